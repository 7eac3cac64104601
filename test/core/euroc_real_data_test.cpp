// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Real data check (issue 2, item 7): the shared EuRoC MH_05 excerpt, read
// with TumDataset (undistorted), must have ground-truth poses consistent with
// its images: ORB matches between frame pairs satisfy the epipolar constraint
// of the GT relative pose to sub-pixel Sampson error, and the inverse pose
// convention does not. Skips when the data folder is absent.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/features2d.hpp>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

/// FDM_SOURCE_DIR/../shared/data/euroc_mh05, resolved physically: the source
/// dir is often a symlink in a catkin workspace, so ".." must not be lexical.
std::string DataFolder() {
  std::error_code ec;
  const fs::path p =
      fs::weakly_canonical(fs::path(FDM_SOURCE_DIR) / ".." / "shared" / "data" / "euroc_mh05", ec);
  return ec ? std::string(FDM_SOURCE_DIR) + "/../shared/data/euroc_mh05" : p.string();
}

struct Correspondence {
  Eigen::Vector2d a, b;  // pixels in the undistorted images
};

/// ORB matches that pass Lowe's ratio test and are mutual best matches.
std::vector<Correspondence> MatchOrb(const cv::Mat& image_a, const cv::Mat& image_b) {
  cv::Ptr<cv::ORB> orb = cv::ORB::create(2000);
  std::vector<cv::KeyPoint> ka, kb;
  cv::Mat da, db;
  orb->detectAndCompute(image_a, cv::noArray(), ka, da);
  orb->detectAndCompute(image_b, cv::noArray(), kb, db);
  std::vector<Correspondence> out;
  if (da.empty() || db.empty()) return out;
  cv::BFMatcher matcher(cv::NORM_HAMMING);
  std::vector<std::vector<cv::DMatch>> ab, ba;
  matcher.knnMatch(da, db, ab, 2);
  matcher.knnMatch(db, da, ba, 1);
  for (const auto& m : ab) {
    if (m.size() < 2 || m[0].distance > 0.8f * m[1].distance) continue;
    const auto& back = ba[m[0].trainIdx];
    if (back.empty() || back[0].trainIdx != m[0].queryIdx) continue;
    const cv::Point2f pa = ka[m[0].queryIdx].pt, pb = kb[m[0].trainIdx].pt;
    out.push_back({Eigen::Vector2d(pa.x, pa.y), Eigen::Vector2d(pb.x, pb.y)});
  }
  return out;
}

/// Median Sampson distance (pixels) of the correspondences under the relative
/// pose `b_from_a` (maps camera-a coordinates to camera-b coordinates).
double MedianSampson(const std::vector<Correspondence>& c, const Pose& b_from_a,
                     const PinholeCamera& cam) {
  const Eigen::Vector3d t = b_from_a.translation();
  Eigen::Matrix3d tx;
  tx << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  const Eigen::Matrix3d e = tx * b_from_a.linear();
  Eigen::Matrix3d k;
  k << cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1;
  const Eigen::Matrix3d f = k.inverse().transpose() * e * k.inverse();
  std::vector<double> d;
  for (const Correspondence& m : c) {
    const Eigen::Vector3d xa(m.a.x(), m.a.y(), 1), xb(m.b.x(), m.b.y(), 1);
    const Eigen::Vector3d fa = f * xa, fb = f.transpose() * xb;
    const double num = xb.dot(fa);
    const double den = fa.x() * fa.x() + fa.y() * fa.y() + fb.x() * fb.x() + fb.y() * fb.y();
    d.push_back(std::abs(num) / std::sqrt(den));
  }
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

TEST(EurocRealDataTest, GroundTruthPosesAreEpipolarConsistent) {
  const std::string folder = DataFolder();
  if (!fs::exists(fs::path(folder) / "rgb.txt")) {
    GTEST_SKIP() << "real data folder " << folder << " not present; skipping";
  }
  const TumDataset ds(folder);  // undistorts: camera.txt has radial-tangential terms
  ASSERT_EQ(ds.size(), 160u);
  ASSERT_EQ(ds.frames_without_pose(), 0u);
  ASSERT_TRUE(ds.input_camera().HasDistortion());
  ASSERT_FALSE(ds.camera().HasDistortion());
  const PinholeCamera& cam = ds.camera();

  const std::vector<std::pair<size_t, size_t>> pairs = {{0, 10}, {40, 50}, {100, 110}, {140, 150}};
  double good_40_50 = 0;
  for (const auto& [ia, ib] : pairs) {
    const cv::Mat a = ds.LoadImage(ia), b = ds.LoadImage(ib);
    ASSERT_EQ(a.cols, cam.width);
    const std::vector<Correspondence> c = MatchOrb(a, b);
    ASSERT_GE(c.size(), 100u) << "pair " << ia << "-" << ib;
    const Pose& wa = ds.frames()[ia].camera_to_world;
    const Pose& wb = ds.frames()[ib].camera_to_world;
    // Poses are camera-to-world: X_b = T_WC(b)^-1 * T_WC(a) * X_a.
    const double good = MedianSampson(c, wb.inverse() * wa, cam);
    // Read as world-to-camera instead: X_b = T(b) * T(a)^-1 * X_a.
    const double inverse = MedianSampson(c, wb * wa.inverse(), cam);
    std::printf(
        "pair %3zu-%3zu: %4zu matches, median Sampson %.3f px (inverse convention "
        "%.2f px)\n",
        ia, ib, c.size(), good, inverse);
    if (ia == 40) good_40_50 = good;
    EXPECT_LT(good, 1.0) << "pair " << ia << "-" << ib;
    EXPECT_GT(inverse, 5.0) << "pair " << ia << "-" << ib;
    EXPECT_GT(inverse, 10 * good) << "pair " << ia << "-" << ib;
  }

  // Without undistortion the same check degrades: the distortion matters.
  DatasetOptions raw_options;
  raw_options.undistort = false;
  const TumDataset raw(folder, raw_options);
  const std::vector<Correspondence> c = MatchOrb(raw.LoadImage(40), raw.LoadImage(50));
  const double distorted = MedianSampson(
      c, raw.frames()[50].camera_to_world.inverse() * raw.frames()[40].camera_to_world,
      raw.camera());
  std::printf("pair  40- 50 without undistortion: median Sampson %.3f px\n", distorted);
  EXPECT_GT(distorted, 2 * good_40_50);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
