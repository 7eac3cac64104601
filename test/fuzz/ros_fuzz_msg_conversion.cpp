// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: ROS message -> core conversion (src/ros/msg_conversion.h),
// what the node does with every image, camera_info and pose it receives.
// The input fills the messages' fields: encoding (one of the accepted ones
// or arbitrary text), width, height, step and data of any length; camera_info
// size, K, D (any length), P, distortion model; a pose with arbitrary
// numbers. Conversions may accept or throw a std::exception (the node drops
// that frame with a warning); a crash or UB is a finding.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <sensor_msgs/distortion_models.h>

#include "msg_conversion.h"

namespace {

class Input {
 public:
  Input(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  template <typename T>
  T Take() {
    T v{};
    const size_t n = std::min(sizeof(T), size_ - std::min(size_, pos_));
    if (n > 0) std::memcpy(&v, data_ + pos_, n);
    pos_ += sizeof(T);
    return v;
  }
  std::vector<uint8_t> Rest(size_t max) {
    const size_t start = std::min(pos_, size_);
    const size_t n = std::min(max, size_ - start);
    pos_ = start + n;
    return std::vector<uint8_t>(data_ + start, data_ + start + n);
  }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  static const char* kEncodings[] = {"mono8", "mono16", "rgb8", "bgr8", "32FC1", "bayer_rggb8",
                                     "rgba8", "8UC3", "", "mono8 "};
  sensor_msgs::Image image;
  image.encoding = kEncodings[in.Take<uint8_t>() % 10];
  image.width = in.Take<uint8_t>() % 64;
  image.height = in.Take<uint8_t>() % 48;
  image.step = in.Take<uint16_t>() % 512;
  image.is_bigendian = in.Take<uint8_t>() & 1;

  sensor_msgs::CameraInfo info;
  const uint8_t info_size = in.Take<uint8_t>();
  info.width = (info_size & 1) ? image.width : in.Take<uint8_t>() % 64;
  info.height = (info_size & 2) ? image.height : in.Take<uint8_t>() % 48;
  static const std::string kModels[] = {sensor_msgs::distortion_models::PLUMB_BOB,
                                        sensor_msgs::distortion_models::RATIONAL_POLYNOMIAL,
                                        sensor_msgs::distortion_models::EQUIDISTANT, "",
                                        "fisheye"};
  info.distortion_model = kModels[in.Take<uint8_t>() % 5];
  for (double& k : info.K) k = in.Take<float>();
  for (double& p : info.P) p = in.Take<float>();
  for (double& r : info.R) r = in.Take<float>();
  info.D.resize(in.Take<uint8_t>() % 10);
  for (double& d : info.D) d = in.Take<float>();

  geometry_msgs::Pose pose;
  pose.position.x = in.Take<double>();
  pose.position.y = in.Take<double>();
  pose.position.z = in.Take<double>();
  pose.orientation.x = in.Take<double>();
  pose.orientation.y = in.Take<double>();
  pose.orientation.z = in.Take<double>();
  pose.orientation.w = in.Take<double>();
  image.data = in.Rest(64 * 48 * 4);

  cv::Mat mono;
  try {
    mono = fdm::ToMono8(image);
  } catch (const std::exception&) {
  }
  try {
    const fdm::ImageRectifier rectifier(info);
    rectifier.camera().Validate();
    if (!mono.empty()) rectifier.Rectify(mono);
  } catch (const std::exception&) {
  }
  try {
    fdm::PoseFromMsg(pose);
  } catch (const std::exception&) {
  }
  return 0;
}
