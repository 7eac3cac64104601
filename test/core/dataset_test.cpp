// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/dataset.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace fdm {
namespace {

namespace fs = std::filesystem;

class DatasetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = (fs::temp_directory_path() /
            ("fdm_dataset_test_" + std::to_string(getpid()) + "_" + info->name()))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string P(const std::string& rel) const { return dir_ + "/" + rel; }
  void Write(const std::string& rel, const std::string& text) const {
    fs::create_directories(fs::path(P(rel)).parent_path());
    std::ofstream(P(rel)) << text;
  }
  /// A valid small dataset: 4x3 grey images at t = 1.0, 1.1, 1.2.
  void WriteValidDataset() const {
    Write("camera.txt", "10 10 2 1.5 4 3\n");
    Write("rgb.txt", "# comment\n1.0 rgb/a.png\n1.1 rgb/b.png\n1.2 rgb/c.png\n");
    Write("groundtruth.txt",
          "# timestamp tx ty tz qx qy qz qw\n1.0 0 0 0 0 0 0 1\n1.1 1 0 0 0 0 0 1\n"
          "1.2 2 0 0 0 0 0 1\n");
    fs::create_directories(P("rgb"));
    for (const char* n : {"a", "b", "c"}) {
      cv::imwrite(P(std::string("rgb/") + n + ".png"), cv::Mat(3, 4, CV_8UC1, cv::Scalar(7)));
    }
  }
  /// Expects `f` to throw a DatasetError whose message contains every string of `parts`.
  static void ExpectError(const std::function<void()>& f, const std::vector<std::string>& parts) {
    try {
      f();
      ADD_FAILURE() << "no DatasetError thrown; expected one containing " << parts[0];
    } catch (const DatasetError& e) {
      for (const std::string& p : parts) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
            << "message '" << e.what() << "' lacks '" << p << "'";
      }
    }
  }

  std::string dir_;
};

PinholeCamera TestCamera(int w, int h, bool distorted) {
  PinholeCamera c;
  c.fx = 0.8 * w;
  c.fy = 0.8 * w + 1.25;
  c.cx = 0.5 * w - 0.3;
  c.cy = 0.5 * h + 0.7;
  c.width = w;
  c.height = h;
  if (distorted) c.distortion = Distortion{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05, 0};
  return c;
}

Pose RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Eigen::Quaterniond q(u(rng), u(rng), u(rng), u(rng));
  q.normalize();
  Pose p = Pose::Identity();
  p.linear() = q.toRotationMatrix();
  p.translation() = Eigen::Vector3d(3 * u(rng), 3 * u(rng), 3 * u(rng));
  return p;
}

TEST(FormatTest, TimestampAndExact) {
  EXPECT_EQ(FormatTimestamp(1403638538.577829376), "1403638538.577829");
  EXPECT_EQ(FormatTimestamp(0.5), "0.500000");
  for (double v : {0.1, 1.0 / 3.0, -2.5e-7, 458.654, 1.76187114e-05}) {
    EXPECT_EQ(std::stod(FormatExact(v)), v) << FormatExact(v);
  }
}

TEST_F(DatasetTest, CameraFileRoundTripIsExact) {
  for (bool distorted : {false, true}) {
    const PinholeCamera c = TestCamera(752, 480, distorted);
    WriteCameraFile(P("camera.txt"), c);
    const PinholeCamera r = ReadCameraFile(P("camera.txt"));
    EXPECT_EQ(r.fx, c.fx);
    EXPECT_EQ(r.fy, c.fy);
    EXPECT_EQ(r.cx, c.cx);
    EXPECT_EQ(r.cy, c.cy);
    EXPECT_EQ(r.width, c.width);
    EXPECT_EQ(r.height, c.height);
    EXPECT_EQ(r.distortion.AsArray(), c.distortion.AsArray());
    EXPECT_EQ(r.HasDistortion(), distorted);
  }
  // One line only, and a 4-coefficient distortion line, are both accepted.
  Write("c1.txt", "1 2 3 4 5 6\n");
  EXPECT_FALSE(ReadCameraFile(P("c1.txt")).HasDistortion());
  Write("c2.txt", "# EuRoC\n1 2 3 4 5 6\n0.1 0.2 0.3 0.4\n");
  EXPECT_EQ(ReadCameraFile(P("c2.txt")).distortion.p2, 0.4);
}

