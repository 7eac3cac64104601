// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/keyframe_selection.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "fpga_depth_mapper/thread_pool.h"

namespace fdm {
namespace {

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = c.fy = 100;
  c.cx = 50;
  c.cy = 40;
  c.width = 100;
  c.height = 80;
  return c;
}

MapPoint Published(float idepth) {
  MapPoint p = MakeHypothesis(idepth, 0.01f, 10.0f);
  p.idepth_smoothed = idepth;
  p.idepth_var_smoothed = 0.01f;
  return p;
}

Keyframe EmptyKeyframe(const PinholeCamera& c) {
  Keyframe kf;
  kf.image = cv::Mat(c.height, c.width, CV_8UC1, cv::Scalar(0));
  kf.map.assign(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  return kf;
}

TEST(KeyframeSelectionTest, ScoreIsLsdSlamsFormula) {
  KeyframeSelectionOptions o;  // weights 4 and 3
  // dist = (0.1, 0, 0.2) * 0.5 = (0.05, 0, 0.1): |dist|^2 = 0.0125, * 16 = 0.2;
  // usage 0.8: 0.2^2 * 9 = 0.36.
  EXPECT_NEAR(KeyframeScore(Eigen::Vector3d(0.1, 0, 0.2), 0.5, 0.8, o), 0.56, 1e-12);
  // Scale-free: metres * inverse metres.
  EXPECT_NEAR(KeyframeScore(Eigen::Vector3d(1.0, 0, 2.0), 0.05, 0.8, o), 0.56, 1e-12);
  EXPECT_DOUBLE_EQ(KeyframeScore(Eigen::Vector3d::Zero(), 3.0, 1.0, o), 0.0);
  o.dist_weight = 1;
  o.usage_weight = 0;
  EXPECT_NEAR(KeyframeScore(Eigen::Vector3d(0, 3, 4), 1.0, 0.0, o), 25.0, 1e-12);
}

TEST(KeyframeSelectionTest, ThresholdFollowsInitializationPhase) {
  KeyframeSelectionOptions o;  // phase count 5
  EXPECT_NEAR(KeyframeScoreThreshold(0, o), 0.2 * 0.7, 1e-12);
  EXPECT_NEAR(KeyframeScoreThreshold(1, o), (0.2 + 0.16) * 0.7, 1e-12);
  EXPECT_NEAR(KeyframeScoreThreshold(4, o), (0.2 + 0.64) * 0.7, 1e-12);
  EXPECT_NEAR(KeyframeScoreThreshold(5, o), 1.0, 1e-12);
  EXPECT_NEAR(KeyframeScoreThreshold(50, o), 1.0, 1e-12);
}

TEST(KeyframeSelectionTest, PointUsageCountsPointsProjectingIntoTheFrame) {
  const PinholeCamera c = TestCamera();
  Keyframe kf = EmptyKeyframe(c);
  EXPECT_DOUBLE_EQ(PointUsage(kf, c, Pose::Identity()), 1.0);  // no points
  // Four points at depth 1 m (idepth 1): pixels x = 10, 30, 70, 90 on row 40.
  for (int x : {10, 30, 70, 90}) kf.map[40 * c.width + x] = Published(1.0f);
  // An invalid point and one without a smoothed value do not count.
  kf.map[5 * c.width + 5] = MakeHypothesis(1.0f, 0.01f, 1.0f);
  EXPECT_DOUBLE_EQ(PointUsage(kf, c, Pose::Identity()), 1.0);
  // Shift the frame's camera by +0.45 m in x: X_frame = X_kf - 0.45, so
  // u = 50 + 100 * (X - 0.45): x=10 -> X=-0.4 -> u=-35 (out), x=30 -> u=-25 (out),
  // x=70 -> u=25, x=90 -> u=45 (in).
  Pose frame_from_kf = Pose::Identity();
  frame_from_kf.translation() = Eigen::Vector3d(-0.45, 0, 0);
  EXPECT_DOUBLE_EQ(PointUsage(kf, c, frame_from_kf), 0.5);
  // Points behind the frame (frame 1.5 m ahead) are not seen.
  frame_from_kf.translation() = Eigen::Vector3d(0, 0, -1.5);
  EXPECT_DOUBLE_EQ(PointUsage(kf, c, frame_from_kf), 0.0);
}

TEST(KeyframeSelectionTest, PointUsageOnAPoolIsTheSameAtAnyThreadCount) {
  const PinholeCamera c = TestCamera();
  Keyframe kf = EmptyKeyframe(c);
  // Points on every row (more rows than one block), some of them landing
  // outside the frame, so the blocks' counts differ.
  for (int y = 0; y < c.height; ++y) {
    for (int x = (y * 7) % 5; x < c.width; x += 3) {
      kf.map[static_cast<size_t>(y) * c.width + x] = Published(0.5f + 0.01f * ((x + y) % 37));
    }
  }
  Pose frame_from_kf = Pose::Identity();
  frame_from_kf.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d(0.2, 1, 0.1).normalized())
                               .toRotationMatrix();
  frame_from_kf.translation() = Eigen::Vector3d(-0.3, 0.1, 0.05);
  const double serial = PointUsage(kf, c, frame_from_kf);
  EXPECT_GT(serial, 0.2);
  EXPECT_LT(serial, 0.9);
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    EXPECT_EQ(PointUsage(kf, c, frame_from_kf, &pool), serial) << threads << " threads";
  }
}

