// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The cycle model against hand computations (paper section 4.3).
#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "fpga_depth_mapper/cycle_model.h"

namespace fdm {
namespace {

TEST(CycleModel, RowIsTheMaxOfSlowAndFastRateWork) {
  CycleModelConfig c;
  c.init_cycles_per_scan = 0;
  c.pipeline_fill_rows = 0;
  // Row 0: the paper's example, 160 of 640 points scanned with 11 steps and
  // 480 skipped in one cycle: 2240 fast cycles < 640*5 = 3200 slow cycles.
  // Row 1: 400 scanned: 4400 + 240 = 4640 > 3200.
  const CycleEstimate e = ModelUpdate(c, 640, 2, {160, 400}, 11.0);
  EXPECT_DOUBLE_EQ(e.compute_cycles, 3200.0 + 4640.0);
  EXPECT_DOUBLE_EQ(e.compute_ms, 7840.0 / 100e6 * 1e3);
  // Memory at 1 GB/s: cache 1280 B, map read 1280*25 B, write 1280*24 B.
  EXPECT_DOUBLE_EQ(e.cache_load_ms, 1280.0 / 1e9 * 1e3);
  EXPECT_DOUBLE_EQ(e.map_read_ms, 32000.0 / 1e9 * 1e3);
  EXPECT_DOUBLE_EQ(e.map_write_ms, 30720.0 / 1e9 * 1e3);
  EXPECT_DOUBLE_EQ(e.total_ms, e.cache_load_ms + e.compute_ms);
}

TEST(CycleModel, InitialSamplesFillRowsAndMemoryBoundCase) {
  CycleModelConfig c;  // init 4 cycles per scan, 8 fill rows
  const CycleEstimate e = ModelUpdate(c, 100, 1, {50}, 10.0);
  // fast = 50*(10+4) + 50 = 750 > 500; + 8 rows * 500
  EXPECT_DOUBLE_EQ(e.compute_cycles, 750.0 + 4000.0);
  // A slow write port makes the update memory bound.
  c.write_bytes_per_s = 1e6;
  const CycleEstimate m = ModelUpdate(c, 100, 1, {50}, 10.0);
  EXPECT_DOUBLE_EQ(m.map_write_ms, 2400.0 / 1e6 * 1e3);
  EXPECT_DOUBLE_EQ(m.total_ms, m.cache_load_ms + m.map_write_ms);
  // Clock scales compute.
  c = CycleModelConfig{};
  c.clock_mhz = 125.0;
  EXPECT_DOUBLE_EQ(ModelUpdate(c, 100, 1, {50}, 10.0).compute_ms, 4750.0 / 125e6 * 1e3);
}

TEST(CycleModel, PaperDesignPointIsAbout16Ms) {
  // 640x480, 25 % of each row scanned with 11 steps: every row takes the
  // slow-rate 3200 cycles -> 480*3200 + 8*3200 cycles at 100 MHz, plus the
  // frame cache load: 15.6 + 0.3 ms (the paper measures ~16.2 ms).
  const CycleEstimate e =
      ModelUpdate(CycleModelConfig{}, 640, 480, std::vector<uint32_t>(480, 160), 11.0);
  EXPECT_DOUBLE_EQ(e.compute_cycles, 488.0 * 3200.0);
  EXPECT_NEAR(e.total_ms, 15.616 + 0.3072, 1e-9);
}

TEST(CycleModel, FromAnOutputMap) {
  ParamBlock p = DefaultParamBlock();
  p.width = 4;
  p.height = 2;
  std::vector<MapPoint> map(8, EmptyMapPoint());
  map[1].flags = kPointFlagScanned;
  map[2].flags = kPointFlagScanned;
  map[5].flags = kPointFlagScanned | kPointFlagValid;
  UpdateStats s{};
  s.points_scanned = 3;
  s.scan_steps = 30;  // mean 10
  CycleModelConfig c;
  c.pipeline_fill_rows = 0;
  // row 0: 2*(10+4) + 2 = 30 > 20; row 1: 14 + 3 = 17 < 20
  EXPECT_DOUBLE_EQ(ModelUpdate(c, p, map.data(), s).compute_cycles, 30.0 + 20.0);
}

TEST(CycleModel, RejectsBadInput) {
  CycleModelConfig c;
  c.clock_mhz = 0.0;
  EXPECT_THROW(ModelUpdate(c, 10, 1, {0}, 1.0), std::invalid_argument);
  EXPECT_THROW(ModelUpdate(CycleModelConfig{}, 10, 2, {0}, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
