// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Topic and service names of mapping_node / MappingNodelet (DESIGN.md
// section 7). Inputs are relative to the node's namespace (remap them),
// outputs and services are private (~).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_NODE_CONSTANTS_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_NODE_CONSTANTS_H_

namespace fdm {
namespace ros_node {

// Inputs (node namespace). camera_info is derived from the image topic by
// image_transport (<image namespace>/camera_info).
constexpr char kImageTopic[] = "image";
constexpr char kPoseTopic[] = "pose";
constexpr char kOdometryTopic[] = "odom";
/// ~image_transport compressed: sensor_msgs/CompressedImage on <image>/compressed
/// (image_transport's name for it).
constexpr char kCompressedSuffix[] = "/compressed";

// Outputs (private namespace).
constexpr char kDepthTopic[] = "depth";
constexpr char kDepthCameraInfoTopic[] = "camera_info";
constexpr char kDepthVarianceTopic[] = "depth_variance";
constexpr char kDepthColorTopic[] = "depth_color";
constexpr char kPointsTopic[] = "points";
constexpr char kKeyframeTopic[] = "keyframe";
constexpr char kStatsTopic[] = "stats";
/// pose_mode track: the tracked camera pose (geometry_msgs/PoseStamped in ~world_frame).
constexpr char kTrackedPoseTopic[] = "pose";
/// The frame of the map's first keyframe, <node name>/first_keyframe, on
/// /tf_static (~world_frame -> it): where config/mapping.rviz frames its view.
constexpr char kViewFrameSuffix[] = "first_keyframe";

// Services (private namespace).
constexpr char kResetService[] = "reset";
constexpr char kSaveMapService[] = "save_map";

constexpr char kNodeletName[] = "fpga_depth_mapper/MappingNodelet";
/// Added by mapping_node to the nodelet's argv: a failed start shuts the
/// process down instead of leaving an idle nodelet in a shared manager.
constexpr char kStandaloneArg[] = "--fdm-standalone";

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_NODE_CONSTANTS_H_
