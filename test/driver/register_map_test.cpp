// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The driver's register map (src/driver/register_map.h) agrees with the
// offsets the kernel writes next to its INTERFACE pragmas
// (hw/kernel/register_offsets.h) and with the Vitis HLS layout rules
// (ap_ctrl_hs block, 64-bit pointers at a 12-byte stride from 0x10, in the
// parameter order of map_update_top).
#include <gtest/gtest.h>

#include <set>

#include "hw/kernel/register_offsets.h"
#include "src/driver/register_map.h"

namespace fdm {
namespace {

TEST(RegisterMap, ControlBlockAgreesWithKernel) {
  EXPECT_EQ(regs::kApCtrl, kernel_regs::kControl);
  EXPECT_EQ(regs::kGie, kernel_regs::kGlobalInterruptEnable);
  EXPECT_EQ(regs::kIer, kernel_regs::kInterruptEnable);
  EXPECT_EQ(regs::kIsr, kernel_regs::kInterruptStatus);
  EXPECT_EQ(regs::kApStart, kernel_regs::kControlStart);
  EXPECT_EQ(regs::kApDone, kernel_regs::kControlDone);
  EXPECT_EQ(regs::kApIdle, kernel_regs::kControlIdle);
  EXPECT_EQ(regs::kApReady, kernel_regs::kControlReady);
  EXPECT_EQ(regs::kAutoRestart, kernel_regs::kControlAutoRestart);
  EXPECT_EQ(regs::kIrqDone, kernel_regs::kInterruptDone);
  EXPECT_EQ(regs::kIrqReady, kernel_regs::kInterruptReady);
  EXPECT_EQ(regs::kWindowBytes, kernel_regs::kWindowBytes);
}

TEST(RegisterMap, PointerArgumentsAgreeWithKernel) {
  using regs::Arg;
  EXPECT_EQ(regs::ArgLo(Arg::kMapIn), kernel_regs::kMapInLow);
  EXPECT_EQ(regs::ArgHi(Arg::kMapIn), kernel_regs::kMapInHigh);
  EXPECT_EQ(regs::ArgLo(Arg::kMapOut), kernel_regs::kMapOutLow);
  EXPECT_EQ(regs::ArgHi(Arg::kMapOut), kernel_regs::kMapOutHigh);
  EXPECT_EQ(regs::ArgLo(Arg::kKeyframeImage), kernel_regs::kKeyframeImageLow);
  EXPECT_EQ(regs::ArgHi(Arg::kKeyframeImage), kernel_regs::kKeyframeImageHigh);
  EXPECT_EQ(regs::ArgLo(Arg::kFrameImage), kernel_regs::kFrameImageLow);
  EXPECT_EQ(regs::ArgHi(Arg::kFrameImage), kernel_regs::kFrameImageHigh);
  EXPECT_EQ(regs::ArgLo(Arg::kParams), kernel_regs::kParamsLow);
  EXPECT_EQ(regs::ArgHi(Arg::kParams), kernel_regs::kParamsHigh);
  EXPECT_EQ(regs::ArgLo(Arg::kStats), kernel_regs::kStatsLow);
  EXPECT_EQ(regs::ArgHi(Arg::kStats), kernel_regs::kStatsHigh);
}

TEST(RegisterMap, HlsLayoutRules) {
  std::set<uint32_t> used = {regs::kApCtrl, regs::kGie, regs::kIer, regs::kIsr};
  for (int a = 0; a < regs::kNumArgs; ++a) {
    const auto arg = static_cast<regs::Arg>(a);
    EXPECT_EQ(regs::ArgLo(arg), 0x10u + 12u * a) << regs::ArgName(arg);
    EXPECT_EQ(regs::ArgHi(arg), regs::ArgLo(arg) + 4) << regs::ArgName(arg);
    EXPECT_EQ(regs::ArgLo(arg) % 4, 0u);
    EXPECT_TRUE(used.insert(regs::ArgLo(arg)).second) << "overlap at " << regs::ArgName(arg);
    EXPECT_TRUE(used.insert(regs::ArgHi(arg)).second) << "overlap at " << regs::ArgName(arg);
    EXPECT_LT(regs::ArgHi(arg) + 4, regs::kWindowBytes + 1);
  }
  EXPECT_EQ(regs::kPointerBits, 64);
  EXPECT_EQ(regs::kApCtrlWritable, regs::kApStart | regs::kAutoRestart);
  EXPECT_STREQ(regs::ArgName(regs::Arg::kFrameImage), "frame_image");
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
