// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The one conversion module between ROS messages and the core's types
// (cartographer_ros msg_conversion style: stateless free functions). Every
// function that can fail throws std::invalid_argument naming the bad value.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_MSG_CONVERSION_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_MSG_CONVERSION_H_

#include <string>
#include <vector>

#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <image_geometry/pinhole_camera_model.h>
#include <opencv2/core.hpp>
#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>

#include "fpga_depth_mapper/Keyframe.h"
#include "fpga_depth_mapper/MappingStats.h"
#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/keyframe.h"
#include "fpga_depth_mapper/pose.h"
#include "node_options.h"

namespace fdm {

// ---- Inputs -----------------------------------------------------------

/// 8-bit grey image (CV_8UC1, deep copy) from mono8, mono16 (upper 8 bits),
/// rgb8 or bgr8. Throws for any other encoding, a step/size mismatch.
cv::Mat ToMono8(const sensor_msgs::Image& image);

/// The largest CompressedImage decoded, in pixels (8192 x 8192): a stream
/// may declare any size up to 65535 x 65535 (JPEG) or 2^31 (PNG) in a few
/// bytes, and the decoder allocates it before it finds the data missing.
constexpr size_t kMaxCompressedPixels = size_t{1} << 26;

/// Width and height that a JPEG (its SOFn frame header) or PNG (its IHDR
/// chunk) stream declares, read from the header without decoding. Throws
/// std::invalid_argument when the stream is neither, the header is missing
/// or cut, or a dimension is 0.
cv::Size CompressedImageSize(const std::vector<uint8_t>& data);

/// 8-bit grey image (CV_8UC1) decoded from a JPEG or PNG CompressedImage
/// (image_transport's compressed format: "jpeg", "png", "bgr8; jpeg
/// compressed bgr8", ...; colour is converted to grey, 16-bit PNG keeps its
/// upper 8 bits). Throws std::invalid_argument for another format (e.g.
/// compressedDepth), data that is not a complete JPEG / PNG stream
/// (checked by its signature and, for JPEG, its end marker), a declared
/// size (CompressedImageSize) above `max_pixels`, refused before anything
/// is allocated, or data that OpenCV cannot decode.
cv::Mat CompressedToMono8(const sensor_msgs::CompressedImage& image,
                          size_t max_pixels = kMaxCompressedPixels);

/// Rectifies images of one camera_info (image_geometry): the mapper sees
/// the undistorted pinhole of the projection matrix P.
class ImageRectifier {
 public:
  /// Throws std::invalid_argument if the camera_info is unusable (zero
  /// size, K or P not positive/finite, an unsupported distortion model).
  explicit ImageRectifier(const sensor_msgs::CameraInfo& info);
  /// The pinhole of the mapper's images (no distortion).
  const PinholeCamera& camera() const { return camera_; }
  bool rectifies() const { return rectify_; }
  /// True if `info` describes the same camera (size, K, D, P).
  bool SameCamera(const sensor_msgs::CameraInfo& info) const;
  /// mono: CV_8UC1 of the camera_info size. Throws on a size mismatch.
  cv::Mat Rectify(const cv::Mat& mono) const;

