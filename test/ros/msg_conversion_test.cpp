// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The ROS layer's stateless parts (no master): conversions, rectification,
// the point filter, the pose buffer, option validation and the
// dynamic_reconfigure defaults.
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <string>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include "msg_conversion.h"
#include "node_options.h"
#include "pose_buffer.h"

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
#include "fpga_depth_mapper/MappingConfig.h"
#include "mapping.h"
#endif

namespace fdm {
namespace {

namespace enc = sensor_msgs::image_encodings;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

sensor_msgs::Image MakeImage(const std::string& encoding, int w, int h, int channels,
                             int bytes_per_channel) {
  sensor_msgs::Image img;
  img.encoding = encoding;
  img.width = w;
  img.height = h;
  img.step = w * channels * bytes_per_channel;
  img.data.resize(static_cast<size_t>(img.step) * h);
  return img;
}

sensor_msgs::CameraInfo MakeInfo(int w, int h, double k1 = 0) {
  sensor_msgs::CameraInfo info;
  info.width = w;
  info.height = h;
  info.distortion_model = "plumb_bob";
  info.D = {k1, 0, 0, 0, 0};
  info.K = {200, 0, w / 2.0, 0, 210, h / 2.0, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {200, 0, w / 2.0, 0, 0, 210, h / 2.0, 0, 0, 0, 1, 0};
  return info;
}

TEST(ToMono8, AcceptsTheFourEncodings) {
  auto mono = MakeImage(enc::MONO8, 4, 3, 1, 1);
  mono.data[5] = 77;
  cv::Mat m = ToMono8(mono);
  ASSERT_EQ(m.type(), CV_8UC1);
  EXPECT_EQ(m.at<uint8_t>(1, 1), 77);

  auto m16 = MakeImage(enc::MONO16, 4, 3, 1, 2);
  uint16_t v = 65535;
  std::memcpy(&m16.data[2 * 5], &v, 2);  // little endian, is_bigendian = 0
  EXPECT_EQ(ToMono8(m16).at<uint8_t>(1, 1), 255);
  v = 100 * 256;
  std::memcpy(&m16.data[2 * 5], &v, 2);
  EXPECT_EQ(ToMono8(m16).at<uint8_t>(1, 1), 100);

  auto rgb = MakeImage(enc::RGB8, 4, 3, 3, 1);
  rgb.data[3 * 5 + 0] = 255;  // pure red
  auto bgr = MakeImage(enc::BGR8, 4, 3, 3, 1);
  bgr.data[3 * 5 + 2] = 255;  // pure red
  const int red_grey = ToMono8(rgb).at<uint8_t>(1, 1);
  EXPECT_NEAR(red_grey, 76, 1);  // 0.299 * 255
  EXPECT_EQ(ToMono8(bgr).at<uint8_t>(1, 1), red_grey);
}

TEST(ToMono8, RejectsOtherEncodingsAndShortData) {
  auto f = MakeImage(enc::TYPE_32FC1, 4, 3, 1, 4);
  try {
    ToMono8(f);
    FAIL() << "32FC1 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("32FC1"), std::string::npos) << e.what();
  }
  auto short_img = MakeImage(enc::MONO8, 4, 3, 1, 1);
  short_img.data.resize(5);
  EXPECT_THROW(ToMono8(short_img), std::invalid_argument);
  auto zero = MakeImage(enc::MONO8, 0, 0, 1, 1);
  EXPECT_THROW(ToMono8(zero), std::invalid_argument);
}

TEST(ImageRectifier, PassesUndistortedThroughAndChecksSize) {
  ImageRectifier r(MakeInfo(64, 48));
  EXPECT_FALSE(r.rectifies());
  EXPECT_DOUBLE_EQ(r.camera().fx, 200);
  EXPECT_DOUBLE_EQ(r.camera().fy, 210);
  EXPECT_EQ(r.camera().width, 64);
  cv::Mat img(48, 64, CV_8UC1, cv::Scalar(9));
  EXPECT_EQ(cv::norm(r.Rectify(img), img, cv::NORM_INF), 0);
  cv::Mat wrong(24, 32, CV_8UC1, cv::Scalar(9));
  try {
    r.Rectify(wrong);
    FAIL() << "size mismatch accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("32x24"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("64x48"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(r.SameCamera(MakeInfo(64, 48)));
  EXPECT_FALSE(r.SameCamera(MakeInfo(64, 48, 0.1)));
}

TEST(ImageRectifier, RectifiesDistortedImages) {
  ImageRectifier r(MakeInfo(64, 48, -0.3));
  EXPECT_TRUE(r.rectifies());
  cv::Mat img(48, 64, CV_8UC1);
  cv::randu(img, 0, 255);
  const cv::Mat out = r.Rectify(img);
  ASSERT_EQ(out.size(), img.size());
  // The centre stays (no distortion at the principal point), the border moves.
  EXPECT_NEAR(out.at<uint8_t>(24, 32), img.at<uint8_t>(24, 32), 1);
  EXPECT_GT(cv::norm(out, img, cv::NORM_L1), 0);
}

TEST(ImageRectifier, RejectsBadCameraInfo) {
  auto info = MakeInfo(64, 48);
  info.K[0] = 0;
  EXPECT_THROW(ImageRectifier{info}, std::invalid_argument);
  info = MakeInfo(0, 48);
  EXPECT_THROW(ImageRectifier{info}, std::invalid_argument);
  info = MakeInfo(64, 48, 0.1);
  info.distortion_model = "fisheye_unknown";
  EXPECT_THROW(ImageRectifier{info}, std::invalid_argument);
}

TEST(PoseFromMsg, RejectsNaNAndNonUnitQuaternions) {
  geometry_msgs::Pose p;
  p.orientation.w = 1;
  p.position.x = 1;
  EXPECT_NEAR(PoseFromMsg(p).translation().x(), 1, 1e-12);
  p.position.y = std::nan("");
  EXPECT_THROW(PoseFromMsg(p), std::invalid_argument);
  p.position.y = 0;
  p.orientation.w = 0.5;
  EXPECT_THROW(PoseFromMsg(p), std::invalid_argument);
  const Pose round = PoseFromMsg(ToPoseMsg(Pose(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()))));
  EXPECT_NEAR(Eigen::AngleAxisd(round.rotation()).angle(), 0.3, 1e-12);
}

TEST(PoseFromMsg, RefusesATranslationNoFloatMapCanCarry) {
  // A pose of 1e300 m (finite) used to abort further in, naming a source file.
  geometry_msgs::Pose p;
  p.orientation.w = 1;
  p.position.x = 1e300;
  try {
    PoseFromMsg(p);
    ADD_FAILURE() << "1e300 m accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("beyond 1e+09 m"), std::string::npos) << e.what();
  }
  geometry_msgs::Transform t;
  t.rotation.w = 1;
  t.translation.z = -2e9;
  EXPECT_THROW(PoseFromMsg(t), std::invalid_argument);
  t.translation.z = 6e6;  // a UTM northing is fine
  EXPECT_NEAR(PoseFromMsg(t).translation().z(), 6e6, 1e-6);
}

TEST(DepthToColor, FixedScaleAndBlackInvalid) {
  cv::Mat d(1, 4, CV_32FC1);
  d.at<float>(0) = 0.5f;
  d.at<float>(1) = 8.0f;
  d.at<float>(2) = kNaN;
  d.at<float>(3) = -1.0f;
  const cv::Mat c = DepthToColor(d, 0.5, 8.0);
  ASSERT_EQ(c.type(), CV_8UC3);
  const cv::Vec3b near = c.at<cv::Vec3b>(0), far = c.at<cv::Vec3b>(1);
  EXPECT_GT(near[2], 100);  // red
  EXPECT_LT(near[0], 50);
  EXPECT_GT(far[0], 100);  // blue
  EXPECT_LT(far[2], 50);
  EXPECT_EQ(c.at<cv::Vec3b>(2), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(c.at<cv::Vec3b>(3), cv::Vec3b(0, 0, 0));
  EXPECT_THROW(DepthToColor(d, 1.0, 1.0), std::invalid_argument);
}

// A keyframe looking at a fronto-parallel plane at 2 m, one noisy corner.
Keyframe PlaneKeyframe(const PinholeCamera& cam) {
  Keyframe kf;
  kf.id = 3;
  kf.image = cv::Mat(cam.height, cam.width, CV_8UC1, cv::Scalar(128));
  kf.map.assign(static_cast<size_t>(cam.width) * cam.height, EmptyMapPoint());
  for (int y = 2; y < cam.height - 2; ++y) {
    for (int x = 2; x < cam.width - 2; ++x) {
      MapPoint p = MakeHypothesis(0.5f, 1e-6f, 5.0f);
      p.idepth_smoothed = 0.5f;
      p.idepth_var_smoothed = (x < 6 && y < 6) ? 0.1f : 1e-6f;  // noisy corner
      kf.map[static_cast<size_t>(y) * cam.width + x] = p;
    }
  }
  kf.mean_idepth = 0.5;
  kf.camera_to_world = Pose::Identity();
  kf.camera_to_world.translation() = Eigen::Vector3d(1, 0, 0);
  return kf;
}

TEST(PointCloud, WorldPointsFieldsAndVarianceFilter) {
  PinholeCamera cam;
  cam.fx = cam.fy = 20;
  cam.cx = 10;
  cam.cy = 8;
  cam.width = 20;
  cam.height = 16;
  const Keyframe kf = PlaneKeyframe(cam);
  std_msgs::Header h;
  h.frame_id = "world";
  PointFilterOptions filter;
  const auto cloud = ToPointCloudMsg(kf, cam, filter, h);
  ASSERT_EQ(cloud->fields.size(), 5u);
  EXPECT_EQ(cloud->fields[0].name, "x");
  EXPECT_EQ(cloud->fields[3].name, "intensity");
  EXPECT_EQ(cloud->fields[4].name, "variance");
  EXPECT_EQ(cloud->header.frame_id, "world");
  // Interior points minus the noisy corner (and corner points without enough
  // support at the plane's border).
  const int interior = (cam.width - 4) * (cam.height - 4);
  EXPECT_LT(static_cast<int>(cloud->width), interior - 10);
  EXPECT_GT(static_cast<int>(cloud->width), interior / 2);
  sensor_msgs::PointCloud2ConstIterator<float> x(*cloud, "x"), z(*cloud, "z"),
      i(*cloud, "intensity"), v(*cloud, "variance");
  double min_x = 1e9;
  for (; x != x.end(); ++x, ++z, ++i, ++v) {
    EXPECT_NEAR(*z, 2.0f, 1e-5);
    EXPECT_FLOAT_EQ(*i, 128.0f);
    EXPECT_FLOAT_EQ(*v, 1e-6f);
    min_x = std::min(min_x, static_cast<double>(*x));
  }
  // The plane's border column x = 2 lacks support (6 of 9 neighbours); x = 3
  // at 2 m: (3 - 10) / 20 * 2 = -0.7, shifted by the pose's +1.
  EXPECT_NEAR(min_x, 0.3, 1e-5);

  // In the camera frame: the pose's shift is gone.
  const auto cam_cloud = ToPointCloudMsg(kf, cam, filter, h, false);
  sensor_msgs::PointCloud2ConstIterator<float> cx(*cam_cloud, "x");
  double cam_min_x = 1e9;
  for (; cx != cx.end(); ++cx) cam_min_x = std::min(cam_min_x, static_cast<double>(*cx));
  EXPECT_NEAR(cam_min_x, -0.7, 1e-5);

  filter.min_near_support = 0;
  filter.max_abs_depth_var = 1e9;
  filter.max_scaled_depth_var = 1e9;
  EXPECT_EQ(static_cast<int>(ToPointCloudMsg(kf, cam, filter, h)->width), interior);
}

TEST(KeyframeMsg, ArraysAndPose) {
  PinholeCamera cam;
  cam.fx = cam.fy = 20;
  cam.cx = 10;
  cam.cy = 8;
  cam.width = 20;
  cam.height = 16;
  const Keyframe kf = PlaneKeyframe(cam);
  std_msgs::Header h;
  h.frame_id = "camera_optical";
  const auto msg = ToKeyframeMsg(kf, cam, "world", h);
  EXPECT_EQ(msg->id, 3u);
  EXPECT_EQ(msg->world_frame, "world");
  EXPECT_EQ(msg->inverse_depth.size(), 320u);
  EXPECT_EQ(msg->inverse_depth_variance.size(), 320u);
  EXPECT_TRUE(std::isnan(msg->inverse_depth[0]));
  EXPECT_FLOAT_EQ(msg->inverse_depth[2 * 20 + 2], 0.5f);
  EXPECT_EQ(msg->valid_points, 16u * 12u);
  EXPECT_DOUBLE_EQ(msg->pose.position.x, 1.0);
}

bool SameBytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && a.isContinuous() && b.isContinuous() &&
         std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

// The node extracts every output's images in one pass (PublishedImages):
// byte for byte (NaN included) what the per-image functions give, on a map
// with every kind of point (invalid, negative, zero, NaN, inf, unsmoothed).
TEST(KeyframeImages, OnePassEqualsTheSeparateImages) {
  PinholeCamera cam;
  cam.fx = cam.fy = 20;
  cam.cx = 10;
  cam.cy = 8;
  cam.width = 20;
  cam.height = 16;
  Keyframe kf = PlaneKeyframe(cam);
  const float odd[] = {-0.5f, 0.0f, std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity(), 1e-30f, -1.0f};
  for (size_t i = 0; i < kf.map.size(); i += 3) {
    MapPoint& p = kf.map[i];
    if (i % 2 == 0) p.idepth_smoothed = odd[(i / 3) % 6];
    if (i % 5 == 0) p.idepth_var_smoothed = odd[(i / 5) % 6];
    if (i % 7 == 0) p.idepth_smoothed = 0.25f + 1e-3f * static_cast<float>(i);
  }
  const KeyframeImages images = kf.PublishedImages();
  EXPECT_TRUE(SameBytes(images.depth, kf.DepthMeters()));
  EXPECT_TRUE(SameBytes(images.idepth, kf.InverseDepth()));
  EXPECT_TRUE(SameBytes(images.variance, kf.InverseDepthVariance()));
  EXPECT_EQ(images.valid, kf.CountValid());
  EXPECT_GT(images.valid, 0);
  EXPECT_LT(images.valid, cam.width * cam.height);
  // And the messages built from them are the ones built from the keyframe.
  std_msgs::Header h;
  h.frame_id = "world";
  const PointFilterOptions filter;
  EXPECT_EQ(ToPointCloudMsg(kf, images, cam, filter, h)->data,
            ToPointCloudMsg(kf, cam, filter, h)->data);
  const auto a = ToKeyframeMsg(kf, images, cam, "world", h);
  const auto b = ToKeyframeMsg(kf, cam, "world", h);
  EXPECT_EQ(std::memcmp(a->inverse_depth.data(), b->inverse_depth.data(),
                        a->inverse_depth.size() * sizeof(float)), 0);
  EXPECT_EQ(a->valid_points, static_cast<uint32_t>(kf.CountValid()));
}

// The conversions before the node built its messages in place (kept here as
// the reference): cv_bridge's image message, applyColorMap's preview, the
// point cloud through PointCloud2Modifier and its iterators.
cv::Mat ReferenceDepthToColor(const cv::Mat& depth, double min_depth, double max_depth) {
  cv::Mat level(depth.size(), CV_8UC1);
  cv::Mat valid(depth.size(), CV_8UC1);
  const double scale = 255.0 / (max_depth - min_depth);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const float d = depth.at<float>(y, x);
      const bool ok = std::isfinite(d) && d > 0;
      valid.at<uint8_t>(y, x) = ok ? 255 : 0;
      const double s = ok ? (max_depth - d) * scale : 0.0;
      level.at<uint8_t>(y, x) =
          static_cast<uint8_t>(std::lround(std::min(255.0, std::max(0.0, s))));
    }
  }
  cv::Mat color;
  cv::applyColorMap(level, color, cv::COLORMAP_JET);
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_8UC3);
  color.copyTo(out, valid);
  return out;
}

sensor_msgs::PointCloud2 ReferenceCloud(const Keyframe& kf, const KeyframeImages& images,
                                        const PinholeCamera& camera,
                                        const PointFilterOptions& filter,
                                        const std_msgs::Header& header, bool in_world) {
  const double mean_depth = kf.mean_idepth > 0 ? 1.0 / kf.mean_idepth : 0.0;
  std::vector<int> kept;
  for (int y = 0; y < images.idepth.rows; ++y) {
    for (int x = 0; x < images.idepth.cols; ++x) {
      if (PassesPointFilter(images.idepth, images.variance, x, y, mean_depth, filter)) {
        kept.push_back(y * images.idepth.cols + x);
      }
    }
  }
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2Fields(5, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1,
                                sensor_msgs::PointField::FLOAT32, "z", 1,
                                sensor_msgs::PointField::FLOAT32, "intensity", 1,
                                sensor_msgs::PointField::FLOAT32, "variance", 1,
                                sensor_msgs::PointField::FLOAT32);
  modifier.resize(kept.size());
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(kept.size());
  cloud.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> ix(cloud, "x"), iy(cloud, "y"), iz(cloud, "z"),
      ii(cloud, "intensity"), iv(cloud, "variance");
  const Eigen::Isometry3d t = in_world ? kf.camera_to_world : Eigen::Isometry3d::Identity();
  for (int idx : kept) {
    const int x = idx % images.idepth.cols, y = idx / images.idepth.cols;
    const double depth = 1.0 / images.idepth.at<float>(y, x);
    const Eigen::Vector3d p = t * Eigen::Vector3d((x - camera.cx) / camera.fx * depth,
                                                  (y - camera.cy) / camera.fy * depth, depth);
    *ix = static_cast<float>(p.x());
    *iy = static_cast<float>(p.y());
    *iz = static_cast<float>(p.z());
    *ii = static_cast<float>(kf.image.at<uint8_t>(y, x));
    *iv = images.variance.at<float>(y, x);
    ++ix, ++iy, ++iz, ++ii, ++iv;
  }
  return cloud;
}

// The serialized bytes of a message (NaN compares unequal, its bytes do not).
template <typename M>
std::vector<uint8_t> Bytes(const M& msg) {
  std::vector<uint8_t> bytes(ros::serialization::serializationLength(msg));
  ros::serialization::OStream stream(bytes.data(), static_cast<uint32_t>(bytes.size()));
  ros::serialization::serialize(stream, msg);
  return bytes;
}

// A keyframe of varied depths and variances, odd values included.
Keyframe NoisyKeyframe(const PinholeCamera& cam, uint32_t seed) {
  Keyframe kf = PlaneKeyframe(cam);
  cv::RNG rng(seed);
  cv::randu(kf.image, cv::Scalar(0), cv::Scalar(256));
  const float odd[] = {-0.5f, 0.0f, std::numeric_limits<float>::quiet_NaN(),
                       std::numeric_limits<float>::infinity(), 1e-30f, 1e30f};
  // (a huge inverse depth would make the mean depth ~0 and filter every point)
  const float odd_idepth[] = {-0.5f, 0.0f, std::numeric_limits<float>::quiet_NaN(),
                              std::numeric_limits<float>::infinity(), 1e-30f, 3.0f};
  for (size_t i = 0; i < kf.map.size(); ++i) {
    MapPoint& p = kf.map[i];
    if (!p.valid()) continue;
    // A slanted plane with noise; neighbours agree within twice the
    // variance for some points and not for others.
    const int x = static_cast<int>(i % static_cast<size_t>(cam.width));
    p.idepth_smoothed = 0.4f + 0.001f * static_cast<float>(x) + rng.uniform(-1e-4f, 1e-4f);
    p.idepth_var_smoothed = std::pow(10.0f, rng.uniform(-7.5f, -4.5f));
    if (i % 37 == 0) p.idepth_smoothed = odd_idepth[(i / 37) % 6];
    if (i % 41 == 0) p.idepth_var_smoothed = odd[(i / 41) % 6];
  }
  kf.mean_idepth = kf.ComputeMeanIdepth();
  kf.camera_to_world = Pose(Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 2, 3).normalized()));
  kf.camera_to_world.translation() = Eigen::Vector3d(0.3, -1.2, 2.5);
  return kf;
}

