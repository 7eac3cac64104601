// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Integer downscaling of the input images, so that a camera larger than the
// accelerator's design point (hw/kernel/kernel_config.h) runs on it: a
// 1280x960 camera downscaled by 2 is 640x480. The matching intrinsics come
// from PinholeCamera::Downscaled.
#ifndef FPGA_DEPTH_MAPPER_IMAGE_SCALING_H_
#define FPGA_DEPTH_MAPPER_IMAGE_SCALING_H_

#include <opencv2/core.hpp>

namespace fdm {

/// The mono8 image with every factor x factor block of pixels replaced by
/// their mean, rounded to nearest (ties up); columns and rows that do not
/// fill a block at the right or bottom are dropped, so the result is
/// (cols / factor) x (rows / factor). Pixel (0, 0) of the result covers
/// pixels 0..factor-1 of the input, which is what PinholeCamera::Downscaled
/// assumes. factor 1 returns the image itself (shared, not copied). Throws
/// std::invalid_argument for factor < 1, an image that is not CV_8UC1, or a
/// result that would be empty.
cv::Mat DownscaleImage(const cv::Mat& mono8, int factor);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_IMAGE_SCALING_H_
