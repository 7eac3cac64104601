// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// FrameQueue (src/ros/frame_queue.h): the node's queue of frames waiting for
// the mapping thread. Its order, its two bounds (length, age of a waiting
// frame), the frames each drops, and a keyframe spike on a 30 fps stream.
#include <algorithm>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "frame_queue.h"

namespace fdm {
namespace ros_node {
namespace {

constexpr double kPeriod = 1.0 / 30;  // s

std::vector<int> Drain(FrameQueue<int>* q, double now, double max_age, size_t* dropped) {
  std::vector<int> out;
  int item = -1;
  size_t n = 0;
  *dropped = 0;
  while (q->Pop(now, max_age, &item, &n)) {
    out.push_back(item);
    *dropped += n;
  }
  return out;
}

TEST(FrameQueue, KeepsArrivalOrder) {
  FrameQueue<int> q;
  for (int i = 0; i < 5; ++i) EXPECT_EQ(q.Push(i, i * kPeriod, 8), 0u);
  EXPECT_EQ(q.size(), 5u);
  size_t dropped = 0;
  EXPECT_EQ(Drain(&q, 5 * kPeriod, 0.0, &dropped), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(dropped, 0u);
  EXPECT_TRUE(q.empty());
  int item = 7;
  EXPECT_FALSE(q.Pop(1.0, 0.25, &item));
  EXPECT_EQ(item, 7);  // untouched when empty
}

TEST(FrameQueue, FullDropsTheOldestAndCountsIt) {
  FrameQueue<int> q;
  size_t dropped = 0;
  for (int i = 0; i < 10; ++i) dropped += q.Push(i, i * kPeriod, 3);
  EXPECT_EQ(dropped, 7u);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.peak(), 3u);
  EXPECT_EQ(Drain(&q, 10 * kPeriod, 0.0, &dropped), (std::vector<int>{7, 8, 9}));
  // Length one: the newest frame replaces the waiting one (the old default).
  FrameQueue<int> one;
  EXPECT_EQ(one.Push(1, 0.0, 1), 0u);
  EXPECT_EQ(one.Push(2, kPeriod, 1), 1u);
  EXPECT_EQ(Drain(&one, 1.0, 0.25, &dropped), (std::vector<int>{2}));
  EXPECT_EQ(dropped, 0u);
  EXPECT_THROW(one.Push(3, 0.0, 0), std::invalid_argument);
}

TEST(FrameQueue, TooOldFramesGoWhenANewerOneWaits) {
  FrameQueue<int> q;
  for (int i = 0; i < 6; ++i) q.Push(i, i * 0.1, 8);  // received at 0, 0.1, ..., 0.5 s
  int item = -1;
  size_t dropped = 0;
  // At 0.62 s, frames 0 (0.62 s old) and 1 (0.52 s) exceed 0.5 s.
  ASSERT_TRUE(q.Pop(0.62, 0.5, &item, &dropped));
  EXPECT_EQ(item, 2);
  EXPECT_EQ(dropped, 2u);
  // Exactly at the bound: kept.
  ASSERT_TRUE(q.Pop(0.8, 0.5, &item, &dropped));
  EXPECT_EQ(item, 3);
  EXPECT_EQ(dropped, 0u);
  // All too old: the newest is still taken, never none.
  ASSERT_TRUE(q.Pop(100.0, 0.5, &item, &dropped));
  EXPECT_EQ(item, 5);
  EXPECT_EQ(dropped, 1u);
  EXPECT_TRUE(q.empty());
  // No bound (0): nothing goes for its age.
  for (int i = 0; i < 4; ++i) q.Push(i, 0.0, 8);
  EXPECT_EQ(Drain(&q, 100.0, 0.0, &dropped), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(dropped, 0u);
}

TEST(FrameQueue, MovesItsFrames) {
  FrameQueue<std::unique_ptr<int>> q;
  q.Push(std::make_unique<int>(1), 0.0, 2);
  q.Push(std::make_unique<int>(2), 0.0, 2);
  std::unique_ptr<int> item;
  ASSERT_TRUE(q.Pop(0.0, 0.25, &item));
  ASSERT_TRUE(item);
  EXPECT_EQ(*item, 1);
}

// A 30 fps stream into a mapping thread of 25 ms per frame, but 110 ms for a
// keyframe creation and the first update after it (frames 10 and 11): the
// events in time order, as the node sees them. Returns the frames mapped
// and counts the drops; `latency_max`: the longest wait plus processing.
std::vector<int> Replay(size_t capacity, double max_age, int frames, size_t* dropped,
                        double* latency_max) {
  FrameQueue<int> q;
  std::vector<int> mapped;
  std::vector<double> received(static_cast<size_t>(frames));
  *dropped = 0;
  *latency_max = 0;
  double busy_until = 0;  // the mapping thread is free from then on
  int next = 0;
  while (next < frames || !q.empty()) {
    const double arrival = next < frames ? next * kPeriod : 1e30;
    if (!q.empty() && busy_until <= arrival) {
      int item = -1;
      size_t n = 0;
      if (!q.Pop(busy_until, max_age, &item, &n)) {
        ADD_FAILURE() << "Pop found nothing in a non-empty queue";
        break;
      }
      *dropped += n;
      const double cost = (item == 10 || item == 11) ? 0.110 : 0.025;
      busy_until += cost;
      *latency_max = std::max(*latency_max, busy_until - received[static_cast<size_t>(item)]);
      mapped.push_back(item);
      continue;
    }
    received[static_cast<size_t>(next)] = arrival;
    *dropped += q.Push(next, arrival, capacity);
    if (busy_until < arrival) busy_until = arrival;  // idle until this frame
    ++next;
  }
  return mapped;
}

TEST(FrameQueue, DefaultCarriesAKeyframeSpikeAt30Fps) {
  size_t dropped = 0;
  double latency_max = 0;
  // One frame of queue (the old default) drops frames during the spike.
  const std::vector<int> one = Replay(1, 0.25, 60, &dropped, &latency_max);
  EXPECT_GE(dropped, 2u);  // 2 of the frames that arrive in the 220 ms
  EXPECT_EQ(one.size() + dropped, 60u);
  // The default (8 frames, 0.25 s) drops none, in order, bounded latency.
  const std::vector<int> deep = Replay(8, 0.25, 60, &dropped, &latency_max);
  EXPECT_EQ(dropped, 0u);
  ASSERT_EQ(deep.size(), 60u);
  for (int i = 0; i < 60; ++i) EXPECT_EQ(deep[static_cast<size_t>(i)], i);
  EXPECT_LE(latency_max, 0.25 + 0.110);
  // A tighter age bound drops again, the oldest frames first, and
  // keeps the latency under it.
  const std::vector<int> tight = Replay(8, 0.1, 60, &dropped, &latency_max);
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(tight.size() + dropped, 60u);
  EXPECT_LE(latency_max, 0.1 + 0.110 + 1e-9);
  for (size_t i = 1; i < tight.size(); ++i) EXPECT_LT(tight[i - 1], tight[i]);
}

}  // namespace
}  // namespace ros_node
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
