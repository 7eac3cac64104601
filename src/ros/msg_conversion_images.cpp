// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// msg_conversion.h's inputs, images and camera: ToMono8, the compressed
// image's declared size and its decoding, ImageRectifier. The poses and
// the outputs are in msg_conversion.cpp.
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/distortion_models.h>
#include <sensor_msgs/image_encodings.h>

#include "msg_conversion.h"

namespace fdm {
namespace {

namespace enc = sensor_msgs::image_encodings;

bool AllFinite(const double* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

cv::Mat ToMono8(const sensor_msgs::Image& image) {
  const std::string& e = image.encoding;
  int channels = 0;
  int depth_bytes = 1;
  if (e == enc::MONO8) {
    channels = 1;
  } else if (e == enc::MONO16) {
    channels = 1;
    depth_bytes = 2;
  } else if (e == enc::RGB8 || e == enc::BGR8) {
    channels = 3;
  } else {
    throw std::invalid_argument("image encoding \"" + e +
                                "\" not supported (mono8, mono16, rgb8, bgr8 are)");
  }
  if (image.width == 0 || image.height == 0) {
    throw std::invalid_argument("image of size " + std::to_string(image.width) + "x" +
                                std::to_string(image.height));
  }
  const size_t row_bytes = static_cast<size_t>(image.width) * channels * depth_bytes;
  if (image.step < row_bytes || image.data.size() < static_cast<size_t>(image.step) * image.height) {
    std::ostringstream s;
    s << "image " << image.width << "x" << image.height << " " << e << ": step " << image.step
      << " (row needs " << row_bytes << ") and " << image.data.size() << " data bytes (need "
      << static_cast<size_t>(image.step) * image.height << ")";
    throw std::invalid_argument(s.str());
  }
  cv_bridge::CvImageConstPtr cv;
  try {
    // A copy in the own encoding: never converts, handles is_bigendian.
    cv = cv_bridge::toCvCopy(image, e);
  } catch (const cv_bridge::Exception& ex) {
    throw std::invalid_argument(std::string("cv_bridge: ") + ex.what());
  }
  cv::Mat mono;
  if (e == enc::MONO8) {
    mono = cv->image;
  } else if (e == enc::MONO16) {
    cv->image.convertTo(mono, CV_8U, 1.0 / 256.0);
  } else if (e == enc::RGB8) {
    cv::cvtColor(cv->image, mono, cv::COLOR_RGB2GRAY);
  } else {
    cv::cvtColor(cv->image, mono, cv::COLOR_BGR2GRAY);
  }
  if (!mono.isContinuous()) mono = mono.clone();
  return mono;
}

namespace {

constexpr uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};

uint32_t BigEndian(const std::vector<uint8_t>& d, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | d[at + static_cast<size_t>(i)];
  return v;
}

/// A JPEG start-of-frame marker (SOF0..SOF15 but DHT, JPG and DAC).
bool IsStartOfFrame(uint8_t marker) {
  return marker >= 0xc0 && marker <= 0xcf && marker != 0xc4 && marker != 0xc8 && marker != 0xcc;
}

}  // namespace

cv::Size CompressedImageSize(const std::vector<uint8_t>& d) {
  uint32_t width = 0, height = 0;
  if (d.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, d.begin())) {
    // The first chunk is IHDR: length, "IHDR", width, height (big-endian).
    if (d.size() < 24 || !std::equal(d.begin() + 12, d.begin() + 16, "IHDR")) {
      throw std::invalid_argument("PNG stream without its IHDR header");
    }
    width = BigEndian(d, 16, 4);
    height = BigEndian(d, 20, 4);
  } else if (d.size() >= 2 && d[0] == 0xff && d[1] == 0xd8) {
    // Marker segments up to the frame header: FF, marker, 16-bit length
    // (counting itself), payload; each step advances by at least 2 bytes.
    size_t i = 2;
    while (true) {
      while (i < d.size() && d[i] == 0xff && i + 1 < d.size() && d[i + 1] == 0xff) ++i;  // fill
      if (i + 4 > d.size() || d[i] != 0xff) {
        throw std::invalid_argument("JPEG stream without a frame header (SOF) before byte " +
                                    std::to_string(i));
      }
      const uint8_t marker = d[i + 1];
      if (marker == 0x01 || (marker >= 0xd0 && marker <= 0xd7)) {  // TEM, RSTn: no length
        i += 2;
        continue;
      }
      if (marker == 0xd9 || marker == 0xda) {
        throw std::invalid_argument("JPEG stream without a frame header (SOF) before its scan");
      }
      const size_t length = BigEndian(d, i + 2, 2);
      if (length < 2) throw std::invalid_argument("JPEG marker segment of length < 2");
      if (IsStartOfFrame(marker)) {
        // length, precision, height, width.
        if (i + 9 > d.size()) throw std::invalid_argument("JPEG frame header cut short");
        height = BigEndian(d, i + 5, 2);
        width = BigEndian(d, i + 7, 2);
        break;
      }
      i += 2 + length;
    }
  } else {
    throw std::invalid_argument("neither a JPEG nor a PNG stream (bad signature)");
  }
  if (width == 0 || height == 0 || width > static_cast<uint32_t>(INT32_MAX) ||
      height > static_cast<uint32_t>(INT32_MAX)) {
    throw std::invalid_argument("the stream declares a size of " + std::to_string(width) + "x" +
                                std::to_string(height));
  }
  return cv::Size(static_cast<int>(width), static_cast<int>(height));
}

cv::Mat CompressedToMono8(const sensor_msgs::CompressedImage& image, size_t max_pixels) {
  const std::string& format = image.format;
  if (format.find("compressedDepth") != std::string::npos) {
    throw std::invalid_argument("compressed image format \"" + format +
                                "\" is a depth image, not a camera image");
  }
  const bool says_jpeg = format.find("jpeg") != std::string::npos ||
                         format.find("jpg") != std::string::npos;
  const bool says_png = format.find("png") != std::string::npos;
  if (!says_jpeg && !says_png) {
    throw std::invalid_argument("compressed image format \"" + format +
                                "\" not supported (jpeg and png are)");
  }
  const std::vector<uint8_t>& d = image.data;
  const bool is_jpeg = d.size() >= 4 && d[0] == 0xff && d[1] == 0xd8;
  const bool is_png = d.size() >= 8 && std::equal(kPngSignature, kPngSignature + 8, d.begin());
  std::ostringstream what;
  what << "compressed image (format \"" << format << "\", " << d.size() << " bytes): ";
  if (!is_jpeg && !is_png) {
    throw std::invalid_argument(what.str() + "neither a JPEG nor a PNG stream (bad signature)");
  }
  if (is_jpeg) {
    // libjpeg decodes a truncated stream with a warning and grey rows: refuse
    // it. The end-of-image marker ends the stream (padding may follow).
    bool eoi = false;
    for (size_t i = d.size() - 1; i >= 1 && i + 16 >= d.size() && !eoi; --i) {
      eoi = d[i - 1] == 0xff && d[i] == 0xd9;
    }
    if (!eoi) throw std::invalid_argument(what.str() + "truncated JPEG (no end-of-image marker)");
  }
  cv::Size declared;
  try {
    declared = CompressedImageSize(d);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(what.str() + e.what());
  }
  if (static_cast<uint64_t>(declared.width) * static_cast<uint64_t>(declared.height) >
      max_pixels) {
    throw std::invalid_argument(what.str() + "declares " + std::to_string(declared.width) + "x" +
                                std::to_string(declared.height) + ", more than the " +
                                std::to_string(max_pixels) + " pixels allowed: not decoded");
  }
  cv::Mat mono;
  try {
    mono = cv::imdecode(cv::Mat(1, static_cast<int>(d.size()), CV_8UC1,
                                const_cast<uint8_t*>(d.data())),
                        cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception& e) {
    throw std::invalid_argument(what.str() + "OpenCV: " + e.what());
  }
  if (mono.empty() || mono.type() != CV_8UC1) {
    throw std::invalid_argument(what.str() + "OpenCV cannot decode it (corrupt " +
                                (is_jpeg ? "JPEG" : "PNG") + " data)");
  }
  if (!mono.isContinuous()) mono = mono.clone();
  return mono;
}

ImageRectifier::ImageRectifier(const sensor_msgs::CameraInfo& info) : info_(info) {
  if (info.width == 0 || info.height == 0) {
    throw std::invalid_argument("camera_info of size " + std::to_string(info.width) + "x" +
                                std::to_string(info.height));
  }
  if (!AllFinite(info.K.data(), 9) || !AllFinite(info.P.data(), 12) ||
      !AllFinite(info.D.data(), static_cast<int>(info.D.size()))) {
    throw std::invalid_argument("camera_info with non-finite K, P or D");
  }
  if (info.K[0] <= 0 || info.K[4] <= 0) {
    std::ostringstream s;
    s << "camera_info K has fx = " << info.K[0] << ", fy = " << info.K[4] << " (must be > 0)";
    throw std::invalid_argument(s.str());
  }
  bool distorted = false;
  for (double d : info.D) distorted = distorted || d != 0.0;
  if (distorted && info.distortion_model != sensor_msgs::distortion_models::PLUMB_BOB &&
      info.distortion_model != sensor_msgs::distortion_models::RATIONAL_POLYNOMIAL &&
      info.distortion_model != sensor_msgs::distortion_models::EQUIDISTANT) {
    throw std::invalid_argument("camera_info distortion model \"" + info.distortion_model +
                                "\" not supported (plumb_bob, rational_polynomial, equidistant)");
  }
  rectify_ = distorted;
  // A camera_info without P (all zero) describes the raw pinhole K.
  const bool has_p = info.P[0] > 0 && info.P[5] > 0;
  camera_.width = static_cast<int>(info.width);
  camera_.height = static_cast<int>(info.height);
  if (has_p) {
    camera_.fx = info.P[0];
    camera_.fy = info.P[5];
    camera_.cx = info.P[2];
    camera_.cy = info.P[6];
  } else {
    if (rectify_) {
      throw std::invalid_argument("distorted camera_info without a projection matrix P");
    }
    camera_.fx = info.K[0];
    camera_.fy = info.K[4];
    camera_.cx = info.K[2];
    camera_.cy = info.K[5];
  }
  camera_.Validate();
  if (rectify_) {
    try {
      model_.fromCameraInfo(info);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("image_geometry: ") + e.what());
    }
  }
}

bool ImageRectifier::SameCamera(const sensor_msgs::CameraInfo& info) const {
  return info.width == info_.width && info.height == info_.height && info.K == info_.K &&
         info.D == info_.D && info.P == info_.P && info.R == info_.R &&
         info.distortion_model == info_.distortion_model;
}

cv::Mat ImageRectifier::Rectify(const cv::Mat& mono) const {
  if (mono.type() != CV_8UC1 || mono.cols != camera_.width || mono.rows != camera_.height) {
    std::ostringstream s;
    s << "image " << mono.cols << "x" << mono.rows << " does not match camera_info "
      << camera_.width << "x" << camera_.height;
    throw std::invalid_argument(s.str());
  }
  if (!rectify_) return mono;
  cv::Mat rectified;
  model_.rectifyImage(mono, rectified, cv::INTER_LINEAR);
  if (!rectified.isContinuous()) rectified = rectified.clone();
  return rectified;
}

}  // namespace fdm
