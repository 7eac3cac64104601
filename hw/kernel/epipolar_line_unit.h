// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Epipolar Line and 5-Point Unit (paper section 4.1): the epipolar line of a
// keyframe point in the new frame and its checks (LSD-SLAM's makeAndCheckEPL),
// the search range (full for a new point, prior +- stereo_epl_var_fac sigma
// for an existing one), the 5-point keyframe pattern, and the segment and
// border checks of doLineStereo before its scan. Points that fail go on with
// the reason (outcome or StereoStatus); the others carry a ScanSetup to the
// fast-rate pipeline.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_

#include <limits>

#include "fdm_stream.h"
#include "hls_pragma.h"
#include "loop_processing_unit.h"
#include "subpixel_intensity.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// The Epipolar Line and 5-Point Unit's arithmetic over lanes `L`
/// (ScalarLanes: one point, the accelerator's form; the host's vector lanes,
/// scan_lanes.cpp: one point per lane). Each stage is LSD-SLAM's code as IEEE
/// operations in its order, its early returns written as a mask of the
/// points still alive and the first failure's code, its branches as selects:
/// the lane type changes how many points run, never an operation or its
/// order. A lane that has failed computes on (its results are never read);
/// the pattern's sample positions of such a lane are replaced by the point
/// itself before they become patch indices.
template <typename L>
struct EplLanes {
  typedef typename L::F F;
  typedef typename L::I I;
  typedef typename L::M M;
  M alive;      ///< every check so far passed
  I outcome;    ///< the line check that failed (PointOutcome), else kNotVisited
  I status;     ///< the stereo setup's failure (StereoStatus), else kOk
  F epxn, epyn;
  F min_idepth, prior_idepth, max_idepth;
  F kinv_p[2];  ///< K^-1 (u, v, 1): the third is 1
  F rescale_factor;
  F real_val[5];
  F kf_gx, kf_gy;
  F p_far[2], p_close[2], inc[2];
  F epl_length;

  /// Starts with every lane alive.
  FDM_LANE_INLINE void Reset() {
    alive = L::SplatI(0) == L::SplatI(0);
    outcome = L::SplatI(static_cast<int32_t>(PointOutcome::kNotVisited));
    status = L::SplatI(static_cast<int32_t>(StereoStatus::kOk));
  }
  /// An early return of makeAndCheckEPL where `fails` (first failure wins).
  FDM_LANE_INLINE void FailLine(M fails, PointOutcome code) {
    outcome = L::Select(L::And(alive, fails), L::SplatI(static_cast<int32_t>(code)), outcome);
    alive = L::And(alive, L::Not(fails));
  }
  /// An early return of doLineStereo where `fails`.
  FDM_LANE_INLINE void FailStereo(M fails, StereoStatus code) {
    status = L::Select(L::And(alive, fails), L::SplatI(static_cast<int32_t>(code)), status);
    alive = L::And(alive, L::Not(fails));
  }
};

/// makeAndCheckEPL at (x, y): the normalized epipolar direction (length
/// gradient_sample_dist) in s->epxn, s->epyn, or a failed lane with its
/// reason (kStereoArithmetic, kEplTooShort, kEplGradientTooSmall,
/// kEplAngleTooLarge). px.Centre(dx, dy): the keyframe pixel at that offset
/// from the point, as F.
template <typename L, typename Pixels>
FDM_LANE_INLINE void MakeAndCheckEplLanes(const DerivedParams& d, const ParamBlock& p,
                                          typename L::I x, typename L::I y, const Pixels& px,
                                          EplLanes<L>* s) {
  typedef typename L::F F;
  const F epx =
      -d.fx * d.this_to_other_t[0] + d.this_to_other_t[2] * (L::ToFloat(x) - d.cx);
  const F epy =
      -d.fy * d.this_to_other_t[1] + d.this_to_other_t[2] * (L::ToFloat(y) - d.cy);
  const F epsum = epx + epy;
  s->FailLine(epsum != epsum, PointOutcome::kStereoArithmetic);
  const F epl_length_squared = epx * epx + epy * epy;
  s->FailLine(epl_length_squared < p.min_epl_length_squared, PointOutcome::kEplTooShort);
  // Full (not halved) central differences of the keyframe.
  const F gx = px.Centre(1, 0) - px.Centre(-1, 0);
  const F gy = px.Centre(0, 1) - px.Centre(0, -1);
  F epl_grad_squared = gx * epx + gy * epy;
  epl_grad_squared = epl_grad_squared * epl_grad_squared / epl_length_squared;
  s->FailLine(epl_grad_squared < p.min_epl_grad_squared, PointOutcome::kEplGradientTooSmall);
  s->FailLine(epl_grad_squared / (gx * gx + gy * gy) < p.min_epl_angle_squared,
              PointOutcome::kEplAngleTooLarge);
  const F fac = p.gradient_sample_dist / L::Sqrt(epl_length_squared);
  s->epxn = epx * fac;
  s->epyn = epy * fac;
  // Half central-difference gradient at (u, v) for the geometric error.
  s->kf_gx = 0.5f * gx;
  s->kf_gy = 0.5f * gy;
}