TEST_F(DatasetTest, WriterReaderRoundTrip) {
  const PinholeCamera cam = TestCamera(64, 48, false);
  std::mt19937 rng(5);
  std::vector<double> stamps = {1403638538.577829, 1403638538.627829, 1403638538.677829,
                                1403638538.727829};
  std::vector<cv::Mat> images, depths;
  std::vector<Pose> poses;
  {
    TumWriter w(dir_, cam, "round trip test\nsecond line");
    for (size_t i = 0; i < stamps.size(); ++i) {
      cv::Mat im(cam.height, cam.width, i % 2 ? CV_8UC3 : CV_8UC1);
      cv::randu(im, 0, 256);
      cv::Mat d(cam.height, cam.width, CV_32FC1);
      cv::randu(d, 0.2, kTumMaxDepth);
      d.at<float>(3, 5) = std::numeric_limits<float>::quiet_NaN();
      d.at<float>(4, 6) = 0;
      images.push_back(im);
      depths.push_back(d);
      poses.push_back(RandomPose(rng));
      w.AddFrame(stamps[i], im, poses.back(), i == 2 ? cv::Mat() : d);
    }
    w.Close();
  }
  ASSERT_TRUE(fs::exists(P("depth.txt")));
  TumDataset ds(dir_);
  ASSERT_EQ(ds.size(), stamps.size());
  EXPECT_EQ(ds.frames_without_pose(), 0u);
  EXPECT_TRUE(ds.has_depth());
  EXPECT_FALSE(ds.input_camera().HasDistortion());
  EXPECT_EQ(ds.camera().fx, cam.fx);
  for (size_t i = 0; i < stamps.size(); ++i) {
    const DatasetFrame& f = ds.frames()[i];
    EXPECT_NEAR(f.timestamp, stamps[i], 1e-6);
    EXPECT_EQ(f.pose_time_offset, 0.0);
    EXPECT_LT((f.camera_to_world.matrix() - poses[i].matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "frame " << i;
    cv::Mat expected = images[i];
    if (expected.channels() == 3) cv::cvtColor(expected, expected, cv::COLOR_BGR2GRAY);
    const cv::Mat got = ds.LoadImage(i);
    ASSERT_EQ(got.type(), CV_8UC1);
    EXPECT_EQ(cv::norm(got, expected, cv::NORM_INF), 0.0) << "frame " << i;
    if (i == 2) {
      EXPECT_TRUE(f.depth_path.empty());
      EXPECT_TRUE(ds.LoadDepth(i).empty());
      continue;
    }
    const cv::Mat dg = ds.LoadDepth(i);
    ASSERT_EQ(dg.type(), CV_32FC1);
    EXPECT_TRUE(std::isnan(dg.at<float>(3, 5)));
    EXPECT_TRUE(std::isnan(dg.at<float>(4, 6)));
    double worst = 0;
    for (int y = 0; y < dg.rows; ++y) {
      for (int x = 0; x < dg.cols; ++x) {
        const float a = depths[i].at<float>(y, x);
        if (std::isnan(a) || a == 0) continue;
        ASSERT_FALSE(std::isnan(dg.at<float>(y, x))) << x << "," << y;
        worst = std::max(worst, std::abs(double(a) - dg.at<float>(y, x)));
      }
    }
    EXPECT_LE(worst, 0.5 / kTumDepthScale + 1e-6);
  }
  // The list readers see exactly what was written.
  const auto rgb = ReadTimedPathList(P("rgb.txt"));
  ASSERT_EQ(rgb.size(), stamps.size());
  EXPECT_EQ(rgb[0].path, "rgb/" + FormatTimestamp(stamps[0]) + ".png");
  EXPECT_EQ(ReadTimedPathList(P("depth.txt")).size(), stamps.size() - 1);
}

TEST_F(DatasetTest, DestructorClosesWriter) {
  {
    TumWriter w(dir_, TestCamera(8, 6, true), "no explicit close");
    w.AddFrame(2.0, cv::Mat(6, 8, CV_8UC1, cv::Scalar(1)), Pose::Identity());
  }
  EXPECT_TRUE(fs::exists(P("rgb.txt")));
  EXPECT_TRUE(fs::exists(P("groundtruth.txt")));
  EXPECT_FALSE(fs::exists(P("depth.txt")));
  EXPECT_TRUE(ReadCameraFile(P("camera.txt")).HasDistortion());
}

TEST_F(DatasetTest, AssociationWithTolerance) {
  Write("camera.txt", "10 10 2 1.5 4 3\n");
  // Images every 0.1 s; poses near some of them.
  Write("rgb.txt", "0.0 rgb/0.png\n0.1 rgb/1.png\n0.2 rgb/2.png\n0.3 rgb/3.png\n0.4 rgb/4.png\n");
  Write("groundtruth.txt",
        "0.005 0 0 0 0 0 0 1\n"   // image 0: 5 ms
        "0.08 1 0 0 0 0 0 1\n"    // image 1: 20 ms, but 0.115 is nearer
        "0.115 2 0 0 0 0 0 1\n"   // image 1: 15 ms
        "0.25 3 0 0 0 0 0 1\n"    // images 2, 3: 50 ms -> dropped
        "0.41 4 0 0 0 0 0 1\n");  // image 4: 10 ms
  Write("depth.txt", "0.01 d/0.png\n0.35 d/3.png\n0.415 d/4.png\n");
  fs::create_directories(P("rgb"));
  fs::create_directories(P("d"));
  for (int i = 0; i < 5; ++i) {
    cv::imwrite(P("rgb/" + std::to_string(i) + ".png"), cv::Mat(3, 4, CV_8UC1, cv::Scalar(i)));
  }
  cv::Mat d16(3, 4, CV_16UC1, cv::Scalar(5000));
  for (const char* n : {"0", "3", "4"}) cv::imwrite(P(std::string("d/") + n + ".png"), d16);

  DatasetOptions opt;
  opt.association_tolerance = 0.02;
  TumDataset ds(dir_, opt);
  ASSERT_EQ(ds.size(), 3u);
  EXPECT_EQ(ds.frames_without_pose(), 2u);
  EXPECT_EQ(ds.frames()[0].timestamp, 0.0);
  EXPECT_EQ(ds.frames()[1].timestamp, 0.1);
  EXPECT_EQ(ds.frames()[2].timestamp, 0.4);
  EXPECT_NEAR(ds.frames()[0].pose_time_offset, 0.005, 1e-12);
  EXPECT_NEAR(ds.frames()[1].pose_time_offset, 0.015, 1e-12);
  EXPECT_EQ(ds.frames()[1].camera_to_world.translation().x(), 2.0);
  EXPECT_EQ(ds.frames()[2].camera_to_world.translation().x(), 4.0);
  EXPECT_EQ(ds.LoadImage(2).at<uint8_t>(0, 0), 4);
  EXPECT_EQ(fs::path(ds.frames()[0].depth_path).filename(), "0.png");
  EXPECT_TRUE(ds.frames()[1].depth_path.empty());
  EXPECT_EQ(fs::path(ds.frames()[2].depth_path).filename(), "4.png");  // 15 ms
  EXPECT_FLOAT_EQ(ds.LoadDepth(0).at<float>(1, 1), 1.0f);

  opt.association_tolerance = 0.06;
  TumDataset wide(dir_, opt);
  EXPECT_EQ(wide.size(), 5u);
  EXPECT_EQ(wide.frames_without_pose(), 0u);

  opt.association_tolerance = 0.001;
  ExpectError([&] { TumDataset none(dir_, opt); }, {P("rgb.txt") + ": ", "within 0.001 s"});
}

// Renders a grid of dark lines on bright ground as a pinhole image; then
// distorts it with the camera model; the dataset's undistortion must give the
// pinhole image back.
TEST_F(DatasetTest, UndistortionRestoresPinholeImage) {
  const PinholeCamera cam = TestCamera(320, 240, true);
  cv::Mat pinhole(cam.height, cam.width, CV_8UC1, cv::Scalar(200));
  for (int x = 10; x < cam.width; x += 25) cv::line(pinhole, {x, 0}, {x, cam.height}, 40, 3);
  for (int y = 8; y < cam.height; y += 25) cv::line(pinhole, {0, y}, {cam.width, y}, 40, 3);
  cv::GaussianBlur(pinhole, pinhole, cv::Size(5, 5), 1.2);

  // Distorted image: for every distorted pixel, its pinhole position.
  const cv::Matx33d k(cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1);
  const auto dc = cam.distortion.AsArray();
  const std::vector<double> dist(dc.begin(), dc.end());
  std::vector<cv::Point2f> distorted_px;
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) distorted_px.emplace_back(x, y);
  }
  std::vector<cv::Point2f> pinhole_px;
  cv::undistortPoints(distorted_px, pinhole_px, k, dist, cv::noArray(), k);
  cv::Mat mapx(cam.height, cam.width, CV_32FC1), mapy(cam.height, cam.width, CV_32FC1);
  for (size_t i = 0; i < pinhole_px.size(); ++i) {
    mapx.at<float>(int(i) / cam.width, int(i) % cam.width) = pinhole_px[i].x;
    mapy.at<float>(int(i) / cam.width, int(i) % cam.width) = pinhole_px[i].y;
  }
  cv::Mat distorted;
  cv::remap(pinhole, distorted, mapx, mapy, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  {
    TumWriter w(dir_, cam, "undistortion test");
    w.AddFrame(1.0, distorted, Pose::Identity());
  }
  // Compare in the central region (the corners map outside the distorted image).
  const cv::Rect roi(40, 30, cam.width - 80, cam.height - 60);
  TumDataset ds(dir_);
  EXPECT_TRUE(ds.input_camera().HasDistortion());
  EXPECT_FALSE(ds.camera().HasDistortion());
  EXPECT_EQ(ds.camera().fx, cam.fx);
  const cv::Mat und = ds.LoadImage(0);
  const double err_und =
      cv::mean(cv::abs(cv::Mat_<double>(und(roi)) - cv::Mat_<double>(pinhole(roi))))[0];
  DatasetOptions raw_opt;
  raw_opt.undistort = false;
  TumDataset raw(dir_, raw_opt);
  EXPECT_TRUE(raw.camera().HasDistortion());
  const cv::Mat as_is = raw.LoadImage(0);
  const double err_raw =
      cv::mean(cv::abs(cv::Mat_<double>(as_is(roi)) - cv::Mat_<double>(pinhole(roi))))[0];
  EXPECT_LT(err_und, 3.0);
  EXPECT_GT(err_raw, 5 * err_und);
  RecordProperty("mean_abs_err_undistorted", std::to_string(err_und));
  RecordProperty("mean_abs_err_raw", std::to_string(err_raw));
}

TEST_F(DatasetTest, ValidDatasetLoads) {
  WriteValidDataset();
  TumDataset ds(dir_);
  EXPECT_EQ(ds.size(), 3u);
  EXPECT_FALSE(ds.has_depth());
}

TEST_F(DatasetTest, MissingFiles) {
  ExpectError([&] { TumDataset ds(P("nope")); }, {P("nope"), "does not exist"});
  WriteValidDataset();
  fs::remove(P("camera.txt"));
  ExpectError([&] { TumDataset ds(dir_); }, {P("camera.txt") + ": cannot open"});
  WriteValidDataset();
  fs::remove(P("groundtruth.txt"));
  ExpectError([&] { TumDataset ds(dir_); }, {P("groundtruth.txt") + ": cannot open"});
  WriteValidDataset();
  fs::remove(P("rgb.txt"));
  ExpectError([&] { TumDataset ds(dir_); }, {P("rgb.txt") + ": cannot open"});
  WriteValidDataset();
  fs::remove(P("rgb/b.png"));
  ExpectError([&] { TumDataset ds(dir_); }, {P("rgb.txt") + ":3: ", "rgb/b.png"});
  WriteValidDataset();
  Write("depth.txt", "1.0 depth/missing.png\n");
  ExpectError([&] { TumDataset ds(dir_); }, {P("depth.txt") + ":1: ", "depth/missing.png"});
  ExpectError([&] { ReadDepthPng(P("none.png")); }, {P("none.png") + ": cannot read"});
}

TEST_F(DatasetTest, MalformedLines) {
  Write("rgb.txt", "# c\n1.0 a.png\n1.1 b.png extra\n");
  ExpectError([&] { ReadTimedPathList(P("rgb.txt")); },
              {P("rgb.txt") + ":3: ", "expected 2 fields", "found 3"});
  Write("rgb.txt", "1.0 a.png\n\n1.x b.png\n");
  ExpectError([&] { ReadTimedPathList(P("rgb.txt")); },
              {P("rgb.txt") + ":3: ", "timestamp is not a number", "'1.x'"});
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 1\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":2: ", "expected 8 fields"});
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 1\n1.1 0 0 zero 0 0 0 1\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":2: ", "tz is not a number"});
  Write("camera.txt", "10 10 2 1.5 4\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); },
              {P("camera.txt") + ":1: ", "expected 6 fields"});
  Write("camera.txt", "10 10 2 1.5 4.5 3\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); },
              {P("camera.txt") + ":1: ", "width is not an integer"});
  Write("camera.txt", "-10 10 2 1.5 4 3\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); },
              {P("camera.txt") + ":1: ", "fx must be positive"});
  Write("camera.txt", "10 10 2 1.5 4 3\n0.1 0.2 0.3\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); },
              {P("camera.txt") + ":2: ", "distortion coefficients"});
  Write("camera.txt", "10 10 2 1.5 4 3\n0.1 0.2 0.3 nan 0\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); },
              {P("camera.txt") + ":2: ", "p2 is not finite"});
  Write("camera.txt", "\n# only comments\n");
  ExpectError([&] { ReadCameraFile(P("camera.txt")); }, {P("camera.txt") + ": empty"});
  // Through the dataset: the error names the list file and line.
  WriteValidDataset();
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0 0 0\n");
  ExpectError([&] { TumDataset ds(dir_); }, {P("groundtruth.txt") + ":2: "});
}

