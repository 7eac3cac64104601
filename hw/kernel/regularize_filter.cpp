// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "regularize_filter.h"

#include "hls_pragma.h"

namespace fdm {

void RegularizeFilter(const ParamBlock p, hls::stream<MapPoint>& in,
                      hls::stream<MapPoint>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
  MapWindowShifter s;  // line buffers + 5x5 shift register (kernel_types.h)
  // The float datapath: each point's 6 weights (PointReciprocals), computed
  // once as it enters and carried in line buffers + a shift register beside
  // the points.
  WindowShifter<RegularizeReciprocals, ReciprocalWindow> reciprocals;
  // The fixed datapath: the window's points in fx::Bfp (FixedRegularizeInput),
  // a second 5x5 shift register beside the map points'. Each column is
  // converted as it enters the window (5 points, 3 fields each, per point
  // instead of 25 x 3 per window), the per-update constants once.
  FixedRegularizeInputWindow fixed_window;
  const FixedRegularizeConstants constants = MakeFixedRegularizeConstants(p);
  // clang-format off
  FDM_HLS(ARRAY_PARTITION variable = s.line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = s.window.p complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = reciprocals.line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = reciprocals.window.p complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = fixed_window.p complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = constants.dist_fac complete dim = 0)
  // clang-format on

  // One flattened loop over the window positions, row by row: no pipeline
  // drain at the end of each row; the iterations and their order are the
  // rows x columns ones.
  const int rows = height + kFilterRadius;
  const int cols = width + kFilterRadius;
  int row = 0;
  int col = 0;
Loop_Window:
  for (int i = 0; i < rows * cols; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 324 max = 363428)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    const int yi = row;
    const int xi = col;
    if (++col == cols) {
      col = 0;
      ++row;
    }
    if (xi < width) {
      const MapPoint point = yi < height ? in.read() : EmptyMapPoint();
      s.Push(xi, point);
      // 6 fdiv per point, once (only valid points' weights are read).
      reciprocals.Push(xi, !fixed && point.valid() ? PointReciprocals(p, point)
                                                   : RegularizeReciprocals{});
    } else {
      s.PushOutside(EmptyMapPoint());
      reciprocals.PushOutside(RegularizeReciprocals{});
    }
    if (fixed) {
    Loop_ShiftFixedWindow:
      for (int r = 0; r < kFilterSize; ++r) {
        for (int c = 0; c < kFilterSize - 1; ++c) {
          fixed_window.p[r][c] = fixed_window.p[r][c + 1];
        }
        fixed_window.p[r][kFilterSize - 1] =
            FixedRegularizeInputOf(s.window.p[r][kFilterSize - 1]);
      }
    }
    const int xo = xi - kFilterRadius;
    const int yo = yi - kFilterRadius;
    if (xo < 0 || yo < 0) continue;
    const MapPoint centre = s.centre();
    if (!InRegularizeRegion(xo, yo, width, height) || !centre.valid()) {
      out.write(centre);
      continue;
    }
    out.write(fixed ? FixedRegularizeCentre(constants, centre, fixed_window, false)
                    : RegularizePointWithReciprocals(p, s.window, reciprocals.window, false));
  }
}

}  // namespace fdm