 private:
  sensor_msgs::CameraInfo info_;
  image_geometry::PinholeCameraModel model_;
  PinholeCamera camera_;
  bool rectify_ = false;
};

/// Camera-to-world pose from a message pose / transform (camera optical
/// frame in the world). Throws for non-finite values or a quaternion whose
/// norm differs from 1 by more than `unit_tolerance`.
Pose PoseFromMsg(const geometry_msgs::Pose& pose, double unit_tolerance = 1e-3);
Pose PoseFromMsg(const geometry_msgs::Transform& transform, double unit_tolerance = 1e-3);

// ---- Outputs ----------------------------------------------------------

geometry_msgs::Pose ToPoseMsg(const Pose& pose);
/// Transform parent -> child (header.frame_id = parent, child_frame_id =
/// child) of the pose of `child` in `parent`.
geometry_msgs::TransformStamped ToTransformMsg(const Pose& child_to_parent,
                                               const std_msgs::Header& parent_header,
                                               const std::string& child_frame);

/// 32FC1 image message (deep copy) of a CV_32FC1 matrix.
sensor_msgs::ImagePtr ToFloatImageMsg(const cv::Mat& image, const std_msgs::Header& header);
/// The same into `msg`, reusing its data buffer (what cv_bridge's
/// toImageMsg gives, byte for byte).
void FillFloatImageMsg(const cv::Mat& image, const std_msgs::Header& header,
                       sensor_msgs::Image* msg);

/// Camera info of an undistorted pinhole (plumb_bob, D = 0, P = [K | 0]).
sensor_msgs::CameraInfoPtr ToCameraInfoMsg(const PinholeCamera& camera,
                                           const std_msgs::Header& header);

/// bgr8 preview of a depth map (CV_32FC1 m): fixed jet scale, red at
/// min_depth, blue at max_depth (clamped), black where not finite or <= 0.
cv::Mat DepthToColor(const cv::Mat& depth, double min_depth, double max_depth);
/// The same preview as a bgr8 image message, written into `msg` in one pass
/// (reusing its data buffer).
void FillDepthColorMsg(const cv::Mat& depth, double min_depth, double max_depth,
                       const std_msgs::Header& header, sensor_msgs::Image* msg);

/// True if the point at (x, y) passes the LSD-SLAM viewer filter.
/// idepth / variance: CV_32FC1, NaN where invalid; mean_depth in m.
bool PassesPointFilter(const cv::Mat& idepth, const cv::Mat& variance, int x, int y,
                       double mean_depth, const PointFilterOptions& filter);

/// Point cloud of a keyframe: fields x y z intensity variance (float32;
/// variance of the inverse depth, 1/m^2), filtered with PassesPointFilter.
/// in_world: points in the world frame (through keyframe.camera_to_world),
/// else in the keyframe's optical frame; header.frame_id should match.
sensor_msgs::PointCloud2Ptr ToPointCloudMsg(const Keyframe& keyframe, const PinholeCamera& camera,
                                            const PointFilterOptions& filter,
                                            const std_msgs::Header& header, bool in_world = true);
/// The same from the keyframe's images (Keyframe::PublishedImages), which
/// the node extracts once per frame for all its outputs.
sensor_msgs::PointCloud2Ptr ToPointCloudMsg(const Keyframe& keyframe, const KeyframeImages& images,
                                            const PinholeCamera& camera,
                                            const PointFilterOptions& filter,
                                            const std_msgs::Header& header, bool in_world = true);

/// The same into `cloud` in one pass over the images, each point written
/// straight into its data buffer (reused: sized for images.valid points).
void FillPointCloudMsg(const Keyframe& keyframe, const KeyframeImages& images,
                       const PinholeCamera& camera, const PointFilterOptions& filter,
                       const std_msgs::Header& header, bool in_world,
                       sensor_msgs::PointCloud2* cloud);

/// header: stamp of the keyframe image, its optical frame.
fpga_depth_mapper::KeyframePtr ToKeyframeMsg(const Keyframe& keyframe,
                                             const PinholeCamera& camera,
                                             const std::string& world_frame,
                                             const std_msgs::Header& header);
/// The same from the keyframe's images (Keyframe::PublishedImages).
fpga_depth_mapper::KeyframePtr ToKeyframeMsg(const Keyframe& keyframe, const KeyframeImages& images,
                                             const PinholeCamera& camera,
                                             const std::string& world_frame,
                                             const std_msgs::Header& header);
/// The same into `msg`, reusing its arrays.
void FillKeyframeMsg(const Keyframe& keyframe, const KeyframeImages& images,
                     const PinholeCamera& camera, const std::string& world_frame,
                     const std_msgs::Header& header, fpga_depth_mapper::Keyframe* msg);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_MSG_CONVERSION_H_
