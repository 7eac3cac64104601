// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// SimulateUpdate against the reference simulation
// (cycle_simulation_reference.h): identical results, field by field, on the
// workloads recorded over rendered sequences at 320x240 and 640x480 (the
// first update, with its full-range scans, included) and on random
// synthetic workloads with bursts of long scans that fill the FIFOs, on
// rows of long scans followed by short ones, over
// several N, FIFO depths, pipelines, ports and clocks.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/cycle_simulation_reference.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "lib/renderer.h"

namespace fdm {
namespace {

void ExpectIdentical(const CycleSimResult& fast, const CycleSimResult& ref,
                     const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(fast.total_cycles, ref.total_cycles);
  EXPECT_EQ(fast.cache_load_cycles, ref.cache_load_cycles);
  EXPECT_EQ(fast.total_ms, ref.total_ms);  // exact: the same cycles, the same division
  EXPECT_EQ(fast.explained, ref.explained);
  ASSERT_EQ(fast.units.size(), ref.units.size());
  for (size_t i = 0; i < ref.units.size(); ++i) {
    const UnitActivity& a = fast.units[i];
    const UnitActivity& b = ref.units[i];
    SCOPED_TRACE(b.name);
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.firings, b.firings);
    EXPECT_EQ(a.busy_cycles, b.busy_cycles);
    EXPECT_EQ(a.stall_input_cycles, b.stall_input_cycles);
    EXPECT_EQ(a.stall_output_cycles, b.stall_output_cycles);
    EXPECT_EQ(a.stall_memory_cycles, b.stall_memory_cycles);
  }
}

// The configurations compared: the design point and one change each that
// moves the network into another regime (faster or slower slow units,
// shallow or unbounded FIFOs, two pipelines, slow or unlimited memory,
// another clock, the explained run's counterfactuals).
std::vector<std::pair<std::string, CycleSimConfig>> Configs(bool all) {
  std::vector<std::pair<std::string, CycleSimConfig>> out;
  out.emplace_back("design point", CycleSimConfig{});
  CycleSimConfig c;
  c.slow_ii = 2;
  out.emplace_back("N = 2", c);
  c = CycleSimConfig{};
  c.decoupling_depth = 8;
  out.emplace_back("boundary FIFOs of 8", c);
  c = CycleSimConfig{};
  c.scan_pipelines = 2;
  out.emplace_back("two scan pipelines", c);
  if (!all) return out;
  c = CycleSimConfig{};
  c.slow_ii = 9;
  out.emplace_back("N = 9", c);
  c = CycleSimConfig{};
  c.decoupling_depth = 2;
  c.scan_pipelines = 2;
  out.emplace_back("two pipelines, boundary FIFOs of 2", c);
  c = CycleSimConfig{};
  c.clock_mhz = 150;
  c.memory_latency = 100;
  out.emplace_back("150 MHz, latency 100", c);
  c = CycleSimConfig{};
  c.port_bytes_per_s = 0.2e9;
  c.burst_buffer_points = 1;
  out.emplace_back("slow ports, burst buffer of 1", c);
  c = CycleSimConfig{};
  c.unbounded_fifos = true;
  out.emplace_back("unbounded FIFOs", c);
  c.unlimited_memory = true;
  out.emplace_back("unlimited memory", c);
  c.scans_take_one_cycle = true;
  out.emplace_back("one-cycle scans", c);
  return out;
}

void CompareOn(const ScanWorkload& w, const std::string& name, bool all_configs) {
  for (const auto& [label, c] : Configs(all_configs)) {
    ExpectIdentical(SimulateUpdate(c, w), SimulateUpdateReference(c, w), name + ", " + label);
  }
}

// The workloads the emulation backend records over a rendered sequence.
std::vector<std::shared_ptr<const ScanWorkload>> RecordedWorkloads(const std::string& scene,
                                                                   int width, int height,
                                                                   int frames) {
  const double fps = 30;
  const render::SceneSetup setup = render::BuildScene(scene, 1, frames / fps);
  const PinholeCamera camera = render::DefaultCamera(width, height);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, camera, ro);
  auto backend = std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
  backend->set_defer_hardware_model(true);
  DepthMapper mapper(camera, MappingOptions(), backend);
  std::vector<std::shared_ptr<const ScanWorkload>> out;
  for (int i = 0; i < frames; ++i) {
    const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, i / fps);
    Frame f;
    f.timestamp = i / fps;
    f.image = rf.image;
    f.camera_to_world = rf.camera_to_world;
    const FrameResult r = mapper.ProcessFrame(f);
    if (r.mapped && r.update.workload) out.push_back(r.update.workload);
  }
  return out;
}

TEST(CycleSimulationEquivalence, RecordedRoom320x240) {
  const auto workloads = RecordedWorkloads("room", 320, 240, 12);
  ASSERT_GE(workloads.size(), 6u);
  for (size_t i = 0; i < workloads.size(); ++i) {
    // Every configuration on the first update (full-range scans) and on
    // one later one; the design point's neighbours on the rest.
    CompareOn(*workloads[i], "room 320x240 update " + std::to_string(i), i == 0 || i == 5);
  }
}

