<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     mapping_node with its parameters (DESIGN.md section 7). Inputs are
     remappable; outputs are /<node_name>/depth, .../camera_info,
     .../depth_variance, .../depth_color, .../points, .../keyframe, .../stats,
     .../pose (pose_mode track), and the services .../reset, .../save_map. Every ~parameter not given
     here keeps the core's default (LSD-SLAM's); add more with `params`. -->
<launch>
  <arg name="image" default="/camera/image_raw" doc="input image (mono8, mono16, rgb8, bgr8)"/>
  <arg name="camera_info" default="/camera/camera_info" doc="its camera_info (same stamps)"/>
  <arg name="pose" default="/camera/pose" doc="geometry_msgs/PoseStamped input, with pose_source:=topic"/>
  <arg name="pose_source" default="tf" doc="tf | topic | odom"/>
  <arg name="odom" default="/odom" doc="nav_msgs/Odometry input, with pose_source:=odom"/>
  <arg name="body_frame" default="base_link" doc="pose_source odom: the odometry's child frame; camera extrinsic from tf"/>
  <arg name="pose_mode" default="given" doc="given | refine (track against the keyframe, given pose as prior) | track (images only)"/>
  <arg name="publish_tf" default="true" doc="pose_mode track: publish tf world_frame -> the image's frame"/>
  <arg name="image_transport" default="raw" doc="raw | compressed (JPEG / PNG CompressedImage on image/compressed)"/>
  <arg name="world_frame" default="world" doc="frame of the poses, points and keyframes"/>
  <arg name="backend" default="auto" doc="auto | fpga | emulation | device-model"/>
  <arg name="emulation_mode" default="parallel" doc="parallel | dataflow | concurrent"/>
  <arg name="datapath" default="float" doc="float | fixed: the kernel's arithmetic (hw/README.md)"/>
  <arg name="threads" default="0" doc="emulation threads, 0 = all cores"/>
  <arg name="downscale" default="1" doc="integer factor the images are downscaled by (intrinsics scaled)"/>
  <arg name="uio_name" default="fdm_map_update" doc="/sys/class/uio/uioN/name of the accelerator"/>
  <arg name="udmabuf_name" default="udmabuf0" doc="u-dma-buf device of the DMA buffers"/>
  <arg name="tf_timeout" default="0.1" doc="s to wait for the image's transform"/>
  <arg name="params" default="$(find fpga_depth_mapper)/config/mapping.yaml"
       doc="YAML file of further ~parameters"/>
  <arg name="node_name" default="mapping_node"/>
  <arg name="required" default="false" doc="end the launch when the node ends"/>
  <arg name="output" default="screen"/>
  <arg name="launch_prefix" default=""/>

  <node pkg="fpga_depth_mapper" type="mapping_node" name="$(arg node_name)"
        output="$(arg output)" required="$(arg required)" launch-prefix="$(arg launch_prefix)">
    <rosparam command="load" file="$(arg params)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="emulation_mode" value="$(arg emulation_mode)"/>
    <param name="datapath" value="$(arg datapath)"/>
    <param name="threads" value="$(arg threads)"/>
    <param name="downscale" value="$(arg downscale)"/>
    <param name="uio_name" value="$(arg uio_name)"/>
    <param name="udmabuf_name" value="$(arg udmabuf_name)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="body_frame" value="$(arg body_frame)"/>
    <param name="pose_mode" value="$(arg pose_mode)"/>
    <param name="publish_tf" value="$(arg publish_tf)"/>
    <param name="image_transport" value="$(arg image_transport)"/>
    <param name="world_frame" value="$(arg world_frame)"/>
    <param name="tf_timeout" value="$(arg tf_timeout)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="camera_info" to="$(arg camera_info)"/>
    <remap from="pose" to="$(arg pose)"/>
    <remap from="odom" to="$(arg odom)"/>
  </node>
</launch>
