// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The fixed datapath of the scan pipeline (hw/kernel/fixed_scan.h): the
// integer bilinear against its exact definition and against the float unit,
// and the fixed Loop Processing Unit against the float one on samples where
// float arithmetic is exact, so the two must agree field by field
// (best / second best, the neighbours and LSD-SLAM's sentinels).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>

#include "hw/kernel/fixed_scan.h"
#include "hw/kernel/loop_processing_unit.h"
#include "hw/kernel/subpixel_intensity.h"

namespace fdm {
namespace {

TEST(FixedScan, BilinearIsTheRoundedInterpolationWithQuantizedWeights) {
  std::mt19937 rng(17);
  for (int i = 0; i < 200000; ++i) {
    const uint8_t p[4] = {static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng()),
                          static_cast<uint8_t>(rng()), static_cast<uint8_t>(rng())};
    const int32_t wx = static_cast<int32_t>(rng() % 1025);
    const int32_t wy = static_cast<int32_t>(rng() % 1025);
    const double fx = wx / 1024.0;
    const double fy = wy / 1024.0;
    const double top = p[0] + fx * (p[1] - p[0]);
    const double bottom = p[2] + fx * (p[3] - p[2]);
    const double v = (top + fy * (bottom - top)) * 64.0;  // exact in double
    const int64_t expected = static_cast<int64_t>(v >= 0 ? std::floor(v + 0.5) : -std::floor(-v + 0.5));
    ASSERT_EQ(FixedBilinear(p[0], p[1], p[2], p[3], wx, wy), expected);
  }
  // Integer positions give the pixel exactly; the corners of the weights too.
  EXPECT_EQ(FixedBilinear(7, 9, 11, 13, 0, 0), 7 * 64);
  EXPECT_EQ(FixedBilinear(7, 9, 11, 13, 1024, 0), 9 * 64);
  EXPECT_EQ(FixedBilinear(7, 9, 11, 13, 0, 1024), 11 * 64);
  EXPECT_EQ(FixedBilinear(7, 9, 11, 13, 1024, 1024), 13 * 64);
  EXPECT_EQ(FixedBilinear(255, 255, 255, 255, 517, 3), kSampleMax);
}

TEST(FixedScan, BilinearIsWithinItsQuantizationOfTheFloatUnit) {
  std::mt19937 rng(19);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    CachedPixels c{};
    c.p00 = static_cast<uint8_t>(rng());
    c.p10 = static_cast<uint8_t>(rng());
    c.p01 = static_cast<uint8_t>(rng());
    c.p11 = static_cast<uint8_t>(rng());
    c.dx = u(rng);
    c.dy = u(rng);
    const double fixed = FixedInterpolateCachedPixels(c) / 64.0;
    const double ref = InterpolateCachedPixels(c);
    const double err = std::abs(fixed - ref);
    worst = err > worst ? err : worst;
  }
  // Half an LSB of Q8.6, plus each weight's half LSB of Q0.10 times the
  // largest pixel difference (255): 1/128 + 2 * 255/2048.
  EXPECT_LT(worst, 1.0 / 128.0 + 2.0 * 255.0 / 2048.0);
  EXPECT_GT(worst, 0.0);  // it is a quantization, not the float unit
}

bool SameFloat(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) || std::memcmp(&a, &b, sizeof(float)) == 0;
}

void ExpectSameResult(const LpuResult& f, const LpuResult& q, int trial) {
  EXPECT_TRUE(SameFloat(f.best_err, q.best_err)) << trial << ": " << f.best_err << " " << q.best_err;
  EXPECT_TRUE(SameFloat(f.second_err, q.second_err)) << trial << ": " << f.second_err << " " << q.second_err;
  EXPECT_EQ(f.loop_best, q.loop_best) << trial;
  EXPECT_EQ(f.loop_second, q.loop_second) << trial;
  EXPECT_TRUE(SameFloat(f.best_err_pre, q.best_err_pre)) << trial << ": " << f.best_err_pre << " " << q.best_err_pre;
  EXPECT_TRUE(SameFloat(f.best_err_post, q.best_err_post)) << trial << ": " << f.best_err_post << " " << q.best_err_post;
  EXPECT_TRUE(SameFloat(f.best_diff_err_pre, q.best_diff_err_pre))
      << trial << ": " << f.best_diff_err_pre << " " << q.best_diff_err_pre;
  EXPECT_TRUE(SameFloat(f.best_diff_err_post, q.best_diff_err_post))
      << trial << ": " << f.best_diff_err_post << " " << q.best_diff_err_post;
  EXPECT_TRUE(SameFloat(f.best_x, q.best_x)) << trial;
  EXPECT_TRUE(SameFloat(f.best_y, q.best_y)) << trial;
  EXPECT_EQ(f.steps, q.steps) << trial;
}

TEST(FixedScan, LoopProcessorEqualsTheFloatUnitWhereFloatIsExact) {
  // Values on the Q8.6 grid in [0, 20]: every residual, square, sum and dot
  // product is exact in float (below 2^24 / 4096), so both units see the same
  // numbers and must make the same decisions and report the same values.
  std::mt19937 rng(23);
  auto grid = [&](int max_steps) { return static_cast<int32_t>(rng() % (max_steps + 1)); };
  for (int trial = 0; trial < 3000; ++trial) {
    ScanSetup s{};
    s.p_far[0] = 10.0f + static_cast<float>(rng() % 100) * 0.25f;
    s.p_far[1] = 12.0f + static_cast<float>(rng() % 100) * 0.125f;
    s.inc[0] = 0.75f;
    s.inc[1] = -0.5f;
    // Few distinct values make ties (equal errors) frequent, so the strict
    // compares and the sentinels are exercised.
    const int levels = trial % 3 == 0 ? 4 : 1280;
    for (float& r : s.real_val) r = static_cast<float>(grid(levels)) / 64.0f;
    int32_t q[4 + kMaxScanSteps];
    const int steps = 1 + static_cast<int>(rng() % 30);
    for (int k = 0; k < 4 + steps; ++k) q[k] = grid(levels);
    LoopProcessor f;
    FixedLoopProcessor x;
    f.Start(s, q[0] / 64.0f, q[1] / 64.0f, q[2] / 64.0f, q[3] / 64.0f);
    x.Start(s, q[0], q[1], q[2], q[3]);
    for (int k = 0; k < steps; ++k) {
      f.Step(q[4 + k] / 64.0f);
      x.Step(q[4 + k]);
    }
    ExpectSameResult(f.result(), x.result(), trial);
    if (HasFailure()) return;
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
