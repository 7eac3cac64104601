// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The depths of map_update_top's m_axi ports, in elements of each port's
// type: ONE source for the INTERFACE pragmas (map_update_top.cpp, macros
// expanded before FDM_HLS stringizes them) and the testbench, which
// allocates every buffer at exactly these depths, as Vitis co-simulation's
// wrapper copies `depth` elements in and out of each pointer
// (hw/hls/vitis_flow_check.py checks both against the pragmas).
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_PORT_DEPTHS_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_PORT_DEPTHS_H_

#include "kernel_config.h"

/// map_in / map_out: 3 64-bit words per point, 752 x 480 points.
#define FDM_PORT_DEPTH_MAP 1082880
/// keyframe_image / frame_image: 8 pixels per 64-bit word, 752 x 480 pixels.
#define FDM_PORT_DEPTH_IMAGE 45120
/// params / stats: 64 32-bit words (256-byte blocks).
#define FDM_PORT_DEPTH_BLOCK 64

namespace fdm {

constexpr long kPortDepthMap = FDM_PORT_DEPTH_MAP;
constexpr long kPortDepthImage = FDM_PORT_DEPTH_IMAGE;
constexpr int kPortDepthBlock = FDM_PORT_DEPTH_BLOCK;

static_assert(kPortDepthMap >= 3L * kMaxWidth * kMaxHeight,
              "FDM_PORT_DEPTH_MAP must hold the largest map (raise it with MAX_SIZE)");
static_assert(kPortDepthImage >= (static_cast<long>(kMaxWidth) * kMaxHeight + 7) / 8,
              "FDM_PORT_DEPTH_IMAGE must hold the largest image (raise it with MAX_SIZE)");

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_PORT_DEPTHS_H_
