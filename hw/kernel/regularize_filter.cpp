// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "regularize_filter.h"

#include "hls_pragma.h"

namespace fdm {

MapPoint RegularizePoint(const ParamBlock& p, const MapWindow& window, bool remove_occlusions) {
  const MapPoint& centre = window.p[kFilterRadius][kFilterRadius];
  if (!centre.valid()) return centre;

  float sum = 0.0f;
  float val_sum = 0.0f;
  float sum_ivar = 0.0f;
  int32_t num_occluding = 0;
  int32_t num_not_occluding = 0;
  // LSD-SLAM's order: dx outer, dy inner.
Loop_Dx:
  for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
  Loop_Dy:
    for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
      const MapPoint& s = window.p[dy + kFilterRadius][dx + kFilterRadius];
      if (!s.valid()) continue;
      const float diff = s.idepth - centre.idepth;
      if (p.diff_fac_smoothing * diff * diff > s.idepth_var + centre.idepth_var) {
        if (remove_occlusions && s.idepth > centre.idepth) ++num_occluding;
        continue;
      }
      val_sum += s.validity_counter;
      if (remove_occlusions) ++num_not_occluding;
      const float dist_fac = static_cast<float>(dx * dx + dy * dy) * p.reg_dist_var;
      const float ivar = 1.0f / (s.idepth_var + dist_fac);
      sum += s.idepth * ivar;
      sum_ivar += ivar;
    }
  }

  MapPoint out = centre;
  if (val_sum < p.val_sum_min_for_keep) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    out.blacklisted = DecrementBlacklist(out.blacklisted);
    return out;
  }
  if (remove_occlusions && num_occluding > num_not_occluding) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    return out;
  }
  out.idepth_smoothed = Unzero(sum / sum_ivar);
  out.idepth_var_smoothed = 1.0f / sum_ivar;
  out.flags = static_cast<uint8_t>(out.flags | kPointFlagSmoothed);
  return out;
}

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
