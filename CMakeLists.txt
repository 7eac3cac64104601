cmake_minimum_required(VERSION 3.10)
project(fpga_depth_mapper)

# Layers (DESIGN.md section 2), each its own target:
#   fdm_kernel  hw/kernel/      the accelerator source (standard C++ only)
#   fdm_core    src/core/       no ROS: camera, poses, dataset I/O, pipeline, emulation
#   fdm_driver  src/driver/     no ROS: UIO / u-dma-buf driver, FPGA backend, device model
#   fdm_ros     src/ros/        node and nodelet
#   fdm_tools   tools/lib/      shared code of the command-line tools (may use rosbag)
# Source files are globbed per layer; component details live in cmake/*.cmake.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
add_compile_options(-Wall -Wextra)

set(FDM_CATKIN_COMPONENTS
  camera_calibration_parsers
  cv_bridge
  diagnostic_updater
  dynamic_reconfigure
  geometry_msgs
  image_geometry
  image_transport
  message_filters
  message_generation
  nav_msgs
  nodelet
  pluginlib
  rosbag
  roscpp
  roslib
  sensor_msgs
  std_msgs
  std_srvs
  tf2
  tf2_geometry_msgs
  tf2_msgs
  tf2_ros
  topic_tools
)
find_package(catkin REQUIRED COMPONENTS ${FDM_CATKIN_COMPONENTS})
include(cmake/opencv_components.cmake)
find_package(OpenCV REQUIRED COMPONENTS ${FDM_OPENCV_COMPONENTS})
find_package(Eigen3 REQUIRED)
find_package(Threads REQUIRED)
# The golden vectors' SHA-256 (tests, fpga_selftest): libcrypto.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

add_message_files(FILES Keyframe.msg MappingStats.msg)
add_service_files(FILES SaveMap.srv)
generate_messages(DEPENDENCIES geometry_msgs std_msgs)

include(cmake/dynamic_reconfigure.cmake OPTIONAL)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES fdm_core fdm_driver fdm_kernel
  CATKIN_DEPENDS
    camera_calibration_parsers
    cv_bridge
    diagnostic_updater
    dynamic_reconfigure
    geometry_msgs
    image_geometry
    image_transport
    message_filters
    message_runtime
    nav_msgs
    nodelet
    pluginlib
    rosbag
    roscpp
    roslib
    sensor_msgs
    std_msgs
    std_srvs
    tf2
    tf2_geometry_msgs
    tf2_msgs
    tf2_ros
    topic_tools
  DEPENDS EIGEN3 OpenCV
)

# The repository root is an include root so that "hw/kernel/..." resolves.
set(FDM_INCLUDE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
include_directories(SYSTEM ${EIGEN3_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})

# A layer whose folder has no sources yet still gets its (empty) library.
macro(fdm_nonempty var)
  if(NOT ${var})
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${var}_empty.cpp "// no sources yet\n")
    set(${var} ${CMAKE_CURRENT_BINARY_DIR}/${var}_empty.cpp)
  endif()
endmacro()

include(cmake/kernel.cmake)
include(cmake/core.cmake)
include(cmake/driver.cmake)
include(cmake/ros.cmake)
include(cmake/tools.cmake)

install(TARGETS fdm_core fdm_driver fdm_kernel
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY hw/kernel/ DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/hw/kernel)

if(CATKIN_ENABLE_TESTING)
  include(cmake/tests.cmake)
endif()