TEST(CycleSimulationEquivalence, RecordedRoomAndDesk640x480) {
  for (const char* scene : {"room", "desk"}) {
    const auto workloads = RecordedWorkloads(scene, 640, 480, 4);
    ASSERT_GE(workloads.size(), 2u);
    uint64_t first_steps = workloads[0]->total_steps();
    std::printf("%s 640x480: %zu updates, first with %llu scanned points and %llu steps\n", scene,
                workloads.size(), static_cast<unsigned long long>(workloads[0]->scanned_points()),
                static_cast<unsigned long long>(first_steps));
    for (size_t i = 0; i < workloads.size(); ++i) {
      CompareOn(*workloads[i], std::string(scene) + " 640x480 update " + std::to_string(i),
                i == 0);
    }
  }
}

// Random rows: most points unscanned or short scans, with bursts of long
// scans (up to `max_steps`) that fill the boundary and sample FIFOs.
ScanWorkload RandomBursts(std::mt19937* rng, int width, int height, int max_steps) {
  ScanWorkload w;
  w.Reset(width, height);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<int> short_steps(0, 12);
  std::uniform_int_distribution<int> long_steps(max_steps / 2, max_steps);
  const double density = u(*rng);
  bool burst = false;
  for (size_t i = 0; i < w.points(); ++i) {
    if (u(*rng) < 0.02) burst = !burst;
    if (burst || u(*rng) < density * 0.3) {
      w.scanned[i] = 1;
      w.steps[i] = static_cast<uint16_t>(burst ? long_steps(*rng) : short_steps(*rng));
    }
  }
  return w;
}

TEST(CycleSimulationEquivalence, RandomWorkloadsWithBursts) {
  std::mt19937 rng(20260);
  std::uniform_int_distribution<int> side(1, 90);
  for (int trial = 0; trial < 40; ++trial) {
    const int width = side(rng) + 4, height = side(rng) / 3 + 1;
    const int max_steps = trial % 4 == 0 ? 3000 : 200;
    const ScanWorkload w = RandomBursts(&rng, width, height, max_steps);
    CompareOn(w, "random " + std::to_string(trial) + " (" + std::to_string(width) + "x" +
                     std::to_string(height) + ")",
              true);
  }
}

// Rows of long scans followed by rows of short ones (and the reverse):
// the boundary, scan-point and sample FIFOs fill during the long stretch,
// the slow units wait on them during the short one, and the fast units
// alternate between runs that start back to back and runs cut by a full
// or empty FIFO.
TEST(CycleSimulationEquivalence, LongScansThenShortOnes) {
  for (const int long_steps : {40, 300, 2500}) {
    for (const bool long_first : {true, false}) {
      ScanWorkload w;
      w.Reset(160, 12);
      for (int y = 0; y < w.height; ++y) {
        const bool long_row = (y % 4 < 2) == long_first;
        for (int x = 0; x < w.width; ++x) {
          const size_t i = static_cast<size_t>(y) * w.width + x;
          if (long_row ? x % 3 != 2 : x % 5 == 0) {
            w.scanned[i] = 1;
            w.steps[i] = static_cast<uint16_t>(long_row ? long_steps - x % 7 : x % 9);
          }
        }
      }
      CompareOn(w, "long scans of " + std::to_string(long_steps) +
                       (long_first ? ", long rows first" : ", short rows first"),
                true);
    }
  }
}

TEST(CycleSimulationEquivalence, EdgeWorkloads) {
  // One point, one row, one column; nothing scanned; everything scanned;
  // fewer points than pipelines.
  for (const auto& [wd, ht] : std::vector<std::pair<int, int>>{{1, 1}, {7, 1}, {1, 9}, {40, 30}}) {
    ScanWorkload none;
    none.Reset(wd, ht);
    CompareOn(none, "unscanned " + std::to_string(wd) + "x" + std::to_string(ht), true);
    ScanWorkload all = none;
    for (size_t i = 0; i < all.points(); ++i) {
      all.scanned[i] = 1;
      all.steps[i] = static_cast<uint16_t>(i % 5 == 0 ? 0 : 40 + i % 7);
    }
    CompareOn(all, "all scanned " + std::to_string(wd) + "x" + std::to_string(ht), true);
  }
}

TEST(CycleSimulationEquivalence, ExplainedBreakdownIdentical) {
  std::mt19937 rng(7);
  const ScanWorkload w = RandomBursts(&rng, 120, 20, 400);
  const CycleSimResult fast = SimulateUpdateExplained(CycleSimConfig{}, w);
  CycleSimConfig c;
  const CycleSimResult ref = SimulateUpdateReference(c, w);
  ExpectIdentical(SimulateUpdate(c, w), ref, "explained base run");
  c.unbounded_fifos = true;
  const int64_t t_unbounded = SimulateUpdateReference(c, w).total_cycles;
  EXPECT_EQ(fast.fifo_full_cycles, ref.total_cycles - t_unbounded);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
