// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "epipolar_line_unit.h"

#include <cmath>

#include "derived_params.h"
#include "fixed_slow_path.h"
#include "hls_pragma.h"
#include "scan_point_generator.h"
#include "subpixel_intensity.h"

namespace fdm {
namespace {

// The keyframe pixels of the unit's lanes from the point's patch (one point).
struct PatchPixels {
  const KeyframePatch& patch;
  float Centre(int dx, int dy) const {
    return static_cast<float>(patch.px[kPatchRadius + dy][kPatchRadius + dx]);
  }
  void Quad(int c, int r, float* p00, float* p10, float* p01, float* p11) const {
    *p00 = static_cast<float>(patch.px[r][c]);
    *p10 = static_cast<float>(patch.px[r][c + 1]);
    *p01 = static_cast<float>(patch.px[r + 1][c]);
    *p11 = static_cast<float>(patch.px[r + 1][c + 1]);
  }
};

}  // namespace

bool MakeAndCheckEpl(const DerivedParams& d, const ParamBlock& p, int x, int y,
                     const KeyframePatch& patch, float* epxn, float* epyn, PointOutcome* failure) {
  EplLanes<ScalarLanes> s;
  s.Reset();
  MakeAndCheckEplLanes<ScalarLanes>(d, p, x, y, PatchPixels{patch}, &s);
  if (!s.alive) {
    *failure = static_cast<PointOutcome>(s.outcome);
    return false;
  }
  *epxn = s.epxn;
  *epyn = s.epyn;
  return true;
}

void SearchRange(const DerivedParams& d, const ParamBlock& p, PointAction action,
                 const MapPoint& point, float* min_idepth, float* prior_idepth, float* max_idepth) {
  EplLanes<ScalarLanes> s;
  SearchRangeLanes<ScalarLanes>(d, p, action == PointAction::kUpdate, point.idepth_smoothed,
                                point.idepth_var_smoothed, &s);
  *min_idepth = s.min_idepth;
  *prior_idepth = s.prior_idepth;
  *max_idepth = s.max_idepth;
}

StereoStatus SetupLineStereo(const DerivedParams& d, const ParamBlock& p, int u, int v,
                             const KeyframePatch& patch, float epxn, float epyn, float min_idepth,
                             float prior_idepth, float max_idepth, ScanSetup* setup) {
  EplLanes<ScalarLanes> s;
  s.Reset();
  const PatchPixels px{patch};
  // The gradient terms of the setup come with the line check.
  s.kf_gx = 0.5f * (px.Centre(1, 0) - px.Centre(-1, 0));
  s.kf_gy = 0.5f * (px.Centre(0, 1) - px.Centre(0, -1));
  s.epxn = epxn;
  s.epyn = epyn;
  s.min_idepth = min_idepth;
  s.prior_idepth = prior_idepth;
  s.max_idepth = max_idepth;
  SetupLineStereoLanes<ScalarLanes>(d, p, u, v, px, &s);
  if (s.alive) ScanSetupOfLanes(s, setup);
  return static_cast<StereoStatus>(s.status);
}

EplPoint EpipolarLinePoint(const DerivedParams& d, const ParamBlock& p, const CheckedPoint& in) {
  if (d.fixed) return FixedEpipolarLinePoint(d, p, in);
  EplPoint out = UnscannedEplPoint(in);
  if (in.action == PointAction::kNone) return out;

  EplLanes<ScalarLanes> s;
  EpipolarLineLanes<ScalarLanes>(d, p, in.x, in.y, in.action == PointAction::kUpdate,
                                 in.point.idepth_smoothed, in.point.idepth_var_smoothed,
                                 PatchPixels{in.patch}, &s);
  FinishEplPoint(s, &out);
  return out;
}

void EpipolarLineUnit(const ParamBlock p, const DerivedParams d, hls::stream<CheckedPoint>& in,
                      hls::stream<EplPoint>& out) {
  const int n = static_cast<int>(p.width * p.height);
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    const CheckedPoint point = in.read();
    // The 7x7 patch as 49 registers: the 5-point pattern's bilinear samples
    // read it at run-time positions (20 reads per point), which a BRAM's two
    // ports would serve in 10 cycles.
    FDM_HLS(ARRAY_PARTITION variable = point.patch.px complete dim = 0)
    EplPoint e = EpipolarLinePoint(d, p, point);
    // The scan's start, step and end in Q11.20 here, at II = 5, so that
    // Generate Scan Points' II = 1 loop starts a scan from integers (no float
    // conversion between reading a point and knowing its first sample).
    if (e.scan) e.scan_fixed = d.fixed ? MakeScanFixedBits(e.setup) : MakeScanFixed(e.setup);
    out.write(e);
  }
}

}  // namespace fdm
