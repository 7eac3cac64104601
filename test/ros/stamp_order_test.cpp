// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// StampOrder: the node's verdict on each frame's stamp (the bad_input
// rostest replays the same cases through the node).
#include "stamp_order.h"

#include <gtest/gtest.h>

namespace fdm {
namespace ros_node {
namespace {

using Kind = StampOrder::Verdict::Kind;

// Frames at 30 Hz from t0, each checked with the clock at its stamp and
// mapped.
double MapFrames(StampOrder* order, double t0, int n, const StampOrder::Limits& limits) {
  double t = t0;
  for (int i = 0; i < n; ++i, t += 1.0 / 30) {
    const StampOrder::Verdict v = order->Check(t, t, limits);
    EXPECT_EQ(v.kind, StampOrder::Verdict::kMap) << v.message;
    EXPECT_TRUE(v.message.empty()) << v.message;
    order->Accept(t);
  }
  return t - 1.0 / 30;
}

TEST(StampOrder, AStampFarAheadOfTheClockIsRefused) {
  StampOrder order;
  const StampOrder::Limits limits;
  const StampOrder::Verdict v = order.Check(1000 + 3600, 1000, limits);
  EXPECT_EQ(v.kind, Kind::kAhead);
  EXPECT_NE(v.message.find("s ahead of the clock"), std::string::npos) << v.message;
  // Without a clock (0) nothing is ahead of it.
  EXPECT_EQ(order.Check(1000 + 3600, 0, limits).kind, Kind::kMap);
}

TEST(StampOrder, ASingleStaleFrameIsDroppedAndTheMapKept) {
  StampOrder order;
  const StampOrder::Limits limits;
  const double last = MapFrames(&order, 100, 10, limits);
  // 5 s back while the clock goes on: out of order, not a jump.
  StampOrder::Verdict v = order.Check(last - 5, last + 0.01, limits);
  EXPECT_EQ(v.kind, Kind::kOutOfOrder);
  EXPECT_NE(v.message.find("while the clock did not jump back"), std::string::npos) << v.message;
  EXPECT_EQ(order.out_of_order(), 1u);
  // A small step back: dropped too.
  v = order.Check(last - 0.01, last + 0.02, limits);
  EXPECT_EQ(v.kind, Kind::kOutOfOrder);
  EXPECT_NE(v.message.find("not after the previous frame's"), std::string::npos) << v.message;
  // The next frame in line maps.
  EXPECT_EQ(order.Check(last + 0.03, last + 0.03, limits).kind, Kind::kMap);
}

TEST(StampOrder, AFrameBackInLineAfterOneStampedAheadGoesOn) {
  StampOrder order;
  const StampOrder::Limits limits;
  const double last = MapFrames(&order, 100, 10, limits);
  // One frame 9 s ahead (within max_ahead) maps, then the next is back in line.
  ASSERT_EQ(order.Check(last + 9, last + 0.03, limits).kind, Kind::kMap);
  order.Accept(last + 9);
  const StampOrder::Verdict v = order.Check(last + 0.07, last + 0.07, limits);
  EXPECT_EQ(v.kind, Kind::kMap);
  EXPECT_NE(v.message.find("the previous frame was stamped out of order; going on"),
            std::string::npos)
      << v.message;
  order.Accept(last + 0.07);
  EXPECT_EQ(order.Check(last + 0.1, last + 0.1, limits).kind, Kind::kMap);
}

TEST(StampOrder, AJumpBackResetsWithTheClockOrWhenFramesAgree) {
  const StampOrder::Limits limits;
  {
    // A looped bag (2 s): the clock jumps back with the stamps.
    StampOrder order;
    const double last = MapFrames(&order, 100, 60, limits);
    const StampOrder::Verdict v = order.Check(100, 100, limits);
    EXPECT_EQ(v.kind, Kind::kJump);
    EXPECT_TRUE(v.back);
    EXPECT_NE(v.message.find("(with the clock)"), std::string::npos) << v.message;
    (void)last;
  }
  {
    // A restarted source on a clock that goes on: kJumpAgreement frames.
    StampOrder order;
    const double last = MapFrames(&order, 100, 10, limits);
    double t = 50;
    for (int i = 1; i < StampOrder::kJumpAgreement; ++i, t += 1.0 / 30) {
      EXPECT_EQ(order.Check(t, last + i, limits).kind, Kind::kOutOfOrder) << i;
    }
    const StampOrder::Verdict v = order.Check(t, last + 10, limits);
    EXPECT_EQ(v.kind, Kind::kJump);
    EXPECT_NE(v.message.find("(several frames agree)"), std::string::npos) << v.message;
    order.Reset();
    order.Accept(t);
    EXPECT_EQ(order.Check(t + 1.0 / 30, last + 11, limits).kind, Kind::kMap);
  }
}

TEST(StampOrder, AJumpForwardBeyondTheLimitNeedsAgreement) {
  StampOrder order;
  StampOrder::Limits limits;
  limits.max_ahead = 1e6;
  const double last = MapFrames(&order, 100, 10, limits);
  EXPECT_EQ(order.Check(last + 120, last + 0.03, limits).kind, Kind::kOutOfOrder);
  EXPECT_EQ(order.Check(last + 120.03, last + 0.06, limits).kind, Kind::kOutOfOrder);
  const StampOrder::Verdict v = order.Check(last + 120.06, last + 0.09, limits);
  EXPECT_EQ(v.kind, Kind::kJump);
  EXPECT_FALSE(v.back);
}

}  // namespace
}  // namespace ros_node
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
