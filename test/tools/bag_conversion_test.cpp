// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/bag_conversion.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fpga_depth_mapper/dataset.h"
#include "tool_test_util.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

using testing_util::ErrorOf;
using testing_util::TempDir;

using testing_util::ReadFile;

/// The data lines of a list file (comments dropped: they name the writer).
std::vector<std::string> DataLines(const std::string& file) {
  std::ifstream in(file);
  EXPECT_TRUE(in) << file;
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l[0] != '#') lines.push_back(l);
  }
  return lines;
}

constexpr int kW = 32, kH = 24, kFrames = 5;
// EuRoC-like stamps: large seconds, microsecond fractions (as FormatTimestamp writes).
double Stamp(int i) { return 1403636579.763555 + 0.05 * i + 1e-6 * i; }

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = 30.25;
  c.fy = 30.5;
  c.cx = 15.75;
  c.cy = 11.5;
  c.width = kW;
  c.height = kH;
  c.distortion.k1 = -0.28;
  c.distortion.k2 = 0.07;
  c.distortion.p1 = 1.8e-4;
  c.distortion.p2 = -2.1e-5;
  return c;
}

Pose TestPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  Pose p = Pose::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() << 3 * u(rng), 3 * u(rng), 3 * u(rng);
  return p;
}

/// A dataset written by the real TumWriter: grey (or colour) images, random
/// poses, depth with unknown pixels on the 1/5000 m grid.
void WriteDataset(const std::string& dir, bool colour, bool depth) {
  TumWriter w(dir, TestCamera(), "bag conversion test");
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pixel(0, 255), units(2500, 60000);
  for (int i = 0; i < kFrames; ++i) {
    cv::Mat img(kH, kW, colour ? CV_8UC3 : CV_8UC1);
    for (int k = 0; k < static_cast<int>(img.total() * img.channels()); ++k) {
      img.data[k] = static_cast<uchar>(pixel(rng));
    }
    cv::Mat d(kH, kW, CV_32FC1);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        d.at<float>(y, x) = (x + y + i) % 7 == 0 ? kNaN : static_cast<float>(units(rng) / 5000.0);
      }
    }
    w.AddFrame(Stamp(i), img, TestPose(rng), depth ? d : cv::Mat());
  }
  w.Close();
}

