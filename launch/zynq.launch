<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     mapping_node on a Zynq board: the FPGA backend through UIO + u-dma-buf
     (device names as in hw/), poses from tf2. Run rviz and recording on a PC
     on the same ROS master (README: "Splitting the graph across machines"). -->
<launch>
  <arg name="image" default="/camera/image_raw"/>
  <arg name="camera_info" default="/camera/camera_info"/>
  <arg name="pose" default="/camera/pose"/>
  <arg name="pose_source" default="tf" doc="tf | topic | odom"/>
  <arg name="odom" default="/odom" doc="nav_msgs/Odometry, with pose_source:=odom"/>
  <arg name="body_frame" default="base_link"/>
  <arg name="pose_mode" default="given" doc="given | refine | track"/>
  <arg name="world_frame" default="world"/>
  <arg name="publish_tf" default="" doc="pose_mode track: publish tf world_frame -> the image's frame (node default true)"/>
  <arg name="camera_info_url" default="" doc="calibration file overriding the camera_info topic (file://, package://, a path; YAML / INI / EuRoC sensor.yaml)"/>
  <arg name="backend" default="fpga" doc="fpga fails at start without the device; auto falls back"/>
  <arg name="uio_name" default="fdm_map_update"/>
  <arg name="udmabuf_name" default="udmabuf0"/>
  <arg name="threads" default="2" doc="fallback emulation threads (the two Cortex-A9 cores)"/>

  <include file="$(find fpga_depth_mapper)/launch/mapping.launch">
    <arg name="image" value="$(arg image)"/>
    <arg name="camera_info" value="$(arg camera_info)"/>
    <arg name="pose" value="$(arg pose)"/>
    <arg name="pose_source" value="$(arg pose_source)"/>
    <arg name="odom" value="$(arg odom)"/>
    <arg name="body_frame" value="$(arg body_frame)"/>
    <arg name="pose_mode" value="$(arg pose_mode)"/>
    <arg name="world_frame" value="$(arg world_frame)"/>
    <arg name="publish_tf" value="$(arg publish_tf)"/>
    <arg name="camera_info_url" value="$(arg camera_info_url)"/>
    <arg name="backend" value="$(arg backend)"/>
    <arg name="threads" value="$(arg threads)"/>
    <arg name="uio_name" value="$(arg uio_name)"/>
    <arg name="udmabuf_name" value="$(arg udmabuf_name)"/>
    <arg name="params" value="$(find fpga_depth_mapper)/config/zynq.yaml"/>
    <arg name="required" value="true"/>
  </include>
</launch>
