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
#include "fpga_depth_mapper/keyframe_archive.h"

namespace fdm {

enum class PoseSource {
  kTf,        ///< tf2: ~world_frame -> image frame_id at the image stamp
  kTopic,     ///< geometry_msgs/PoseStamped on `pose` (camera optical frame in world)
  kOdometry,  ///< nav_msgs/Odometry on `odom` (~body_frame in world; the camera
              ///< extrinsic ~body_frame -> image frame_id from tf2; covariance
              ///< and twist ignored)
};
/// "tf" / "topic" / "odom"; throws std::invalid_argument otherwise.
PoseSource ParsePoseSource(const std::string& name);
std::string ToString(PoseSource source);

/// How images arrive: sensor_msgs/Image through image_transport ("raw") or
/// sensor_msgs/CompressedImage (JPEG / PNG) on <image>/compressed, decoded
/// with OpenCV ("compressed"; Debian ships no compressed image_transport plugin).
enum class ImageInput { kRaw, kCompressed };
/// "raw" / "compressed"; throws std::invalid_argument otherwise.
ImageInput ParseImageInput(const std::string& name);
std::string ToString(ImageInput input);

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

/// Keyframes the node's DepthMapper keeps (the current and the previous one).
constexpr int kMapperKeyframes = 2;
/// s: bounds of ~camera_info_timeout and ~tf_timeout (ros::Duration and the
/// pairing window's int64 nanoseconds stay far inside their range).
constexpr double kMaxCameraInfoTimeout = 3600.0;
constexpr double kMaxTfTimeout = 60.0;
/// Frames: bound of ~queue_size (each waiting frame holds its image).
constexpr int kMaxQueueSize = 64;
/// s: bound of ~queue_max_age.
constexpr double kMaxQueueAge = 10.0;

struct NodeOptions {
  /// mapping.max_keyframes is always kMapperKeyframes: the mapper keeps the
  /// current keyframe and the one just finalized; the finalized ones live
  /// compactly in the archive.
  MappingOptions mapping = [] {
    MappingOptions m;
    m.max_keyframes = kMapperKeyframes;
    return m;
  }();
  BackendOptions backend;
  /// ~max_keyframes, ~max_map_memory_mb, ~evict_policy, ~evict_file.
  ArchiveOptions archive;

  /// s: a frame stamped further ahead of the clock (ros::Time::now()) is
  /// rejected with a warning (and the tf buffer cleared).
  double max_stamp_ahead = 10.0;
  /// s: a jump forward beyond this resets the map and clears the tf buffer
  /// (a jump back beyond mapping.reset_on_time_jump_back does the same).
  double reset_on_time_jump_forward = 60.0;
  /// s: images without a camera_info of the same stamp for this long give a
  /// warning; also the pairing window (int64 ns). In (0, kMaxCameraInfoTimeout].
  double camera_info_timeout = 2.0;

  std::string world_frame = "world";  ///< frame of poses, ~points, ~keyframe
  /// Calibration file overriding the camera_info topic's intrinsics
  /// ("file:///..." or a path, "package://pkg/..."): camera_calibration_parsers
  /// YAML / INI or a EuRoC sensor.yaml (camera_info_file.h). Set: the node
  /// subscribes to no camera_info. Empty: the topic's.
  std::string camera_info_url;
  /// ~points in the world frame (default) or in the keyframe's optical frame.
  bool points_in_world = true;
  /// Where poses come from; unused (no pose input at all) with
  /// mapping.pose_mode == PoseMode::kTrack.
  PoseSource pose_source = PoseSource::kTf;
  /// pose_source odom: the frame the Odometry poses (child_frame_id); the
  /// camera's extrinsic is the tf2 transform ~body_frame -> image frame_id.
  std::string body_frame = "base_link";
  ImageInput image_input = ImageInput::kRaw;  ///< ~image_transport
  /// pose_mode track: publish the tracked pose as tf2 ~world_frame -> image
  /// frame_id (off if the camera frame already has a parent in the tf tree).
  bool publish_tf = true;
  double tf_timeout = 0.1;         ///< s to wait for the image's transform
  double pose_tolerance = 0.005;   ///< s between image and nearest PoseStamped
  int pose_buffer_size = 400;      ///< PoseStamped messages kept
  /// Frames waiting for the mapping thread, in [1, kMaxQueueSize]. When the
  /// queue is full the oldest waiting frame is dropped (counted): 1 is the
  /// newest frame only (lowest latency). The default 8 (267 ms at 30 fps)
  /// carries a keyframe creation and the new keyframe's first update (about
  /// 100 ms each at 640x480, back to back: 6-7 frames arrive meanwhile)
  /// without a drop when the mapping thread's mean keeps up; queue_max_age
  /// bounds the wait.
  int queue_size = 8;
  /// s a frame may wait for the mapping thread: an older one is dropped
  /// (counted) when a newer one waits, so the latency stays bounded (at most
  /// this plus one frame's processing) and a machine that cannot keep up
  /// maps the newest frames, at any frame rate. 0 = no bound (the length
  /// only); in [0, kMaxQueueAge]. The default 0.25 s lets the 8 frames of a
  /// 30 fps camera wait and keeps the latency below ~max_latency (0.5 s).
  double queue_max_age = 0.25;
  /// ~init_mode two-view: from the start until this many frames are tracked
  /// after it, no frame is dropped (the queue holds up to kMaxQueueSize):
  /// the young first keyframe needs small steps (measured on a rendered desk
  /// with every third frame dropped from the start: 10.8 % ATE, against
  /// 0.14 % with its first 10 frames in order). 0 = off; in [0, 1000].
  int start_frames_in_order = 5;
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
  /// Wall s during which frames arrive and none is mapped (nothing started,
  /// every frame skipped or lost): diagnostics ERROR naming why.
  double stall_warn_s = 10.0;

  /// Throws std::invalid_argument naming the first bad option (includes
  /// MappingOptions::Validate()).
  void Validate() const;
};

/// mapping_node: true once the nodelet hosted in this process failed to
/// start (the process then exits 1, not 0, after ros::spin returns).
bool StandaloneStartFailed();
void SetStandaloneStartFailed();

/// Reads every option from `pnh` (private node handle). A frame id with a
/// leading slash (~world_frame, ~body_frame) is read without it, with one
/// INFO line. Missing parameters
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