TEST(BagConversion, TumToBagToTumIsIdentical) {
  TempDir tmp;
  WriteDataset(tmp / "in", /*colour=*/false, /*depth=*/true);
  size_t progress_calls = 0;
  TumToBagOptions to_bag;
  to_bag.progress = [&](size_t done, size_t total) {
    ++progress_calls;
    EXPECT_EQ(total, static_cast<size_t>(kFrames));
    EXPECT_EQ(done, progress_calls);
  };
  const ConversionSummary a = ConvertTumToBag(tmp / "in", tmp / "d.bag", to_bag);
  EXPECT_EQ(a.frames, static_cast<size_t>(kFrames));
  EXPECT_EQ(a.depth_frames, static_cast<size_t>(kFrames));
  EXPECT_EQ(progress_calls, static_cast<size_t>(kFrames));

  const ConversionSummary b = ConvertBagToTum(tmp / "d.bag", tmp / "out");
  EXPECT_EQ(b.frames, static_cast<size_t>(kFrames));
  EXPECT_EQ(b.depth_frames, static_cast<size_t>(kFrames));
  EXPECT_EQ(b.skipped_no_pose, 0u);
  EXPECT_EQ(b.skipped_other, 0u);

  EXPECT_EQ(ReadFile(tmp / "in/camera.txt"), ReadFile(tmp / "out/camera.txt"));
  for (const char* list : {"rgb.txt", "depth.txt"}) {
    const auto in = DataLines(tmp / ("in/" + std::string(list)));
    const auto out = DataLines(tmp / ("out/" + std::string(list)));
    ASSERT_EQ(in.size(), static_cast<size_t>(kFrames)) << list;
    EXPECT_EQ(in, out) << list;
  }
  // groundtruth.txt: stamps and translations identical text. The quaternion
  // goes through the core's rotation-matrix Pose (file -> matrix -> tf
  // quaternion -> matrix -> file), which may change its last bit; the bag
  // itself stores the doubles exactly.
  const auto gt_in = DataLines(tmp / "in/groundtruth.txt");
  const auto gt_out = DataLines(tmp / "out/groundtruth.txt");
  ASSERT_EQ(gt_in.size(), static_cast<size_t>(kFrames));
  ASSERT_EQ(gt_out.size(), gt_in.size());
  for (size_t i = 0; i < gt_in.size(); ++i) {
    std::istringstream a(gt_in[i]), b(gt_out[i]);
    std::vector<std::string> ta, tb;
    for (std::string t; a >> t;) ta.push_back(t);
    for (std::string t; b >> t;) tb.push_back(t);
    ASSERT_EQ(ta.size(), 8u);
    ASSERT_EQ(tb.size(), 8u);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(ta[k], tb[k]) << gt_out[i];
    for (int k = 4; k < 8; ++k) EXPECT_NEAR(std::stod(ta[k]), std::stod(tb[k]), 1e-15) << gt_out[i];
  }
  // Images and depth maps: byte-identical files and identical pixels.
  const auto in_rgb = ReadTimedPathList(tmp / "in/rgb.txt");
  const auto in_depth = ReadTimedPathList(tmp / "in/depth.txt");
  for (int i = 0; i < kFrames; ++i) {
    const std::string rgb = in_rgb[i].path, depth = in_depth[i].path;
    EXPECT_EQ(ReadFile(tmp / ("in/" + std::string(rgb))),
              ReadFile(tmp / ("out/" + std::string(rgb))))
        << rgb;
    const cv::Mat a_img = cv::imread(tmp / ("in/" + std::string(rgb)), cv::IMREAD_UNCHANGED);
    const cv::Mat b_img = cv::imread(tmp / ("out/" + std::string(rgb)), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(a_img.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(a_img, b_img, cv::NORM_INF), 0.0) << rgb;
    const cv::Mat a_d = ReadDepthPng(tmp / ("in/" + std::string(depth))),
                  b_d = ReadDepthPng(tmp / ("out/" + std::string(depth)));
    for (int k = 0; k < static_cast<int>(a_d.total()); ++k) {
      const float x = a_d.at<float>(k), y = b_d.at<float>(k);
      ASSERT_EQ(std::isnan(x), std::isnan(y)) << depth << " pixel " << k;
      if (!std::isnan(x)) {
        ASSERT_NEAR(x, y, 1.0 / kTumDepthScale) << depth << " pixel " << k;
      }
    }
    EXPECT_EQ(ReadFile(tmp / ("in/" + std::string(depth))),
              ReadFile(tmp / ("out/" + std::string(depth))))
        << depth;
  }
  const auto pa = ReadTrajectory(tmp / "in/groundtruth.txt");
  const auto pb = ReadTrajectory(tmp / "out/groundtruth.txt");
  ASSERT_EQ(pa.size(), pb.size());
  for (size_t i = 0; i < pa.size(); ++i) {
    EXPECT_EQ(pa[i].timestamp, pb[i].timestamp);
    EXPECT_TRUE(pa[i].camera_to_world.translation() == pb[i].camera_to_world.translation()) << i;
    EXPECT_LT(
        (pa[i].camera_to_world.linear() - pb[i].camera_to_world.linear()).cwiseAbs().maxCoeff(),
        1e-15)
        << i;
  }
}

TEST(BagConversion, BagHoldsTheDocumentedMessages) {
  TempDir tmp;
  WriteDataset(tmp / "in", /*colour=*/true, /*depth=*/true);
  TumToBagOptions options;
  options.topics.frame_id = "cam0_optical";
  options.topics.world_frame = "map";
  options.compression = "lz4";
  ConvertTumToBag(tmp / "in", tmp / "d.bag", options);
  const TumDataset dataset(tmp / "in", [] {
    DatasetOptions o;
    o.undistort = false;
    return o;
  }());

  rosbag::Bag bag(tmp / "d.bag", rosbag::bagmode::Read);
  int images = 0, infos = 0, tfs = 0, depths = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const double t = m.getTime().toSec();
    size_t frame = kFrames;
    for (size_t i = 0; i < dataset.size(); ++i) {
      if (std::abs(dataset.frames()[i].timestamp - t) < 1e-7) frame = i;
    }
    ASSERT_LT(frame, static_cast<size_t>(kFrames)) << "record time " << t;
    if (m.getTopic() == options.topics.image) {
      const auto img = m.instantiate<sensor_msgs::Image>();
      ASSERT_TRUE(img);
      EXPECT_EQ(img->encoding, "mono8");
      EXPECT_EQ(img->header.frame_id, "cam0_optical");
      EXPECT_EQ(img->header.stamp, m.getTime());
      // Colour converted to grey, not undistorted.
      const cv::Mat colour = cv::imread(dataset.frames()[frame].image_path, cv::IMREAD_COLOR);
      cv::Mat grey;
      cv::cvtColor(colour, grey, cv::COLOR_BGR2GRAY);
      EXPECT_EQ(cv::norm(cv_bridge::toCvCopy(img)->image, grey, cv::NORM_INF), 0.0);
      ++images;
    } else if (m.getTopic() == options.topics.camera_info) {
      const auto info = m.instantiate<sensor_msgs::CameraInfo>();
      ASSERT_TRUE(info);
      const PinholeCamera c = TestCamera();
      EXPECT_EQ(info->distortion_model, "plumb_bob");
      EXPECT_EQ(info->D, (std::vector<double>{c.distortion.k1, c.distortion.k2, c.distortion.p1,
                                              c.distortion.p2, c.distortion.k3}));
      EXPECT_EQ(info->K[0], c.fx);
      EXPECT_EQ(info->K[2], c.cx);
      EXPECT_EQ(info->K[4], c.fy);
      EXPECT_EQ(info->K[5], c.cy);
      EXPECT_EQ(info->P[0], c.fx);
      EXPECT_EQ(info->P[3], 0.0);
      EXPECT_EQ(info->P[10], 1.0);
      EXPECT_EQ(info->width, static_cast<uint32_t>(kW));
      EXPECT_EQ(info->header.frame_id, "cam0_optical");
      ++infos;
    } else if (m.getTopic() == "/tf") {
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      ASSERT_TRUE(tf);
      ASSERT_EQ(tf->transforms.size(), 1u);
      const auto& t = tf->transforms[0];
      EXPECT_EQ(t.header.frame_id, "map");
      EXPECT_EQ(t.child_frame_id, "cam0_optical");
      const Pose& p = dataset.frames()[frame].camera_to_world;
      EXPECT_NEAR(t.transform.translation.y, p.translation().y(), 1e-12);
      const Eigen::Quaterniond q(t.transform.rotation.w, t.transform.rotation.x,
                                 t.transform.rotation.y, t.transform.rotation.z);
      EXPECT_LT((q.toRotationMatrix() - p.linear()).cwiseAbs().maxCoeff(), 1e-12);
      ++tfs;
    } else if (m.getTopic() == options.topics.depth) {
      const auto img = m.instantiate<sensor_msgs::Image>();
      ASSERT_TRUE(img);
      EXPECT_EQ(img->encoding, "32FC1");
      const cv::Mat d = cv_bridge::toCvCopy(img)->image;
      const cv::Mat gt = dataset.LoadDepth(frame);
      for (int k = 0; k < static_cast<int>(gt.total()); ++k) {
        if (std::isnan(gt.at<float>(k))) {
          EXPECT_TRUE(std::isnan(d.at<float>(k)));
        } else {
          EXPECT_EQ(d.at<float>(k), gt.at<float>(k));
        }
      }
      ++depths;
    } else {
      ADD_FAILURE() << "unexpected topic " << m.getTopic();
    }
  }
  EXPECT_EQ(images, kFrames);
  EXPECT_EQ(infos, kFrames);
  EXPECT_EQ(tfs, kFrames);
  EXPECT_EQ(depths, kFrames);

  // Reading back with the same frames works; with the default frames it
  // fails naming the transforms it saw.
  BagToTumOptions back;
  back.topics = options.topics;
  EXPECT_EQ(ConvertBagToTum(tmp / "d.bag", tmp / "out", back).frames, static_cast<size_t>(kFrames));
  const std::string msg = ErrorOf([&] { ConvertBagToTum(tmp / "d.bag", tmp / "out2"); });
  EXPECT_NE(msg.find("map -> cam0_optical"), std::string::npos) << msg;
  EXPECT_FALSE(fs::exists(tmp / "out2/rgb.txt"));
}

