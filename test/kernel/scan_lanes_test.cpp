// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The scans in vector lanes (hw/kernel/scan_lanes.h) against the scalar scan
// of one point, bit for bit: random scan setups of every length (one step to
// kMaxScanSteps), inside and outside the image, with extreme but NaN-free
// patterns, through every lane width the CPU runs, with and without the
// kernel's subnormal flushing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>
#include <random>
#include <vector>

#include "hw/kernel/fp_environment.h"
#include "hw/kernel/kernel_types.h"
#include "hw/kernel/loop_processing_unit.h"
#include "hw/kernel/scan_lanes.h"

namespace fdm {
namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;

std::vector<uint8_t> NoiseImage(std::mt19937* rng) {
  std::vector<uint8_t> image(static_cast<size_t>(kWidth) * kHeight);
  std::uniform_int_distribution<int> pixel(0, 255);
  for (size_t i = 0; i < image.size(); ++i) {
    // Noise with flat 0 / 255 patches: extremes and exact ties of the SSD.
    const int x = static_cast<int>(i % kWidth);
    image[i] = static_cast<uint8_t>(x < 8 ? 0 : (x >= kWidth - 8 ? 255 : pixel(*rng)));
  }
  return image;
}

float Pick(std::mt19937* rng, const std::vector<float>& values) {
  return values[std::uniform_int_distribution<size_t>(0, values.size() - 1)(*rng)];
}

// A scan setup of a random length and direction: p_far anywhere from outside
// the image to its far side, the step of length <= 1 in any direction
// (including axis-parallel, zero, and tiny), p_close before p_far (one
// step), on a step, or far away (capped at kMaxScanSteps).
ScanSetup RandomSetup(std::mt19937* rng) {
  std::uniform_real_distribution<float> pos_x(-30.0f, kWidth + 30.0f);
  std::uniform_real_distribution<float> pos_y(-30.0f, kHeight + 30.0f);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> kind(0, 9);
  std::uniform_int_distribution<int> steps(0, 120);
  ScanSetup s{};
  s.p_far[0] = pos_x(*rng);
  s.p_far[1] = pos_y(*rng);
  switch (kind(*rng)) {
    case 0:  // axis-parallel, exactly one pixel
      s.inc[0] = Pick(rng, {1.0f, -1.0f, 0.0f});
      s.inc[1] = s.inc[0] == 0.0f ? Pick(rng, {1.0f, -1.0f}) : 0.0f;
      break;
    case 1:  // no step at all: the scan runs to kMaxScanSteps
      s.inc[0] = 0.0f;
      s.inc[1] = 0.0f;
      break;
    case 2:  // tiny steps
      s.inc[0] = unit(*rng) * 1e-6f;
      s.inc[1] = unit(*rng) * 1e-6f;
      break;
    default: {
      const float a = unit(*rng), b = unit(*rng);
      s.inc[0] = a;
      s.inc[1] = b;
      break;
    }
  }
  const int n = steps(*rng);
  if (kind(*rng) == 0) {
    // Before p_far: the scan ends after its first step.
    s.p_close[0] = s.p_far[0] - s.inc[0];
    s.p_close[1] = s.p_far[1] - s.inc[1];
  } else {
    s.p_close[0] = s.p_far[0] + static_cast<float>(n) * s.inc[0] + unit(*rng) * 0.01f;
    s.p_close[1] = s.p_far[1] + static_cast<float>(n) * s.inc[1] + unit(*rng) * 0.01f;
  }
  std::uniform_real_distribution<float> grey(0.0f, 255.0f);
  for (int i = 0; i < 5; ++i) {
    // Extreme but finite: residuals up to ~1e18 keep the SSD finite.
    s.real_val[i] =
        kind(*rng) == 0 ? Pick(rng, {0.0f, 255.0f, 1e18f, -1e18f, 1e-30f, 1e-40f}) : grey(*rng);
  }
  return s;
}

void ExpectSameBits(const LpuResult& lanes, const LpuResult& scalar, int lane_width, int j) {
  static_assert(sizeof(LpuResult) == 11 * 4, "LpuResult has no padding");
  EXPECT_EQ(0, std::memcmp(&lanes, &scalar, sizeof(LpuResult)))
      << "scan " << j << " at lane width " << lane_width << ": steps " << lanes.steps << " vs "
      << scalar.steps << ", best " << lanes.loop_best << " vs " << scalar.loop_best
      << ", best_err " << lanes.best_err << " vs " << scalar.best_err << ", second "
      << lanes.second_err << " vs " << scalar.second_err;
}

void CheckAllWidths(const std::vector<uint8_t>& image, const std::vector<ScanSetup>& setups) {
  std::vector<const ScanSetup*> queue;
  for (const ScanSetup& s : setups) queue.push_back(&s);
  std::vector<LpuResult> scalar(setups.size());
  for (size_t j = 0; j < setups.size(); ++j) {
    scalar[j] = ScanPointFloat(image.data(), kWidth, kHeight, setups[j]);
  }
  int widths[4];
  const int count = ScanLaneWidths(widths, 4);
  ASSERT_GE(count, 1);
  std::string list;
  for (int w = 0; w < count; ++w) list += " " + std::to_string(widths[w]);
  ::testing::Test::RecordProperty("lane_widths", list);
  for (int w = 0; w <= count; ++w) {
    const int lanes = w < count ? widths[w] : 0;  // and the default choice
    std::vector<LpuResult> got(setups.size());
    ScanPointsFloat(image.data(), kWidth, kHeight, queue.data(), static_cast<int>(queue.size()),
                    got.data(), lanes);
    for (size_t j = 0; j < setups.size(); ++j) {
      ExpectSameBits(got[j], scalar[j], lanes, static_cast<int>(j));
    }
  }
}

TEST(ScanLanes, RandomSetupsEqualTheScalarScan) {
  std::mt19937 rng(20261216);
  const std::vector<uint8_t> image = NoiseImage(&rng);
  std::vector<ScanSetup> setups;
  for (int j = 0; j < 3000; ++j) setups.push_back(RandomSetup(&rng));
  // The lengths vary from one step to the cap (lanes end at different steps).
  int shortest = kMaxScanSteps, longest = 0;
  for (const ScanSetup& s : setups) {
    const int steps = ScanPointFloat(image.data(), kWidth, kHeight, s).steps;
    shortest = std::min(shortest, steps);
    longest = std::max(longest, steps);
  }
  EXPECT_EQ(shortest, 1);
  EXPECT_EQ(longest, kMaxScanSteps);
  {
    const KernelFpEnvironment fp_env;  // as the emulation computes
    CheckAllWidths(image, setups);
  }
  CheckAllWidths(image, setups);  // and with gradual underflow
}

TEST(ScanLanes, QueuesShorterThanTheLanes) {
  std::mt19937 rng(7);
  const std::vector<uint8_t> image = NoiseImage(&rng);
  for (int n = 0; n <= 9; ++n) {
    std::vector<ScanSetup> setups;
    for (int j = 0; j < n; ++j) setups.push_back(RandomSetup(&rng));
    CheckAllWidths(image, setups);
  }
}

// The lanes can fail: a setup changed in one lane only must change that
// lane's result (so the comparison above sees a lane that diverges).
TEST(ScanLanes, EachLaneComputesItsOwnScan) {
  std::mt19937 rng(11);
  const std::vector<uint8_t> image = NoiseImage(&rng);
  ScanSetup s{};
  s.p_far[0] = 40.0f;
  s.p_far[1] = 60.0f;
  s.inc[0] = 1.0f;
  s.p_close[0] = 60.0f;
  s.p_close[1] = 60.0f;
  for (int i = 0; i < 5; ++i) s.real_val[i] = 100.0f;
  std::vector<ScanSetup> setups(5, s);
  setups[2].p_close[0] = 50.0f;  // shorter
  setups[3].real_val[2] = 0.0f;  // another pattern
  std::vector<const ScanSetup*> queue;
  for (const ScanSetup& q : setups) queue.push_back(&q);
  std::vector<LpuResult> got(setups.size());
  ScanPointsFloat(image.data(), kWidth, kHeight, queue.data(), 5, got.data(), 0);
  EXPECT_EQ(got[0].steps, 21);
  EXPECT_EQ(got[2].steps, 11);
  EXPECT_EQ(0, std::memcmp(&got[0], &got[1], sizeof(LpuResult)));
  EXPECT_EQ(0, std::memcmp(&got[0], &got[4], sizeof(LpuResult)));
  EXPECT_NE(got[0].best_err, got[3].best_err);
  EXPECT_THROW(ScanPointsFloat(image.data(), kWidth, kHeight, queue.data(), 5, got.data(), 3),
               std::invalid_argument);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
