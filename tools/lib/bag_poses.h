// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Ground-truth poses into an existing bag as /tf (tool add_poses_to_bag):
// the public EuRoC bags carry images but no pose of the camera, which the
// node takes from tf2 (~world_frame -> the image's frame_id, looked up at
// the image stamp).
//
// The output bag holds every message of the input, unchanged and at its
// record time, plus per image with a pose one tf2_msgs/TFMessage on the tf
// topic: world_frame -> frame_id, stamped with the image's header stamp and
// recorded just before the image. The poses are interpolated to the image
// stamps (linear position, slerp rotation, between the two ground-truth
// samples around the stamp), so that a lookup at the image stamp is exact,
// and a gap in the ground truth wider than `max_gap` is never bridged
// (tf2 itself would interpolate across any gap). Images outside the
// ground truth's time span or in a gap get no transform and are counted.
//
// Ground truth:
//   TUM    "timestamp tx ty tz qx qy qz qw" (seconds, camera-to-world of the
//          optical frame), written as it is;
//   EuRoC  state_groundtruth_estimate0/data.csv ("timestamp [ns], p_RS_R x y
//          z, q_RS w x y z, ...": body-to-world); with the camera's
//          sensor.yaml the camera pose T_WB(t) * T_BS is written, without it
//          the body pose.
// With a sensor.yaml and no camera_info in the input bag (the EuRoC bags
// have none), a camera_info from sensor.yaml (plumb_bob) is written beside
// every image, with its header.
//
// The input is never written: the output must be another file, written
// under a temporary name and renamed when complete (WriteBagAtomically).
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_POSES_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_POSES_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "lib/bag_conversion.h"
#include "lib/euroc.h"

namespace fdm {

enum class GroundTruthFormat { kTum, kEuroc };

/// Reads a ground-truth file as samples of the tracked frame's pose in the
/// world (BodyState::body_to_world holds it: the body for EuRoC, the camera
/// for TUM; interpolate with euroc::InterpolateBodyPose): strictly
/// increasing stamps, finite values, unit quaternions, at least one sample.
/// Throws DatasetError naming the file and line otherwise.
std::vector<euroc::BodyState> ReadGroundTruthPoses(const std::string& file,
                                                   GroundTruthFormat format);

struct AddPosesOptions {
  GroundTruthFormat format = GroundTruthFormat::kTum;
  std::string groundtruth;  ///< the ground-truth file
  /// EuRoC: the camera's sensor.yaml (T_BS and the camera_info); optional.
  std::string sensor_yaml;
  /// Image topic (sensor_msgs/Image or CompressedImage); empty: the bag's
  /// only image topic.
  std::string image_topic;
  /// camera_info topic written from sensor.yaml; empty: beside the image
  /// topic (/cam0/image_raw -> /cam0/camera_info, image_transport's rule).
  std::string camera_info_topic;
  std::string tf_topic = "/tf";
  std::string world_frame = "world";
  /// Child frame of the transforms; empty: the images' header.frame_id.
  std::string frame_id;
  double max_gap = 0.05;  ///< s, the widest ground-truth gap interpolated over
  /// Transforms already in the bag (tf topic or /tf_static) that give
  /// frame_id a parent are an error (two parents); true drops them instead.
  bool replace_existing = false;
  std::string compression = "none";  ///< of the output: none, lz4, bz2
  ProgressCallback progress;         ///< (messages done, messages total)
};

struct AddPosesSummary {
  std::string image_topic;        ///< the image topic used
  std::string frame_id;           ///< the child frame written
  std::string camera_info_topic;  ///< written from sensor.yaml, or empty
  size_t messages = 0;            ///< messages of the input copied
  size_t images = 0;              ///< images on the image topic
  size_t poses = 0;               ///< transforms written (one per image with a pose)
  size_t before_start = 0;        ///< images before the first ground-truth sample
  size_t after_end = 0;           ///< images after the last one
  size_t in_gap = 0;              ///< images in a gap wider than max_gap
  size_t camera_infos = 0;        ///< camera_info messages written
  size_t replaced = 0;            ///< existing transforms of frame_id dropped
  double groundtruth_start = 0, groundtruth_end = 0;  ///< s
  double images_start = 0, images_end = 0;            ///< s, header stamps
};

/// Writes `out_bag`: `in_bag` with the poses of `options.groundtruth` on the
/// tf topic. Throws BagOptionError for bad options (out_bag the same file as
/// in_bag included), DatasetError for a bad ground-truth or sensor file, and
/// BagConversionError for an unusable bag: no or several image topics,
/// images without a frame_id (and no frame_id option), a frame that already
/// has a parent, or no image within the ground truth's time span (with both
/// spans in the message).
AddPosesSummary AddPosesToBag(const std::string& in_bag, const std::string& out_bag,
                              const AddPosesOptions& options);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_POSES_H_