TEST_F(DatasetTest, NanAndNonUnitQuaternions) {
  Write("groundtruth.txt", "# h\n1.0 0 0 0 0 0 0 1\n1.1 nan 0 0 0 0 0 1\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":3: ", "tx is not finite", "'nan'"});
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 NaN\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":1: ", "qw is not finite"});
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 1\n1.1 0 0 0 0.5 0 0 1\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":2: ", "quaternion is not unit", "1.118"});
  Write("groundtruth.txt", "1.0 0 0 0 0 0 0 0\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":1: ", "not unit"});
  // 4-decimal quaternions (as in TUM files) are accepted.
  Write("groundtruth.txt", "1.0 0 0 0 0.7071 0 0 0.7071\n");
  EXPECT_EQ(ReadTrajectory(P("groundtruth.txt")).size(), 1u);
}

TEST_F(DatasetTest, UnsortedTimestamps) {
  Write("rgb.txt", "1.0 a.png\n1.2 b.png\n1.1 c.png\n");
  ExpectError([&] { ReadTimedPathList(P("rgb.txt")); },
              {P("rgb.txt") + ":3: ", "strictly increasing", "1.1 after 1.2"});
  Write("rgb.txt", "1.0 a.png\n# x\n1.0 b.png\n");
  ExpectError([&] { ReadTimedPathList(P("rgb.txt")); }, {P("rgb.txt") + ":3: ", "1 after 1"});
  Write("groundtruth.txt", "2.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  ExpectError([&] { ReadTrajectory(P("groundtruth.txt")); },
              {P("groundtruth.txt") + ":2: ", "strictly increasing"});
  TumWriter w(dir_ + "/out", TestCamera(4, 3, false), "x");
  w.AddFrame(9.5, cv::Mat(3, 4, CV_8UC1, cv::Scalar(0)), Pose::Identity());
  w.AddFrame(10.0, cv::Mat(3, 4, CV_8UC1, cv::Scalar(0)), Pose::Identity());
  ExpectError([&] { w.AddFrame(9.9, cv::Mat(3, 4, CV_8UC1), Pose::Identity()); },
              {"9.900000 after 10.000000"});
  w.AddFrame(11.0, cv::Mat(3, 4, CV_8UC1, cv::Scalar(0)), Pose::Identity());
  ExpectError([&] { w.AddFrame(11.0000001, cv::Mat(3, 4, CV_8UC1), Pose::Identity()); },
              {"at least 1 us", "11.000000 after 11.000000"});
}