TEST(BagConversion, NoDepth) {
  TempDir tmp;
  WriteDataset(tmp / "in", false, true);
  TumToBagOptions options;
  options.write_depth = false;
  EXPECT_EQ(ConvertTumToBag(tmp / "in", tmp / "d.bag", options).depth_frames, 0u);
  {
    rosbag::Bag bag(tmp / "d.bag", rosbag::bagmode::Read);
    EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery("/camera/depth_gt")).size(), 0u);
  }
  const ConversionSummary s = ConvertBagToTum(tmp / "d.bag", tmp / "out");
  EXPECT_EQ(s.frames, static_cast<size_t>(kFrames));
  EXPECT_FALSE(fs::exists(tmp / "out/depth.txt"));
}

/// A hand-made bag: mono8 images at stamps, tf at tf_stamps, camera_info optional,
/// depth as 16UC1 millimetres optional.
void WriteHandBag(const std::string& file, const std::vector<double>& stamps,
                  const std::vector<double>& tf_stamps, bool camera_info, bool depth_mm) {
  rosbag::Bag bag(file, rosbag::bagmode::Write);
  for (double t : stamps) {
    std_msgs::Header h;
    h.stamp = ros::Time(t);
    h.frame_id = "camera_optical";
    cv::Mat img(kH, kW, CV_8UC1, cv::Scalar(static_cast<int>(t * 10) % 256));
    bag.write("/camera/image_raw", h.stamp, *cv_bridge::CvImage(h, "mono8", img).toImageMsg());
    if (camera_info) {
      sensor_msgs::CameraInfo info = ToCameraInfo(TestCamera());
      info.header = h;
      bag.write("/camera/camera_info", h.stamp, info);
    }
    if (depth_mm) {
      cv::Mat mm(kH, kW, CV_16UC1, cv::Scalar(1500));
      mm.at<uint16_t>(0, 0) = 0;
      mm.at<uint16_t>(1, 0) = 20000;  // 20 m: beyond the TUM PNG range
      bag.write("/camera/depth_gt", h.stamp, *cv_bridge::CvImage(h, "16UC1", mm).toImageMsg());
    }
  }
  for (double t : tf_stamps) {
    geometry_msgs::TransformStamped tr;
    tr.header.stamp = ros::Time(t);
    tr.header.frame_id = "/world";  // a leading slash is accepted
    tr.child_frame_id = "camera_optical";
    tr.transform.rotation.w = 1;
    tr.transform.translation.x = t;
    tf2_msgs::TFMessage tf;
    tf.transforms.push_back(tr);
    bag.write("/tf", tr.header.stamp, tf);
  }
}

