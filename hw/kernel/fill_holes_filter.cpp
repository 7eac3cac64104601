// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fill_holes_filter.h"

#include "hls_pragma.h"

namespace fdm {

MapPoint FillHolesPoint(const ParamBlock& p, const MapWindow& window, float max_grad) {
  const MapPoint& centre = window.p[kFilterRadius][kFilterRadius];
  if (!FillHolesCandidate(p, centre, max_grad)) return centre;

  // Validity sum over the window (LSD-SLAM's validity integral buffer):
  // integer-truncated counters of valid points.
  int32_t val = 0;
Loop_ValiditySum:
  for (int r = 0; r < kFilterSize; ++r) {
    for (int c = 0; c < kFilterSize; ++c) {
      const MapPoint& s = window.p[r][c];
      if (s.valid()) val += static_cast<int32_t>(s.validity_counter);
    }
  }
  const bool create = (centre.blacklisted >= p.min_blacklist && val > p.val_sum_min_for_create) ||
                      val > p.val_sum_min_for_unblacklist;
  if (!create) return centre;

  float sum_idepth_obs = 0.0f;
  float sum_ivar_obs = 0.0f;
Loop_WeightedMean:
  for (int r = 0; r < kFilterSize; ++r) {
    for (int c = 0; c < kFilterSize; ++c) {
      const MapPoint& s = window.p[r][c];
      if (!s.valid()) continue;
      sum_idepth_obs += s.idepth / s.idepth_var;
      sum_ivar_obs += 1.0f / s.idepth_var;
    }
  }
  MapPoint filled =
      MakeHypothesis(Unzero(sum_idepth_obs / sum_ivar_obs), p.var_random_init_initial, 0.0f);
  filled.outcome = centre.outcome;
  filled.flags = static_cast<uint8_t>(filled.flags | (centre.flags & kPointFlagScanned) |
                                      kPointFlagFilledHole);
  return filled;
}

void FillHolesFilter(const ParamBlock& p, hls::stream<IntegratedPoint>& in,
                     hls::stream<MapPoint>& out) {
  const int width = static_cast<int>(p.width);
  const int height = static_cast<int>(p.height);
  // Row buffers: map row r and its max gradients in line[r % kFilterSize].
  MapPoint line[kFilterSize][kMaxWidth];
  float grad[kFilterSize][kMaxWidth];
  // clang-format off
  FDM_HLS(ARRAY_PARTITION variable = line complete dim = 1)
  FDM_HLS(ARRAY_PARTITION variable = grad complete dim = 1)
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
      if (yi < height && xi < width) {
        const IntegratedPoint token = in.read();
        line[yi % kFilterSize][xi] = token.point;
        grad[yi % kFilterSize][xi] = token.max_grad;
      }
      const int xo = xi - kFilterRadius;
      const int yo = yi - kFilterRadius;
      if (xo < 0 || yo < 0) continue;
      const MapPoint& centre = line[yo % kFilterSize][xo];
      const float max_grad = grad[yo % kFilterSize][xo];
      if (!InFillHolesRegion(xo, yo, width, height) || !FillHolesCandidate(p, centre, max_grad)) {
        out.write(centre);
        continue;
      }
      MapWindow window;
      LoadMapWindow(line, xo, yo, &window);
      out.write(FillHolesPoint(p, window, max_grad));
    }
  }
}

}  // namespace fdm
