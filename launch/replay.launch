<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     Replays a bag (e.g. from tum_to_bag) into mapping_node on simulated
     time and ends when the bag has finished:
       roslaunch fpga_depth_mapper replay.launch bag:=/path/seq.bag rviz:=true
     Topics: /mapping_node/depth, /mapping_node/points, ... -->
<launch>
  <arg name="bag" doc="bag file with image, camera_info and /tf (world -> camera optical frame)"/>
  <arg name="image_topic" default="/camera/image_raw"/>
  <arg name="camera_info_topic" default="/camera/camera_info"/>
  <arg name="world_frame" default="world"/>
  <arg name="backend" default="emulation" doc="emulation | device-model | fpga | auto"/>
  <arg name="rate" default="1.0" doc="bag play rate"/>
  <arg name="rviz" default="false" doc="start rviz with config/mapping.rviz"/>
  <arg name="delay" default="2.0" doc="s before playing, for the node to subscribe"/>
  <arg name="threads" default="0"/>
  <arg name="params" default="$(find fpga_depth_mapper)/config/mapping.yaml"/>
  <arg name="pose_mode" default="given" doc="given | refine | track (a bag without /tf: images only)"/>
  <arg name="image_transport" default="raw" doc="raw | compressed (image_topic/compressed)"/>
  <arg name="launch_prefix" default="" doc="prefix of the node's command, e.g. a profiler (perf record -g)"/>

  <param name="use_sim_time" value="true"/>

  <include file="$(find fpga_depth_mapper)/launch/mapping.launch">
    <arg name="image" value="$(arg image_topic)"/>
    <arg name="camera_info" value="$(arg camera_info_topic)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="backend" value="$(arg backend)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="params" value="$(arg params)"/>
    <arg name="pose_mode" value="$(arg pose_mode)"/>
    <arg name="image_transport" value="$(arg image_transport)"/>
    <arg name="node_name" value="mapping_node"/>
    <arg name="launch_prefix" value="$(arg launch_prefix)"/>
  </include>

  <node pkg="rosbag" type="play" name="rosbag_play" required="true" output="screen"
        args="--clock --quiet --rate=$(arg rate) --delay=$(arg delay) $(arg bag)"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz"
        args="-d $(find fpga_depth_mapper)/config/mapping.rviz"/>
</launch>
