<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     mapping_node with its parameters (DESIGN.md section 7). Inputs are
     remappable; outputs are /<node_name>/depth, .../camera_info,
     .../depth_variance, .../depth_color, .../points, .../keyframe, .../stats,
     .../pose (pose_mode track), and the services .../reset, .../save_map.
     The `params` YAML is loaded first; an argument below overrides it only
     when given (every one defaults to "": the YAML's value, else the node's
     default, named in its doc). Every ~parameter not given keeps the core's
     default (LSD-SLAM's). -->
<launch>
  <arg name="image" default="/camera/image_raw" doc="input image (mono8, mono16, rgb8, bgr8)"/>
  <arg name="camera_info" default="/camera/camera_info" doc="its camera_info (same stamps)"/>
  <arg name="pose" default="/camera/pose" doc="geometry_msgs/PoseStamped input, with pose_source:=topic"/>
  <arg name="odom" default="/odom" doc="nav_msgs/Odometry input, with pose_source:=odom"/>
  <arg name="pose_source" default="" doc="tf (node default) | topic | odom"/>
  <arg name="body_frame" default="" doc="pose_source odom: the odometry's child frame; camera extrinsic from tf (node default base_link)"/>
  <arg name="pose_mode" default="" doc="given (node default) | refine (track against the keyframe, given pose as prior) | track (images only)"/>
  <arg name="publish_tf" default="" doc="pose_mode track: publish tf world_frame -> the image's frame (node default true)"/>
  <arg name="camera_info_url" default="" doc="calibration file overriding the camera_info topic (file:///..., package://..., a path: camera_calibration_parsers YAML / INI or a EuRoC sensor.yaml); then no camera_info topic is needed"/>
  <arg name="image_transport" default="" doc="raw (node default) | compressed (JPEG / PNG CompressedImage on image/compressed)"/>
  <arg name="world_frame" default="" doc="frame of the poses, points and keyframes (node default world)"/>
  <arg name="backend" default="" doc="auto (node default) | fpga | emulation | device-model"/>
  <arg name="emulation_mode" default="" doc="parallel (node default) | dataflow | concurrent"/>
  <arg name="datapath" default="" doc="float (node default) | fixed: the kernel's arithmetic (hw/README.md)"/>
  <arg name="threads" default="" doc="emulation threads (node default 0 = all cores)"/>
  <arg name="downscale" default="" doc="integer factor the images are downscaled by, intrinsics scaled (node default 1)"/>
  <arg name="uio_name" default="" doc="/sys/class/uio/uioN/name of the accelerator (node default fdm_map_update)"/>
  <arg name="udmabuf_name" default="" doc="u-dma-buf device of the DMA buffers (node default udmabuf0)"/>
  <arg name="tf_timeout" default="" doc="s to wait for the image's transform (node default 0.1)"/>
  <arg name="depth_color_min" default="" doc="m, red end of ~depth_color (config/mapping.yaml: 0.5)"/>
  <arg name="depth_color_max" default="" doc="m, blue end of ~depth_color (config/mapping.yaml: 8)"/>
  <arg name="params" default="$(find fpga_depth_mapper)/config/mapping.yaml"
       doc="YAML file of further ~parameters (loaded first: the arguments given override it)"/>
  <arg name="node_name" default="mapping_node"/>
  <arg name="required" default="false" doc="end the launch when the node ends"/>
  <arg name="output" default="screen"/>
  <arg name="launch_prefix" default=""/>

  <node pkg="fpga_depth_mapper" type="mapping_node" name="$(arg node_name)"
        output="$(arg output)" required="$(arg required)" launch-prefix="$(arg launch_prefix)">
    <rosparam command="load" file="$(arg params)"/>
    <param if="$(eval backend != '')" name="backend" value="$(arg backend)"/>
    <param if="$(eval emulation_mode != '')" name="emulation_mode" value="$(arg emulation_mode)"/>
    <param if="$(eval datapath != '')" name="datapath" value="$(arg datapath)"/>
    <param if="$(eval threads != '')" name="threads" type="int" value="$(arg threads)"/>
    <param if="$(eval downscale != '')" name="downscale" type="int" value="$(arg downscale)"/>
    <param if="$(eval uio_name != '')" name="uio_name" value="$(arg uio_name)"/>
    <param if="$(eval udmabuf_name != '')" name="udmabuf_name" value="$(arg udmabuf_name)"/>
    <param if="$(eval pose_source != '')" name="pose_source" value="$(arg pose_source)"/>
    <param if="$(eval body_frame != '')" name="body_frame" type="str" value="$(arg body_frame)"/>
    <param if="$(eval pose_mode != '')" name="pose_mode" value="$(arg pose_mode)"/>
    <param if="$(eval publish_tf != '')" name="publish_tf" type="bool" value="$(arg publish_tf)"/>
    <param if="$(eval camera_info_url != '')" name="camera_info_url" type="str" value="$(arg camera_info_url)"/>
    <param if="$(eval image_transport != '')" name="image_transport" value="$(arg image_transport)"/>
    <param if="$(eval world_frame != '')" name="world_frame" type="str" value="$(arg world_frame)"/>
    <param if="$(eval tf_timeout != '')" name="tf_timeout" type="double" value="$(arg tf_timeout)"/>
    <param if="$(eval depth_color_min != '')" name="depth_color_min" type="double" value="$(arg depth_color_min)"/>
    <param if="$(eval depth_color_max != '')" name="depth_color_max" type="double" value="$(arg depth_color_max)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="pose" to="$(arg pose)"/>
    <remap from="odom" to="$(arg odom)"/>
  </node>
</launch>
