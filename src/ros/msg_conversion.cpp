// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "msg_conversion.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/distortion_models.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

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

namespace {

// A camera farther than this from the world origin is no pose the float32
// parameter block (relative poses, depths) can carry: refused with the value
// (a pose of 1e300 m used to abort further in).
constexpr double kMaxTranslation = 1e9;  // m (UTM coordinates stay far below)

Pose CheckedPose(double x, double y, double z, double qx, double qy, double qz, double qw,
                 double unit_tolerance) {
  const Pose pose = PoseFromTranslationQuaternion(x, y, z, qx, qy, qz, qw, unit_tolerance);
  const double t = pose.translation().norm();
  if (!(t <= kMaxTranslation)) {
    std::ostringstream s;
    s << "translation (" << x << ", " << y << ", " << z << ") is " << t
      << " m from the origin, beyond " << kMaxTranslation << " m";
    throw std::invalid_argument(s.str());
  }
  return pose;
}

}  // namespace

Pose PoseFromMsg(const geometry_msgs::Pose& pose, double unit_tolerance) {
  const auto& p = pose.position;
  const auto& q = pose.orientation;
  return CheckedPose(p.x, p.y, p.z, q.x, q.y, q.z, q.w, unit_tolerance);
}

Pose PoseFromMsg(const geometry_msgs::Transform& transform, double unit_tolerance) {
  const auto& p = transform.translation;
  const auto& q = transform.rotation;
  return CheckedPose(p.x, p.y, p.z, q.x, q.y, q.z, q.w, unit_tolerance);
}

geometry_msgs::Pose ToPoseMsg(const Pose& pose) {
  geometry_msgs::Pose msg;
  const Eigen::Vector3d t = pose.translation();
  const Eigen::Quaterniond q(pose.rotation());
  msg.position.x = t.x();
  msg.position.y = t.y();
  msg.position.z = t.z();
  msg.orientation.x = q.x();
  msg.orientation.y = q.y();
  msg.orientation.z = q.z();
  msg.orientation.w = q.w();
  return msg;
}

geometry_msgs::TransformStamped ToTransformMsg(const Pose& child_to_parent,
                                               const std_msgs::Header& parent_header,
                                               const std::string& child_frame) {
  const geometry_msgs::Pose p = ToPoseMsg(child_to_parent);
  geometry_msgs::TransformStamped t;
  t.header = parent_header;
  t.child_frame_id = child_frame;
  t.transform.translation.x = p.position.x;
  t.transform.translation.y = p.position.y;
  t.transform.translation.z = p.position.z;
  t.transform.rotation = p.orientation;
  return t;
}

sensor_msgs::ImagePtr ToFloatImageMsg(const cv::Mat& image, const std_msgs::Header& header) {
  if (image.type() != CV_32FC1) {
    throw std::invalid_argument("ToFloatImageMsg: expected CV_32FC1, got type " +
                                std::to_string(image.type()));
  }
  auto msg = boost::make_shared<sensor_msgs::Image>();
  FillFloatImageMsg(image, header, msg.get());
  return msg;
}

namespace {

// The fields of an image message of `rows` x `cols` pixels of `pixel_bytes`
// (what cv_bridge::CvImage::toImageMsg sets); data resized, not cleared.
void SetImageMsgLayout(const std_msgs::Header& header, const std::string& encoding, int rows,
                       int cols, size_t pixel_bytes, sensor_msgs::Image* msg) {
  msg->header = header;
  msg->height = static_cast<uint32_t>(rows);
  msg->width = static_cast<uint32_t>(cols);
  msg->encoding = encoding;
  msg->is_bigendian = false;  // cv_bridge: the host's order (little-endian targets only)
  msg->step = static_cast<uint32_t>(cols * pixel_bytes);
  msg->data.resize(static_cast<size_t>(msg->step) * static_cast<size_t>(rows));
}

}  // namespace

void FillFloatImageMsg(const cv::Mat& image, const std_msgs::Header& header,
                       sensor_msgs::Image* msg) {
  if (image.type() != CV_32FC1) {
    throw std::invalid_argument("FillFloatImageMsg: expected CV_32FC1, got type " +
                                std::to_string(image.type()));
  }
  SetImageMsgLayout(header, enc::TYPE_32FC1, image.rows, image.cols, sizeof(float), msg);
  const size_t row_bytes = static_cast<size_t>(image.cols) * sizeof(float);
  for (int y = 0; y < image.rows; ++y) {
    std::memcpy(msg->data.data() + static_cast<size_t>(y) * row_bytes, image.ptr(y), row_bytes);
  }
}

