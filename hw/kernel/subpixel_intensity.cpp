// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "subpixel_intensity.h"

#include "datapath.h"
#include "fixed_scan.h"
#include "hls_pragma.h"

namespace fdm {

void SubpixelIntensity(const ParamBlock p, hls::stream<CachedPixels>& in,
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
