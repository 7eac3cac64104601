// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "new_depth.h"

#include <cmath>

#include "derived_params.h"
#include "fixed_slow_path.h"
#include "hls_pragma.h"
#include "scalar_lanes.h"

namespace fdm {

bool SubpixelStereo(const float inc[2], LpuResult* r) { return SubpixelStereoOf(inc, r); }

StereoResult NewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& s,
                      const LpuResult& lpu_in) {
  if (d.fixed) return FixedNewDepth(d, p, s, lpu_in);
  StereoResult out;
  out.idepth = 0.0f;
  out.var = 0.0f;
  out.epl_length = s.epl_length;
  float idepth = 0.0f;
  float var = 0.0f;
  out.status = NewDepthOf<ScalarLanes>(d, p, s, lpu_in, &idepth, &var);
  if (out.status == StereoStatus::kOk) {
    out.idepth = idepth;
    out.var = var;
  }
  return out;
}

void NewDepthUnit(const ParamBlock p, const DerivedParams d, hls::stream<ScannedPoint>& in,
                  hls::stream<DepthPoint>& out) {
  const int n = static_cast<int>(p.width * p.height);
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    const ScannedPoint sp = in.read();
    DepthPoint dp;
    dp.point = sp.epl.point;
    dp.max_grad = sp.epl.max_grad;
    dp.action = sp.epl.action;
    dp.scanned = sp.epl.scan;
    dp.scan_steps = sp.epl.scan ? sp.lpu.steps : 0;
    if (sp.epl.scan) {
      dp.stereo = NewDepth(d, p, sp.epl.setup, sp.lpu);
    } else {
      dp.stereo.status = sp.epl.status;
      dp.stereo.idepth = 0.0f;
      dp.stereo.var = 0.0f;
      dp.stereo.epl_length = 0.0f;
    }
    out.write(dp);
  }
}

}  // namespace fdm