sensor_msgs::CameraInfoPtr ToCameraInfoMsg(const PinholeCamera& camera,
                                           const std_msgs::Header& header) {
  auto info = boost::make_shared<sensor_msgs::CameraInfo>();
  info->header = header;
  info->width = static_cast<uint32_t>(camera.width);
  info->height = static_cast<uint32_t>(camera.height);
  info->distortion_model = sensor_msgs::distortion_models::PLUMB_BOB;
  info->D.assign(5, 0.0);
  info->K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  info->R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info->P = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  return info;
}

namespace {

void CheckDepthColorInput(const cv::Mat& depth, double min_depth, double max_depth,
                          const char* what) {
  if (depth.type() != CV_32FC1) {
    throw std::invalid_argument(std::string(what) + ": expected CV_32FC1, got type " +
                                std::to_string(depth.type()));
  }
  if (!(min_depth > 0) || !(max_depth > min_depth)) {
    std::ostringstream s;
    s << what << ": bad scale [" << min_depth << ", " << max_depth << "]";
    throw std::invalid_argument(s.str());
  }
}

// OpenCV's jet colour map as a table: cv::applyColorMap is a lookup of each
// level in this table.
const cv::Mat& JetTable() {
  static const cv::Mat table = [] {
    cv::Mat ramp(1, 256, CV_8UC1);
    for (int i = 0; i < 256; ++i) ramp.at<uint8_t>(i) = static_cast<uint8_t>(i);
    cv::Mat color;
    cv::applyColorMap(ramp, color, cv::COLORMAP_JET);
    return color;
  }();
  return table;
}

// One row of the preview: black where the depth is not finite or <= 0,
// else the jet colour of its level (255 red at min_depth, 0 blue at max_depth).
void DepthColorRow(const float* d, int cols, double min_depth, double max_depth, uint8_t* bgr) {
  const cv::Vec3b* table = JetTable().ptr<cv::Vec3b>(0);
  const double scale = 255.0 / (max_depth - min_depth);
  for (int x = 0; x < cols; ++x) {
    uint8_t* out = bgr + 3 * static_cast<size_t>(x);
    if (!(std::isfinite(d[x]) && d[x] > 0)) {
      out[0] = out[1] = out[2] = 0;
      continue;
    }
    const double s = (max_depth - d[x]) * scale;
    const cv::Vec3b& c = table[std::lround(std::min(255.0, std::max(0.0, s)))];
    out[0] = c[0];
    out[1] = c[1];
    out[2] = c[2];
  }
}

}  // namespace

cv::Mat DepthToColor(const cv::Mat& depth, double min_depth, double max_depth) {
  CheckDepthColorInput(depth, min_depth, max_depth, "DepthToColor");
  cv::Mat out(depth.size(), CV_8UC3);
  for (int y = 0; y < depth.rows; ++y) {
    DepthColorRow(depth.ptr<float>(y), depth.cols, min_depth, max_depth, out.ptr<uint8_t>(y));
  }
  return out;
}

void FillDepthColorMsg(const cv::Mat& depth, double min_depth, double max_depth,
                       const std_msgs::Header& header, sensor_msgs::Image* msg) {
  CheckDepthColorInput(depth, min_depth, max_depth, "FillDepthColorMsg");
  SetImageMsgLayout(header, enc::BGR8, depth.rows, depth.cols, 3, msg);
  for (int y = 0; y < depth.rows; ++y) {
    DepthColorRow(depth.ptr<float>(y), depth.cols, min_depth, max_depth,
                  msg->data.data() + static_cast<size_t>(y) * msg->step);
  }
}

namespace {

// PassesPointFilter on raw rows (continuous images of cols x rows).
inline bool PointPasses(const float* idepth, const float* variance, int cols, int rows, int x,
                        int y, double mean_depth, const PointFilterOptions& filter) {
  const size_t at = static_cast<size_t>(y) * cols + x;
  const float id = idepth[at];
  const float var = variance[at];
  if (!(id > 0) || !std::isfinite(var)) return false;
  const double depth = 1.0 / id;
  const double depth4 = depth * depth * depth * depth;
  // First-order depth variance: var(1/id) = var(id) / id^4.
  const double depth_var = var * depth4;
  if (depth_var > filter.max_abs_depth_var) return false;
  if (mean_depth > 0 && depth_var / (mean_depth * mean_depth) > filter.max_scaled_depth_var) {
    return false;
  }
  if (filter.min_near_support > 0) {
    // The 3x3 neighbourhood (the point itself included, as LSD-SLAM's viewer
    // counts it) agreeing within twice the point's variance.
    int support = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      const int ny = y + dy;
      if (ny < 0 || ny >= rows) continue;
      const float* row = idepth + static_cast<size_t>(ny) * cols;
      for (int dx = -1; dx <= 1; ++dx) {
        const int nx = x + dx;
        if (nx < 0 || nx >= cols) continue;
        const float n = row[nx];
        if (!(n > 0)) continue;
        const double diff = n - id;
        if (diff * diff <= 2.0 * var) ++support;
      }
    }
    if (support < filter.min_near_support) return false;
  }
  return true;
}

