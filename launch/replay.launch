<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     Replays a bag (e.g. from tum_to_bag, or a TUM RGB-D / EuRoC bag) into
     mapping_node on simulated time and ends when the bag has finished:
       roslaunch fpga_depth_mapper replay.launch bag:=/path/seq.bag rviz:=true
     Topics: /mapping_node/depth, /mapping_node/points, ...
     The node's options default to "" (the `params` YAML's value, else the
     node's default): a value in params:= is not overridden. The node is
     required: when it stops (e.g. a bad parameter), the replay ends.
     replay_check (scripts/replay_check.py) watches the node's ~stats and,
     once the bag has ended and the node is idle, prints whether anything
     was mapped and ends the launch. roslaunch always exits 0: for an exit
     status (0 mapped, 1 nothing mapped or stopped early, else the node's
     exit code) run it through
       rosrun fpga_depth_mapper replay.sh bag:=/path/seq.bag [args] -->
<launch>
  <arg name="bag" doc="bag file with image, camera_info (or camera_info_url) and /tf (world -> camera optical frame; none for pose_mode track)"/>
  <arg name="image_topic" default="/camera/image_raw"/>
  <arg name="camera_info_topic" default="/camera/camera_info"/>
  <arg name="camera_info_url" default="" doc="calibration file overriding the bag's camera_info (file:///..., package://..., a path: camera_calibration_parsers YAML / INI or a EuRoC sensor.yaml)"/>
  <arg name="world_frame" default="" doc="frame of the poses (node default world; a leading slash is dropped)"/>
  <arg name="backend" default="emulation" doc="emulation | device-model | fpga | auto"/>
  <arg name="rate" default="1.0" doc="bag play rate"/>
  <arg name="rviz" default="false" doc="start rviz with config/mapping.rviz"/>
  <arg name="delay" default="2.0" doc="s before playing, for the node to subscribe"/>
  <arg name="threads" default=""/>
  <arg name="params" default="$(find fpga_depth_mapper)/config/mapping.yaml"/>
  <arg name="pose_mode" default="" doc="given (node default) | refine | track (images only)"/>
  <arg name="pose_source" default="" doc="tf (node default) | topic | odom"/>
  <arg name="pose_topic" default="/camera/pose" doc="PoseStamped, with pose_source:=topic"/>
  <arg name="odom_topic" default="/odom" doc="nav_msgs/Odometry, with pose_source:=odom"/>
  <arg name="body_frame" default="" doc="pose_source odom: the odometry's child frame (node default base_link)"/>
  <arg name="publish_tf" default="" doc="pose_mode track: publish tf world -> camera (node default true; false for a bag whose /tf already has the camera)"/>
  <arg name="image_transport" default="" doc="raw (node default) | compressed (image_topic/compressed)"/>
  <arg name="depth_color_min" default="" doc="m, red end of ~depth_color and rviz's view of it (config/mapping.yaml: 0.5)"/>
  <arg name="depth_color_max" default="" doc="m, blue end (config/mapping.yaml: 8)"/>
  <arg name="keep_alive" default="false" doc="keep rosbag play (and so the launch) alive after the bag's end, e.g. to inspect the map"/>
  <arg name="launch_prefix" default="" doc="prefix of the node's command, e.g. a profiler (perf record -g)"/>
  <arg name="status_file" default="" doc="replay_check writes its exit code and verdict here (scripts/replay.sh sets it)"/>
  <arg name="settle" default="3" doc="wall s without ~stats after the bag's end before the verdict"/>
  <arg name="check" default="true" doc="false: no replay_check; the launch ends with the bag (rosbag play required), without a verdict"/>
  <arg name="_no_check" value="$(eval not arg('check'))"/>
  <arg name="_check_ends" value="$(eval bool(arg('check')) and not arg('keep_alive'))"/>
  <arg name="_check_stays" value="$(eval bool(arg('check')) and bool(arg('keep_alive')))"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find fpga_depth_mapper)/launch/mapping.launch">
    <arg name="image" value="$(arg image_topic)"/>
    <arg name="camera_info" value="$(arg camera_info_topic)"/>
    <arg name="camera_info_url" value="$(arg camera_info_url)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="backend" value="$(arg backend)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="params" value="$(arg params)"/>
    <arg name="pose_mode" value="$(arg pose_mode)"/>
    <arg name="pose_source" value="$(arg pose_source)"/>
    <arg name="pose" value="$(arg pose_topic)"/>
    <arg name="odom" value="$(arg odom_topic)"/>
    <arg name="body_frame" value="$(arg body_frame)"/>
    <arg name="publish_tf" value="$(arg publish_tf)"/>
    <arg name="image_transport" value="$(arg image_transport)"/>
    <arg name="depth_color_min" value="$(arg depth_color_min)"/>
    <arg name="depth_color_max" value="$(arg depth_color_max)"/>
    <arg name="node_name" value="mapping_node"/>
    <arg name="required" value="true"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
  </include>

  <!-- the end of the bag ends the launch through replay_check's verdict,
       once the node has mapped its last frames (check:=false: at once) -->
  <node pkg="rosbag" type="play" name="rosbag_play" output="screen" required="$(arg _no_check)"
        args="--clock --quiet --rate=$(arg rate) --delay=$(arg delay) $(arg bag)"
        unless="$(arg keep_alive)"/>
  <node pkg="rosbag" type="play" name="rosbag_play" required="true" output="screen"
        args="--clock --quiet --keep-alive --rate=$(arg rate) --delay=$(arg delay) $(arg bag)"
        if="$(arg keep_alive)"/>

  <node pkg="fpga_depth_mapper" type="replay_check.py" name="replay_check" output="screen"
        required="true" if="$(arg _check_ends)">
    <param name="bag" value="$(arg bag)"/>
    <param name="status_file" value="$(arg status_file)"/>
    <param name="settle_s" value="$(arg settle)"/>
  </node>
  <!-- keep_alive: the verdict is printed and the launch goes on -->
  <node pkg="fpga_depth_mapper" type="replay_check.py" name="replay_check" output="screen"
        if="$(arg _check_stays)">
    <param name="bag" value="$(arg bag)"/>
    <param name="status_file" value="$(arg status_file)"/>
    <param name="settle_s" value="$(arg settle)"/>
  </node>

  <!-- rviz's fixed frame: the config's (world), or world_frame without its slash. -->
  <arg name="rviz_fixed_frame" value="$(eval world_frame.lstrip('/'))"/>
  <node if="$(eval rviz and world_frame == '')" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find fpga_depth_mapper)/config/mapping.rviz">
    <remap from="camera_image" to="$(arg image_topic)"/>
  </node>
  <node if="$(eval rviz and world_frame != '')" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find fpga_depth_mapper)/config/mapping.rviz -f $(arg rviz_fixed_frame)">
    <remap from="camera_image" to="$(arg image_topic)"/>
  </node>
</launch>
