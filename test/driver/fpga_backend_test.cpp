// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// FpgaBackend on the device model: byte-identical to the emulation over
// chained updates (every ISR / wait / coherency variant); every injected
// fault falls back with the keyframe unchanged, the result byte-identical to
// the emulation and the event counted; staying on the emulation after
// repeated failures; cross-check; concurrency; capacity and alignment errors.
#include <gtest/gtest.h>

#include <cstring>
#include <thread>
#include <tuple>

#include "driver_test_util.h"
#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "src/driver/device_model.h"
#include "src/driver/dma_layout.h"
#include "src/driver/driver_error.h"
#include "src/driver/fpga_backend.h"

namespace fdm {
namespace {

using testing_util::RandomInputs;
using testing_util::SameBytes;
using testing_util::UpdateInputs;

constexpr int kW = 48;
constexpr int kH = 32;

std::vector<MapPoint> Emulate(const UpdateInputs& in, UpdateStats* stats = nullptr) {
  EmulationBackend emu(EmulationMode::kDataflow);
  std::vector<MapPoint> out(in.pixels());
  const MapUpdateResult r = emu.Update(in.Request(), out.data());
  if (stats) *stats = r.stats;
  return out;
}

struct Rig {
  explicit Rig(DeviceModelOptions mo = DeviceModelOptions(),
               FpgaBackendOptions fo = FpgaBackendOptions()) {
    if (mo.dma_bytes == 0) mo.dma_bytes = ComputeDmaLayout(kW, kH).total;
    if (mo.slow_ms == DeviceModelOptions().slow_ms) mo.slow_ms = 120;
    model = std::make_shared<DeviceModel>(mo);
    fo.name = "device-model";
    if (fo.timeout_ms == FpgaBackendOptions().timeout_ms) fo.timeout_ms = 2000;
    backend.reset(new FpgaBackend(model, model->dma(), fo));
  }
  std::shared_ptr<DeviceModel> model;
  std::unique_ptr<FpgaBackend> backend;
};

// ---------------------------------------------------------------------------
// Byte-identical to the emulation, in every protocol variant.

using Variant = std::tuple<IsrClearMode, WaitMode, bool /*coherent*/>;

class BackendVariants : public ::testing::TestWithParam<Variant> {};

TEST_P(BackendVariants, ChainedUpdatesAreByteIdenticalToTheEmulation) {
  DeviceModelOptions mo;
  mo.isr_mode = std::get<0>(GetParam());
  mo.dma_coherent = std::get<2>(GetParam());
  FpgaBackendOptions fo;
  fo.wait_mode = std::get<1>(GetParam());
  Rig rig(mo, fo);
  UpdateInputs in = RandomInputs(kW, kH, 5);
  std::vector<MapPoint> hw(in.pixels());
  for (int k = 0; k < 4; ++k) {
    UpdateStats ref_stats;
    const std::vector<MapPoint> ref = Emulate(in, &ref_stats);
    const std::vector<MapPoint> keyframe_before = in.map;
    std::vector<MapPoint> emu_out(in.pixels());
    const MapUpdateResult er =
        EmulationBackend(EmulationMode::kDataflow).Update(in.Request(), emu_out.data());
    const MapUpdateResult r = rig.backend->Update(in.Request(), hw.data());
    ASSERT_FALSE(r.fell_back) << r.note;
    // The FPGA backend simulates the workload its output map shows.
    EXPECT_EQ(r.modelled_hw_ms, ModelledHardwareMsFromMap(*in.Request().params, emu_out.data(),
                                                          er.stats));
    EXPECT_NEAR(r.modelled_hw_ms, er.modelled_hw_ms, 0.05 * er.modelled_hw_ms);
    EXPECT_GT(r.modelled_hw_ms, 0.0);
    EXPECT_EQ(r.backend, "device-model");
    EXPECT_TRUE(SameBytes(hw, ref)) << "update " << k;
    EXPECT_EQ(std::memcmp(&r.stats, &ref_stats, sizeof(UpdateStats)), 0) << "update " << k;
    EXPECT_TRUE(SameBytes(in.map, keyframe_before));
    // Next update: the result is the keyframe, a new frame arrives.
    UpdateInputs next = RandomInputs(kW, kH, 100 + k);
    in.map = hw;
    in.frame = next.frame;
    in.params.t[0] = next.params.t[0];
    in.params.num_frames_tracked_on_keyframe = float(k + 1);
  }
  const FpgaCounters c = rig.backend->counters();
  EXPECT_EQ(c.hardware_ok, 4u);
  EXPECT_EQ(c.fallbacks, 0u);
  EXPECT_EQ(c.input_reuses, 3u);  // the written buffer became the next input
  // The identification update at open, then the four.
  EXPECT_EQ(rig.model->counters().runs_completed, 5u);
  if (std::get<1>(GetParam()) == WaitMode::kInterrupt) {
    EXPECT_EQ(c.control.interrupts, 5u);
    EXPECT_EQ(c.control.missed_interrupts, 0u);
  } else {
    EXPECT_EQ(rig.model->counters().interrupts, 0u);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Protocol, BackendVariants,
    ::testing::Values(Variant{IsrClearMode::kToggleOnWrite, WaitMode::kInterrupt, false},
                      Variant{IsrClearMode::kClearOnRead, WaitMode::kInterrupt, false},
                      Variant{IsrClearMode::kToggleOnWrite, WaitMode::kPolling, false},
                      Variant{IsrClearMode::kToggleOnWrite, WaitMode::kInterrupt, true}));

TEST(FpgaBackend, ParallelEngineModelMatchesTooAndSizesMayChange) {
  DeviceModelOptions mo;
  mo.engine = std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
  mo.dma_bytes = ComputeDmaLayout(64, 40).total;
  Rig rig(mo);
  for (const auto& wh : {std::make_pair(kW, kH), std::make_pair(64, 40), std::make_pair(20, 16)}) {
    const UpdateInputs in = RandomInputs(wh.first, wh.second, 77);
    std::vector<MapPoint> hw(in.pixels());
    const MapUpdateResult r = rig.backend->Update(in.Request(), hw.data());
    ASSERT_FALSE(r.fell_back) << r.note;
    EXPECT_TRUE(SameBytes(hw, Emulate(in))) << wh.first << "x" << wh.second;
  }
}

// ---------------------------------------------------------------------------
// Faults: keyframe unchanged, result == emulation, event counted, recovery.

struct FaultCase {
  ModelFault fault;
  const char* note_part;
  uint64_t FpgaCounters::*counter;
};

class BackendFaults : public ::testing::TestWithParam<FaultCase> {};

TEST_P(BackendFaults, FallsBackKeepsKeyframeAndRecovers) {
  // Generous enough for a loaded CI machine to finish the good update in
  // time; the slow fault takes longer than that.
  FpgaBackendOptions fo;
  fo.timeout_ms = 400;
  DeviceModelOptions mo;
  mo.slow_ms = 5000;
  Rig rig(mo, fo);
  const UpdateInputs in = RandomInputs(kW, kH, 21);
  const std::vector<MapPoint> keyframe_before = in.map;
  const std::vector<MapPoint> ref = Emulate(in);
  std::vector<MapPoint> out(in.pixels(), EmptyMapPoint());

  rig.model->InjectFault(GetParam().fault);
  const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_NE(r.note.find(GetParam().note_part), std::string::npos) << r.note;
  EXPECT_NE(r.note.find("update redone on the emulation"), std::string::npos) << r.note;
  EXPECT_NE(r.backend, "device-model");
  EXPECT_TRUE(SameBytes(in.map, keyframe_before));
  EXPECT_TRUE(SameBytes(out, ref));
  FpgaCounters c = rig.backend->counters();
  EXPECT_EQ(c.*(GetParam().counter), 1u);
  EXPECT_EQ(c.fallbacks, 1u);
  EXPECT_EQ(c.consecutive_failures, 1u);
  EXPECT_EQ(c.control.resets, 2u);  // at construction and after the failure
  EXPECT_FALSE(c.hardware_disabled);
  EXPECT_EQ(c.last_failure.find(GetParam().note_part), 0u) << c.last_failure;

  // The next update runs on the hardware again and is right.
  std::vector<MapPoint> out2(in.pixels());
  const MapUpdateResult r2 = rig.backend->Update(in.Request(), out2.data());
  EXPECT_FALSE(r2.fell_back) << r2.note;
  EXPECT_TRUE(SameBytes(out2, ref));
  c = rig.backend->counters();
  EXPECT_EQ(c.consecutive_failures, 0u);
  EXPECT_EQ(c.hardware_ok, 1u);
}

INSTANTIATE_TEST_SUITE_P(
    Faults, BackendFaults,
    ::testing::Values(FaultCase{ModelFault::kNeverFinish, "timeout: no ap_done within 400 ms",
                                &FpgaCounters::timeouts},
                      FaultCase{ModelFault::kSlow, "timeout", &FpgaCounters::timeouts},
                      FaultCase{ModelFault::kNoWrite, "output failed the sanity check: stats magic",
                                &FpgaCounters::sanity_failures},
                      FaultCase{ModelFault::kGarbage, "output failed the sanity check",
                                &FpgaCounters::sanity_failures},
                      FaultCase{ModelFault::kWrongStatus,
                                "bad status: interrupt while the core is not done",
                                &FpgaCounters::bad_status}),
    [](const ::testing::TestParamInfo<FaultCase>& i) {
      std::string n = ToString(i.param.fault);
      for (char& ch : n)
        if (ch == '-') ch = '_';
      return n;
    });

TEST(FpgaBackend, SlowWithinTheTimeoutIsNotAFailure) {
  Rig rig;  // slow_ms 120, timeout 2000
  const UpdateInputs in = RandomInputs(kW, kH, 3);
  std::vector<MapPoint> out(in.pixels());
  rig.model->InjectFault(ModelFault::kSlow);
  const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_FALSE(r.fell_back) << r.note;
  EXPECT_GE(r.wall_ms, 100.0);
  EXPECT_TRUE(SameBytes(out, Emulate(in)));
}

TEST(FpgaBackend, LostAndExtraInterruptsAreCountedNotFatal) {
  Rig rig;
  const UpdateInputs in = RandomInputs(kW, kH, 4);
  const std::vector<MapPoint> ref = Emulate(in);
  std::vector<MapPoint> out(in.pixels());
  rig.model->InjectFault(ModelFault::kLoseInterrupt);
  MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_FALSE(r.fell_back) << r.note;
  EXPECT_LT(r.wall_ms, 1000.0);  // found by the AP_CTRL check between wait slices
  EXPECT_TRUE(SameBytes(out, ref));
  EXPECT_EQ(rig.backend->counters().control.missed_interrupts, 1u);
  rig.model->InjectFault(ModelFault::kExtraInterrupt);
  r = rig.backend->Update(in.Request(), out.data());
  EXPECT_FALSE(r.fell_back) << r.note;
  EXPECT_TRUE(SameBytes(out, ref));
  EXPECT_EQ(rig.backend->counters().control.missed_interrupts, 2u);
  EXPECT_EQ(rig.backend->counters().fallbacks, 0u);
}

TEST(FpgaBackend, StaysOnTheEmulationAfterMaxFailures) {
  FpgaBackendOptions fo;
  fo.timeout_ms = 30;
  fo.max_failures = 2;
  Rig rig(DeviceModelOptions(), fo);
  rig.model->InjectFault(ModelFault::kNeverFinish, -1);
  const UpdateInputs in = RandomInputs(kW, kH, 8);
  const std::vector<MapPoint> ref = Emulate(in);
  std::vector<MapPoint> out(in.pixels());
  for (int k = 0; k < 2; ++k) {
    const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
    EXPECT_TRUE(r.fell_back);
    EXPECT_TRUE(SameBytes(out, ref));
  }
  EXPECT_TRUE(rig.backend->hardware_disabled());
  const uint64_t runs = rig.model->counters().runs_started;
  EXPECT_EQ(runs, 3u);  // the identification at open and the two failures
  rig.model->ClearFaults();
  const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_NE(r.note.find("hardware disabled, running on the emulation"), std::string::npos)
      << r.note;
  EXPECT_NE(r.note.find("failed 2 updates in a row"), std::string::npos) << r.note;
  EXPECT_TRUE(SameBytes(out, ref));
  EXPECT_EQ(rig.model->counters().runs_started, runs);  // the hardware is left alone
  const FpgaCounters c = rig.backend->counters();
  EXPECT_EQ(c.fallbacks, 3u);
  EXPECT_EQ(c.timeouts, 2u);
}

TEST(FpgaBackend, CrossCheckCatchesAPlausibleWrongResult) {
  FpgaBackendOptions fo;
  fo.cross_check = true;
  Rig rig(DeviceModelOptions(), fo);
  const UpdateInputs in = RandomInputs(kW, kH, 9);
  const std::vector<MapPoint> ref = Emulate(in);
  std::vector<MapPoint> out(in.pixels());
  MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_FALSE(r.fell_back) << r.note;
  EXPECT_TRUE(SameBytes(out, ref));
  rig.model->InjectFault(ModelFault::kSubtleError);
  r = rig.backend->Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_NE(r.note.find(
                "cross-check mismatch: hardware result differs from the emulation first at pixel"),
            std::string::npos)
      << r.note;
  EXPECT_TRUE(SameBytes(out, ref));
  const FpgaCounters c = rig.backend->counters();
  EXPECT_EQ(c.cross_checks, 2u);
  EXPECT_EQ(c.cross_check_mismatches, 1u);
}

TEST(FpgaBackend, SubtleErrorPassesTheSanityCheckWithoutCrossCheck) {
  // Shows what the cross-check is for: the sanity check alone cannot see it.
  Rig rig;
  const UpdateInputs in = RandomInputs(kW, kH, 9);
  std::vector<MapPoint> out(in.pixels());
  rig.model->InjectFault(ModelFault::kSubtleError);
  const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_FALSE(r.fell_back);
  EXPECT_FALSE(SameBytes(out, Emulate(in)));
}

TEST(FpgaBackend, ConcurrentUpdatesAreSerializedAndCorrect) {
  Rig rig;
  rig.model->InjectFault(ModelFault::kSlow, 2);  // make the overlap certain
  std::vector<UpdateInputs> ins;
  std::vector<std::vector<MapPoint>> refs, outs;
  for (int t = 0; t < 3; ++t) {
    ins.push_back(RandomInputs(kW, kH, 300 + t));
    refs.push_back(Emulate(ins.back()));
    outs.emplace_back(ins.back().pixels());
  }
  std::vector<std::thread> threads;
  std::vector<int> fell(3, -1);
  for (int t = 0; t < 3; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 2; ++k) {
        const MapUpdateResult r = rig.backend->Update(ins[t].Request(), outs[t].data());
        if (r.fell_back) fell[t] = 1;
        if (!SameBytes(outs[t], refs[t])) fell[t] = 2;
      }
      if (fell[t] < 0) fell[t] = 0;
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 3; ++t) EXPECT_EQ(fell[t], 0) << "thread " << t;
  EXPECT_EQ(rig.model->counters().starts_while_busy, 0u);  // never started while running
  EXPECT_EQ(rig.model->counters().runs_completed, 7u);  // with the identification at open
}

TEST(FpgaBackend, BufferTooSmallNamesBothSizesAndFallsBack) {
  DeviceModelOptions mo;
  mo.dma_bytes = 64 * 1024;
  Rig rig(mo);
  const size_t needed = ComputeDmaLayout(kW, kH).total;
  try {
    rig.backend->CheckCapacity(kW, kH);
    FAIL();
  } catch (const DmaBufferTooSmallError& e) {
    EXPECT_EQ(e.needed(), needed);
    EXPECT_EQ(e.available(), 65536u);
    const std::string m = e.what();
    EXPECT_NE(m.find("too small for 48x32 images"), std::string::npos) << m;
    EXPECT_NE(m.find("it has 65536 bytes, the update needs " + std::to_string(needed)),
              std::string::npos)
        << m;
  }
  const UpdateInputs in = RandomInputs(kW, kH, 1);
  std::vector<MapPoint> out(in.pixels());
  const MapUpdateResult r = rig.backend->Update(in.Request(), out.data());
  EXPECT_TRUE(r.fell_back);
  EXPECT_NE(r.note.find("65536 bytes"), std::string::npos) << r.note;
  EXPECT_TRUE(SameBytes(out, Emulate(in)));
  EXPECT_TRUE(rig.backend->hardware_disabled());
  EXPECT_EQ(rig.model->counters().runs_started, 1u);  // the (16x16) identification only
}

TEST(FpgaBackend, UnalignedDmaAddressIsRejected) {
  DeviceModelOptions mo;
  mo.dma_bytes = 1 << 20;
  mo.dma_phys_addr = 0x38000010;
  auto model = std::make_shared<DeviceModel>(mo);
  try {
    FpgaBackend b(model, model->dma());
    FAIL();
  } catch (const DmaAlignmentError& e) {
    EXPECT_NE(std::string(e.what()).find("0x38000010 is not aligned to 4096 bytes"),
              std::string::npos)
        << e.what();
  }
}

TEST(FpgaBackend, InvalidRequestThrowsAndLeavesOutputUntouched) {
  Rig rig;
  UpdateInputs in = RandomInputs(kW, kH, 2);
  in.params.magic = 0;
  std::vector<MapPoint> out(in.pixels(), MakeHypothesis(1, 1, 1));
  const std::vector<MapPoint> before = out;
  EXPECT_THROW(rig.backend->Update(in.Request(), out.data()), MapUpdateError);
  EXPECT_TRUE(SameBytes(out, before));
  in.params.magic = kParamBlockMagic;
  EXPECT_THROW(rig.backend->Update(in.Request(), nullptr), MapUpdateError);
  EXPECT_THROW(rig.backend->Update(in.Request(), const_cast<MapPoint*>(in.map.data())),
               MapUpdateError);
  EXPECT_EQ(rig.model->counters().runs_started, 1u);  // the identification at open only
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
