// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The accelerator's top function: one keyframe map update (DESIGN.md
// section 3). Interface only; the units live in their own files.
//
// Arguments (all m_axi pointers into DMA memory; s_axilite holds their
// 64-bit addresses and the ap_ctrl_hs control register, see
// src/driver/register_map.h for the offsets):
//   map_in          width*height MapPoint, the keyframe map before the update (read only)
//   map_out         width*height MapPoint, the updated map (write only; never aliases map_in)
//   keyframe_image  width*height uint8, the keyframe image
//   frame_image     width*height uint8, the new frame (cached on chip)
//   params          one ParamBlock
//   stats           one UpdateStats, written last
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_

#include <cstdint>

#include "kernel_config.h"
#include "map_point.h"
#include "param_block.h"
#include "update_stats.h"

namespace fdm {

void map_update_top(const MapPoint* map_in, MapPoint* map_out, const uint8_t* keyframe_image,
                    const uint8_t* frame_image, const ParamBlock* params, UpdateStats* stats);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_
