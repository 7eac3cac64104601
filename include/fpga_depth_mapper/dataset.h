// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Dataset folders in the TUM RGB-D layout (DESIGN.md section 8):
//   rgb.txt          "timestamp path"            (# comments allowed)
//   groundtruth.txt  "timestamp tx ty tz qx qy qz qw", camera-to-world of the optical frame
//   depth.txt        "timestamp path" (optional), 16-bit PNG, 5000 per metre, 0 = unknown
//   camera.txt       "fx fy cx cy width height", second line "k1 k2 p1 p2 k3" (optional)
// Errors throw DatasetError naming the file and line.
#ifndef FPGA_DEPTH_MAPPER_DATASET_H_
#define FPGA_DEPTH_MAPPER_DATASET_H_

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr double kTumDepthScale = 5000.0;  ///< 16-bit depth PNG units per metre
/// Largest depth a TUM depth PNG can hold (65535 / 5000 = 13.107 m).
constexpr double kTumMaxDepth = 65535.0 / kTumDepthScale;

struct TimedPath {
  double timestamp = 0;
  std::string path;  ///< relative to the dataset folder
};

struct TimedPose {
  double timestamp = 0;
  Pose camera_to_world = Pose::Identity();
};

struct DatasetFrame {
  double timestamp = 0;
  std::string image_path;  ///< absolute
  Pose camera_to_world = Pose::Identity();
  double pose_time_offset = 0;  ///< |pose stamp - image stamp|, s
  std::string depth_path;       ///< absolute, empty if none
};

// ---- file level readers and writers (throw DatasetError with file:line) ----
PinholeCamera ReadCameraFile(const std::string& file);
void WriteCameraFile(const std::string& file, const PinholeCamera& camera);
/// Timestamps must be strictly increasing.
std::vector<TimedPath> ReadTimedPathList(const std::string& file);
void WriteTimedPathList(const std::string& file, const std::vector<TimedPath>& list,
                        const std::string& header_comment);
std::vector<TimedPose> ReadTrajectory(const std::string& file);
void WriteTrajectory(const std::string& file, const std::vector<TimedPose>& poses,
                     const std::string& header_comment);

/// Depth PNG (16-bit, 5000/m) <-> CV_32FC1 metres with NaN for unknown.
/// Writing: NaN, +inf and 0 are stored as 0 (unknown), values are rounded to
/// the nearest 1/5000 m; a negative depth or one beyond kTumMaxDepth throws
/// DatasetError (count and worst value in the message) -- callers that render
/// farther than 13.1 m must set those pixels to NaN themselves.
cv::Mat ReadDepthPng(const std::string& file);
void WriteDepthPng(const std::string& file, const cv::Mat& depth_m);

struct DatasetOptions {
  double association_tolerance = 0.02;  ///< s, max |pose stamp - image stamp|
  bool undistort = true;                ///< undistort images when camera.txt has distortion
  /// false: groundtruth.txt may be absent (tracking from images alone);
  /// then every image of rgb.txt is a frame with an identity pose and
  /// has_poses() is false. When the file exists it is used as always.
  bool require_poses = true;
};

/// A TUM-layout dataset: frames associated with poses (and depth, if any).
class TumDataset {
 public:
  /// Reads the index files; throws DatasetError on any problem.
  explicit TumDataset(const std::string& folder, const DatasetOptions& options = {});

  const std::string& folder() const { return folder_; }
  /// The camera of the files (possibly distorted).
  const PinholeCamera& input_camera() const { return input_camera_; }
  /// The camera of the images returned by LoadImage (undistorted pinhole).
  const PinholeCamera& camera() const { return camera_; }
  const std::vector<DatasetFrame>& frames() const { return frames_; }
  size_t size() const { return frames_.size(); }
  bool has_depth() const { return has_depth_; }
  /// False if groundtruth.txt was absent (DatasetOptions::require_poses).
  bool has_poses() const { return has_poses_; }
  /// Images of rgb.txt dropped because no pose lies within the association
  /// tolerance (they are not in frames()). The reader never prints.
  size_t frames_without_pose() const { return frames_without_pose_; }

  /// Grey 8-bit image of frame i (colour converted), undistorted to camera().
  /// Throws DatasetError if unreadable or of the wrong size.
  cv::Mat LoadImage(size_t i) const;
  /// Ground-truth depth (CV_32FC1 metres, NaN unknown) of frame i; empty Mat
  /// if the frame has none. Never called by the mapper unless asked to.
  cv::Mat LoadDepth(size_t i) const;

 private:
  std::string folder_;
  DatasetOptions options_;
  PinholeCamera input_camera_, camera_;
  std::vector<DatasetFrame> frames_;
  bool has_depth_ = false;
  bool has_poses_ = true;
  size_t frames_without_pose_ = 0;
  cv::Mat map1_, map2_;  // undistortion maps, empty if none
};

/// Writes a TUM-layout folder frame by frame (used by the renderer and the
/// converters). Images are written as PNG under rgb/, depth under depth/.
class TumWriter {
 public:
  TumWriter(const std::string& folder, const PinholeCamera& camera, const std::string& description);
  void AddFrame(double timestamp, const cv::Mat& image, const Pose& camera_to_world,
                const cv::Mat& depth_m = cv::Mat());
  /// Writes rgb.txt, groundtruth.txt, depth.txt (if any), camera.txt.
  void Close();
  ~TumWriter();

 private:
  std::string folder_, description_;
  PinholeCamera camera_;
  std::vector<TimedPath> rgb_, depth_;
  std::vector<TimedPose> poses_;
  bool closed_ = false;
};

/// Formats a timestamp as used in file names and lists ("%.6f").
std::string FormatTimestamp(double t);

/// Shortest text that reads back to exactly the same double (list and
/// camera files use it, so writer -> reader round trips are exact).
std::string FormatExact(double v);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_DATASET_H_
