// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "input_stage.h"

#include <algorithm>
#include <exception>
#include <utility>

#include "fpga_depth_mapper/image_scaling.h"

namespace fdm {
namespace ros_node {

InputStage::InputStage(int downscale, ImageSizeLimit size_limit)
    : downscale_(downscale), size_limit_(size_limit) {}

cv::Mat InputStage::Decode(const sensor_msgs::ImageConstPtr& image,
                           const sensor_msgs::CompressedImageConstPtr& compressed,
                           const sensor_msgs::CameraInfo& info) {
  try {
    if (image) return ToMono8(*image);
    // The stream's declared size is bounded before decoding: by the
    // camera_info it must match (checked by Rectify), at most
    // kMaxCompressedPixels.
    const size_t info_pixels = static_cast<size_t>(info.width) * info.height;
    return CompressedToMono8(*compressed, info_pixels > 0
                                              ? std::min(info_pixels, kMaxCompressedPixels)
                                              : kMaxCompressedPixels);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kImage, e.what());
  }
}

bool InputStage::UseCamera(const sensor_msgs::CameraInfo& info,
                           const std::function<void(const PinholeCamera&)>& on_change) {
  if (rectifier_ && rectifier_->SameCamera(info)) return false;
  std::unique_ptr<ImageRectifier> rectifier;
  try {
    rectifier = std::make_unique<ImageRectifier>(info);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kCamera, e.what());
  }
  if (rectifier_ && on_change) on_change(rectifier->camera());
  // The size check of the backend, once per camera: a camera larger than
  // the accelerator's design point is refused with the limit and the way
  // out, and so is every frame of it.
  PinholeCamera mapped;
  try {
    mapped = rectifier->camera().Downscaled(downscale_);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kCamera, std::string("~downscale: ") + e.what());
  }
  size_problem_ = ImageSizeProblem(mapped.width, mapped.height, size_limit_);
  rectifier_ = std::move(rectifier);
  mapping_camera_ = mapped;
  return true;
}

cv::Mat InputStage::Rectify(const cv::Mat& mono) const {
  if (!size_problem_.empty()) throw FrameRejected(Reject::kCamera, size_problem_);
  try {
    return DownscaleImage(rectifier_->Rectify(mono), downscale_);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kImage, e.what());
  }
}

}  // namespace ros_node
}  // namespace fdm
