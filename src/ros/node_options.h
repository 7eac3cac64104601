// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The options of mapping_node / MappingNodelet: the core's MappingOptions
// and BackendOptions plus the ROS layer's own, read from ~parameters with
// the core's defaults and validated once at start.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_NODE_OPTIONS_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_NODE_OPTIONS_H_

#include <string>
#include <vector>

#include <ros/node_handle.h>

#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/depth_mapper.h"

namespace fdm {

enum class PoseSource {
  kTf,     ///< tf2: ~world_frame -> image frame_id at the image stamp
  kTopic,  ///< geometry_msgs/PoseStamped on `pose` (camera optical frame in world)
};
/// "tf" / "topic"; throws std::invalid_argument otherwise.
PoseSource ParsePoseSource(const std::string& name);
std::string ToString(PoseSource source);

/// LSD-SLAM viewer style point filter (KeyFrameDisplay): a point is drawn
/// if its depth variance is small enough, absolute and relative to the
/// keyframe's mean depth, and enough neighbours agree with it.
struct PointFilterOptions {
  /// var(idepth) * depth^4 / mean_depth^2 must not exceed this
  /// (LSD-SLAM's scaledDepthVarTH, for keyframes scaled to mean depth 1).
  double max_scaled_depth_var = 1e-3;
  /// var(idepth) * depth^4 (m^2) must not exceed this (absDepthVarTH).
  double max_abs_depth_var = 1e-1;
  /// Valid 8-neighbours whose inverse depth agrees within the summed
  /// variances (minNearSupport); 0 disables the check.
  int min_near_support = 7;
};

struct NodeOptions {
  MappingOptions mapping;
  BackendOptions backend;

  std::string world_frame = "world";  ///< frame of poses, ~points, ~keyframe
  /// ~points in the world frame (default) or in the keyframe's optical frame.
  bool points_in_world = true;
  PoseSource pose_source = PoseSource::kTf;
  double tf_timeout = 0.1;         ///< s to wait for the image's transform
  double pose_tolerance = 0.005;   ///< s between image and nearest PoseStamped
  int pose_buffer_size = 400;      ///< PoseStamped messages kept
  /// Integer factor the (rectified) images are downscaled by before mapping,
  /// intrinsics scaled to match (PinholeCamera::Downscaled): a camera larger
  /// than the accelerator's design point runs on it. Outputs are published
  /// at the downscaled size with the matching camera_info.
  int downscale = 1;

  double depth_color_min = 0.5;    ///< m, red end of ~depth_color's fixed scale
  double depth_color_max = 8.0;    ///< m, blue end
  PointFilterOptions points;

  // Diagnostics.
  double expected_rate_min = 5.0;   ///< Hz of map updates, below: warning
  double expected_rate_max = 120.0; ///< Hz, above: warning
  double max_latency = 0.5;         ///< s image stamp -> depth publish, above: warning

  /// Throws std::invalid_argument naming the first bad option (includes
  /// MappingOptions::Validate()).
  void Validate() const;
};

/// Reads every option from `pnh` (private node handle). Missing parameters
/// keep the defaults above; a parameter of the wrong type or an invalid
/// value throws std::invalid_argument naming the parameter and the value.
NodeOptions LoadNodeOptions(const ros::NodeHandle& pnh);

/// The ParamBlock thresholds reachable as ~parameters (and, the subset in
/// cfg/Mapping.cfg, by dynamic_reconfigure): name and member.
struct FloatParamField {
  const char* name;
  float ParamBlock::*member;
};
struct IntParamField {
  const char* name;
  int32_t ParamBlock::*member;
};
const std::vector<FloatParamField>& FloatParamFields();
const std::vector<IntParamField>& IntParamFields();

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_NODE_OPTIONS_H_
