// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Input Memory Controller and Unpack (paper section 4.1): reads the
// parameter block once and hands a copy to every unit; loads the new frame
// into the on-chip frame cache (the caches are updated first); then
// burst-reads keyframe pixels and map points and streams them in raster
// order, the pixels kPatchRadius rows (+ kPatchRadius pixels) ahead of the
// map points, as the Keypoint and Gradient Check consumes them.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_

#include <cstdint>

#include "fdm_stream.h"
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

/// Reads *params once and hands a copy to each unit (one FIFO per unit, so
/// the dataflow region has a single reader of the m_axi port).
void ReadParams(const ParamBlock* params, hls::stream<ParamBlock>& to_unpack,
                hls::stream<ParamBlock>& to_gradient, hls::stream<ParamBlock>& to_epl,
                hls::stream<ParamBlock>& to_scan_gen, hls::stream<ParamBlock>& to_cache,
                hls::stream<ParamBlock>& to_lpu, hls::stream<ParamBlock>& to_new_depth,
                hls::stream<ParamBlock>& to_integration, hls::stream<ParamBlock>& to_fill_holes,
                hls::stream<ParamBlock>& to_regularize, hls::stream<ParamBlock>& to_pack);

/// The Input Memory Controller + Unpack unit.
void InputUnpack(hls::stream<ParamBlock>& params, const MapPoint* map_in,
                 const uint8_t* keyframe_image, const uint8_t* frame_image,
                 uint8_t frame_cache[kMaxPixels], hls::stream<uint8_t>& kf_pixels,
                 hls::stream<MapPoint>& points);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_INPUT_UNPACK_H_
