// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The concurrent C-simulation of a dataflow region (hls_stream_shim.h,
// dataflow_region.h): bounded blocking FIFOs, one thread per process, the
// deadlock watchdog; the dataflow graph table (stream_depths.h); the
// subnormal handling (fp_environment.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>

#include "hw/kernel/dataflow_region.h"
#include "hw/kernel/fp_environment.h"
#include "hw/kernel/stream_depths.h"

namespace fdm {
namespace {

// A tiny region with a reconvergent path, the classic FIFO-depth deadlock:
// Producer writes `count` tokens to `data`, then one to `marker`; Consumer
// reads `marker` first, then the data. With `data` shallower than `count`,
// Producer blocks on a full `data` while Consumer waits on an empty `marker`.
void Producer(int count, hls::stream<int>& data, hls::stream<int>& marker) {
  for (int i = 0; i < count; ++i) data.write(i);
  marker.write(-1);
}
void Consumer(int count, hls::stream<int>& data, hls::stream<int>& marker, int* sum) {
  *sum = marker.read();
  for (int i = 0; i < count; ++i) *sum += data.read();
}
int RunTinyRegion(int count, int data_depth) {
  hls::stream<int> data("data");
  hls::stream<int> marker("marker");
  FDM_STREAM_DEPTH(data, data_depth);
  int sum = 0;
  FDM_DATAFLOW_REGION(region);
  FDM_DATAFLOW_PROCESS(region, Producer, count, data, marker);
  FDM_DATAFLOW_PROCESS(region, Consumer, count, data, marker, &sum);
  FDM_DATAFLOW_END(region);
  return sum;
}

TEST(ConcurrentDataflow, SequentialCSimulationHasUnboundedFifos) {
  // No ConcurrentScope: the processes run one after the other and the FIFO
  // holds all 10 tokens, as in Xilinx's csim (which therefore cannot see the
  // deadlock below).
  EXPECT_EQ(RunTinyRegion(10, 2), 45 - 1);
}

TEST(ConcurrentDataflow, DeepEnoughFifosComplete) {
  const hls::ConcurrentScope concurrent;
  EXPECT_EQ(RunTinyRegion(10, 10), 45 - 1);
  EXPECT_EQ(RunTinyRegion(10, 16), 45 - 1);
}

TEST(ConcurrentDataflow, DeadlockIsDetectedAndNamed) {
  const hls::ConcurrentScope concurrent;
  try {
    RunTinyRegion(10, 4);
    FAIL() << "the region should have deadlocked";
  } catch (const hls::DeadlockError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("Producer writes 'data' (full, 4/4)"), std::string::npos) << what;
    EXPECT_NE(what.find("Consumer reads 'marker' (empty)"), std::string::npos) << what;
    EXPECT_NE(what.find("data 4/4 full"), std::string::npos) << what;
    EXPECT_NE(what.find("marker 0/2 empty"), std::string::npos) << what;
  }
  // The scope stays usable: the context of a deadlocked region is per scope,
  // and a new scope starts clean.
  const hls::ConcurrentScope again;
  EXPECT_EQ(RunTinyRegion(3, 4), 3 - 1);
}

TEST(ConcurrentDataflow, BlockingWritesBoundTheFifo) {
  // A FIFO of depth 1 between two processes: never more than one token in
  // it, and the order is kept.
  const hls::ConcurrentScope concurrent;
  hls::stream<int> s("s");
  FDM_STREAM_DEPTH(s, 1);
  int max_seen = 0;
  bool in_order = true;
  FDM_DATAFLOW_REGION(region);
  region.Process("Writer", [&]() {
    for (int i = 0; i < 1000; ++i) s.write(i);
  });
  region.Process("Reader", [&]() {
    for (int i = 0; i < 1000; ++i) {
      const int n = static_cast<int>(s.size());
      if (n > max_seen) max_seen = n;
      if (s.read() != i) in_order = false;
    }
  });
  FDM_DATAFLOW_END(region);
  EXPECT_LE(max_seen, 1);
  EXPECT_TRUE(in_order);
}

TEST(ConcurrentDataflow, AProcessExceptionReachesTheCaller) {
  const hls::ConcurrentScope concurrent;
  hls::stream<int> s("s");
  FDM_DATAFLOW_REGION(region);
  region.Process("Thrower", []() { throw std::runtime_error("unit failed"); });
  region.Process("Waiter", [&]() { s.read(); });  // never fed: woken by the abort
  EXPECT_THROW(FDM_DATAFLOW_END(region), std::runtime_error);
}

TEST(DataflowGraph, ChannelsAreWellFormed) {
  std::set<std::string> names;
  for (const ChannelSpec& c : kChannels) {
    EXPECT_TRUE(names.insert(c.name).second) << "duplicate channel " << c.name;
    EXPECT_GT(c.depth, 0) << c.name;
    // Streaming order: every channel goes downstream (no feedback loop).
    EXPECT_LT(static_cast<int>(c.producer), static_cast<int>(c.consumer)) << c.name;
    EXPECT_EQ(ChannelDepth(c.name), c.depth);
  }
  EXPECT_EQ(ChannelDepth("no_such_channel"), 0);
  EXPECT_EQ(ChannelDepth("points_epl"), FDM_DEPTH_POINTS_EPL);
  // Every process reads a stream but the memory ports' read loops, every
  // process writes one but the map port's write loop.
  for (int p = 0; p < kNumDataflowProcesses; ++p) {
    bool reads = false, writes = false;
    for (const ChannelSpec& c : kChannels) {
      reads |= static_cast<int>(c.consumer) == p;
      writes |= static_cast<int>(c.producer) == p;
    }
    const bool port_reader = p == static_cast<int>(DataflowProcess::kReadMapWords) ||
                             p == static_cast<int>(DataflowProcess::kReadKeyframeWords);
    EXPECT_TRUE(reads || port_reader) << kDataflowProcessNames[p];
    EXPECT_EQ(reads, !port_reader) << kDataflowProcessNames[p];
    EXPECT_TRUE(writes || p == kNumDataflowProcesses - 1) << kDataflowProcessNames[p];
  }
}

float Halve(volatile float x) { return x * 0.5f; }

TEST(KernelFpEnvironment, FlushesSubnormalsAsTheXilinxCoresAndRestores) {
  ASSERT_TRUE(kFpEnvironmentFlushesSubnormals) << "no flush-to-zero control on this CPU";
  const float min_normal = std::numeric_limits<float>::min();
  volatile float subnormal = min_normal / 4.0f;
  ASSERT_GT(subnormal, 0.0f);            // IEEE gradual underflow outside
  ASSERT_GT(Halve(min_normal), 0.0f);
  {
    const KernelFpEnvironment fp_env;
    EXPECT_EQ(Halve(min_normal), 0.0f);  // result flushed
    const float neg = Halve(-min_normal);
    EXPECT_EQ(neg, 0.0f);
    EXPECT_TRUE(std::signbit(neg));      // sign kept
    volatile float one = 1.0f;
    EXPECT_EQ(subnormal + 0.0f, 0.0f);   // operand read as zero
    EXPECT_EQ(subnormal * one, 0.0f);
    EXPECT_FALSE(subnormal > 0.0f);      // compare sees zero
  }
  EXPECT_GT(Halve(min_normal), 0.0f);     // restored
  EXPECT_GT(subnormal * 1.0f, 0.0f);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
