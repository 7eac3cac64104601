// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The s_axilite register map Vitis HLS assigns to map_update_top
// (bundle "control", ap_ctrl_hs; every argument is a 64-bit m_axi address
// with offset=slave, so each takes 12 bytes: low word, high word, reserved).
// The same layout is written next to the INTERFACE pragmas in
// map_update_top.cpp; src/driver/register_map.h mirrors it and a driver test
// checks the two agree.
//
//   0x00 control   bit 0 ap_start, 1 ap_done (clear on read), 2 ap_idle,
//                  3 ap_ready, 7 auto_restart
//   0x04 GIE       global interrupt enable (bit 0)
//   0x08 IER       IP interrupt enable (bit 0 ap_done, bit 1 ap_ready)
//   0x0C ISR       IP interrupt status (toggle on write)
//   0x10 map_in          [31:0]   0x14 [63:32]
//   0x1C map_out         [31:0]   0x20 [63:32]
//   0x28 keyframe_image  [31:0]   0x2C [63:32]
//   0x34 frame_image     [31:0]   0x38 [63:32]
//   0x40 params          [31:0]   0x44 [63:32]
//   0x4C stats           [31:0]   0x50 [63:32]
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_REGISTER_OFFSETS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_REGISTER_OFFSETS_H_

#include <cstdint>

namespace fdm {
namespace kernel_regs {

constexpr uint32_t kControl = 0x00;
constexpr uint32_t kGlobalInterruptEnable = 0x04;
constexpr uint32_t kInterruptEnable = 0x08;
constexpr uint32_t kInterruptStatus = 0x0C;
constexpr uint32_t kMapInLow = 0x10;
constexpr uint32_t kMapInHigh = 0x14;
constexpr uint32_t kMapOutLow = 0x1C;
constexpr uint32_t kMapOutHigh = 0x20;
constexpr uint32_t kKeyframeImageLow = 0x28;
constexpr uint32_t kKeyframeImageHigh = 0x2C;
constexpr uint32_t kFrameImageLow = 0x34;
constexpr uint32_t kFrameImageHigh = 0x38;
constexpr uint32_t kParamsLow = 0x40;
constexpr uint32_t kParamsHigh = 0x44;
constexpr uint32_t kStatsLow = 0x4C;
constexpr uint32_t kStatsHigh = 0x50;
/// Size of the register window (next free offset, rounded up as Vitis does).
constexpr uint32_t kWindowBytes = 0x80;

/// Control register bits (ap_ctrl_hs).
constexpr uint32_t kControlStart = 1u << 0;
constexpr uint32_t kControlDone = 1u << 1;
constexpr uint32_t kControlIdle = 1u << 2;
constexpr uint32_t kControlReady = 1u << 3;
constexpr uint32_t kControlAutoRestart = 1u << 7;
/// IER / ISR bits.
constexpr uint32_t kInterruptDone = 1u << 0;
constexpr uint32_t kInterruptReady = 1u << 1;

}  // namespace kernel_regs
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_REGISTER_OFFSETS_H_