TEST(InPlaceOutputs, EqualTheReferenceConversions) {
  PinholeCamera cam;
  cam.fx = 180;
  cam.fy = 175;
  cam.cx = 31.5;
  cam.cy = 23.5;
  cam.width = 64;
  cam.height = 48;
  std_msgs::Header h;
  h.frame_id = "world";
  h.stamp.fromSec(12.5);
  // One set of reused messages over keyframes of different contents: a
  // message filled again must not keep anything of its previous contents.
  sensor_msgs::Image depth_msg, color_msg;
  sensor_msgs::PointCloud2 cloud;
  fpga_depth_mapper::Keyframe kf_msg;
  KeyframeImages images;
  int clouds_with_points = 0;
  for (uint32_t seed = 1; seed <= 6; ++seed) {
    const Keyframe kf = NoisyKeyframe(cam, seed);
    kf.PublishedImages(&images);
    const KeyframeImages fresh = kf.PublishedImages();
    EXPECT_TRUE(SameBytes(images.depth, fresh.depth));
    EXPECT_TRUE(SameBytes(images.idepth, fresh.idepth));
    EXPECT_TRUE(SameBytes(images.variance, fresh.variance));
    EXPECT_EQ(images.valid, fresh.valid);

    const sensor_msgs::ImagePtr bridge =
        cv_bridge::CvImage(h, enc::TYPE_32FC1, images.depth).toImageMsg();
    FillFloatImageMsg(images.depth, h, &depth_msg);
    EXPECT_EQ(Bytes(depth_msg), Bytes(*bridge));

    for (const auto& scale : {std::make_pair(0.5, 8.0), std::make_pair(0.7, 1.3)}) {
      const cv::Mat reference = ReferenceDepthToColor(images.depth, scale.first, scale.second);
      EXPECT_TRUE(SameBytes(DepthToColor(images.depth, scale.first, scale.second), reference));
      FillDepthColorMsg(images.depth, scale.first, scale.second, h, &color_msg);
      EXPECT_EQ(Bytes(color_msg), Bytes(*cv_bridge::CvImage(h, enc::BGR8, reference).toImageMsg()));
    }

    PointFilterOptions filter;
    if (seed % 3 == 0) filter.min_near_support = 0;
    if (seed % 2 == 0) filter.max_scaled_depth_var = 1e9;
    const bool in_world = seed % 2 == 1;
    FillPointCloudMsg(kf, images, cam, filter, h, in_world, &cloud);
    const sensor_msgs::PointCloud2 reference = ReferenceCloud(kf, images, cam, filter, h, in_world);
    EXPECT_EQ(Bytes(cloud), Bytes(reference)) << "seed " << seed;
    EXPECT_EQ(Bytes(*ToPointCloudMsg(kf, images, cam, filter, h, in_world)), Bytes(reference));
    if (reference.width > static_cast<uint32_t>(images.valid) / 4) ++clouds_with_points;

    FillKeyframeMsg(kf, images, cam, "world", h, &kf_msg);
    EXPECT_EQ(Bytes(kf_msg), Bytes(*ToKeyframeMsg(kf, images, cam, "world", h)));
    EXPECT_EQ(std::memcmp(kf_msg.inverse_depth.data(), images.idepth.data,
                          images.idepth.total() * sizeof(float)), 0);
  }
  EXPECT_GE(clouds_with_points, 4);  // the comparison saw real clouds
}

