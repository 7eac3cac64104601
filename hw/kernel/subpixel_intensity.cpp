// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "subpixel_intensity.h"

#include "datapath.h"
#include "fixed_scan.h"
#include "hls_pragma.h"

namespace fdm {

float Bilinear(float p00, float p10, float p01, float p11, float dx, float dy) {
  const float dxdy = dx * dy;
  return dxdy * p11 + (dy - dxdy) * p01 + (dx - dxdy) * p10 + (1.0f - dx - dy + dxdy) * p00;
}

float InterpolateCachedPixels(const CachedPixels& c) {
  return Bilinear(static_cast<float>(c.p00), static_cast<float>(c.p10), static_cast<float>(c.p01),
                  static_cast<float>(c.p11), c.dx, c.dy);
}

float InterpolatePatch(const KeyframePatch& patch, int u, int v, float x, float y) {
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

void SubpixelIntensity(const ParamBlock& p, hls::stream<CachedPixels>& in,
                       hls::stream<Sample>& out) {
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
Loop_Samples:
  for (int i = 0; i < kMaxSampleTokens; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 1 max = 100000)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    const CachedPixels c = in.read();
    Sample s;
    s.end = c.end;
    s.last = c.last;
    s.value = c.end || fixed ? 0.0f : InterpolateCachedPixels(c);
    s.q = static_cast<int16_t>(c.end || !fixed ? 0 : FixedInterpolateCachedPixels(c));
    out.write(s);
    if (c.end) break;
  }
}

}  // namespace fdm
