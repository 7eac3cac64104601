// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Intrinsics from a calibration file (~camera_info_url), overriding the
// camera_info topic: camera_calibration_parsers' YAML / INI (as camera
// drivers take, e.g. camera_info_manager's files) or a EuRoC sensor.yaml
// (intrinsics, resolution, radial-tangential distortion), read with yaml-cpp.
// And frame ids with a leading slash (ROS 1 bags of the public datasets),
// which tf2 refuses in a lookup.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_CAMERA_INFO_FILE_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_CAMERA_INFO_FILE_H_

#include <string>

#include <sensor_msgs/CameraInfo.h>

namespace fdm {

/// The file of a camera_info_url: "file:///abs/path" or a plain path as it
/// is, "package://pkg/rel/path" resolved with ros::package. Throws
/// std::invalid_argument for another scheme, an unknown package or an
/// empty path.
std::string ResolveCameraInfoUrl(const std::string& url);

/// Reads a calibration file: a EuRoC sensor.yaml (keys `intrinsics`,
/// `resolution`, `distortion_coefficients`; OpenCV's "%YAML:1.0" first line
/// accepted) or a camera_calibration_parsers YAML (.yaml / .yml) or INI
/// (.ini) file. The result has distortion_model plumb_bob, K, D, R = I and P
/// from K. Throws std::runtime_error naming the file and what is wrong
/// (missing, unreadable, not a calibration, a non-positive or non-finite
/// intrinsic, a size of 0).
sensor_msgs::CameraInfo ReadCameraInfoFile(const std::string& url);

/// `frame_id` without one leading '/' (tf2 strips it when a transform is
/// inserted but refuses it in a lookup); *stripped says whether it had one.
std::string StripLeadingSlash(const std::string& frame_id, bool* stripped = nullptr);

/// The cause of a tf2 lookup failure in words (frame unknown,
/// extrapolation into the past / future, frames not connected, a leading
/// slash), from tf2's error text.
std::string TfFailureCause(const std::string& tf2_error);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_CAMERA_INFO_FILE_H_
