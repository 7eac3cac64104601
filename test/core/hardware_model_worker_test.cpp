// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// HardwareModelWorker: the cycle simulation off the caller's thread, a
// queue of one (newest wins), failures counted and never thrown.
#include <gtest/gtest.h>

#include <memory>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/hardware_model_worker.h"

namespace fdm {
namespace {

std::shared_ptr<const ScanWorkload> Workload(int width, int height, int scan_every) {
  auto w = std::make_shared<ScanWorkload>();
  w->Reset(width, height);
  for (size_t i = 0; i < w->points(); i += static_cast<size_t>(scan_every)) {
    w->scanned[i] = 1;
    w->steps[i] = static_cast<uint16_t>(3 + i % 17);
  }
  return w;
}

TEST(HardwareModelWorker, GivesTheInlineFigureWithItsKey) {
  HardwareModelWorker worker(false);
  EXPECT_FALSE(worker.latest().valid);
  const auto w = Workload(96, 64, 7);
  worker.Submit(12.5, w);
  ASSERT_TRUE(worker.WaitIdle(60.0));
  const HardwareModelWorker::Figure f = worker.latest();
  ASSERT_TRUE(f.valid);
  EXPECT_EQ(f.key, 12.5);
  EXPECT_EQ(f.ms, ModelledHardwareMs(*w));
  EXPECT_EQ(worker.counts().modelled, 1u);
  EXPECT_EQ(worker.counts().skipped, 0u);
}

// Submitted faster than simulated: every workload is either simulated or
// skipped (replaced while waiting), and the last one is always simulated.
TEST(HardwareModelWorker, NewestWinsAndNothingIsLost) {
  HardwareModelWorker worker;  // low priority, as the node runs it
  constexpr int kSubmitted = 20;
  for (int i = 0; i < kSubmitted; ++i) worker.Submit(i, Workload(160, 120, 3 + i % 5));
  ASSERT_TRUE(worker.WaitIdle(120.0));
  const HardwareModelWorker::Counts c = worker.counts();
  EXPECT_EQ(c.modelled + c.skipped, static_cast<uint64_t>(kSubmitted));
  EXPECT_EQ(c.failed, 0u);
  EXPECT_EQ(worker.latest().key, kSubmitted - 1.0);
  EXPECT_EQ(worker.latest().ms, ModelledHardwareMs(*Workload(160, 120, 3 + (kSubmitted - 1) % 5)));
  worker.Submit(99, nullptr);  // ignored
  ASSERT_TRUE(worker.WaitIdle(10.0));
  EXPECT_EQ(worker.counts().modelled + worker.counts().skipped, static_cast<uint64_t>(kSubmitted));
}

TEST(HardwareModelWorker, FailureIsCountedNotThrown) {
  HardwareModelWorker worker(false);
  worker.Submit(1, std::make_shared<ScanWorkload>());  // empty: the simulation refuses it
  ASSERT_TRUE(worker.WaitIdle(10.0));
  EXPECT_EQ(worker.counts().failed, 1u);
  EXPECT_FALSE(worker.latest().valid);
  worker.Submit(2, Workload(32, 24, 2));
  ASSERT_TRUE(worker.WaitIdle(30.0));
  EXPECT_TRUE(worker.latest().valid);
  EXPECT_EQ(worker.latest().key, 2.0);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
