// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "regularize_filter.h"

#include "hls_pragma.h"

namespace fdm {

void RegularizeFilter(const ParamBlock& p, hls::stream<MapPoint>& in,
                      hls::stream<MapPoint>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  MapWindowShifter s;  // line buffers + 5x5 shift register (kernel_types.h)
  // clang-format off
  FDM_HLS(ARRAY_PARTITION variable = s.line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = s.window.p complete dim = 0)
  // clang-format on

Loop_Rows:
  for (int yi = 0; yi < height + kFilterRadius; ++yi) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 18 max = 482)
    // clang-format on
  Loop_Columns:
    for (int xi = 0; xi < width + kFilterRadius; ++xi) {
      // clang-format off
      FDM_HLS(LOOP_TRIPCOUNT min = 18 max = 754)
      FDM_HLS(PIPELINE II = 5)
      // clang-format on
      if (xi < width) {
        s.Push(xi, yi < height ? in.read() : EmptyMapPoint());
      } else {
        s.PushOutside(EmptyMapPoint());
      }
      const int xo = xi - kFilterRadius;
      const int yo = yi - kFilterRadius;
      if (xo < 0 || yo < 0) continue;
      const MapPoint centre = s.centre();
      if (!InRegularizeRegion(xo, yo, width, height) || !centre.valid()) {
        out.write(centre);
        continue;
      }
      out.write(RegularizePoint(p, s.window, false));
    }
  }
}

}  // namespace fdm
