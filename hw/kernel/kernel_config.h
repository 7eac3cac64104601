// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Compile-time maxima of the accelerator. Run-time width and height come
// from the parameter block and must not exceed these.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_

namespace fdm {

constexpr int kMaxWidth = 752;   ///< EuRoC cam0
constexpr int kMaxHeight = 480;
constexpr int kMinWidth = 16;    ///< below this the 7-pixel borders leave nothing
constexpr int kMinHeight = 16;
constexpr int kMaxPixels = kMaxWidth * kMaxHeight;

static_assert(kMaxWidth >= 640 && kMaxHeight >= 480, "must hold VGA");
static_assert(kMaxWidth >= 752, "must hold EuRoC cam0");

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_CONFIG_H_
