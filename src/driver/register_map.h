// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The s_axilite register map of map_update_top (hw/kernel/map_update_top.h)
// as Vitis HLS generates it for ap_ctrl_hs with 64-bit m_axi pointer
// arguments (the layout of the generated x<top>_hw.h). The only place in
// the driver where offsets appear; test/driver/register_map_test.cpp checks
// it against the offsets the kernel writes next to its INTERFACE pragmas
// (hw/kernel/register_offsets.h).
//
// 0x00 : Control signals
//        bit 0  - ap_start (Read/Write/COH: cleared when the core accepts it)
//        bit 1  - ap_done (Read/COR: cleared when this register is read)
//        bit 2  - ap_idle (Read)
//        bit 3  - ap_ready (Read/COR)
//        bit 7  - auto_restart (Read/Write)
//        others - reserved
// 0x04 : Global Interrupt Enable Register
//        bit 0  - Global Interrupt Enable (Read/Write)
// 0x08 : IP Interrupt Enable Register (Read/Write)
//        bit 0  - enable ap_done interrupt
//        bit 1  - enable ap_ready interrupt
// 0x0c : IP Interrupt Status Register (Read/TOW: writing 1 toggles the bit;
//        some HLS versions clear it on read instead - the driver handles both)
//        bit 0  - ap_done
//        bit 1  - ap_ready
// 0x10 : map_in          bits 31..0    0x14 : map_in bits 63..32          0x18 : reserved
// 0x1c : map_out         bits 31..0    0x20 : map_out bits 63..32         0x24 : reserved
// 0x28 : keyframe_image  bits 31..0    0x2c : keyframe_image bits 63..32  0x30 : reserved
// 0x34 : frame_image     bits 31..0    0x38 : frame_image bits 63..32     0x3c : reserved
// 0x40 : params          bits 31..0    0x44 : params bits 63..32          0x48 : reserved
// 0x4c : stats           bits 31..0    0x50 : stats bits 63..32           0x54 : reserved
// (SC = Self Clear, COR = Clear on Read, TOW = Toggle on Write, COH = Clear on Handshake)
//
// The core's identification is not a register: an HLS s_axilite block has
// no constant read-only register (an output scalar holds a value only once
// the core has run), so the core writes two words into every stats block
// instead (hw/kernel/update_stats.h: core_id at byte 28, core_max_size at
// byte 160, formerly reserved and zero; encoding in hw/kernel/core_id.h),
// and FpgaBackend runs one small identification update at open to read
// them (src/driver/core_identification.h). The register map is unchanged.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_REGISTER_MAP_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_REGISTER_MAP_H_

#include <cstdint>

namespace fdm {
namespace regs {

constexpr uint32_t kApCtrl = 0x00;
constexpr uint32_t kGie = 0x04;
constexpr uint32_t kIer = 0x08;
constexpr uint32_t kIsr = 0x0c;

// kApCtrl bits.
constexpr uint32_t kApStart = 1u << 0;
constexpr uint32_t kApDone = 1u << 1;
constexpr uint32_t kApIdle = 1u << 2;
constexpr uint32_t kApReady = 1u << 3;
constexpr uint32_t kAutoRestart = 1u << 7;
/// Bits of kApCtrl a write changes (the rest are read-only status).
constexpr uint32_t kApCtrlWritable = kApStart | kAutoRestart;

// kGie bit.
constexpr uint32_t kGieEnable = 1u << 0;

// kIer / kIsr bits.
constexpr uint32_t kIrqDone = 1u << 0;
constexpr uint32_t kIrqReady = 1u << 1;
constexpr uint32_t kIrqMask = kIrqDone | kIrqReady;

/// A 64-bit pointer argument: lo word, hi word, then a reserved word
/// (12-byte stride).
constexpr uint32_t kArgBase = 0x10;
constexpr uint32_t kArgStride = 12;
constexpr uint32_t kArgHiOffset = 4;  ///< hi word relative to the lo word
constexpr int kPointerBits = 64;

/// Argument order = parameter order of map_update_top.
enum class Arg : int {
  kMapIn = 0,
  kMapOut = 1,
  kKeyframeImage = 2,
  kFrameImage = 3,
  kParams = 4,
  kStats = 5,
};
constexpr int kNumArgs = 6;

constexpr uint32_t ArgLo(Arg a) { return kArgBase + kArgStride * static_cast<uint32_t>(a); }
constexpr uint32_t ArgHi(Arg a) { return ArgLo(a) + kArgHiOffset; }

constexpr const char* ArgName(Arg a) {
  switch (a) {
    case Arg::kMapIn:
      return "map_in";
    case Arg::kMapOut:
      return "map_out";
    case Arg::kKeyframeImage:
      return "keyframe_image";
    case Arg::kFrameImage:
      return "frame_image";
    case Arg::kParams:
      return "params";
    case Arg::kStats:
      return "stats";
  }
  return "?";
}

/// End of the last register (exclusive) and the window HLS generates
/// (C_S_AXI_CONTROL_ADDR_WIDTH = 7 -> 128 bytes). The UIO map is usually
/// larger (the address editor's 64 KiB); it must be at least kWindowBytes.
constexpr uint32_t kLastRegisterEnd = ArgLo(Arg::kStats) + kArgStride;
constexpr uint32_t kWindowBytes = 0x80;

static_assert(ArgLo(Arg::kMapIn) == 0x10, "first argument at 0x10");
static_assert(ArgLo(Arg::kMapOut) == 0x1c, "12-byte stride");
static_assert(ArgLo(Arg::kStats) == 0x4c, "six pointer arguments");
static_assert(kLastRegisterEnd <= kWindowBytes, "registers fit the window");

}  // namespace regs
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_REGISTER_MAP_H_