void CheckFilterImages(const cv::Mat& idepth, const cv::Mat& variance, const char* what) {
  if (variance.size() != idepth.size() || idepth.type() != CV_32FC1 ||
      variance.type() != CV_32FC1 || !idepth.isContinuous() || !variance.isContinuous()) {
    throw std::invalid_argument(std::string(what) +
                                ": inverse depth and variance of different sizes, not CV_32FC1 "
                                "or not continuous");
  }
}

}  // namespace

bool PassesPointFilter(const cv::Mat& idepth, const cv::Mat& variance, int x, int y,
                       double mean_depth, const PointFilterOptions& filter) {
  CheckFilterImages(idepth, variance, "PassesPointFilter");
  if (x < 0 || y < 0 || x >= idepth.cols || y >= idepth.rows) {
    throw std::invalid_argument("PassesPointFilter: (" + std::to_string(x) + ", " +
                                std::to_string(y) + ") outside the image");
  }
  return PointPasses(idepth.ptr<float>(), variance.ptr<float>(), idepth.cols, idepth.rows, x, y,
                     mean_depth, filter);
}

sensor_msgs::PointCloud2Ptr ToPointCloudMsg(const Keyframe& keyframe, const PinholeCamera& camera,
                                            const PointFilterOptions& filter,
                                            const std_msgs::Header& header, bool in_world) {
  return ToPointCloudMsg(keyframe, keyframe.PublishedImages(), camera, filter, header, in_world);
}

sensor_msgs::PointCloud2Ptr ToPointCloudMsg(const Keyframe& keyframe, const KeyframeImages& images,
                                            const PinholeCamera& camera,
                                            const PointFilterOptions& filter,
                                            const std_msgs::Header& header, bool in_world) {
  auto cloud = boost::make_shared<sensor_msgs::PointCloud2>();
  FillPointCloudMsg(keyframe, images, camera, filter, header, in_world, cloud.get());
  return cloud;
}

