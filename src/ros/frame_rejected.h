// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Why the node dropped a frame: every stage of the node (input, pose
// source, time, mapper) throws FrameRejected with its kind and a message
// naming the bad value; the worker counts it and warns once per kind every
// few seconds (wall time).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_REJECTED_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_REJECTED_H_

#include <stdexcept>
#include <string>

namespace fdm {
namespace ros_node {

/// The kind of a rejection (the warning's prefix: "bad image", "bad
/// camera_info", "no pose", "no camera extrinsic", "time", "mapping").
enum class Reject { kImage, kCamera, kPose, kExtrinsic, kTime, kMapping };

struct FrameRejected : std::runtime_error {
  FrameRejected(Reject r, const std::string& what) : std::runtime_error(what), reason(r) {}
  Reject reason;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_REJECTED_H_
