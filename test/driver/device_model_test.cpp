// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Register-protocol sequences against the device model: the ap_ctrl_hs
// semantics (start, done clear-on-read, idle, ready, auto-restart), GIE /
// IER gating, both ISR behaviours, the interrupt through the UIO-semantics
// fd, reset, bus errors and each injected fault at the register level; the
// simulated non-coherent DMA buffer; AcceleratorControl's waits (interrupt,
// polling, timeout, lost interrupt).
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <thread>

#include "driver_test_util.h"
#include "hw/kernel/core_id.h"
#include "hw/kernel/map_update_top.h"
#include "src/driver/accelerator_control.h"
#include "src/driver/device_model.h"
#include "src/driver/dma_layout.h"
#include "src/driver/driver_error.h"
#include "src/driver/interrupt_channel.h"
#include "src/driver/register_map.h"

namespace fdm {
namespace {

using testing_util::RandomInputs;
using testing_util::UpdateInputs;

constexpr int kW = 32;
constexpr int kH = 24;

/// Stages inputs in the model's DMA memory (device view) and writes the
/// pointer registers, as a driver would.
class ModelFixture : public ::testing::Test {
 protected:
  void SetUp() override { Build(DeviceModelOptions(), false); }

  /// A model of options `o` with the inputs staged (the parameter block
  /// asking for the fixed datapath if `fixed`).
  void Build(DeviceModelOptions o, bool fixed) {
    o.dma_bytes = ComputeDmaLayout(kW, kH).total;
    o.slow_ms = 150;
    model_.reset(new DeviceModel(o));
    layout_ = ComputeDmaLayout(kW, kH);
    in_ = RandomInputs(kW, kH, 11);
    if (fixed) in_.params.options |= kOptionFixedDatapath;
    SimulatedDmaBuffer& dma = *model_->dma();
    uint8_t* b = dma.data();
    std::memcpy(b + layout_.params.offset, &in_.params, sizeof(ParamBlock));
    std::memcpy(b + layout_.keyframe_image.offset, in_.keyframe.data(), in_.pixels());
    std::memcpy(b + layout_.frame_image.offset, in_.frame.data(), in_.pixels());
    std::memcpy(b + layout_.map[0].offset, in_.map.data(), in_.pixels() * sizeof(MapPoint));
    std::memset(b + layout_.map[1].offset, 0xAB, layout_.map[1].size);
    std::memset(b + layout_.stats.offset, 0, layout_.stats.size);
    dma.SyncForDevice(0, dma.size(), DmaDirection::kToDevice);
    ProgramArgs(dma.phys_addr());
    // Reference: the top function on the same inputs.
    ref_map_.resize(in_.pixels());
    RunMapUpdateTop(in_.map.data(), ref_map_.data(), in_.keyframe.data(), in_.frame.data(),
                   &in_.params, &ref_stats_);
  }

  void ProgramArgs(uint64_t phys) {
    auto set = [this](regs::Arg a, uint64_t v) {
      model_->Write32(regs::ArgLo(a), uint32_t(v));
      model_->Write32(regs::ArgHi(a), uint32_t(v >> 32));
    };
    set(regs::Arg::kMapIn, phys + layout_.map[0].offset);
    set(regs::Arg::kMapOut, phys + layout_.map[1].offset);
    set(regs::Arg::kKeyframeImage, phys + layout_.keyframe_image.offset);
    set(regs::Arg::kFrameImage, phys + layout_.frame_image.offset);
    set(regs::Arg::kParams, phys + layout_.params.offset);
    set(regs::Arg::kStats, phys + layout_.stats.offset);
  }

