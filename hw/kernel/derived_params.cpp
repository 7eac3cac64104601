// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "derived_params.h"

#include "datapath.h"

namespace fdm {

DerivedParams ComputeDerivedParams(const ParamBlock& p) {
  DerivedParams d;
  d.width = static_cast<int>(p.width);
  d.height = static_cast<int>(p.height);
  d.fx = p.fx;
  d.fy = p.fy;
  d.cx = p.cx;
  d.cy = p.cy;
  d.fxi = 1.0f / p.fx;
  d.fyi = 1.0f / p.fy;
  d.cxi = -p.cx / p.fx;
  d.cyi = -p.cy / p.fy;
  const float k[3][3] = {{p.fx, 0.0f, p.cx}, {0.0f, p.fy, p.cy}, {0.0f, 0.0f, 1.0f}};
  float r[3][3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[i][j] = p.r[3 * i + j];
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      d.k_r[i][j] = k[i][0] * r[0][j] + k[i][1] * r[1][j] + k[i][2] * r[2][j];
      d.r_row[i][j] = r[i][j];
    }
    d.k_t[i] = k[i][0] * p.t[0] + k[i][1] * p.t[1] + k[i][2] * p.t[2];
    d.t[i] = p.t[i];
    d.this_to_other_t[i] = -(r[0][i] * p.t[0] + r[1][i] * p.t[1] + r[2][i] * p.t[2]);
  }
  d.max_idepth = 1.0f / p.min_depth;
  d.subpixel = (p.options & kOptionSubpixelStereo) != 0;
  d.allow_negative = (p.options & kOptionAllowNegativeIdepths) != 0;
  d.fixed = DatapathOf(p) == Datapath::kFixed;
  return d;
}

}  // namespace fdm