TEST(BagConversion, CompressedImages) {
  TempDir tmp;
  WriteDataset(tmp / "in", /*colour=*/true, /*depth=*/false);
  const TumDataset dataset(tmp / "in", [] {
    DatasetOptions o;
    o.undistort = false;
    return o;
  }());
  for (const std::string format : {"png", "jpeg"}) {
    TumToBagOptions options;
    options.image_format = format;
    const std::string file = tmp / (format + ".bag");
    EXPECT_EQ(ConvertTumToBag(tmp / "in", file, options).frames, dataset.size());
    rosbag::Bag bag(file, rosbag::bagmode::Read);
    EXPECT_EQ(rosbag::View(bag, rosbag::TopicQuery(options.topics.image)).size(), 0u);
    size_t n = 0;
    for (const rosbag::MessageInstance& m :
         rosbag::View(bag, rosbag::TopicQuery(options.topics.image + "/compressed"))) {
      const auto c = m.instantiate<sensor_msgs::CompressedImage>();
      ASSERT_TRUE(c);
      EXPECT_EQ(c->format, "mono8; " + format + " compressed mono8");
      EXPECT_EQ(c->header.frame_id, options.topics.frame_id);
      const cv::Mat decoded = cv::imdecode(c->data, cv::IMREAD_UNCHANGED);
      const cv::Mat grey = dataset.LoadImage(n++);
      ASSERT_EQ(decoded.type(), CV_8UC1);
      ASSERT_EQ(decoded.size(), grey.size());
      const double mean_error = cv::norm(decoded, grey, cv::NORM_L1) / grey.total();
      if (format == "png") {
        EXPECT_EQ(mean_error, 0.0);
      } else {
        EXPECT_LT(mean_error, 3.0);  // quality 95
      }
    }
    EXPECT_EQ(n, dataset.size());
  }
  TumToBagOptions bad;
  bad.image_format = "gif";
  EXPECT_THROW(ConvertTumToBag(tmp / "in", tmp / "gif.bag", bad), BagOptionError);
  bad.image_format = "jpeg";
  bad.jpeg_quality = 0;
  EXPECT_THROW(ConvertTumToBag(tmp / "in", tmp / "gif.bag", bad), BagOptionError);
  EXPECT_FALSE(fs::exists(tmp / "gif.bag"));
}