  /// Polls AP_CTRL until a read shows done; returns that read.
  uint32_t PollDone(double timeout_ms = 3000) {
    const auto t0 = std::chrono::steady_clock::now();
    for (;;) {
      const uint32_t v = model_->Read32(regs::kApCtrl);
      if (v & regs::kApDone) return v;
      if (std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count() >
          timeout_ms) {
        return v;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
  }

  std::vector<MapPoint> DeviceMapOut() {
    std::vector<MapPoint> m(in_.pixels());
    EXPECT_TRUE(model_->dma()->DeviceRead(model_->dma()->phys_addr() + layout_.map[1].offset,
                                          m.data(), m.size() * sizeof(MapPoint)));
    return m;
  }
  UpdateStats DeviceStats() {
    UpdateStats s{};
    EXPECT_TRUE(model_->dma()->DeviceRead(model_->dma()->phys_addr() + layout_.stats.offset, &s,
                                          sizeof(s)));
    return s;
  }

  std::unique_ptr<DeviceModel> model_;
  DmaLayout layout_;
  UpdateInputs in_;
  std::vector<MapPoint> ref_map_;
  UpdateStats ref_stats_{};
};

TEST_F(ModelFixture, ABuiltDatapathIsComputedWhateverTheParameterBlockSays) {
  // A float-only build asked for the fixed datapath computes float, as a
  // synthesized core ignores kOptionFixedDatapath, and says so in its words.
  DeviceModelOptions o;
  o.built_datapath = Datapath::kFloat;
  Build(o, true);
  const std::vector<MapPoint> fixed_ref = ref_map_;  // the top function follows the bit
  ParamBlock float_params = in_.params;
  float_params.options &= ~kOptionFixedDatapath;
  std::vector<MapPoint> float_ref(in_.pixels());
  UpdateStats float_stats{};
  RunMapUpdateTop(in_.map.data(), float_ref.data(), in_.keyframe.data(), in_.frame.data(),
                  &float_params, &float_stats);
  ASSERT_NE(std::memcmp(fixed_ref.data(), float_ref.data(), fixed_ref.size() * sizeof(MapPoint)),
            0);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  ASSERT_TRUE(PollDone() & regs::kApDone);
  const std::vector<MapPoint> out = DeviceMapOut();
  EXPECT_EQ(std::memcmp(out.data(), float_ref.data(), out.size() * sizeof(MapPoint)), 0);
  const UpdateStats s = DeviceStats();
  EXPECT_EQ(s.core_id, CoreIdWord(DatapathBit(Datapath::kFloat), kScanPipelines));
  EXPECT_EQ(s.core_max_size, kBuiltCoreMaxSize);
  EXPECT_EQ(s.valid_points, float_stats.valid_points);
}

TEST_F(ModelFixture, ABuiltMaximumBelowTheImageHangsTheCore) {
  DeviceModelOptions o;
  o.built_max_width = kW - 2;  // the 32x24 update exceeds the build
  o.identification = false;
  Build(o, false);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  EXPECT_FALSE(PollDone(100) & regs::kApDone);
  EXPECT_EQ(model_->counters().bad_params, 1u);
  DeviceModelOptions bad;
  bad.built_max_width = 8;  // below kMinWidth
  EXPECT_THROW(DeviceModel model(bad), std::invalid_argument);
}

TEST_F(ModelFixture, ResetStateIsIdle) {
  EXPECT_EQ(model_->Read32(regs::kApCtrl), regs::kApIdle);
  EXPECT_EQ(model_->Read32(regs::kGie), 0u);
  EXPECT_EQ(model_->Read32(regs::kIer), 0u);
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
  EXPECT_EQ(model_->Read32(regs::ArgLo(regs::Arg::kMapIn)),
            uint32_t(model_->dma()->phys_addr() + layout_.map[0].offset));
  EXPECT_EQ(model_->Read32(regs::ArgLo(regs::Arg::kMapIn) + 8), 0u);  // reserved word
}

TEST_F(ModelFixture, StartRunsTopFunctionAndDoneIsClearOnRead) {
  model_->InjectFault(ModelFault::kSlow);  // a deterministic busy window
  model_->Write32(regs::kApCtrl, regs::kApStart);
  const uint32_t busy = model_->Read32(regs::kApCtrl);
  EXPECT_EQ(busy & regs::kApIdle, 0u);
  EXPECT_NE(busy & regs::kApStart, 0u);  // held until the handshake
  EXPECT_EQ(busy & regs::kApDone, 0u);
  const uint32_t done = PollDone();
  EXPECT_EQ(done, regs::kApDone | regs::kApIdle | regs::kApReady);
  EXPECT_EQ(model_->Read32(regs::kApCtrl), regs::kApIdle);  // done and ready cleared by the read
  EXPECT_TRUE(testing_util::SameBytes(DeviceMapOut(), ref_map_));
  const UpdateStats s = DeviceStats();
  EXPECT_EQ(std::memcmp(&s, &ref_stats_, sizeof(s)), 0);
  EXPECT_EQ(s.magic, kUpdateStatsMagic);
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);  // IER was 0: no status bit
  EXPECT_EQ(model_->counters().runs_completed, 1u);
}

TEST_F(ModelFixture, IsrIsToggleOnWrite) {
  model_->Write32(regs::kIer, regs::kIrqDone);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  PollDone();
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone);
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone);  // reading does not clear it
  model_->Write32(regs::kIsr, regs::kIrqDone);
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
  model_->Write32(regs::kIsr, regs::kIrqDone);  // toggle: sets it again
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone);
  model_->Write32(regs::kIsr, regs::kIrqDone);
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
}