/// The inverse-depth search interval and prior (SearchRange) per lane:
/// `update` selects prior +- stereo_epl_var_fac sigma, clamped to
/// [0, 1/min_depth], over the full range with prior 1.
template <typename L>
FDM_LANE_INLINE void SearchRangeLanes(const DerivedParams& d, const ParamBlock& p,
                                      typename L::M update, typename L::F idepth_smoothed,
                                      typename L::F idepth_var_smoothed, EplLanes<L>* s) {
  typedef typename L::F F;
  const F sv = L::Sqrt(idepth_var_smoothed);
  F lo = idepth_smoothed - sv * p.stereo_epl_var_fac;
  F hi = idepth_smoothed + sv * p.stereo_epl_var_fac;
  const F zero = L::SplatF(0.0f);
  const F max_idepth = L::SplatF(d.max_idepth);
  lo = L::Select(lo < 0.0f, zero, lo);
  hi = L::Select(hi > d.max_idepth, max_idepth, hi);
  s->min_idepth = L::Select(update, lo, zero);
  s->prior_idepth = L::Select(update, idepth_smoothed, L::SplatF(1.0f));
  s->max_idepth = L::Select(update, hi, max_idepth);
}

/// Bilinear of the keyframe at the absolute position (x, y) from the patch
/// around the integer pixel (u, v) (InterpolatePatch per lane);
/// px.Quad(c, r, ...) gives the patch pixels (c, r), (c+1, r), (c, r+1),
/// (c+1, r+1).
template <typename L, typename Pixels>
FDM_LANE_INLINE typename L::F InterpolatePatchLanes(const Pixels& px, typename L::I u,
                                                    typename L::I v, typename L::F x,
                                                    typename L::F y) {
  typedef typename L::F F;
  typedef typename L::I I;
  const I ix = L::Truncate(x);
  const I iy = L::Truncate(y);
  const F dx = x - L::ToFloat(ix);
  const F dy = y - L::ToFloat(iy);
  I c = ix - u + kPatchRadius;
  I r = iy - v + kPatchRadius;
  const I zero = L::SplatI(0);
  const I top = L::SplatI(kPatchSize - 2);
  c = L::Select(c < 0, zero, L::Select(c > kPatchSize - 2, top, c));
  r = L::Select(r < 0, zero, L::Select(r > kPatchSize - 2, top, r));
  F p00, p10, p01, p11;
  px.Quad(c, r, &p00, &p10, &p01, &p11);
  return Bilinear(p00, p10, p01, p11, dx, dy);
}

/// OutsideBox per lane: on or beyond the border band.
template <typename L>
FDM_LANE_INLINE typename L::M OutsideBoxLanes(typename L::F x, typename L::F y, float border,
                                              float width, float height) {
  return L::Or(L::Or(x <= border, x >= width - border), L::Or(y <= border, y >= height - border));
}

