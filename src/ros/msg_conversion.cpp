// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// msg_conversion.h's poses and outputs (pose, transform, float and colour
// images, camera_info, point cloud, keyframe). The input images and the
// camera are in msg_conversion_images.cpp.
#include "msg_conversion.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include <cv_bridge/cv_bridge.h>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/distortion_models.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

namespace fdm {
namespace {

namespace enc = sensor_msgs::image_encodings;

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
