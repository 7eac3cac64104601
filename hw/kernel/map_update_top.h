// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The accelerator's top function: one keyframe map update (DESIGN.md
// section 3). Interface only; the units live in their own files.
//
// Arguments (all m_axi pointers into DMA memory; s_axilite holds their
// 64-bit addresses and the ap_ctrl_hs control register, see
// src/driver/register_map.h for the offsets). The data ports move 64-bit
// words with explicit packing (axi_words.h); the bytes are the DMA format:
//   map_in          width*height MapPoint (3 words each), the keyframe map before
//                   the update (read only)
//   map_out         width*height MapPoint (3 words each), the updated map (write
//                   only; never aliases map_in)
//   keyframe_image  width*height uint8 (8 per word), the keyframe image
//   frame_image     width*height uint8 (8 per word), the new frame (cached on chip)
//   params          one ParamBlock as 64 32-bit words
//   stats           one UpdateStats as 64 32-bit words, written last
// (the two blocks on 32-bit ports: a 256-byte struct port would be
// aggregated to a 2048-bit m_axi bus, wider than AXI4 allows)
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_

#include <cstdint>

#include "axi_words.h"
#include "kernel_config.h"
#include "map_point.h"
#include "param_block.h"
#include "update_stats.h"

namespace fdm {

void map_update_top(const AxiWord* map_in, AxiWord* map_out, const AxiWord* keyframe_image,
                    const AxiWord* frame_image, const uint32_t* params, uint32_t* stats);

/// The top function on the C++ types of the DMA buffers (C-simulation and
/// emulation callers). The kernel reads and writes the words byte-wise
/// (memcpy) in C-simulation, so any MapPoint / uint8_t / ParamBlock /
/// UpdateStats buffer will do.
inline void RunMapUpdateTop(const MapPoint* map_in, MapPoint* map_out,
                            const uint8_t* keyframe_image, const uint8_t* frame_image,
                            const ParamBlock* params, UpdateStats* stats) {
  map_update_top(reinterpret_cast<const AxiWord*>(map_in), reinterpret_cast<AxiWord*>(map_out),
                 reinterpret_cast<const AxiWord*>(keyframe_image),
                 reinterpret_cast<const AxiWord*>(frame_image),
                 reinterpret_cast<const uint32_t*>(params), reinterpret_cast<uint32_t*>(stats));
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_MAP_UPDATE_TOP_H_
