// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Subpixel Intensity Calculation (paper section 4.1): bilinear interpolation
// from the 4 pixels around a floating-point position (LSD-SLAM's
// getInterpolatedElement).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_

#include <cstdint>

#include "fdm_stream.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// dxdy*p11 + (dy-dxdy)*p01 + (dx-dxdy)*p10 + (1-dx-dy+dxdy)*p00, summed
/// left to right, dxdy = dx*dy.
float Bilinear(float p00, float p10, float p01, float p11, float dx, float dy);

/// Bilinear of the four cached pixels.
float InterpolateCachedPixels(const CachedPixels& c);

/// Bilinear of the keyframe at the absolute position (x, y) from the patch
/// centred on the integer pixel (u, v): the same arithmetic as on the whole
/// image (ix = (int)x, dx = x - ix).
float InterpolatePatch(const KeyframePatch& patch, int u, int v, float x, float y);

/// The streaming unit: CachedPixels in, Sample out, until the end token;
/// float or fixed (Sample::q) by the parameter block's datapath.
void SubpixelIntensity(const ParamBlock& p, hls::stream<CachedPixels>& in,
                       hls::stream<Sample>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_
