// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Subpixel Intensity Calculation (paper section 4.1): bilinear interpolation
// from the 4 pixels around a floating-point position (LSD-SLAM's
// getInterpolatedElement).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_

#include <cstdint>

#include "fdm_stream.h"
#include "hls_pragma.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// dxdy*p11 + (dy-dxdy)*p01 + (dx-dxdy)*p10 + (1-dx-dy+dxdy)*p00, summed
/// left to right, dxdy = dx*dy. T: float, or the host's float vector lanes
/// (scan_lanes.cpp: one sample per lane, the same operations).
template <typename T>
FDM_LANE_INLINE T Bilinear(T p00, T p10, T p01, T p11, T dx, T dy) {
  const T dxdy = dx * dy;
  return dxdy * p11 + (dy - dxdy) * p01 + (dx - dxdy) * p10 + (1.0f - dx - dy + dxdy) * p00;
}

/// Bilinear of the four cached pixels.
inline float InterpolateCachedPixels(const CachedPixels& c) {
  return Bilinear(static_cast<float>(c.p00), static_cast<float>(c.p10), static_cast<float>(c.p01),
                  static_cast<float>(c.p11), c.dx, c.dy);
}

/// Bilinear of the keyframe at the absolute position (x, y) from the patch
/// centred on the integer pixel (u, v): the same arithmetic as on the whole
/// image (ix = (int)x, dx = x - ix).
inline float InterpolatePatch(const KeyframePatch& patch, int u, int v, float x, float y) {
  const int ix = static_cast<int>(x);
  const int iy = static_cast<int>(y);
  const float dx = x - static_cast<float>(ix);
  const float dy = y - static_cast<float>(iy);
  // Patch coordinates; the callers' bounds checks keep them inside, the clamp
  // only guards the memory (it never changes a result under those checks).
  int c = ix - u + kPatchRadius;
  int r = iy - v + kPatchRadius;
  c = c < 0 ? 0 : (c > kPatchSize - 2 ? kPatchSize - 2 : c);
  r = r < 0 ? 0 : (r > kPatchSize - 2 ? kPatchSize - 2 : r);
  return Bilinear(static_cast<float>(patch.px[r][c]), static_cast<float>(patch.px[r][c + 1]),
                  static_cast<float>(patch.px[r + 1][c]),
                  static_cast<float>(patch.px[r + 1][c + 1]), dx, dy);
}

/// The streaming unit: CachedPixels in, Sample out, until the end token;
/// float or fixed (Sample::q) by the parameter block's datapath.
void SubpixelIntensity(const ParamBlock p, hls::stream<CachedPixels>& in,
                       hls::stream<Sample>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SUBPIXEL_INTENSITY_H_