TEST_F(DatasetTest, WrongImageSizes) {
  WriteValidDataset();
  cv::imwrite(P("rgb/b.png"), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  TumDataset ds(dir_);
  EXPECT_NO_THROW(ds.LoadImage(0));
  ExpectError([&] { ds.LoadImage(1); }, {P("rgb/b.png") + ": ", "is 4x4", "says 4x3"});
  ExpectError([&] { ds.LoadImage(3); }, {"frame index 3 out of range"});
  // Depth of the wrong size.
  Write("depth.txt", "1.0 d.png\n");
  cv::imwrite(P("d.png"), cv::Mat(3, 5, CV_16UC1, cv::Scalar(1)));
  TumDataset with_depth(dir_);
  ExpectError([&] { with_depth.LoadDepth(0); }, {P("d.png") + ": ", "is 5x3", "says 4x3"});
  // An 8-bit depth image is rejected.
  cv::imwrite(P("d.png"), cv::Mat(3, 4, CV_8UC1, cv::Scalar(1)));
  ExpectError([&] { with_depth.LoadDepth(0); }, {P("d.png") + ": ", "16-bit"});
  // The writer refuses frames of another size.
  TumWriter w(dir_ + "/out", TestCamera(4, 3, false), "x");
  ExpectError([&] { w.AddFrame(1.0, cv::Mat(4, 4, CV_8UC1), Pose::Identity()); },
              {"1.000000.png: ", "is 4x4", "says 4x3"});
  ExpectError(
      [&] { w.AddFrame(1.0, cv::Mat(3, 4, CV_8UC1), Pose::Identity(), cv::Mat(3, 3, CV_32FC1)); },
      {"depth/1.000000.png: ", "is 3x3"});
}

TEST_F(DatasetTest, DepthRangeAndPoseChecksOnWrite) {
  cv::Mat d(2, 2, CV_32FC1, cv::Scalar(1.0));
  d.at<float>(0, 1) = 14.0f;
  ExpectError([&] { WriteDepthPng(P("far.png"), d); },
              {P("far.png") + ": ", "1 depth value(s) beyond", "largest 14 m"});
  d.at<float>(0, 1) = -0.5f;
  ExpectError([&] { WriteDepthPng(P("neg.png"), d); }, {"negative", "-0.5"});
  d.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  d.at<float>(1, 1) = static_cast<float>(kTumMaxDepth);
  WriteDepthPng(P("ok.png"), d);
  const cv::Mat r = ReadDepthPng(P("ok.png"));
  EXPECT_TRUE(std::isnan(r.at<float>(0, 1)));
  EXPECT_FLOAT_EQ(r.at<float>(1, 1), static_cast<float>(kTumMaxDepth));
  ExpectError([&] { WriteDepthPng(P("t.png"), cv::Mat(2, 2, CV_16UC1)); }, {"CV_32FC1"});

  Pose bad = Pose::Identity();
  bad.linear()(0, 0) = 2;
  TumWriter w(dir_ + "/out", TestCamera(4, 3, false), "x");
  ExpectError([&] { w.AddFrame(1.0, cv::Mat(3, 4, CV_8UC1), bad); }, {"orthonormal"});
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
