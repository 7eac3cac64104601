<?xml version="1.0"?>
<package format="3">
  <name>fpga_depth_mapper</name>
  <version>0.1.0</version>
  <description>
    Direct semi-dense monocular depth mapping (LSD-SLAM's keyframe mapping) as
    the streaming FPGA accelerator of Boikos and Bouganis (ARC 2019): HLS C++
    kernel, bit-exact CPU emulation, UIO/u-dma-buf driver for Xilinx Zynq,
    ROS node and nodelet, offline mapper and dataset tools.
  </description>
  <maintainer email="maintainers@fpga-depth-mapper.invalid">fpga_depth_mapper maintainers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>camera_calibration_parsers</depend>
  <depend>rosbag</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_geometry_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>topic_tools</depend>
  <depend>cv_bridge</depend>
  <depend>image_transport</depend>
  <depend>image_geometry</depend>
  <depend>message_filters</depend>
  <depend>nav_msgs</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>diagnostic_updater</depend>
  <depend>dynamic_reconfigure</depend>
  <depend>eigen</depend>
  <depend>libopencv-dev</depend>
  <build_depend>libcli11-dev</build_depend>
  <depend>yaml-cpp</depend>
  <depend>libssl-dev</depend>

  <build_depend>message_generation</build_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <exec_depend>message_runtime</exec_depend>
  <exec_depend>depth_image_proc</exec_depend>
  <exec_depend>rviz</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>rosunit</test_depend>
  <test_depend>gtest</test_depend>

  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
