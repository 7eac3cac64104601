// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// libFuzzer target: ROS message -> core conversion (src/ros/msg_conversion.h),
// what the node does with every image, camera_info and pose it receives.
// The input fills the messages' fields: encoding (one of the accepted ones
// or arbitrary text), width, height, step and data of any length; camera_info
// size, K, D (any length), P, distortion model; a pose with arbitrary
// numbers. Conversions may accept or throw a std::exception (the node drops
// that frame with a warning); a crash or UB is a finding.
// An input whose first byte is >= 0xf0 is a CompressedImage instead (what
// the node decodes with ~image_transport compressed): its low nibble picks
// the format string, the next byte how the data is built (0: the rest as
// it is; 1: a PNG signature and IHDR declaring the next 2 x 4 bytes as
// width and height, then the rest; 2: a JPEG SOI and SOF0 declaring them
// (16 bits each), the rest, EOI). Decoding is bounded at kMaxPixels: an
// image above it returned, or an allocation beyond -malloc_limit_mb (a
// stream declaring 60000 x 60000 decoded), is a finding.
#include <algorithm>
#include <cstdint>
#include <cstdlib>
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

constexpr size_t kMaxPixels = size_t{1} << 20;

void BigEndian(std::vector<uint8_t>* out, uint32_t v, int bytes) {
  for (int i = bytes - 1; i >= 0; --i) out->push_back(static_cast<uint8_t>(v >> (8 * i)));
}

void FuzzCompressed(Input& in, uint8_t selector) {
  static const char* kFormats[] = {"jpeg", "png", "mono8; jpeg compressed mono8",
                                   "bgr8; png compressed bgr8", "32FC1; compressedDepth png",
                                   "", "theora", "rgb8; jpeg compressed bgr8"};
  sensor_msgs::CompressedImage image;
  image.format = kFormats[selector % 8];
  const uint8_t mode = in.Take<uint8_t>() % 3;
  const uint32_t width = in.Take<uint32_t>();
  const uint32_t height = in.Take<uint32_t>();
  const std::vector<uint8_t> rest = in.Rest(1 << 16);
  std::vector<uint8_t>& d = image.data;
  if (mode == 1) {
    d = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a, 0, 0, 0, 13, 'I', 'H', 'D', 'R'};
    BigEndian(&d, width, 4);
    BigEndian(&d, height, 4);
  } else if (mode == 2) {
    d = {0xff, 0xd8, 0xff, 0xc0, 0, 11, 8};
    BigEndian(&d, height & 0xffff, 2);
    BigEndian(&d, width & 0xffff, 2);
    d.insert(d.end(), {1, 1, 0x11, 0});  // one component, 1x1 sampling, table 0
  }
  d.insert(d.end(), rest.begin(), rest.end());
  if (mode == 2) d.insert(d.end(), {0xff, 0xd9});
  try {
    const cv::Mat mono = fdm::CompressedToMono8(image, kMaxPixels);
    if (mono.type() != CV_8UC1 || mono.total() > kMaxPixels) std::abort();
  } catch (const std::exception&) {
  }
  try {
    fdm::CompressedImageSize(image.data);
  } catch (const std::exception&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Input in(data, size);
  if (size > 0 && data[0] >= 0xf0) {
    FuzzCompressed(in, in.Take<uint8_t>());
    return 0;
  }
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
