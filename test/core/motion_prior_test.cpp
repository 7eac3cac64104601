// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The constant-velocity prior of refine / track (ConstantVelocityPrior):
// the last relative motion scaled along its screw by the ratio of the stamp
// gaps, so that a frame after dropped ones starts from the motion of the
// real gap (ScaledMotion), clamped to MappingOptions::motion_prior_max_scale.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

#include "fpga_depth_mapper/depth_mapper.h"

namespace fdm {
namespace {

Pose MakePose(double rx, double ry, double rz, double tx, double ty, double tz) {
  Pose p = Pose::Identity();
  const Eigen::Vector3d r(rx, ry, rz);
  if (r.norm() > 0) p.linear() = Eigen::AngleAxisd(r.norm(), r.normalized()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(tx, ty, tz);
  return p;
}

// A camera moving forward and sideways while it turns (one frame's motion).
const Pose kPrevious = MakePose(0.1, -0.3, 0.05, 0.4, -0.2, 1.1);
const Pose kMotion = MakePose(0.004, 0.012, -0.002, 0.010, 0.002, 0.015);
const Pose kLast = kPrevious * kMotion;

double Distance(const Pose& a, const Pose& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(ScaledMotion, IsTheMotionRepeatedAlongItsScrew) {
  EXPECT_EQ(0, std::memcmp(ScaledMotion(kMotion, 1).data(), kMotion.data(), sizeof(double) * 16));
  EXPECT_LT(Distance(ScaledMotion(kMotion, 0), Pose::Identity()), 1e-15);
  EXPECT_LT(Distance(ScaledMotion(kMotion, 2), kMotion * kMotion), 1e-12);
  EXPECT_LT(Distance(ScaledMotion(kMotion, 3), kMotion * kMotion * kMotion), 1e-12);
  const Pose half = ScaledMotion(kMotion, 0.5);
  EXPECT_LT(Distance(half * half, kMotion), 1e-12);
  // A large rotation (the small-angle series is not used) and none at all.
  const Pose turn = MakePose(0.0, 1.2, 0.4, 0.3, 0.0, -0.2);
  EXPECT_LT(Distance(ScaledMotion(turn, 2), turn * turn), 1e-12);
  const Pose shift = MakePose(0, 0, 0, 0.1, 0.2, 0.3);
  EXPECT_LT(Distance(ScaledMotion(shift, 2.5), MakePose(0, 0, 0, 0.25, 0.5, 0.75)), 1e-15);
}

TEST(ConstantVelocityPrior, EqualGapsGiveTheLastMotionOnceMore) {
  const double dt = 1.0 / 30;
  const Pose prior = ConstantVelocityPrior(kLast, kPrevious, dt, dt, 5.0);
  // Bit for bit the prior of before the stamp gaps counted.
  const Pose before = Orthonormalized(kLast * (kPrevious.inverse() * kLast));
  EXPECT_EQ(0, std::memcmp(prior.data(), before.data(), sizeof(double) * 16));
}

TEST(ConstantVelocityPrior, SpansTheRealGapAfterDroppedFrames) {
  const double dt = 1.0 / 30;
  // Two frames dropped: the next one is three intervals on.
  EXPECT_LT(Distance(ConstantVelocityPrior(kLast, kPrevious, dt, 3 * dt, 5.0),
                     kLast * kMotion * kMotion * kMotion),
            1e-12);
  // The last motion itself spanned two intervals (a frame dropped before
  // it), the next frame one: half of it.
  EXPECT_LT(Distance(ConstantVelocityPrior(kLast, kPrevious, 2 * dt, dt, 5.0),
                     kLast * ScaledMotion(kMotion, 0.5)),
            1e-12);
  // A pause in the stream: no further than max_scale intervals.
  EXPECT_LT(Distance(ConstantVelocityPrior(kLast, kPrevious, dt, 100 * dt, 5.0),
                     kLast * ScaledMotion(kMotion, 5)),
            1e-12);
  EXPECT_LT(Distance(ConstantVelocityPrior(kLast, kPrevious, dt, 0, 5.0), kLast), 1e-12);
}

TEST(ConstantVelocityPrior, RejectsBadIntervals) {
  EXPECT_THROW(ConstantVelocityPrior(kLast, kPrevious, 0, 0.1, 5.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityPrior(kLast, kPrevious, -0.1, 0.1, 5.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityPrior(kLast, kPrevious, 0.1, -0.1, 5.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityPrior(kLast, kPrevious, 0.1, NAN, 5.0), std::invalid_argument);
  EXPECT_THROW(ConstantVelocityPrior(kLast, kPrevious, 0.1, 0.1, 0), std::invalid_argument);
  MappingOptions o;
  o.motion_prior_max_scale = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.motion_prior_max_scale = INFINITY;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.motion_prior_max_scale = 1;
  EXPECT_NO_THROW(o.Validate());
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
