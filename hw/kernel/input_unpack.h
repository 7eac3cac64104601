// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Input Memory Controller and Unpack (paper section 4.1): reads the
// parameter block once and loads the new frame into the on-chip frame cache
// (the caches are updated first), both before the dataflow region; then, as
// the region's first process, burst-reads keyframe pixels and map points
// and streams them in raster order, the pixels kPatchRadius rows (+ kPatchRadius pixels) ahead of the
// map points, as the Keypoint and Gradient Check consumes them.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_

#include <cstdint>

#include "axi_words.h"
#include "fdm_stream.h"
#include "frame_cache.h"
#include "kernel_config.h"
#include "map_point.h"
#include "param_block.h"

namespace fdm {

/// The point as it enters the pipeline: the per-update flags (all but
/// kPointFlagValid) cleared and the outcome reset to kNotVisited.
inline MapPoint UnpackPoint(const MapPoint& in) {
  MapPoint p = in;
  p.flags = static_cast<uint8_t>(p.flags & kPointFlagValid);
  p.outcome = static_cast<uint8_t>(PointOutcome::kNotVisited);
  return p;
}

/// Reads *params once, before the dataflow region: every unit then takes
/// this register copy (a read-only scalar argument of the region), not a
/// FIFO of its own.
/// The parameter block from its 64 32-bit words (one burst of gmem_param).
constexpr int kParamBlockWords = static_cast<int>(sizeof(ParamBlock) / 4);
ParamBlock ReadParams(const uint32_t* params);

// LoadFrameCache (frame_cache.h) runs before the dataflow region
// (map_update_top), so the Cache Request Handler reads a finished cache in
// any order and the cache is a single buffer (no ping-pong between two
// dataflow processes).

/// The Input Memory Controller: plain unconditional read loops (II 1), one
/// per m_axi port, so that the reads become bursts; each feeds a stream of
/// the port's 64-bit words in address order.
/// map_in: 3 words per point (axi_words.h).
void ReadMapWords(const ParamBlock p, const AxiWord* map_in, hls::stream<AxiWord>& map_words);
/// keyframe_image: 8 pixels per word, (width * height + 7) / 8 words.
void ReadKeyframeWords(const ParamBlock p, const AxiWord* keyframe_image,
                       hls::stream<AxiWord>& kf_words);

/// The Unpack unit: the two word streams to pixels and map points.
void InputUnpack(const ParamBlock p, hls::stream<AxiWord>& map_words,
                 hls::stream<AxiWord>& kf_words, hls::stream<uint8_t>& kf_pixels,
                 hls::stream<MapPoint>& points);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_