TEST_F(ModelFixture, IsrClearOnReadVariant) {
  model_->set_isr_mode(IsrClearMode::kClearOnRead);
  model_->Write32(regs::kIer, regs::kIrqDone | regs::kIrqReady);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  PollDone();
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone | regs::kIrqReady);
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
  model_->Write32(regs::kIsr, regs::kIrqDone);  // writes are ignored
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
}

TEST_F(ModelFixture, InterruptIsLevelGatedByGieAndNeedsRearm) {
  InterruptChannel irq(model_->InterruptFd(), "model");
  model_->Write32(regs::kIer, regs::kIrqDone);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  PollDone();
  EXPECT_FALSE(irq.Wait(40).fired);  // GIE off: status set, line low
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone);
  model_->Write32(regs::kGie, regs::kGieEnable);
  InterruptEvent ev = irq.Wait(1000);
  ASSERT_TRUE(ev.fired);
  EXPECT_EQ(ev.count, 1u);
  // Disarmed after delivery: nothing more until write(1).
  EXPECT_FALSE(irq.Wait(30).fired);
  // Re-arming with the ISR still set fires again (level-sensitive).
  irq.Arm();
  ev = irq.Wait(1000);
  ASSERT_TRUE(ev.fired);
  EXPECT_EQ(ev.count, 2u);
  // Correct order: clear the ISR, then re-arm: quiet.
  model_->Write32(regs::kIsr, regs::kIrqDone);
  irq.Arm();
  EXPECT_FALSE(irq.Wait(40).fired);
  EXPECT_EQ(model_->counters().interrupts, 2u);
}