TEST(PoseBuffer, NearestWithinTolerance) {
  PoseBuffer b(3);
  Pose p = Pose::Identity();
  for (int i = 0; i < 4; ++i) {
    p.translation().x() = i;
    b.Insert(10.0 + 0.1 * i, p);
  }
  EXPECT_EQ(b.size(), 3u);  // 10.0 dropped
  Pose out;
  double stamp = 0;
  ASSERT_TRUE(b.Nearest(10.21, 0.02, &out, &stamp));
  EXPECT_DOUBLE_EQ(out.translation().x(), 2);
  EXPECT_DOUBLE_EQ(stamp, 10.2);
  EXPECT_FALSE(b.Nearest(10.25, 0.02, &out));
  EXPECT_FALSE(b.Nearest(10.0, 0.05, &out));  // evicted
  EXPECT_TRUE(b.HasPoseAfter(10.25));
  EXPECT_FALSE(b.HasPoseAfter(10.3));
  b.DropAfter(10.15);
  EXPECT_EQ(b.size(), 1u);
  EXPECT_THROW(PoseBuffer(0), std::invalid_argument);
}

TEST(NodeOptions, DefaultsAreValidAndBadValuesNamed) {
  NodeOptions o;
  EXPECT_NO_THROW(o.Validate());
  EXPECT_EQ(ParsePoseSource("topic"), PoseSource::kTopic);
  EXPECT_EQ(ParsePoseSource("odom"), PoseSource::kOdometry);
  EXPECT_THROW(ParsePoseSource("vio"), std::invalid_argument);
  EXPECT_EQ(ParseImageInput("compressed"), ImageInput::kCompressed);
  EXPECT_THROW(ParseImageInput("theora"), std::invalid_argument);
  auto expect_named = [](const NodeOptions& bad, const std::string& name) {
    try {
      bad.Validate();
      FAIL() << name << " accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  NodeOptions b = o;
  b.backend.backend = "gpu";
  expect_named(b, "backend");
  b = o;
  b.world_frame = "/world";
  expect_named(b, "world_frame");
  b = o;
  b.depth_color_max = 0.1;
  expect_named(b, "depth_color_max");
  b = o;
  b.points.min_near_support = 10;
  expect_named(b, "points_min_near_support");
  b = o;
  b.expected_rate_max = 1;
  expect_named(b, "expected_rate_max");
  b = o;
  b.body_frame = "";
  expect_named(b, "body_frame");
  b = o;
  b.mapping.pose_mode = PoseMode::kTrack;  // with the empty first keyframe
  expect_named(b, "init mode two-view or random");
  b.mapping.init_mode = InitMode::kRandom;
  EXPECT_NO_THROW(b.Validate());
  b.mapping.refine_max_rotation_deg = 0;
  expect_named(b, "refine_max_rotation_deg");
  b = o;
  b.mapping.refine_prior_translation = -0.001;
  expect_named(b, "refine_prior_translation");
  b = o;
  b.mapping.refine_prior_rotation_deg = std::nan("");
  expect_named(b, "refine_prior_rotation_deg");
  b = o;
  b.mapping.refine_prior_translation = 1e-200;  // 1 / sigma^2 would not be finite
  expect_named(b, "refine_prior_translation");
  b = o;
  b.stall_warn_s = 0;
  expect_named(b, "stall_warn_s");
  // Times that become int64 nanoseconds or a ros::Duration: bounded.
  for (double t : {-1.0, 0.0, 3600.5, 1e12, std::numeric_limits<double>::infinity()}) {
    b = o;
    b.camera_info_timeout = t;
    expect_named(b, "camera_info_timeout");
  }
  b = o;
  b.camera_info_timeout = kMaxCameraInfoTimeout;
  EXPECT_NO_THROW(b.Validate());
  for (double t : {-0.1, 61.0, 1e10, std::numeric_limits<double>::quiet_NaN()}) {
    b = o;
    b.tf_timeout = t;
    expect_named(b, "tf_timeout");
  }
  for (double t : {-0.1, kMaxQueueAge + 0.1, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    b = o;
    b.queue_max_age = t;
    expect_named(b, "queue_max_age");
  }
  for (double t : {0.0, kMaxQueueAge}) {
    b = o;
    b.queue_max_age = t;
    EXPECT_NO_THROW(b.Validate());
  }
  // The device model's build: only for the device model, sizes in range.
  b = o;
  b.backend.model_datapath = Datapath::kFloat;
  expect_named(b, "device_model_datapath");
  b.backend.backend = "device-model";
  EXPECT_NO_THROW(b.Validate());
  b.backend.model_max_width = 8;
  expect_named(b, "device_model_max_width");
  b.backend.model_max_width = 640;
  b.backend.model_max_height = 70000;
  expect_named(b, "device_model_max_height");
}

sensor_msgs::CompressedImage Encode(const cv::Mat& image, const std::string& ext,
                                    const std::string& format) {
  sensor_msgs::CompressedImage c;
  c.format = format;
  EXPECT_TRUE(cv::imencode(ext, image, c.data));
  return c;
}

TEST(CompressedToMono8, DecodesPngExactlyAndJpegClosely) {
  cv::Mat grey(24, 32, CV_8UC1);
  for (int y = 0; y < grey.rows; ++y) {
    for (int x = 0; x < grey.cols; ++x) grey.at<uint8_t>(y, x) = static_cast<uint8_t>(x * 7 + y * 3);
  }
  const cv::Mat png = CompressedToMono8(Encode(grey, ".png", "mono8; png compressed mono8"));
  ASSERT_EQ(png.type(), CV_8UC1);
  EXPECT_EQ(cv::norm(png, grey, cv::NORM_INF), 0.0);
  const cv::Mat jpeg = CompressedToMono8(Encode(grey, ".jpg", "jpeg"));
  ASSERT_EQ(jpeg.size(), grey.size());
  EXPECT_LT(cv::norm(jpeg, grey, cv::NORM_L1) / grey.total(), 3.0);
  // Colour and 16-bit PNG: grey, upper 8 bits.
  cv::Mat bgr;
  cv::cvtColor(grey, bgr, cv::COLOR_GRAY2BGR);
  EXPECT_EQ(cv::norm(CompressedToMono8(Encode(bgr, ".png", "bgr8; png compressed bgr8")), grey,
                     cv::NORM_INF),
            0.0);
  cv::Mat wide;
  grey.convertTo(wide, CV_16UC1, 256.0);
  EXPECT_EQ(cv::norm(CompressedToMono8(Encode(wide, ".png", "png")), grey, cv::NORM_INF), 0.0);
}

TEST(CompressedToMono8, RejectsMalformedDataAndOtherFormats) {
  const cv::Mat grey(16, 16, CV_8UC1, cv::Scalar(90));
  auto expect_rejected = [](const sensor_msgs::CompressedImage& c, const std::string& text) {
    try {
      CompressedToMono8(c);
      FAIL() << text << ": accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
    }
  };
  sensor_msgs::CompressedImage jpeg = Encode(grey, ".jpg", "jpeg");
  sensor_msgs::CompressedImage truncated = jpeg;
  truncated.data.resize(jpeg.data.size() / 2);
  expect_rejected(truncated, "truncated JPEG");
  sensor_msgs::CompressedImage png = Encode(grey, ".png", "png");
  sensor_msgs::CompressedImage cut = png;
  cut.data.resize(png.data.size() - 20);
  expect_rejected(cut, "cannot decode");
  sensor_msgs::CompressedImage garbage = jpeg;
  garbage.data.assign(100, 0x42);
  expect_rejected(garbage, "bad signature");
  sensor_msgs::CompressedImage empty = jpeg;
  empty.data.clear();
  expect_rejected(empty, "bad signature");
  sensor_msgs::CompressedImage depth = png;
  depth.format = "32FC1; compressedDepth png";
  expect_rejected(depth, "depth image");
  sensor_msgs::CompressedImage other = png;
  other.format = "theora";
  expect_rejected(other, "not supported");
}

/// `c` with the size its header declares replaced by width x height (the
/// data after the header untouched: such a stream cannot be decoded).
sensor_msgs::CompressedImage ClaimSize(sensor_msgs::CompressedImage c, uint32_t width,
                                       uint32_t height) {
  auto put = [&](size_t at, uint32_t v, int bytes) {
    for (int i = bytes - 1; i >= 0; --i, v >>= 8) c.data[at + static_cast<size_t>(i)] = v & 0xff;
  };
  if (c.data[0] == 0x89) {  // PNG: IHDR at byte 8, width and height from 16
    put(16, width, 4);
    put(20, height, 4);
    return c;
  }
  for (size_t i = 2; i + 9 < c.data.size(); i += 2 + ((c.data[i + 2] << 8) | c.data[i + 3])) {
    if (c.data[i + 1] == 0xc0) {  // SOF0: length, precision, height, width
      put(i + 5, height, 2);
      put(i + 7, width, 2);
      return c;
    }
  }
  ADD_FAILURE() << "no SOF0 in the JPEG";
  return c;
}

TEST(CompressedToMono8, TheDeclaredSizeIsBoundedBeforeDecoding) {
  const cv::Mat grey(24, 32, CV_8UC1, cv::Scalar(90));
  const sensor_msgs::CompressedImage png = Encode(grey, ".png", "png");
  const sensor_msgs::CompressedImage jpeg = Encode(grey, ".jpg", "jpeg");
  EXPECT_EQ(CompressedImageSize(png.data), cv::Size(32, 24));
  EXPECT_EQ(CompressedImageSize(jpeg.data), cv::Size(32, 24));
  for (const sensor_msgs::CompressedImage& c : {png, jpeg}) {
    // 60000 x 60000 (3.6 GB grey): refused from the header, nothing decoded.
    const sensor_msgs::CompressedImage huge = ClaimSize(c, 60000, 60000);
    EXPECT_EQ(CompressedImageSize(huge.data), cv::Size(60000, 60000));
    try {
      CompressedToMono8(huge);
      ADD_FAILURE() << c.format << ": a 60000x60000 stream was decoded";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("declares 60000x60000, more than the 67108864 pixels"),
                std::string::npos)
          << e.what();
    }
    // The bound is the caller's (the node: its camera_info's size).
    EXPECT_THROW(CompressedToMono8(c, 32 * 24 - 1), std::invalid_argument) << c.format;
    EXPECT_EQ(CompressedToMono8(c, 32 * 24).size(), grey.size()) << c.format;
    // A declared dimension of 0 or a header cut short.
    EXPECT_THROW(CompressedImageSize(ClaimSize(c, 0, 24).data), std::invalid_argument);
    std::vector<uint8_t> cut(c.data.begin(), c.data.begin() + 12);
    EXPECT_THROW(CompressedImageSize(cut), std::invalid_argument) << c.format;
  }
}

TEST(TransformMsg, CarriesThePoseAndFrames) {
  Pose p = Pose::Identity();
  p.translation() = Eigen::Vector3d(1, 2, 3);
  p.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix();
  std_msgs::Header h;
  h.frame_id = "world";
  h.stamp.fromSec(5.0);
  const geometry_msgs::TransformStamped t = ToTransformMsg(p, h, "camera_optical");
  EXPECT_EQ(t.header.frame_id, "world");
  EXPECT_EQ(t.child_frame_id, "camera_optical");
  EXPECT_EQ(t.header.stamp.toSec(), 5.0);
  EXPECT_TRUE(PoseFromMsg(t.transform).isApprox(p, 1e-12));
}

TEST(NodeOptions, ParamFieldsCoverDistinctMembers) {
  // Every float threshold of the ParamBlock between min_abs_grad_create and
  // reg_dist_var is reachable, each once.
  std::set<const void*> seen;
  ParamBlock p = DefaultParamBlock();
  for (const auto& f : FloatParamFields()) EXPECT_TRUE(seen.insert(&(p.*f.member)).second) << f.name;
  for (const auto& f : IntParamFields()) EXPECT_TRUE(seen.insert(&(p.*f.member)).second) << f.name;
  EXPECT_EQ(seen.size(), 32u);
}

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
TEST(DynamicReconfigure, DefaultsEqualTheCoreDefaults) {
  const fpga_depth_mapper::MappingConfig config =
      fpga_depth_mapper::MappingConfig::__getDefault__();
  const MappingOptions defaults;
  const MappingOptions applied = ApplyConfig(config, defaults);
  EXPECT_EQ(std::memcmp(&applied.params, &defaults.params, sizeof(ParamBlock)), 0)
      << "cfg/Mapping.cfg defaults differ from DefaultParamBlock()";
  EXPECT_EQ(applied.kf_dist_weight, defaults.kf_dist_weight);
  EXPECT_EQ(applied.kf_usage_weight, defaults.kf_usage_weight);
  // And a changed value arrives.
  fpga_depth_mapper::MappingConfig changed = config;
  changed.max_var = 0.1;
  changed.use_subpixel_stereo = false;
  const MappingOptions o = ApplyConfig(changed, defaults);
  EXPECT_FLOAT_EQ(o.params.max_var, 0.1f);
  EXPECT_EQ(o.params.options & kOptionSubpixelStereo, 0u);
}
#endif

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
