// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The cycle simulation against hand computations (paper section 4.3) and
// its stall accounting.
#include <gtest/gtest.h>

#include <stdexcept>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "golden/plane_scene.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "hw/kernel/kernel_types.h"

namespace fdm {
namespace {

// Every `every`-th point of every row scanned with `steps` steps.
ScanWorkload Regular(int width, int height, int every, int steps) {
  ScanWorkload w;
  w.Reset(width, height);
  for (size_t i = 0; i < w.points(); ++i) {
    if ((i % width) % every == 0) {
      w.scanned[i] = 1;
      w.steps[i] = static_cast<uint16_t>(steps);
    }
  }
  return w;
}

TEST(CycleSimulation, PaperRowExampleTakes2400KernelIterations) {
  // Section 4.3: 25 % of a 640-point row scanned with 11 cycles each (four
  // initial samples + 7 steps), 75 % skipped in one cycle: the paper counts
  // 160*11 + 480 = 2240. The kernel's Loop_Generate and Loop_Scan spend one
  // more iteration per scanned point loading it: 160*12 + 480 = 2400.
  const ScanWorkload w = Regular(640, 1, 4, 11 - kInitialScanSamples);
  ASSERT_EQ(w.scanned_points(), 160u);
  const CycleSimResult r = SimulateUpdate(CycleSimConfig{}, w);
  // +1: the end-of-update token through the fast-rate units.
  EXPECT_EQ(r.unit("ScanPointGenerator").busy_cycles, 2400 + 1);
  EXPECT_EQ(r.unit("LoopProcessingUnit").busy_cycles, 2400 + 1);
  EXPECT_EQ(r.unit("CacheRequestHandler").busy_cycles, 160 * 11 + 1);
  // 2400 < 640*5 = 3200: the row is bound by the slow-rate units.
  EXPECT_EQ(r.unit("EpipolarLineUnit").busy_cycles, 640 * 5);
}

TEST(CycleSimulation, EveryUnitIteratesAsItsKernelLoop) {
  // Per unit: the loop's trip count times its II, from the kernel's loops
  // (hw/README.md "Expected II per loop").
  const int width = 64, height = 8, steps = 7;
  const ScanWorkload w = Regular(width, height, 4, steps);
  const int64_t n = width * height;
  const int64_t scanned = static_cast<int64_t>(w.scanned_points());
  const int64_t samples = scanned * (steps + kInitialScanSamples);
  const int64_t patch_lead = kPatchRadius * width + kPatchRadius;
  // Loop_Window: the padded (width + r) x (height + r) positions.
  const int64_t patch_window = (width + kPatchRadius) * (height + kPatchRadius);
  const int64_t filter_window = (width + kFilterRadius) * (height + kFilterRadius);
  const CycleSimConfig c;
  const CycleSimResult r = SimulateUpdate(c, w);
  // Loop_Stream: n + the patch lead iterations at II 3 (3 beats per point).
  EXPECT_EQ(r.unit("InputUnpack").busy_cycles, (n + patch_lead) * kUnpackII);
  EXPECT_EQ(r.unit("GradientCheck").busy_cycles, patch_window * c.slow_ii);
  EXPECT_EQ(r.unit("EpipolarLineUnit").busy_cycles, n * c.slow_ii);
  // Loop_Generate / Loop_Scan: one iteration per point, one per sample, the end.
  EXPECT_EQ(r.unit("ScanPointGenerator").busy_cycles, n + samples + 1);
  EXPECT_EQ(r.unit("LoopProcessingUnit").busy_cycles, n + samples + 1);
  // Loop_Requests / the subpixel loop: one iteration per sample and the end.
  EXPECT_EQ(r.unit("CacheRequestHandler").busy_cycles, samples + 1);
  EXPECT_EQ(r.unit("SubpixelIntensity").busy_cycles, samples + 1);
  EXPECT_EQ(r.unit("NewDepthUnit").busy_cycles, n * c.slow_ii);
  EXPECT_EQ(r.unit("DepthIntegration").busy_cycles, n * c.slow_ii);
  EXPECT_EQ(r.unit("FillHolesFilter").busy_cycles, filter_window * c.slow_ii);
  EXPECT_EQ(r.unit("RegularizeFilter").busy_cycles, filter_window * c.slow_ii);
  EXPECT_EQ(r.unit("PackOutput").busy_cycles, n * kPackII);
  // Loop_FrameCache: one 8-pixel word per 2 cycles (4 bytes per cycle).
  EXPECT_EQ(kFrameCacheLoadBytesPerCycle, 4);
  EXPECT_EQ(r.cache_load_cycles, c.memory_latency + n / kFrameCacheLoadBytesPerCycle);
}

TEST(CycleSimulation, PaperDesignPointIsSlowPathBoundNear16Ms) {
  // 640x480, the paper's average load: every row as in section 4.3.
  const ScanWorkload w = Regular(640, 480, 4, 7);
  const CycleSimResult r = SimulateUpdateExplained(CycleSimConfig{}, w);
  // Only the tail: the last scans and the last map writes finish a few
  // cycles after the slow-rate units.
  EXPECT_LT(r.scan_bound_cycles, 100);
  EXPECT_EQ(r.fifo_full_cycles, 0);
  EXPECT_LT(r.memory_bound_cycles, 10);
  EXPECT_EQ(r.slow_path_cycles, 640 * 480 * 5);
  // Frame cache: 307200 bytes at 4 bytes per cycle (Loop_FrameCache) + latency.
  EXPECT_EQ(r.cache_load_cycles, 76800 + 40);
  // Fill: the windows' padding iterations at N each plus latencies
  // (Loop_Window over (w + r) x (h + r): the keyframe patch's radius, the
  // filters' 2). The gradient check's padding is on the critical path; the
  // filters' padded rows run behind it, only their extra rows and columns
  // at the end add.
  const int64_t patch_padding = (640 + kPatchRadius) * (480 + kPatchRadius) - 640 * 480;
  const int64_t filter_padding = (640 + kFilterRadius) * (480 + kFilterRadius) - 640 * 480;
  EXPECT_GE(r.fill_cycles, patch_padding * 5);
  EXPECT_LE(r.fill_cycles, (patch_padding + 2 * filter_padding) * 5 + 2000);
  EXPECT_EQ(r.total_cycles, r.ideal_cycles() + r.scan_bound_cycles + r.memory_bound_cycles);
  // The paper measures ~16.2 ms on the board; the model follows the
  // kernel's loops (the padded windows, the 4-byte-per-cycle cache load) and
  // has no driver or DDR refresh overhead (see hw/README.md "Cycle
  // simulation"): within half the paper's own 1 ms band.
  EXPECT_NEAR(r.total_ms, 16.2, 0.5);
}

TEST(CycleSimulation, SkipOnlyRowCostsPaddedWidthTimesN) {
  // One more row costs one more row of the slowest loop: the gradient
  // check's Loop_Window, width + the patch radius iterations at N.
  for (int n : {3, 5, 8}) {
    CycleSimConfig c;
    c.slow_ii = n;
    const ScanWorkload a = Regular(200, 30, 1 << 30, 0);
    const ScanWorkload b = Regular(200, 31, 1 << 30, 0);
    const CycleSimResult ra = SimulateUpdate(c, a), rb = SimulateUpdate(c, b);
    EXPECT_EQ((rb.total_cycles - rb.cache_load_cycles) - (ra.total_cycles - ra.cache_load_cycles),
              (200 + kPatchRadius) * n)
        << "N " << n;
  }
}

TEST(CycleSimulation, HeavyRowsAreScanBound) {
  // N = 3: a 640-point row has (640 + 3) * 3 = 1929 slow cycles (the
  // gradient check's padded row) but needs 2400 fast ones.
  CycleSimConfig c;
  c.slow_ii = 3;
  c.port_bytes_per_s = 10e9;  // keep the map ports out of it (24 B per 3 cycles > 8 B/cycle)
  const CycleSimResult r = SimulateUpdateExplained(c, Regular(640, 100, 4, 7));
  EXPECT_GT(r.scan_bound_cycles, 99 * (2400 - 1929));
  EXPECT_LT(r.scan_bound_cycles, 100 * (2400 - 1929) + 4000);
  EXPECT_LT(r.memory_bound_cycles, 10);
  EXPECT_EQ(r.total_cycles, r.ideal_cycles() + r.scan_bound_cycles + r.fifo_full_cycles +
                                r.memory_bound_cycles);
}

TEST(CycleSimulation, SmallFifosStallOnBursts) {
  // Each row starts with a burst: 120 points with 16 cycles of scan each
  // (1920 cycles for 600 cycles of slow work), then skips; the row's fast
  // work 120*17 + 520 = 2560 < 3200 slow cycles, so deep FIFOs absorb it.
  ScanWorkload w;
  w.Reset(640, 60);
  for (size_t i = 0; i < w.points(); ++i) {
    if (i % 640 < 120) {
      w.scanned[i] = 1;
      w.steps[i] = 12;
    }
  }
  CycleSimConfig deep;
  const CycleSimResult rd = SimulateUpdateExplained(deep, w);
  EXPECT_EQ(rd.fifo_full_cycles, 0);
  CycleSimConfig shallow;
  shallow.decoupling_depth = 8;
  const CycleSimResult rs = SimulateUpdateExplained(shallow, w);
  EXPECT_GT(rs.fifo_full_cycles, 59 * 1000);
  EXPECT_GT(rs.unit("EpipolarLineUnit").stall_output_cycles, 0);
  EXPECT_EQ(rs.total_cycles, rs.ideal_cycles() + rs.scan_bound_cycles + rs.fifo_full_cycles +
                                 rs.memory_bound_cycles);
  // The burst delay of the first row is paid once, not per row.
  EXPECT_LT(rd.scan_bound_cycles, 3 * 1920);
}

TEST(CycleSimulation, TwoScanPipelinesHalveAScanBoundUpdate) {
  // Every point scanned with 12 cycles (4 initial samples + 8 steps) at
  // N = 5: one pipeline needs 12 cycles per point, scan bound; two take
  // alternate points, 6 cycles per point each, and only just bind.
  CycleSimConfig c;
  c.port_bytes_per_s = 10e9;  // keep the map ports out of it
  const ScanWorkload w = Regular(160, 40, 1, 8);
  const CycleSimResult one = SimulateUpdateExplained(c, w);
  c.scan_pipelines = 2;
  const CycleSimResult two = SimulateUpdateExplained(c, w);
  const int64_t points = 160 * 40;
  EXPECT_GT(one.total_cycles, points * 12);
  EXPECT_LT(one.total_cycles, points * 12 + 20000);  // + cache load, window leads, latencies
  EXPECT_GT(two.total_cycles, points * 6);
  EXPECT_LT(two.total_cycles, points * 6 + 20000);
  EXPECT_GT(one.scan_bound_cycles, points * (12 - 5));
  EXPECT_LT(two.scan_bound_cycles, points * (6 - 5) + 3000);
  // Each pipeline took half of the points and of the samples (+ its end token).
  EXPECT_EQ(two.unit("CacheRequestHandler").busy_cycles, points / 2 * 12 + 1);
  EXPECT_EQ(two.unit("CacheRequestHandler (pipeline 2)").busy_cycles, points / 2 * 12 + 1);
  EXPECT_EQ(two.unit("LoopProcessingUnit").firings + two.unit("LoopProcessingUnit (pipeline 2)").firings,
            one.unit("LoopProcessingUnit").firings + 1);
  EXPECT_EQ(two.total_cycles, two.ideal_cycles() + two.scan_bound_cycles +
                                  two.fifo_full_cycles + two.memory_bound_cycles);
}

TEST(CycleSimulation, TwoScanPipelinesDoNotSlowASlowPathBoundUpdate) {
  // The paper's row load is bound by the slow units: a second pipeline
  // changes nothing but the tail (the round-robin merge keeps raster order).
  const ScanWorkload w = Regular(640, 48, 4, 7);
  CycleSimConfig c;
  const int64_t one = SimulateUpdate(c, w).total_cycles;
  c.scan_pipelines = 2;
  const int64_t two = SimulateUpdate(c, w).total_cycles;
  EXPECT_LE(two, one);
  EXPECT_GT(two, one - 100);
  // Shallow boundary FIFOs with two pipelines: no deadlock.
  c.decoupling_depth = 2;
  EXPECT_NO_THROW(SimulateUpdate(c, w));
  c.scan_pipelines = 3;  // the frame cache has two ports
  EXPECT_THROW(SimulateUpdate(c, w), std::invalid_argument);
  c.scan_pipelines = 0;
  EXPECT_THROW(SimulateUpdate(c, w), std::invalid_argument);
}

TEST(CycleSimulation, SlowMemoryBindsTheUpdate) {
  CycleSimConfig c;
  c.port_bytes_per_s = 0.2e9;  // 2 bytes per cycle: a map point every 12 cycles
  const CycleSimResult r = SimulateUpdateExplained(c, Regular(100, 40, 1 << 30, 0));
  EXPECT_GT(r.memory_bound_cycles, 4000 * 6);
  EXPECT_GT(r.unit("InputUnpack").stall_memory_cycles, 0);
}

TEST(CycleSimulation, ClockScalesTimeAndMemoryPerCycle) {
  CycleSimConfig c;
  c.clock_mhz = 125;
  const CycleSimResult r = SimulateUpdate(c, Regular(640, 480, 4, 7));
  // 0.8 GB/s at 125 MHz is 6.4 bytes per cycle, more than the cache load's
  // 4 (Loop_FrameCache): the load stays at 4 bytes per cycle.
  EXPECT_EQ(r.cache_load_cycles, 76800 + 40);
  EXPECT_DOUBLE_EQ(r.total_ms, r.total_cycles / 125e6 * 1e3);
}

TEST(CycleSimulation, DeterministicAndRejectsBadInput) {
  const ScanWorkload w = Regular(64, 20, 3, 9);
  EXPECT_EQ(SimulateUpdate(CycleSimConfig{}, w).total_cycles,
            SimulateUpdate(CycleSimConfig{}, w).total_cycles);
  CycleSimConfig c;
  c.slow_ii = 0;
  EXPECT_THROW(SimulateUpdate(c, w), std::invalid_argument);
  ScanWorkload bad = w;
  bad.steps.pop_back();
  EXPECT_THROW(SimulateUpdate(CycleSimConfig{}, bad), std::invalid_argument);
}

TEST(CycleSimulation, WindowLeadLargerThanItsFifosDeadlocks) {
  // The keyframe pixels lead the points by 4 rows: if InputUnpack wrote all
  // pixels of a row before its points, a 64-deep pixel FIFO would fill; the
  // kernel interleaves them (one pixel and one point per iteration), so the
  // network runs. A burst buffer of one point still works (slowly).
  CycleSimConfig c;
  c.burst_buffer_points = 1;
  EXPECT_NO_THROW(SimulateUpdate(c, Regular(64, 20, 3, 9)));
}

TEST(ScanWorkload, ApproximationFromTheMapKeepsScansAndTotalSteps) {
  std::vector<MapPoint> map(12, EmptyMapPoint());
  map[1].flags = kPointFlagScanned;
  map[5].flags = kPointFlagScanned | kPointFlagValid;
  map[7].flags = kPointFlagScanned;
  UpdateStats s{};
  s.points_scanned = 3;
  s.scan_steps = 20;
  const ScanWorkload w = ApproximateWorkloadFromMap(4, 3, map.data(), s);
  EXPECT_EQ(w.scanned_points(), 3u);
  EXPECT_EQ(w.total_steps(), 20u);
  EXPECT_EQ(w.steps[1], 7);
  EXPECT_EQ(w.steps[5], 7);
  EXPECT_EQ(w.steps[7], 6);
  s.scan_steps = 5;
  std::vector<MapPoint> none(12, EmptyMapPoint());
  EXPECT_THROW(ApproximateWorkloadFromMap(4, 3, none.data(), s), std::invalid_argument);
}

struct PlaneUpdate {
  ParamBlock params;
  std::vector<uint8_t> keyframe, frame;
  std::vector<MapPoint> map;
  MapUpdateRequest Request() const {
    MapUpdateRequest r;
    r.params = &params;
    r.map_in = map.data();
    r.keyframe_image = keyframe.data();
    r.frame_image = frame.data();
    return r;
  }
};

TEST(CycleSimulation, EveryEmulationModeReportsTheSameModelledTime) {
  PlaneUpdate s;
  const scene::Camera cam{96, 64, 0.8f * 96, 0.8f * 96, 0.5f * 95, 0.5f * 63};
  float rot[9];
  scene::Identity(rot);
  const float t[3] = {0.05f, 0.01f, 0.0f};
  s.params = scene::Params(cam, rot, t);
  s.keyframe = scene::KeyframeImage(cam, 3);
  s.frame = scene::FrameImage(cam, rot, t, 2.0f, 3);
  s.map = scene::EmptyMap(cam);
  std::vector<MapPoint> out(s.map.size());
  // Two chained updates: the second starts from valid hypotheses (prior +- 2 sigma scans).
  std::vector<double> figures;
  for (int k = 0; k < 2; ++k) {
    figures.clear();
    std::vector<MapPoint> next;
    for (EmulationMode mode :
         {EmulationMode::kDataflow, EmulationMode::kConcurrent, EmulationMode::kParallel}) {
      for (int threads : {1, 3}) {
        EmulationBackend backend(mode, threads);
        const MapUpdateResult r = backend.Update(s.Request(), out.data());
        figures.push_back(r.modelled_hw_ms);
        if (next.empty()) next = out;
      }
    }
    for (double f : figures) EXPECT_EQ(f, figures.front()) << "update " << k;
    const ScanWorkload w = RecordScanWorkload(s.Request(), 2);
    EXPECT_GT(w.scanned_points(), 0u);
    EXPECT_EQ(ModelledHardwareMs(w), figures.front());
    s.map = next;
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
