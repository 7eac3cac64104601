// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The on-chip cache of the new frame, banked in 2-D by row and column parity
// (the paper partitions its cache in two dimensions): pixel (x, y) lives in
// bank [y & 1][x & 1] at (y >> 1) * half_width + (x >> 1), half_width =
// (width + 1) / 2. The four pixels of a bilinear sample, (ix, iy) (ix+1, iy)
// (ix, iy+1) (ix+1, iy+1), always fall in four different banks, and each
// bank is read at an address computed for that bank alone (constant bank
// indices after unrolling), so the Cache Request Handler's 4 reads per cycle
// are conflict-free by construction: one read per bank per cycle.
//
// Loaded before the dataflow region (map_update_top) from 64-bit words,
// 8 pixels per word; the 8 pixels of a word go to the two banks of their row
// parity (4 each, or fewer where a word wraps a row), 2 per cycle per
// dual-port bank: II = 2 per word, 4 pixels per cycle. Each bank's stores
// use a compile-time bank index (LoadFrameCache picks, per bank, the word's
// pixels that belong to it: 4 stores per bank per word); a bank index
// computed per pixel would make all 8 stores reach every bank (II 4).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FRAME_CACHE_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FRAME_CACHE_H_

#include <cstdint>

#include "axi_words.h"
#include "kernel_config.h"
#include "param_block.h"

namespace fdm {

static_assert(kMaxWidth % 2 == 0 && kMaxHeight % 2 == 0, "the banks split the maximum evenly");
constexpr int kFrameCacheBankPixels = (kMaxWidth / 2) * (kMaxHeight / 2);

/// [row parity][column parity][address]: a plain array, so that the
/// partition pragmas of map_update_top name it directly.
using FrameCache = uint8_t[2][2][kFrameCacheBankPixels];

/// Address of pixel (x, y) inside its bank.
inline int FrameCacheAddress(int half_width, int x, int y) { return (y >> 1) * half_width + (x >> 1); }

/// Loads the new frame (width*height pixels in 64-bit words) into the cache.
void LoadFrameCache(const ParamBlock& p, const AxiWord* frame_image, FrameCache& cache);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FRAME_CACHE_H_
