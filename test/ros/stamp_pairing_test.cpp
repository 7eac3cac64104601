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
  // Stamps fixed: exact pairs at once.
  const auto fixed = Stream(&p, 60, 10, 0);
  ASSERT_EQ(fixed.size(), 10u);
  for (const auto& x : fixed) EXPECT_TRUE(x.exact);
}

TEST(StampPairing, CameraInfoBehindPairsOnceANewerOneArrives) {
  Pairing p = Make();
  const int64_t shift = -370 * kMs;
  const auto pairs = Stream(&p, 0, 60, shift);
  // An image waits until a camera_info stamped after it proves that its own
  // will not come: the last ones are still waiting.
  const size_t waiting = p.waiting();
  EXPECT_EQ(pairs.size() + waiting, 60u);
  EXPECT_GE(waiting, static_cast<size_t>(370 * kMs / kPeriod) - 1);
  for (const auto& x : pairs) {
    EXPECT_FALSE(x.exact);
    EXPECT_LE(x.info_stamp, x.image_stamp);
    EXPECT_LT(x.image_stamp - x.info_stamp, kPeriod + 1);
  }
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
