<?xml version="1.0"?>
<!-- Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
     Included by public_bag_*.test: replay.launch with the README's command
     for a bag of make_public_bags.py (played at a quarter of real time and
     kept alive after its end for the checker), and public_bag_check.py. -->
<launch>
  <arg name="bag"/>
  <arg name="truth_bag"/>
  <arg name="camera_frame"/>
  <arg name="image_topic"/>
  <arg name="camera_info_url"/>
  <arg name="pose_mode"/>
  <arg name="publish_tf" default=""/>
  <arg name="min_mapped_share"/>
  <arg name="max_keyframe_error" default="0.001"/>
  <arg name="max_track_error" default="0.05"/>

  <include file="$(find fpga_depth_mapper)/launch/replay.launch">
    <arg name="bag" value="$(arg bag)"/>
    <arg name="image_topic" value="$(arg image_topic)"/>
    <arg name="camera_info_url" value="$(arg camera_info_url)"/>
    <arg name="pose_mode" value="$(arg pose_mode)"/>
    <arg name="publish_tf" value="$(arg publish_tf)"/>
    <!-- the test harness: slow enough for 2 loaded cores, and alive after the bag -->
    <arg name="rate" value="0.25"/>
    <arg name="delay" value="3"/>
    <arg name="keep_alive" value="true"/>
  </include>

  <test test-name="public_bag_check" pkg="fpga_depth_mapper" type="public_bag_check.py"
        time-limit="180">
    <param name="bag" value="$(arg bag)"/>
    <param name="truth_bag" value="$(arg truth_bag)"/>
    <param name="camera_frame" value="$(arg camera_frame)"/>
    <param name="image_topic" value="$(arg image_topic)"/>
    <param name="pose_mode" value="$(arg pose_mode)"/>
    <param name="min_mapped_share" value="$(arg min_mapped_share)"/>
    <param name="max_keyframe_error" value="$(arg max_keyframe_error)"/>
    <param name="max_track_error" value="$(arg max_track_error)"/>
  </test>
</launch>