void FillPointCloudMsg(const Keyframe& keyframe, const KeyframeImages& images,
                       const PinholeCamera& camera, const PointFilterOptions& filter,
                       const std_msgs::Header& header, bool in_world,
                       sensor_msgs::PointCloud2* cloud) {
  const cv::Mat& idepth = images.idepth;
  const cv::Mat& variance = images.variance;
  CheckFilterImages(idepth, variance, ("ToPointCloudMsg: keyframe " + std::to_string(keyframe.id)).c_str());
  if (idepth.cols != camera.width || idepth.rows != camera.height) {
    std::ostringstream s;
    s << "keyframe " << keyframe.id << " is " << idepth.cols << "x" << idepth.rows
      << ", camera " << camera.width << "x" << camera.height;
    throw std::invalid_argument(s.str());
  }
  if (keyframe.image.type() != CV_8UC1 || keyframe.image.size() != idepth.size() ||
      !keyframe.image.isContinuous()) {
    throw std::invalid_argument("ToPointCloudMsg: keyframe " + std::to_string(keyframe.id) +
                                " image not CV_8UC1 of the map's size");
  }
  const int cols = idepth.cols, rows = idepth.rows;
  const float* id = idepth.ptr<float>();
  const float* var = variance.ptr<float>();
  const uint8_t* intensity = keyframe.image.ptr<uint8_t>();
  const double mean_depth = keyframe.mean_idepth > 0 ? 1.0 / keyframe.mean_idepth : 0.0;

  // x y z intensity variance, float32 each (the layout PointCloud2Modifier
  // gives these five fields).
  constexpr int kFields = 5;
  constexpr uint32_t kPointStep = kFields * sizeof(float);
  static const char* const kNames[kFields] = {"x", "y", "z", "intensity", "variance"};
  cloud->header = header;
  cloud->fields.resize(kFields);
  for (int f = 0; f < kFields; ++f) {
    sensor_msgs::PointField& field = cloud->fields[static_cast<size_t>(f)];
    field.name = kNames[f];
    field.offset = static_cast<uint32_t>(f * sizeof(float));
    field.datatype = sensor_msgs::PointField::FLOAT32;
    field.count = 1;
  }
  cloud->height = 1;
  cloud->is_bigendian = false;
  cloud->point_step = kPointStep;
  cloud->is_dense = true;

  // One pass: each kept point is written straight into the message's
  // (reused) buffer, sized for the map's valid points (every point kept has
  // one; grown should a caller's count be short), then cut to the kept ones.
  size_t capacity = static_cast<size_t>(std::max(images.valid, 0));
  if (cloud->data.size() < capacity * kPointStep) cloud->data.resize(capacity * kPointStep);
  capacity = cloud->data.size() / kPointStep;
  size_t kept = 0;
  const Eigen::Isometry3d T_out_cam =
      in_world ? keyframe.camera_to_world : Eigen::Isometry3d::Identity();
  for (int y = 0; y < rows; ++y) {
    const float* row = id + static_cast<size_t>(y) * cols;
    for (int x = 0; x < cols; ++x) {
      if (!(row[x] > 0)) continue;  // PointPasses' first test, without the call
      if (!PointPasses(id, var, cols, rows, x, y, mean_depth, filter)) continue;
      if (kept == capacity) {
        capacity = std::max<size_t>(2 * capacity, 1024);
        cloud->data.resize(capacity * kPointStep);
      }
      const size_t idx = static_cast<size_t>(y) * cols + x;
      const double depth = 1.0 / id[idx];
      const Eigen::Vector3d p_cam((x - camera.cx) / camera.fx * depth,
                                  (y - camera.cy) / camera.fy * depth, depth);
      const Eigen::Vector3d p_out = T_out_cam * p_cam;
      const float point[kFields] = {static_cast<float>(p_out.x()), static_cast<float>(p_out.y()),
                                    static_cast<float>(p_out.z()),
                                    static_cast<float>(intensity[idx]), var[idx]};
      std::memcpy(cloud->data.data() + kept * kPointStep, point, sizeof(point));
      ++kept;
    }
  }
  cloud->width = static_cast<uint32_t>(kept);
  cloud->row_step = cloud->width * kPointStep;
  cloud->data.resize(static_cast<size_t>(cloud->row_step));
}

fpga_depth_mapper::KeyframePtr ToKeyframeMsg(const Keyframe& keyframe,
                                             const PinholeCamera& camera,
                                             const std::string& world_frame,
                                             const std_msgs::Header& header) {
  return ToKeyframeMsg(keyframe, keyframe.PublishedImages(), camera, world_frame, header);
}

fpga_depth_mapper::KeyframePtr ToKeyframeMsg(const Keyframe& keyframe, const KeyframeImages& images,
                                             const PinholeCamera& camera,
                                             const std::string& world_frame,
                                             const std_msgs::Header& header) {
  auto msg = boost::make_shared<fpga_depth_mapper::Keyframe>();
  FillKeyframeMsg(keyframe, images, camera, world_frame, header, msg.get());
  return msg;
}

void FillKeyframeMsg(const Keyframe& keyframe, const KeyframeImages& images,
                     const PinholeCamera& camera, const std::string& world_frame,
                     const std_msgs::Header& header, fpga_depth_mapper::Keyframe* msg) {
  const cv::Mat& idepth = images.idepth;
  const cv::Mat& variance = images.variance;
  const size_t n = static_cast<size_t>(camera.width) * camera.height;
  if (idepth.total() != n || variance.total() != n || idepth.type() != CV_32FC1 ||
      variance.type() != CV_32FC1 || !idepth.isContinuous() || !variance.isContinuous()) {
    throw std::invalid_argument("keyframe " + std::to_string(keyframe.id) +
                                " maps do not match the camera size");
  }
  msg->header = header;
  msg->id = static_cast<uint32_t>(keyframe.id);
  msg->finalized = keyframe.finalized;
  msg->world_frame = world_frame;
  msg->pose = ToPoseMsg(keyframe.camera_to_world);
  msg->fx = static_cast<float>(camera.fx);
  msg->fy = static_cast<float>(camera.fy);
  msg->cx = static_cast<float>(camera.cx);
  msg->cy = static_cast<float>(camera.cy);
  msg->width = static_cast<uint32_t>(camera.width);
  msg->height = static_cast<uint32_t>(camera.height);
  msg->inverse_depth.assign(idepth.ptr<float>(), idepth.ptr<float>() + n);
  msg->inverse_depth_variance.assign(variance.ptr<float>(), variance.ptr<float>() + n);
  msg->valid_points = static_cast<uint32_t>(images.valid);
}

}  // namespace fdm