TEST_F(ModelFixture, AutoRestartRepeatsUntilCleared) {
  model_->Write32(regs::kApCtrl, regs::kApStart | regs::kAutoRestart);
  const auto t0 = std::chrono::steady_clock::now();
  while (model_->counters().runs_completed < 3 &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  EXPECT_GE(model_->counters().runs_completed, 3u);
  EXPECT_NE(model_->Read32(regs::kApCtrl) & regs::kAutoRestart, 0u);
  model_->Write32(regs::kApCtrl, 0u);  // auto_restart off: the current run is the last
  ASSERT_TRUE(model_->WaitQuiescent(3000));
  const uint64_t runs = model_->counters().runs_completed;
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  EXPECT_EQ(model_->counters().runs_completed, runs);
  EXPECT_NE(model_->Read32(regs::kApCtrl) & regs::kApIdle, 0u);
  EXPECT_TRUE(testing_util::SameBytes(DeviceMapOut(), ref_map_));
}

TEST_F(ModelFixture, StartWhileBusyIsMergedNotQueued) {
  model_->InjectFault(ModelFault::kSlow);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  PollDone();
  ASSERT_TRUE(model_->WaitQuiescent(3000));
  EXPECT_EQ(model_->counters().runs_completed, 1u);
  EXPECT_EQ(model_->counters().starts_while_busy, 1u);
}

TEST_F(ModelFixture, ResetAbortsARunWhichThenWritesNothing) {
  model_->InjectFault(ModelFault::kSlow);
  model_->Write32(regs::kIer, regs::kIrqDone);
  model_->Write32(regs::kGie, regs::kGieEnable);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  EXPECT_TRUE(model_->ResetCore());
  EXPECT_EQ(model_->Read32(regs::kApCtrl), regs::kApIdle);
  EXPECT_EQ(model_->Read32(regs::kIer), 0u);
  EXPECT_EQ(model_->Read32(regs::ArgLo(regs::Arg::kMapOut)), 0u);  // PL reset clears arguments
  ASSERT_TRUE(model_->WaitQuiescent(3000));
  const std::vector<MapPoint> out = DeviceMapOut();
  for (size_t i = 0; i < out.size(); ++i) {
    ASSERT_EQ(reinterpret_cast<const uint8_t*>(&out[i])[0], 0xAB) << "written after reset at " << i;
  }
  EXPECT_EQ(DeviceStats().magic, 0u);
  EXPECT_EQ(model_->counters().runs_aborted, 1u);
  EXPECT_EQ(model_->counters().runs_completed, 0u);
}

TEST_F(ModelFixture, BusErrorHangsUntilReset) {
  model_->Write32(regs::ArgLo(regs::Arg::kParams), 0x1000u);  // below the buffer
  model_->Write32(regs::ArgHi(regs::Arg::kParams), 0u);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(model_->Read32(regs::kApCtrl) & (regs::kApDone | regs::kApIdle), 0u);
  EXPECT_EQ(model_->counters().bus_errors, 1u);
  model_->ResetCore();
  ASSERT_TRUE(model_->WaitQuiescent(3000));
  EXPECT_EQ(model_->counters().runs_aborted, 1u);
}

TEST_F(ModelFixture, FaultsAtTheRegisterLevel) {
  InterruptChannel irq(model_->InterruptFd(), "model");
  model_->Write32(regs::kIer, regs::kIrqDone);
  model_->Write32(regs::kGie, regs::kGieEnable);
  auto clear = [&] {
    const uint32_t v = model_->Read32(regs::kIsr);
    if (v) model_->Write32(regs::kIsr, v);
    irq.Arm();
  };
  // No write: done, but the output is the poison.
  model_->InjectFault(ModelFault::kNoWrite);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  ASSERT_TRUE(irq.Wait(3000).fired);
  EXPECT_NE(PollDone() & regs::kApDone, 0u);
  EXPECT_EQ(DeviceStats().magic, 0u);
  clear();
  // Garbage: done, stats magic wrong.
  model_->InjectFault(ModelFault::kGarbage);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  ASSERT_TRUE(irq.Wait(3000).fired);
  EXPECT_NE(DeviceStats().magic, kUpdateStatsMagic);
  EXPECT_FALSE(testing_util::SameBytes(DeviceMapOut(), ref_map_));
  PollDone();
  clear();
  // Lost interrupt: correct result, done, no event.
  model_->InjectFault(ModelFault::kLoseInterrupt);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  EXPECT_NE(PollDone() & regs::kApDone, 0u);
  EXPECT_FALSE(irq.Wait(40).fired);
  EXPECT_TRUE(testing_util::SameBytes(DeviceMapOut(), ref_map_));
  clear();
  // Extra interrupt: the count jumps by two.
  const uint32_t before = irq.last_count();
  model_->InjectFault(ModelFault::kExtraInterrupt);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  const InterruptEvent ev = irq.Wait(3000);
  ASSERT_TRUE(ev.fired);
  EXPECT_EQ(ev.count, before + 2);
  EXPECT_EQ(ev.missed, 1u);
  PollDone();
  clear();
  // Wrong status: the interrupt fires, AP_CTRL says busy.
  model_->InjectFault(ModelFault::kWrongStatus);
  model_->Write32(regs::kApCtrl, regs::kApStart);
  ASSERT_TRUE(irq.Wait(3000).fired);
  const uint32_t st = model_->Read32(regs::kApCtrl);
  EXPECT_EQ(st & (regs::kApDone | regs::kApIdle), 0u);
  EXPECT_EQ(model_->Read32(regs::kIsr), regs::kIrqDone);
  model_->ResetCore();
  // Never finishes: busy until reset.
  model_->InjectFault(ModelFault::kNeverFinish);
  ProgramArgs(model_->dma()->phys_addr());
  model_->Write32(regs::kApCtrl, regs::kApStart);
  std::this_thread::sleep_for(std::chrono::milliseconds(30));
  EXPECT_EQ(model_->Read32(regs::kApCtrl) & regs::kApIdle, 0u);
  model_->ResetCore();
  ASSERT_TRUE(model_->WaitQuiescent(3000));
}

TEST(SimulatedDmaBuffer, NonCoherentCacheNeedsTheRightSyncs) {
  SimulatedDmaBuffer b(8192, 0x38000000, false);
  const uint64_t p = b.phys_addr();
  b.data()[100] = 7;
  uint8_t v = 0;
  ASSERT_TRUE(b.DeviceRead(p + 100, &v, 1));
  EXPECT_EQ(v, 0);                                      // not flushed yet
  b.SyncForDevice(0, 4096, DmaDirection::kFromDevice);  // wrong direction: no clean
  ASSERT_TRUE(b.DeviceRead(p + 100, &v, 1));
  EXPECT_EQ(v, 0);
  b.SyncForDevice(0, 4096, DmaDirection::kToDevice);
  ASSERT_TRUE(b.DeviceRead(p + 100, &v, 1));
  EXPECT_EQ(v, 7);
  const uint8_t w = 9;
  ASSERT_TRUE(b.DeviceWrite(p + 5000, &w, 1));
  EXPECT_EQ(b.data()[5000], 0);  // stale until invalidated
  b.SyncForCpu(4096, 4096, DmaDirection::kToDevice);
  EXPECT_EQ(b.data()[5000], 0);
  b.SyncForCpu(4096, 4096, DmaDirection::kFromDevice);
  EXPECT_EQ(b.data()[5000], 9);
  EXPECT_FALSE(b.DeviceRead(p + 8190, &v, 4));
  EXPECT_FALSE(b.DeviceRead(p - 1, &v, 1));
  EXPECT_THROW(b.SyncForCpu(8000, 400, DmaDirection::kFromDevice), DriverError);
  SimulatedDmaBuffer c(4096, 0x38000000, true);
  c.data()[1] = 3;
  ASSERT_TRUE(c.DeviceRead(c.phys_addr() + 1, &v, 1));
  EXPECT_EQ(v, 3);
}

// ---------------------------------------------------------------------------
// AcceleratorControl on the model.

TEST_F(ModelFixture, ControlInterruptWaitAndAcknowledge) {
  AcceleratorControl ctl(model_.get());
  ctl.Start(WaitMode::kInterrupt);
  const WaitResult r = ctl.WaitDone(3000);
  EXPECT_EQ(r.outcome, WaitOutcome::kDone);
  EXPECT_TRUE(r.by_interrupt);
  EXPECT_FALSE(r.missed_interrupt);
  EXPECT_NE(r.isr & regs::kIrqDone, 0u);
  ctl.Acknowledge();
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
  EXPECT_TRUE(testing_util::SameBytes(DeviceMapOut(), ref_map_));
  EXPECT_EQ(ctl.counters().interrupts, 1u);
  EXPECT_EQ(ctl.counters().done, 1u);
  EXPECT_EQ(ctl.ReadPointer(regs::Arg::kStats), model_->dma()->phys_addr() + layout_.stats.offset);
  // A second run on the same control: no stale events, still by interrupt.
  ctl.Start(WaitMode::kInterrupt);
  EXPECT_TRUE(ctl.WaitDone(3000).by_interrupt);
  ctl.Acknowledge();
  EXPECT_EQ(ctl.counters().stale_interrupts, 0u);
  EXPECT_EQ(ctl.counters().missed_interrupts, 0u);
}

TEST_F(ModelFixture, ControlClearOnReadIsrAlsoAcknowledges) {
  model_->set_isr_mode(IsrClearMode::kClearOnRead);
  AcceleratorControl ctl(model_.get());
  for (int i = 0; i < 3; ++i) {
    ctl.Start(WaitMode::kInterrupt);
    const WaitResult r = ctl.WaitDone(3000);
    ASSERT_EQ(r.outcome, WaitOutcome::kDone);
    EXPECT_TRUE(r.by_interrupt);
    ctl.Acknowledge();
  }
  EXPECT_EQ(model_->Read32(regs::kIsr), 0u);
  EXPECT_EQ(ctl.counters().interrupts, 3u);
  EXPECT_EQ(ctl.counters().missed_interrupts, 0u);
}

TEST_F(ModelFixture, ControlPollingMode) {
  AcceleratorControl ctl(model_.get());
  ctl.Start(WaitMode::kPolling);
  EXPECT_EQ(model_->Read32(regs::kGie), 0u);
  const WaitResult r = ctl.WaitDone(3000);
  EXPECT_EQ(r.outcome, WaitOutcome::kDone);
  EXPECT_FALSE(r.by_interrupt);
  ctl.Acknowledge();
  EXPECT_EQ(model_->counters().interrupts, 0u);
}

TEST_F(ModelFixture, ControlTimeoutThenReset) {
  model_->InjectFault(ModelFault::kNeverFinish);
  AcceleratorControl ctl(model_.get());
  ctl.Start(WaitMode::kInterrupt);
  EXPECT_THROW(ctl.Start(WaitMode::kInterrupt), DeviceStatusError);  // busy: refused
  const WaitResult r = ctl.WaitDone(60);
  EXPECT_EQ(r.outcome, WaitOutcome::kTimeout);
  EXPECT_GE(r.waited_ms, 55.0);
  EXPECT_NE(r.detail.find("no ap_done within 60 ms"), std::string::npos) << r.detail;
  EXPECT_TRUE(ctl.Reset());
  EXPECT_EQ(ctl.counters().pl_resets, 1u);
  EXPECT_EQ(ctl.counters().timeouts, 1u);
  ProgramArgs(model_->dma()->phys_addr());  // the PL reset cleared them
  ctl.Start(WaitMode::kInterrupt);
  EXPECT_EQ(ctl.WaitDone(3000).outcome, WaitOutcome::kDone);
  ctl.Acknowledge();
}

TEST_F(ModelFixture, ControlDetectsLostInterruptWithinASlice) {
  model_->InjectFault(ModelFault::kLoseInterrupt);
  AcceleratorControl ctl(model_.get());
  ctl.set_lost_interrupt_check_ms(10);
  ctl.Start(WaitMode::kInterrupt);
  const WaitResult r = ctl.WaitDone(2000);
  EXPECT_EQ(r.outcome, WaitOutcome::kDone);
  EXPECT_FALSE(r.by_interrupt);
  EXPECT_TRUE(r.missed_interrupt);
  EXPECT_LT(r.waited_ms, 1000.0);
  EXPECT_EQ(ctl.counters().missed_interrupts, 1u);
  ctl.Acknowledge();
}

TEST_F(ModelFixture, ControlReportsInterruptWithoutDoneAsBadStatus) {
  model_->InjectFault(ModelFault::kWrongStatus);
  AcceleratorControl ctl(model_.get());
  ctl.Start(WaitMode::kInterrupt);
  const WaitResult r = ctl.WaitDone(3000);
  EXPECT_EQ(r.outcome, WaitOutcome::kBadStatus);
  EXPECT_NE(r.detail.find("interrupt while the core is not done"), std::string::npos) << r.detail;
  EXPECT_TRUE(ctl.Reset());
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