TEST(KeyframeSelectionTest, DecisionNeedsScoreAndEnoughUpdates) {
  const PinholeCamera c = TestCamera();
  Keyframe kf = EmptyKeyframe(c);
  for (int x : {10, 30, 70, 90}) kf.map[40 * c.width + x] = Published(1.0f);
  kf.mean_idepth = 1.0;
  kf.num_mapped = 5;
  KeyframeSelectionOptions o;
  // Frame 0.2 m to the right of the keyframe (world = keyframe frame here):
  // frame_from_kf translation -0.2: u of x=10 -> 50 + 100*(-0.6) < 0 out,
  // the others in: usage 0.75. score = 0.04*16 + 0.0625*9 = 1.2025.
  Pose frame = Pose::Identity();
  frame.translation() = Eigen::Vector3d(0.2, 0, 0);
  KeyframeDecision d = DecideKeyframe(kf, c, frame, 1, o);
  EXPECT_DOUBLE_EQ(d.usage, 0.75);
  EXPECT_NEAR(d.score, 1.2025, 1e-9);
  EXPECT_NEAR(d.threshold, 0.252, 1e-12);
  EXPECT_TRUE(d.new_keyframe);
  kf.num_mapped = 4;  // fewer than MIN_NUM_MAPPED updates
  EXPECT_FALSE(DecideKeyframe(kf, c, frame, 1, o).new_keyframe);
  kf.num_mapped = 5;
  // A small move (2 cm): score 0.0004*16 = 0.0064 below the threshold.
  frame.translation() = Eigen::Vector3d(0.02, 0, 0);
  d = DecideKeyframe(kf, c, frame, 1, o);
  EXPECT_DOUBLE_EQ(d.usage, 1.0);
  EXPECT_NEAR(d.score, 0.0064, 1e-9);
  EXPECT_FALSE(d.new_keyframe);
  // The translation is taken in keyframe coordinates: a keyframe rotated by
  // 90 deg about y sees a world-x move along its -z axis; the score is the same.
  kf.camera_to_world.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix();
  frame = kf.camera_to_world;
  frame.translation() = Eigen::Vector3d(0.02, 0, 0);
  d = DecideKeyframe(kf, c, frame, 1, o);
  EXPECT_NEAR(d.score, 0.0064, 1e-9);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
