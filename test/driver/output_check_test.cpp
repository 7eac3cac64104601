// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The sanity check of accelerator output: each rule rejects what it is for
// and a real emulation result passes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "driver_test_util.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "src/driver/output_check.h"

namespace fdm {
namespace {

struct Output {
  std::vector<MapPoint> map;
  UpdateStats stats;
};

Output RealOutput() {
  const auto in = testing_util::RandomInputs(40, 30, 6);
  Output o;
  o.map.resize(in.pixels());
  o.stats = EmulationBackend(EmulationMode::kDataflow).Update(in.Request(), o.map.data()).stats;
  return o;
}

size_t FirstValid(const Output& o) {
  for (size_t i = 0; i < o.map.size(); ++i) {
    if (o.map[i].valid()) return i;
  }
  return o.map.size();
}

TEST(OutputCheck, EmulationResultPasses) {
  const Output o = RealOutput();
  ASSERT_GT(o.stats.valid_points, 0u);
  EXPECT_EQ(CheckUpdateOutput(o.stats, o.map.data(), o.map.size()), "");
}

TEST(OutputCheck, EachRuleRejects) {
  const Output good = RealOutput();
  const size_t v = FirstValid(good);
  ASSERT_LT(v, good.map.size());
  auto check = [&](Output o) { return CheckUpdateOutput(o.stats, o.map.data(), o.map.size()); };

  Output o = good;
  o.stats.magic = 0;
  EXPECT_NE(check(o).find("stats magic 0x0"), std::string::npos);
  o = good;
  o.stats.points_in += 1;
  EXPECT_NE(check(o).find("points_in"), std::string::npos);
  o = good;
  o.stats.valid_points += 1;
  EXPECT_NE(check(o).find("valid_points"), std::string::npos);
  o = good;
  o.map[v].idepth = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(check(o).find("valid point " + std::to_string(v)), std::string::npos);
  o = good;
  o.map[v].idepth_var = 0.0f;
  EXPECT_NE(check(o).find("non-positive-variance"), std::string::npos);
  o = good;
  o.map[v].idepth_smoothed = std::numeric_limits<float>::infinity();
  EXPECT_NE(check(o), "");
  o = good;
  o.map[0].flags |= 0x80;
  EXPECT_NE(check(o).find("unknown flags"), std::string::npos);
  o = good;
  o.map[0].outcome = static_cast<uint8_t>(PointOutcome::kCount);
  EXPECT_NE(check(o).find("outcome"), std::string::npos);
  // NaN in an invalid point is not an error (its fields are unused).
  o = good;
  for (MapPoint& p : o.map) {
    if (!p.valid()) {
      p.idepth = std::numeric_limits<float>::quiet_NaN();
      break;
    }
  }
  EXPECT_EQ(check(o), "");
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