/// doLineStereo's move of a near point outside the image along the line onto
/// the border of coordinate `a` (extent: the width or height): if
/// p_close[a] <= border, or else >= extent - border, both coordinates move
/// by to_add * inc with to_add = (border or extent - border, - p_close[a]) /
/// inc[a].
template <typename L>
FDM_LANE_INLINE void MoveOntoBorderLanes(int a, float border, float extent, typename L::F incx,
                                         typename L::F incy, typename L::F p_close[2]) {
  typedef typename L::F F;
  typedef typename L::M M;
  const M low = p_close[a] <= border;
  const M high = L::And(L::Not(low), p_close[a] >= extent - border);
  const F to_add =
      L::Select(low, border - p_close[a], extent - border - p_close[a]) / (a == 0 ? incx : incy);
  const M move = L::Or(low, high);
  p_close[0] = L::Select(move, p_close[0] + to_add * incx, p_close[0]);
  p_close[1] = L::Select(move, p_close[1] + to_add * incy, p_close[1]);
}

/// doLineStereo up to its scan loop (SetupLineStereo) per lane, from
/// s->epxn, epyn, min/prior/max_idepth: rescale factor, 5-point keyframe
/// pattern, near/far points, cropping, padding and border handling.
template <typename L, typename Pixels>
FDM_LANE_INLINE void SetupLineStereoLanes(const DerivedParams& d, const ParamBlock& p,
                                          typename L::I u, typename L::I v, const Pixels& px,
                                          EplLanes<L>* s) {
  typedef typename L::F F;
  typedef typename L::M M;
  const F uf = L::ToFloat(u);
  const F vf = L::ToFloat(v);
  const float width = static_cast<float>(d.width);
  const float height = static_cast<float>(d.height);
  const F epxn = s->epxn;
  const F epyn = s->epyn;
  const F prior_idepth = s->prior_idepth;
  const F min_idepth = s->min_idepth;
  s->kinv_p[0] = d.fxi * uf + d.cxi;
  s->kinv_p[1] = d.fyi * vf + d.cyi;
  const F kinv_p2 = L::SplatF(1.0f);
  F p_inf[3];
  for (int i = 0; i < 3; ++i) {
    // Dot3(k_r[i], kinv_p).
    p_inf[i] = d.k_r[i][0] * s->kinv_p[0] + d.k_r[i][1] * s->kinv_p[1] + d.k_r[i][2] * kinv_p2;
  }
  const F p_real2 = p_inf[2] / prior_idepth + d.k_t[2];
  const F rescale = p_real2 * prior_idepth;
  s->rescale_factor = rescale;

  const F first_x = uf - 2.0f * epxn * rescale;
  const F first_y = vf - 2.0f * epyn * rescale;
  const F last_x = uf + 2.0f * epxn * rescale;
  const F last_y = vf + 2.0f * epyn * rescale;
  // Written as "not inside" so that a NaN coordinate (a degenerate line) is
  // out of bounds too; for numbers it is the same test as LSD-SLAM's.
  const M first_inside = L::And(L::And(first_x > 0.0f, first_x < width - 2.0f),
                                L::And(first_y > 0.0f, first_y < height - 2.0f));
  const M last_inside = L::And(L::And(last_x > 0.0f, last_x < width - 2.0f),
                               L::And(last_y > 0.0f, last_y < height - 2.0f));
  s->FailStereo(L::Not(L::And(first_inside, last_inside)), StereoStatus::kOutOfBounds);
  s->FailStereo(L::Not(L::And(rescale > 0.7f, rescale < 1.4f)), StereoStatus::kOutOfBounds);

  // The 5-point keyframe pattern along the epipolar direction (a failed
  // lane samples the point itself: its indices stay inside the patch).
  const M alive = s->alive;
  const F sx = L::Select(alive, epxn * rescale, L::SplatF(0.0f));
  const F sy = L::Select(alive, epyn * rescale, L::SplatF(0.0f));
  const F sx2 = L::Select(alive, 2.0f * epxn * rescale, L::SplatF(0.0f));
  const F sy2 = L::Select(alive, 2.0f * epyn * rescale, L::SplatF(0.0f));
  s->real_val[3] = InterpolatePatchLanes<L>(px, u, v, uf + sx, vf + sy);
  s->real_val[1] = InterpolatePatchLanes<L>(px, u, v, uf - sx, vf - sy);
  s->real_val[2] = InterpolatePatchLanes<L>(px, u, v, uf, vf);
  s->real_val[0] = InterpolatePatchLanes<L>(px, u, v, uf - sx2, vf - sy2);
  s->real_val[4] = InterpolatePatchLanes<L>(px, u, v, uf + sx2, vf + sy2);

  F max_idepth = s->max_idepth;
  F p_close[3];
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + d.k_t[i] * max_idepth;
  // Too close: the range ends where z = 0.001 (recomputed in every lane; a
  // lane that keeps its max computes the same p_close again).
  max_idepth = L::Select(p_close[2] < 0.001f, (0.001f - p_inf[2]) / d.k_t[2], max_idepth);
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + d.k_t[i] * max_idepth;
  const F close_z = p_close[2];
  for (int i = 0; i < 2; ++i) p_close[i] = p_close[i] / close_z;

  F p_far[3];
  for (int i = 0; i < 3; ++i) p_far[i] = p_inf[i] + d.k_t[i] * min_idepth;
  s->FailStereo(L::Or(p_far[2] < 0.001f, max_idepth < min_idepth), StereoStatus::kOutOfBounds);
  const F far_z = p_far[2];
  for (int i = 0; i < 2; ++i) p_far[i] = p_far[i] / far_z;

  const F nan_test = p_far[0] + p_close[0];
  s->FailStereo(nan_test != nan_test, StereoStatus::kArithmetic);

  F incx = p_close[0] - p_far[0];
  F incy = p_close[1] - p_far[1];
  const F epl_length = L::Sqrt(incx * incx + incy * incy);
  s->FailStereo(L::Or(L::Not(epl_length > 0.0f),
                      epl_length == std::numeric_limits<float>::infinity()),
                StereoStatus::kArithmetic);

  const M crop = epl_length > p.max_epl_length_crop;
  p_close[0] = L::Select(crop, p_far[0] + incx * p.max_epl_length_crop / epl_length, p_close[0]);
  p_close[1] = L::Select(crop, p_far[1] + incy * p.max_epl_length_crop / epl_length, p_close[1]);
  incx = incx * (p.gradient_sample_dist / epl_length);
  incy = incy * (p.gradient_sample_dist / epl_length);

  // Extend one sample each side; pad short segments.
  p_far[0] = p_far[0] - incx;
  p_far[1] = p_far[1] - incy;
  p_close[0] = p_close[0] + incx;
  p_close[1] = p_close[1] + incy;
  const M pad_short = epl_length < p.min_epl_length_crop;
  const F pad = (p.min_epl_length_crop - epl_length) / 2.0f;
  p_far[0] = L::Select(pad_short, p_far[0] - incx * pad, p_far[0]);
  p_far[1] = L::Select(pad_short, p_far[1] - incy * pad, p_far[1]);
  p_close[0] = L::Select(pad_short, p_close[0] + incx * pad, p_close[0]);
  p_close[1] = L::Select(pad_short, p_close[1] + incy * pad, p_close[1]);

  const float border = p.sample_point_to_border;
  s->FailStereo(OutsideBoxLanes<L>(p_far[0], p_far[1], border, width, height),
                StereoStatus::kOutOfBounds);
  // The near point outside: moved onto the border along the line, first in
  // x, then in y (a point inside the box takes neither branch).
  const M close_outside = OutsideBoxLanes<L>(p_close[0], p_close[1], border, width, height);
  MoveOntoBorderLanes<L>(0, border, width, incx, incy, p_close);
  MoveOntoBorderLanes<L>(1, border, height, incx, incy, p_close);
  const F fincx = p_close[0] - p_far[0];
  const F fincy = p_close[1] - p_far[1];
  const F new_epl_length = L::Sqrt(fincx * fincx + fincy * fincy);
  s->FailStereo(
      L::And(close_outside,
             L::Or(OutsideBoxLanes<L>(p_close[0], p_close[1], border, width, height),
                   new_epl_length < 8.0f)),
      StereoStatus::kOutOfBounds);

  s->p_far[0] = p_far[0];
  s->p_far[1] = p_far[1];
  s->p_close[0] = p_close[0];
  s->p_close[1] = p_close[1];
  s->inc[0] = incx;
  s->inc[1] = incy;
  s->epl_length = epl_length;
}

