// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// StampPairing (src/ros/stamp_pairing.h): images with their camera_info by
// stamp, and camera_info stamped ahead of or behind the images, which
// stalled message_filters' exact-time synchronizer.
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "stamp_pairing.h"

namespace fdm {
namespace ros_node {
namespace {

using Pairing = StampPairing<std::string, int64_t>;
constexpr int64_t kMs = 1000000;  // ns
constexpr int64_t kPeriod = 33 * kMs;

Pairing Make() { return Pairing(32, 64, 2000 * kMs, 2000 * kMs); }

// Publishes n frames (image, then its camera_info shifted by info_shift)
// and returns every pair delivered.
std::vector<Pairing::Pair> Stream(Pairing* p, int first, int n, int64_t info_shift,
                                  bool info_first = false) {
  std::vector<Pairing::Pair> all;
  auto add = [&](std::vector<Pairing::Pair> got) {
    for (auto& x : got) all.push_back(std::move(x));
  };
  for (int i = first; i < first + n; ++i) {
    const int64_t t = 1000 * kMs + i * kPeriod;
    if (info_first) add(p->AddInfo(t + info_shift, t + info_shift));
    add(p->AddImage(t, "image" + std::to_string(i)));
    if (!info_first) add(p->AddInfo(t + info_shift, t + info_shift));
  }
  return all;
}

TEST(StampPairing, EqualStampsPairExactlyInEitherOrder) {
  for (bool info_first : {false, true}) {
    Pairing p = Make();
    const auto pairs = Stream(&p, 0, 20, 0, info_first);
    ASSERT_EQ(pairs.size(), 20u);
    for (size_t i = 0; i < pairs.size(); ++i) {
      EXPECT_TRUE(pairs[i].exact);
      EXPECT_EQ(pairs[i].image, "image" + std::to_string(i));
      EXPECT_EQ(pairs[i].info, pairs[i].image_stamp);
    }
    EXPECT_EQ(p.waiting(), 0u);
    EXPECT_EQ(p.dropped(), 0u);
  }
}

// The bug: camera_info stamped 370 ms ahead of the images. An exact-time
// synchronizer never paired these; every image must now be mapped, with the
// latest camera_info stamped before it.
TEST(StampPairing, CameraInfoAheadPairsWithTheLatestNotAhead) {
  Pairing p = Make();
  const int64_t shift = 370 * kMs;
  const auto pairs = Stream(&p, 0, 60, shift);
  // The first images have no camera_info before them: dropped.
  const int without = static_cast<int>(shift / kPeriod) + 1;
  ASSERT_EQ(static_cast<int>(pairs.size()), 60 - without);
  EXPECT_EQ(p.dropped(), static_cast<uint64_t>(without));
  for (const auto& x : pairs) {
    EXPECT_FALSE(x.exact);
    EXPECT_LT(x.info_stamp, x.image_stamp);
    EXPECT_LT(x.image_stamp - x.info_stamp, kPeriod + 1);  // the latest one before it
  }
  // Stamps fixed: exact pairs again. The first image, still taken as
  // mis-stamped, pairs at once with the latest camera_info before it; its
  // own camera_info ends that, and every later image waits for its own.
  const auto fixed = Stream(&p, 60, 10, 0);
  ASSERT_EQ(fixed.size(), 10u);
  EXPECT_FALSE(fixed[0].exact);
  for (size_t i = 1; i < fixed.size(); ++i) EXPECT_TRUE(fixed[i].exact) << i;
  EXPECT_EQ(p.waiting(), 0u);
}

TEST(StampPairing, CameraInfoBehindPairsOnceANewerOneArrivesThenAtOnce) {
  Pairing p = Make();
  const int64_t shift = -370 * kMs;
  std::vector<size_t> delivered;  // pairs delivered after each frame
  std::vector<Pairing::Pair> pairs;
  for (int i = 0; i < 60; ++i) {
    auto got = Stream(&p, i, 1, shift);
    delivered.push_back(got.size());
    pairs.insert(pairs.end(), got.begin(), got.end());
  }
  // The first images wait until a camera_info stamped after them proves
  // that their own will not come (the offset, 12 frames); from the first
  // inexact pair on, each image pairs as it arrives: nothing waits, none
  // is lost, and the frames are not delayed by the offset.
  const int proof = static_cast<int>(370 * kMs / kPeriod) + 1;
  for (int i = 0; i < proof - 1; ++i) EXPECT_EQ(delivered[i], 0u) << i;
  for (int i = proof + 1; i < 60; ++i) EXPECT_EQ(delivered[i], 1u) << i;
  EXPECT_EQ(pairs.size(), 60u);
  EXPECT_EQ(p.waiting(), 0u);
  EXPECT_EQ(p.dropped(), 0u);
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(pairs[i].image, "image" + std::to_string(i));  // in order
    EXPECT_FALSE(pairs[i].exact);
    EXPECT_LE(pairs[i].info_stamp, pairs[i].image_stamp);
    EXPECT_LE(pairs[i].image_stamp - pairs[i].info_stamp, 370 * kMs + kPeriod);
  }
  // Stamps fixed: exact pairs again after at most one.
  const auto fixed = Stream(&p, 60, 10, 0);
  ASSERT_EQ(fixed.size(), 10u);
  for (size_t i = 1; i < fixed.size(); ++i) EXPECT_TRUE(fixed[i].exact) << i;
}

TEST(StampPairing, NoCameraInfoDropsImagesBoundedAndPairsNothing) {
  Pairing p = Make();
  std::vector<Pairing::Pair> pairs;
  for (int i = 0; i < 200; ++i) {
    auto got = p.AddImage(1000 * kMs + i * kPeriod, "x");
    pairs.insert(pairs.end(), got.begin(), got.end());
  }
  EXPECT_TRUE(pairs.empty());
  EXPECT_LE(p.waiting(), 32u);
  EXPECT_EQ(p.dropped() + p.waiting(), 200u);
  // A camera_info seconds behind the waiting images (a jump back) pairs nothing.
  const auto late = p.AddInfo(1000 * kMs + 100 * kPeriod, 1);
  EXPECT_TRUE(late.empty());
}

TEST(StampPairing, ALoopedBagStartsOver) {
  Pairing p = Make();
  EXPECT_EQ(Stream(&p, 0, 100, 0).size(), 100u);
  // Back to the start: the old camera_infos must not pair with the new images.
  const auto again = Stream(&p, 0, 20, 0);
  ASSERT_EQ(again.size(), 20u);
  for (const auto& x : again) EXPECT_TRUE(x.exact);
}

}  // namespace
}  // namespace ros_node
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
