// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fill_holes_filter.h"

#include "datapath.h"
#include "fixed_point.h"
#include "hls_pragma.h"

namespace fdm {

HoleQuotients PointQuotients(const ParamBlock& p, const MapPoint& s) {
  if (DatapathOf(p) != Datapath::kFixed) return PointQuotients(s);
  return FixedPointQuotientsOf<fx::BfpArith>(s.idepth, s.idepth_var);
}

void WindowQuotients(const ParamBlock& p, const MapWindow& window, QuotientWindow* quotients) {
  for (int r = 0; r < kFilterSize; ++r) {
    for (int c = 0; c < kFilterSize; ++c) {
      quotients->p[r][c] =
          window.p[r][c].valid() ? PointQuotients(p, window.p[r][c]) : HoleQuotients{};
    }
  }
}

MapPoint FillHolesPoint(const ParamBlock& p, const MapWindow& window, float max_grad) {
  QuotientWindow quotients;
  if (FillHolesCandidate(p, window.p[kFilterRadius][kFilterRadius], max_grad)) {
    WindowQuotients(p, window, &quotients);
  }
  return FillHolesPointWithQuotients(p, window, quotients, max_grad);
}

MapPoint FillHolesPointWithQuotients(const ParamBlock& p, const MapWindow& window,
                                     const QuotientWindow& quotients, float max_grad) {
  const MapPoint& centre = window.p[kFilterRadius][kFilterRadius];
  if (!FillHolesCandidate(p, centre, max_grad)) return centre;
  // Validity sum over the window, column by column (ColumnValidity).
  int32_t column_validity[kFilterSize];
Loop_ValiditySum:
  for (int c = 0; c < kFilterSize; ++c) {
    MapPoint column[kFilterSize];
    for (int r = 0; r < kFilterSize; ++r) column[r] = window.p[r][c];
    column_validity[c] = ColumnValidity(column, 0);
  }
  return FillHolesPointWithSums(p, window, quotients, max_grad,
                                ValiditySumOf<int32_t>(column_validity));
}

MapPoint FillHolesPointWithSums(const ParamBlock& p, const MapWindow& window,
                                const QuotientWindow& quotients, float max_grad,
                                int32_t val) {
  const MapPoint& centre = window.p[kFilterRadius][kFilterRadius];
  if (!FillHolesCandidate(p, centre, max_grad)) return centre;
  if (!FillHolesCreates(p, centre, val)) return centre;

  if (DatapathOf(p) == Datapath::kFixed) {
    // The weighted mean in fx::Bfp: 2 x 25 adds and one division.
    return FilledHole(p, centre,
                      FixedFillHolesMeanOf<fx::BfpArith>(
                          [&window](int r, int c) { return window.p[r][c].valid(); },
                          [&quotients](int r, int c) { return quotients.p[r][c]; }));
  }
  const float mean = FillHolesMeanOf<float>(
      [&window](int r, int c) { return window.p[r][c].valid(); },
      [&quotients](int r, int c, float* idepth_over_var, float* inv_var) {
        *idepth_over_var = quotients.p[r][c].idepth_over_var;
        *inv_var = quotients.p[r][c].inv_var;
      });
  return FilledHole(p, centre, mean);
}

void FillHolesFilter(const ParamBlock p, hls::stream<IntegratedPoint>& in,
                     hls::stream<MapPoint>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  // The 5x5 window as line buffers + shift register (kernel_types.h); the
  // max gradient is needed at the centre only: two line buffers delay it by
  // two rows, a 3-register shift by two columns.
  MapWindowShifter s;
  WindowShifter<HoleQuotients, QuotientWindow> q;
  float grad_line[kFilterRadius][kMaxWidth];
  float grad_delay[kFilterRadius + 1] = {0.0f, 0.0f, 0.0f};
  // The validity sums of the window's 5 columns (ColumnValidity), shifted
  // with the window: each point's counter is truncated once per column it
  // enters, the window's sum is 4 adds.
  int32_t column_validity[kFilterSize] = {0, 0, 0, 0, 0};
  // clang-format off
  FDM_HLS(ARRAY_PARTITION variable = s.line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = s.window.p complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = q.line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = q.window.p complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = grad_line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = grad_delay complete dim = 0)
  FDM_HLS(ARRAY_PARTITION variable = column_validity complete dim = 0)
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
    float grad_in = 0.0f;  // gradient of row yi-2 at column xi
    if (xi < width) {
      IntegratedPoint token;
      token.point = EmptyMapPoint();
      token.max_grad = 0.0f;
      if (yi < height) token = in.read();
      s.Push(xi, token.point);
      // 2 fdiv per point, once (only valid points' quotients are read).
      q.Push(xi, token.point.valid() ? PointQuotients(p, token.point) : HoleQuotients{});
      grad_in = grad_line[0][xi];
      grad_line[0][xi] = grad_line[1][xi];
      grad_line[1][xi] = token.max_grad;
    } else {
      s.PushOutside(EmptyMapPoint());
      q.PushOutside(HoleQuotients{});
    }
    MapPoint column[kFilterSize];
    for (int r = 0; r < kFilterSize; ++r) column[r] = s.window.p[r][kFilterSize - 1];
    for (int c = 0; c < kFilterSize - 1; ++c) column_validity[c] = column_validity[c + 1];
    column_validity[kFilterSize - 1] = ColumnValidity(column, yi - (kFilterSize - 1));
    for (int k = 0; k < kFilterRadius; ++k) grad_delay[k] = grad_delay[k + 1];
    grad_delay[kFilterRadius] = grad_in;
    const int xo = xi - kFilterRadius;
    const int yo = yi - kFilterRadius;
    if (xo < 0 || yo < 0) continue;
    const MapPoint centre = s.centre();
    const float max_grad = grad_delay[0];
    if (!InFillHolesRegion(xo, yo, width, height) || !FillHolesCandidate(p, centre, max_grad)) {
      out.write(centre);
      continue;
    }
    out.write(FillHolesPointWithSums(p, s.window, q.window, max_grad,
                                     ValiditySumOf<int32_t>(column_validity)));
  }
}

}  // namespace fdm
