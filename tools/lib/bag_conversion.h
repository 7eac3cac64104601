// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// TUM-layout dataset folders (DESIGN.md section 8) <-> rosbag files, with the
// C++ rosbag API (no ROS master needed).
//
// Bag contents, one set per frame, all stamped with the dataset timestamp
// (header stamp == bag record time):
//   image topic        sensor_msgs/Image mono8 (colour images converted to grey;
//                      NOT undistorted: camera_info carries the distortion), or
//                      with image format jpeg / png sensor_msgs/CompressedImage
//                      on <image topic>/compressed (image_transport's name and
//                      format string, "mono8; jpeg compressed mono8")
//   camera_info topic  sensor_msgs/CameraInfo: K, P = [K|0], R = I, D = [k1 k2 p1 p2 k3]
//                      "plumb_bob", width, height from camera.txt
//   /tf                tf2_msgs/TFMessage, one transform world_frame -> frame_id =
//                      camera-to-world of the optical frame (the pose of
//                      groundtruth.txt associated with the image)
//   depth topic        (optional) sensor_msgs/Image 32FC1, metres, NaN = unknown
// Reading back (bag -> TUM) takes the pose of each image from the /tf
// transform world_frame -> frame_id with the image's stamp (exact, or nearest
// within `pose_tolerance`); no tf tree is built, so the transform must be the
// direct one. Depth images may be 32FC1 metres or 16UC1 millimetres (REP 118).
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_CONVERSION_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_CONVERSION_H_

#include <cstddef>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <sensor_msgs/CameraInfo.h>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"

namespace CLI {
class App;
}  // namespace CLI
namespace rosbag {
class Bag;
}  // namespace rosbag

namespace fdm {

/// Thrown on unusable input (missing topic, bad encoding, ...); the message
/// names the file and, where it applies, the topic and stamp.
class BagConversionError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A bad option of a conversion (e.g. an unknown compression): the caller's
/// mistake, found before any file is touched.
class BagOptionError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws BagOptionError unless `name` is none, lz4 or bz2.
void ValidateBagCompression(const std::string& name);
/// Throws BagOptionError unless `name` is raw, jpeg or png.
void ValidateBagImageFormat(const std::string& name);

struct BagTopics {
  std::string image = "/camera/image_raw";
  std::string camera_info = "/camera/camera_info";
  std::string depth = "/camera/depth_gt";
  std::string tf = "/tf";
  std::string frame_id = "camera_optical";  ///< child frame of the camera pose
  std::string world_frame = "world";
};

/// Adds the flags of the fields of `topics` to a tool's command line
/// (--frame-id, --world-frame, --image-topic, --camera-info-topic,
/// --depth-topic, --tf-topic; defaults as above).
void AddTopicFlags(CLI::App& app, BagTopics* topics);

/// Progress callback: (frames done, frames total).
using ProgressCallback = std::function<void(size_t, size_t)>;

struct TumToBagOptions {
  BagTopics topics;
  bool write_depth = true;              ///< write GT depth when the dataset has some
  bool write_poses = true;              ///< false: no /tf (images only, e.g. for add_poses_to_bag)
  double association_tolerance = 0.02;  ///< s, image <-> pose / depth
  std::string compression = "none";     ///< none | lz4 | bz2
  /// raw (sensor_msgs/Image) | jpeg | png (sensor_msgs/CompressedImage on
  /// <image topic>/compressed)
  std::string image_format = "raw";
  int jpeg_quality = 95;                ///< 1..100, image_format jpeg
  ProgressCallback progress;
};

struct BagToTumOptions {
  BagTopics topics;
  bool read_depth = true;     ///< convert the depth topic if the bag has it
  double pose_tolerance = 0;  ///< s; 0 = the /tf stamp must equal the image stamp
  ProgressCallback progress;
};

struct ConversionSummary {
  size_t frames = 0;                ///< frames written
  size_t depth_frames = 0;          ///< of these, with depth
  size_t skipped_no_pose = 0;       ///< images without a pose
  size_t skipped_other = 0;         ///< depth without image, out-of-order stamps
  size_t depth_pixels_dropped = 0;  ///< depth beyond the PNG range, stored as unknown
};

/// Intrinsics and distortion <-> CameraInfo (plumb_bob). FromCameraInfo
/// throws BagConversionError for another distortion model or a bad K.
sensor_msgs::CameraInfo ToCameraInfo(const PinholeCamera& camera);
PinholeCamera FromCameraInfo(const sensor_msgs::CameraInfo& info);

/// Writes `bag_file` atomically: `write` fills a bag opened under a
/// temporary name beside it (with the given compression: none, lz4, bz2),
/// which is renamed into place when complete; on any failure it is removed
/// and the exception passed on (rosbag's as BagConversionError naming
/// `bag_file`). An existing `bag_file` is replaced only on success.
void WriteBagAtomically(const std::string& bag_file, const std::string& compression,
                        const std::function<void(rosbag::Bag&)>& write);

/// Opens `bag_file` for reading; BagConversionError "<file>: cannot open
/// bag: ..." otherwise.
void OpenBagForReading(rosbag::Bag& bag, const std::string& bag_file);

/// The topics of an open bag with their message types.
std::map<std::string, std::string> BagTopicTypes(const rosbag::Bag& bag);

/// The transform parent <- child (child_to_parent: the child frame's pose in
/// the parent frame, e.g. camera-to-world) as a message, with the quaternion
/// normalized and w >= 0.
geometry_msgs::TransformStamped ToTransformStamped(const Pose& child_to_parent,
                                                   const ros::Time& stamp,
                                                   const std::string& parent,
                                                   const std::string& child);

/// Writes the frames of the dataset that have a pose to `bag_file`.
/// Throws DatasetError (dataset problems) or BagConversionError.
ConversionSummary ConvertTumToBag(const std::string& dataset_dir, const std::string& bag_file,
                                  const TumToBagOptions& options = {});

/// Writes a TUM-layout folder from the bag's image, camera_info, /tf and
/// (optional) depth topics. Throws BagConversionError when the bag cannot be
/// opened, lacks the image or camera_info topic, or no image has a pose.
ConversionSummary ConvertBagToTum(const std::string& bag_file, const std::string& out_dir,
                                  const BagToTumOptions& options = {});

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_BAG_CONVERSION_H_