/// The whole unit per lane for points that go on from the gradient check:
/// makeAndCheckEPL, the search range, doLineStereo's setup.
template <typename L, typename Pixels>
FDM_LANE_INLINE void EpipolarLineLanes(const DerivedParams& d, const ParamBlock& p,
                                       typename L::I x, typename L::I y, typename L::M update,
                                       typename L::F idepth_smoothed,
                                       typename L::F idepth_var_smoothed, const Pixels& px,
                                       EplLanes<L>* s) {
  s->Reset();
  MakeAndCheckEplLanes<L>(d, p, x, y, px, s);
  SearchRangeLanes<L>(d, p, update, idepth_smoothed, idepth_var_smoothed, s);
  SetupLineStereoLanes<L>(d, p, x, y, px, s);
}

/// The ScanSetup of a point whose unit passed (s.alive).
inline void ScanSetupOfLanes(const EplLanes<ScalarLanes>& s, ScanSetup* setup) {
  setup->kinv_p[0] = s.kinv_p[0];
  setup->kinv_p[1] = s.kinv_p[1];
  setup->kinv_p[2] = 1.0f;
  setup->rescale_factor = s.rescale_factor;
  for (int i = 0; i < 5; ++i) setup->real_val[i] = s.real_val[i];
  setup->kf_gx = s.kf_gx;
  setup->kf_gy = s.kf_gy;
  setup->epxn = s.epxn;
  setup->epyn = s.epyn;
  for (int a = 0; a < 2; ++a) {
    setup->p_far[a] = s.p_far[a];
    setup->p_close[a] = s.p_close[a];
    setup->inc[a] = s.inc[a];
  }
  setup->epl_length = s.epl_length;
}

