// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The node's input stage: an image message (raw, or a JPEG / PNG
// CompressedImage) with its camera_info to the mapper's frame image, in
// three steps: Decode (to 8-bit grey), UseCamera (the camera of the
// camera_info: rectification and ~downscale, checked against the backend's
// size limit once per camera) and Rectify (undistort, then downscale).
// Every failure throws FrameRejected: kImage for the image, kCamera for the
// camera_info or a camera the backend cannot map. Not thread-safe: the
// mapping thread's (Decode is stateless and may run outside its lock).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_INPUT_STAGE_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_INPUT_STAGE_H_

#include <functional>
#include <memory>
#include <string>

#include <opencv2/core.hpp>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "frame_rejected.h"
#include "msg_conversion.h"

namespace fdm {
namespace ros_node {

class InputStage {
 public:
  /// downscale: ~downscale (>= 1). size_limit: the backend's.
  InputStage(int downscale, ImageSizeLimit size_limit);

  /// 8-bit grey image of `image` (raw) or `compressed` (one of them set);
  /// a compressed stream may declare at most the camera_info's pixels
  /// (kMaxCompressedPixels without one). Throws FrameRejected(kImage).
  static cv::Mat Decode(const sensor_msgs::ImageConstPtr& image,
                        const sensor_msgs::CompressedImageConstPtr& compressed,
                        const sensor_msgs::CameraInfo& info);

  /// Makes `info`'s camera the current one unless it already is. A new
  /// camera calls on_change(its rectified pinhole) when there was one before
  /// (the map of the old one must go), then checks the mapped camera
  /// against the size limit: size_problem() non-empty says why the backend
  /// cannot map it (and Rectify refuses every frame of it). Returns true
  /// for a new camera. Throws FrameRejected(kCamera) for an unusable
  /// camera_info or ~downscale (the current camera is then kept).
  bool UseCamera(const sensor_msgs::CameraInfo& info,
                 const std::function<void(const PinholeCamera&)>& on_change);

  /// The mapper's image of `mono` (the current camera's size): rectified,
  /// downscaled. Throws FrameRejected(kCamera) with size_problem(), or
  /// (kImage) on a size mismatch.
  cv::Mat Rectify(const cv::Mat& mono) const;

  /// The mapper's camera: the current camera's pinhole downscaled.
  const PinholeCamera& camera() const { return mapping_camera_; }
  const std::string& size_problem() const { return size_problem_; }
  int downscale() const { return downscale_; }

 private:
  const int downscale_;
  const ImageSizeLimit size_limit_;
  std::unique_ptr<ImageRectifier> rectifier_;
  PinholeCamera mapping_camera_;
  std::string size_problem_;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_INPUT_STAGE_H_
