<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     Soak test (scripts/soak_test.sh): the bag in a loop on simulated time
     through mapping_node with the device-model backend injecting a fault
     into every fault_every-th update; soak_monitor.py reports updates,
     fallbacks, drops, RSS and depth error, and ends the launch. -->
<launch>
  <arg name="bag"/>
  <arg name="minutes" default="30"/>
  <arg name="fault" default="garbage"/>
  <arg name="fault_every" default="50"/>
  <arg name="report" default=""/>
  <arg name="max_keyframes" default="4"/>
  <param name="use_sim_time" value="true"/>
  <node pkg="fpga_depth_mapper" type="mapping_node" name="mapping_node" output="log">
    <param name="backend" value="device-model"/>
    <param name="threads" value="1"/>
    <param name="device_model_fault" value="$(arg fault)"/>
    <param name="device_model_fault_every" value="$(arg fault_every)"/>
    <param name="max_keyframes" value="$(arg max_keyframes)"/>
    <remap from="image" to="/camera/image_raw"/>
    <remap from="camera_info" to="/camera/camera_info"/>
  </node>
  <node pkg="rosbag" type="play" name="rosbag_play" output="log"
        args="--clock --quiet --loop --delay=2 $(arg bag)"/>
  <node pkg="fpga_depth_mapper" type="soak_monitor.py" name="soak_monitor" output="screen"
        required="true">
    <param name="bag" value="$(arg bag)"/>
    <param name="minutes" value="$(arg minutes)"/>
    <param name="fault_every" value="$(arg fault_every)"/>
    <param name="report" value="$(arg report)"/>
  </node>
</launch>