/// The unit's output for one point from its lane (`out` as
/// UnscannedEplPoint made it): a failed line check sets the point's outcome
/// and leaves the pipeline's action (kNone); a failed setup sets the status;
/// a passed one scans with its setup.
inline void FinishEplPoint(const EplLanes<ScalarLanes>& s, EplPoint* out) {
  if (s.outcome != static_cast<int32_t>(PointOutcome::kNotVisited)) {
    out->point.outcome = static_cast<uint8_t>(s.outcome);
    out->action = PointAction::kNone;
    return;
  }
  out->status = static_cast<StereoStatus>(s.status);
  out->scan = s.alive;
  if (out->scan) ScanSetupOfLanes(s, &out->setup);
}

/// makeAndCheckEPL at (x, y): true and the normalized epipolar direction
/// (length gradient_sample_dist) in *epxn, *epyn, or false and the reason in
/// *failure (kStereoArithmetic, kEplTooShort, kEplGradientTooSmall,
/// kEplAngleTooLarge).
bool MakeAndCheckEpl(const DerivedParams& d, const ParamBlock& p, int x, int y,
                     const KeyframePatch& patch, float* epxn, float* epyn, PointOutcome* failure);

/// The inverse-depth search interval and prior of a point: [0, 1/min_depth]
/// with prior 1 for kCreate; prior = idepth_smoothed +- stereo_epl_var_fac *
/// sqrt(idepth_var_smoothed), clamped to [0, 1/min_depth], for kUpdate.
void SearchRange(const DerivedParams& d, const ParamBlock& p, PointAction action,
                 const MapPoint& point, float* min_idepth, float* prior_idepth, float* max_idepth);

/// doLineStereo up to its scan loop: rescale factor, 5-point keyframe
/// pattern, near/far points, cropping, padding and border handling. kOk and
/// *setup filled, or kOutOfBounds / kArithmetic.
StereoStatus SetupLineStereo(const DerivedParams& d, const ParamBlock& p, int u, int v,
                             const KeyframePatch& patch, float epxn, float epyn, float min_idepth,
                             float prior_idepth, float max_idepth, ScanSetup* setup);

/// The unit's work for one point.
EplPoint EpipolarLinePoint(const DerivedParams& d, const ParamBlock& p, const CheckedPoint& in);

/// The streaming unit: one EplPoint per CheckedPoint.
void EpipolarLineUnit(const ParamBlock p, const DerivedParams d, hls::stream<CheckedPoint>& in,
                      hls::stream<EplPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_EPIPOLAR_LINE_UNIT_H_