TEST(BagConversion, MissingCameraInfoIsAClearError) {
  TempDir tmp;
  WriteHandBag(tmp / "no_info.bag", {1.0, 2.0}, {1.0, 2.0}, /*camera_info=*/false, false);
  const std::string msg = ErrorOf([&] { ConvertBagToTum(tmp / "no_info.bag", tmp / "out"); });
  EXPECT_NE(msg.find(tmp / "no_info.bag"), std::string::npos) << msg;
  EXPECT_NE(msg.find("camera_info topic /camera/camera_info"), std::string::npos) << msg;
  EXPECT_NE(msg.find("/camera/image_raw"), std::string::npos) << msg;  // lists what is there
  EXPECT_FALSE(fs::exists(tmp / "out/rgb.txt"));
}

TEST(BagConversion, MissingBagAndMissingPoses) {
  TempDir tmp;
  std::string msg = ErrorOf([&] { ConvertBagToTum(tmp / "absent.bag", tmp / "out"); });
  EXPECT_NE(msg.find(tmp / "absent.bag"), std::string::npos) << msg;

  // Poses 1 ms off the image stamps: none with the exact lookup, all with a tolerance.
  WriteHandBag(tmp / "off.bag", {1.0, 2.0, 3.0}, {1.001, 2.001, 3.001}, true, false);
  msg = ErrorOf([&] { ConvertBagToTum(tmp / "off.bag", tmp / "out"); });
  EXPECT_NE(msg.find("none of the 3 images"), std::string::npos) << msg;
  BagToTumOptions tolerant;
  tolerant.pose_tolerance = 0.002;
  EXPECT_EQ(ConvertBagToTum(tmp / "off.bag", tmp / "out", tolerant).frames, 3u);
  const auto poses = ReadTrajectory(tmp / "out/groundtruth.txt");
  ASSERT_EQ(poses.size(), 3u);
  EXPECT_DOUBLE_EQ(poses[1].camera_to_world.translation().x(), 2.001);
  EXPECT_EQ(poses[1].timestamp, 2.0);  // the image stamp

  // One image without a pose is left out and counted.
  WriteHandBag(tmp / "gap.bag", {1.0, 2.0, 3.0}, {1.0, 3.0}, true, false);
  const ConversionSummary s = ConvertBagToTum(tmp / "gap.bag", tmp / "gap");
  EXPECT_EQ(s.frames, 2u);
  EXPECT_EQ(s.skipped_no_pose, 1u);
}

TEST(BagConversion, MillimetreDepthAndRange) {
  TempDir tmp;
  WriteHandBag(tmp / "mm.bag", {1.0, 2.0}, {1.0, 2.0}, true, /*depth_mm=*/true);
  const ConversionSummary s = ConvertBagToTum(tmp / "mm.bag", tmp / "out");
  EXPECT_EQ(s.depth_frames, 2u);
  EXPECT_EQ(s.depth_pixels_dropped, 2u);
  const auto list = ReadTimedPathList(tmp / "out/depth.txt");
  ASSERT_EQ(list.size(), 2u);
  const cv::Mat d = ReadDepthPng(tmp / ("out/" + list[0].path));
  EXPECT_FLOAT_EQ(d.at<float>(5, 5), 1.5f);
  EXPECT_TRUE(std::isnan(d.at<float>(0, 0)));
  EXPECT_TRUE(std::isnan(d.at<float>(1, 0)));
}

TEST(CameraInfo, RoundTripAndUnsupportedModel) {
  const PinholeCamera c = TestCamera();
  const PinholeCamera back = FromCameraInfo(ToCameraInfo(c));
  EXPECT_EQ(back.ToString(), c.ToString());
  EXPECT_EQ(back.distortion.AsArray(), c.distortion.AsArray());
  sensor_msgs::CameraInfo info = ToCameraInfo(c);
  info.distortion_model = "equidistant";
  EXPECT_NE(ErrorOf([&] { FromCameraInfo(info); }).find("equidistant"), std::string::npos);
  info = ToCameraInfo(c);
  info.K[1] = 0.5;  // skew
  EXPECT_THROW(FromCameraInfo(info), BagConversionError);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
