// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The fixed datapath's Epipolar Line, New Depth and Depth Integration units
// (fixed_slow_path.h) written over their arithmetic A (fx::BfpArith: the
// kernel's, fixed_slow_path.cpp instantiates it), computing per-point
// values in A::B. Per-update constants (parameters, the derived pose terms)
// stay plain fx::Bfp: an operation on constants only is computed once per
// update. src/core/operator_count.cpp instantiates the same code over a Bfp
// that counts every operation on a per-point value and forwards it to
// fx::Bfp's (the same bits), which measures the units' operators.
//
// A branch whose side holds arithmetic has that side in its own function
// (the measurement runs the sides a representative point does not take),
// and the compares of an if / else-if chain are all made before it (HLS
// builds every one).
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_OF_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_OF_H_

#include <cstdint>

#include "derived_params.h"
#include "fixed_point.h"
#include "fixed_scan.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// A per-update constant (a parameter, a derived pose term) as a Bfp.
inline fx::Bfp FixedConstant(float v) { return fx::BfpFromFloat(v); }

/// Dot product (a0*b0 + a1*b1) + a2*b2 of a per-point 3-vector with a
/// constant float one.
template <typename B>
inline B FixedDot3Of(const B a[3], const float b[3]) {
  return a[0] * FixedConstant(b[0]) + a[1] * FixedConstant(b[1]) + a[2] * FixedConstant(b[2]);
}

/// A keyframe patch pixel (dx, dy from the centre) as a Bfp.
template <typename A>
inline typename A::B FixedPatchPixelOf(const KeyframePatch& patch, int dx, int dy) {
  return A::FromInt(patch.px[kPatchRadius + dy][kPatchRadius + dx]);
}

/// (x, y) outside the box `border` pixels inside the image; the four
/// compares all made (no short circuit: HLS builds each).
template <typename B>
inline bool FixedOutsideBoxOf(const B& x, const B& y, const fx::Bfp& border, const fx::Bfp& width,
                              const fx::Bfp& height) {
  const bool left = !(x > border);
  const bool right = !(x < width - border);
  const bool top = !(y > border);
  const bool bottom = !(y < height - border);
  return left || right || top || bottom;
}

/// The four pixels of the patch's 2x2 block at row r, column c (run-time
/// indices: the pattern samples read through multiplexers).
/// src/core/operator_count.cpp overloads it for its counting integer.
inline void PatchQuadAt(const KeyframePatch& patch, int32_t r, int32_t c, int32_t* p00,
                        int32_t* p10, int32_t* p01, int32_t* p11) {
  *p00 = patch.px[r][c];
  *p10 = patch.px[r][c + 1];
  *p01 = patch.px[r + 1][c];
  *p11 = patch.px[r + 1][c + 1];
}

/// The keyframe at the Q.10 position (xq, yq) from the patch whose top-left
/// pixel is (u0, v0): the block's patch column and row (the integer pixel
/// minus the origin, clamped into the patch), FixedBilinear with the Q0.10
/// weights to a Q8.6 sample. Over the integer type I (int32_t: the
/// kernel's; the counting integer of src/core/operator_count.cpp).
template <typename I>
inline I FixedPatchSampleOf(const KeyframePatch& patch, const I& xq, const I& yq, const I& u0,
                            const I& v0) {
  const int32_t mask = (int32_t{1} << kBilinearWeightBits) - 1;
  const I c = ClampPixelOf((xq >> kBilinearWeightBits) - u0, I(kPatchSize - 2));
  const I r = ClampPixelOf((yq >> kBilinearWeightBits) - v0, I(kPatchSize - 2));
  I p00, p10, p01, p11;
  PatchQuadAt(patch, r, c, &p00, &p10, &p01, &p11);
  return FixedBilinearOf(p00, p10, p01, p11, xq & mask, yq & mask);
}

/// The keyframe at (x, y) from the patch whose top-left pixel is (u0, v0):
/// the position in Q.10 (inside the image: 11 integer bits, 22 with the
/// sign), FixedPatchSampleOf; the pattern value handed to the Loop
/// Processing Unit, which takes Q8.6 (exact as a float).
template <typename A>
inline float FixedInterpolatePatchOf(const KeyframePatch& patch, const typename A::I& u0,
                                     const typename A::I& v0, const typename A::B& x,
                                     const typename A::B& y) {
  typedef typename A::I I;
  const I xq = A::Int(A::ToFixed(x, kBilinearWeightBits), 22);
  const I yq = A::Int(A::ToFixed(y, kBilinearWeightBits), 22);
  return A::FixedToFloat(FixedPatchSampleOf(patch, xq, yq, u0, v0), kSampleFracBits);
}

/// makeAndCheckEPL (MakeAndCheckEpl).
template <typename A>
inline bool FixedMakeAndCheckEplOf(const DerivedParams& d, const ParamBlock& p, int x, int y,
                                   const KeyframePatch& patch, typename A::B* epxn,
                                   typename A::B* epyn, PointOutcome* failure) {
  typedef typename A::B B;
  const fx::Bfp t0 = FixedConstant(d.this_to_other_t[0]);
  const fx::Bfp t1 = FixedConstant(d.this_to_other_t[1]);
  const fx::Bfp t2 = FixedConstant(d.this_to_other_t[2]);
  const B epx = -FixedConstant(d.fx) * t0 + t2 * (A::FromInt(x) - FixedConstant(d.cx));
  const B epy = -FixedConstant(d.fy) * t1 + t2 * (A::FromInt(y) - FixedConstant(d.cy));
  if (A::IsNan(epx + epy)) {
    *failure = PointOutcome::kStereoArithmetic;
    return false;
  }
  const B epl_length_squared = epx * epx + epy * epy;
  if (epl_length_squared < FixedConstant(p.min_epl_length_squared)) {
    *failure = PointOutcome::kEplTooShort;
    return false;
  }
  const B gx = FixedPatchPixelOf<A>(patch, 1, 0) - FixedPatchPixelOf<A>(patch, -1, 0);
  const B gy = FixedPatchPixelOf<A>(patch, 0, 1) - FixedPatchPixelOf<A>(patch, 0, -1);
  B epl_grad_squared = gx * epx + gy * epy;
  epl_grad_squared = epl_grad_squared * epl_grad_squared / epl_length_squared;
  if (epl_grad_squared < FixedConstant(p.min_epl_grad_squared)) {
    *failure = PointOutcome::kEplGradientTooSmall;
    return false;
  }
  if (epl_grad_squared / (gx * gx + gy * gy) < FixedConstant(p.min_epl_angle_squared)) {
    *failure = PointOutcome::kEplAngleTooLarge;
    return false;
  }
  const B fac = FixedConstant(p.gradient_sample_dist) / A::Sqrt(epl_length_squared);
  *epxn = epx * fac;
  *epyn = epy * fac;
  return true;
}

/// The near point moved to the minimum depth z = 0.001 when it lies behind
/// it: the largest inverse depth recomputed, the near point with it.
template <typename B>
inline void FixedCloseAtMinDepthOf(const fx::Bfp& min_z, const B p_inf[3], const fx::Bfp k_t[3],
                                   B* max_idepth, B p_close[3]) {
  // (min_z - p_inf[2]) / k_t[2], the divisor a constant: fx::Bfp's
  // division is the product with its reciprocal.
  *max_idepth = (min_z - p_inf[2]) * fx::BfpReciprocal(k_t[2]);
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + k_t[i] * *max_idepth;
}

/// The near point cropped to max_epl_length_crop from the far point.
template <typename B>
inline void FixedCropCloseOf(const B p_far[3], const B& incx, const B& incy,
                             const fx::Bfp& max_crop, const B& inv_length, B p_close[3]) {
  p_close[0] = p_far[0] + incx * max_crop * inv_length;
  p_close[1] = p_far[1] + incy * max_crop * inv_length;
}

/// A segment shorter than min_epl_length_crop padded at both ends.
template <typename B>
inline void FixedPadSegmentOf(const fx::Bfp& min_crop, const B& epl_length, const B& incx,
                              const B& incy, B p_far[3], B p_close[3]) {
  const B pad = (min_crop - epl_length) * FixedConstant(0.5f);
  p_far[0] = p_far[0] - incx * pad;
  p_far[1] = p_far[1] - incy * pad;
  p_close[0] = p_close[0] + incx * pad;
  p_close[1] = p_close[1] + incy * pad;
}

/// One border correction of the near point: along its axis (0: x, 1: y)
/// onto `edge` (a constant), the other coordinate along the line.
template <typename B>
inline void FixedCorrectCloseOf(int axis, const B& edge, const B& incx, const B& incy,
                                B p_close[3]) {
  const B to_add = (edge - p_close[axis]) / (axis == 0 ? incx : incy);
  p_close[0] = p_close[0] + to_add * incx;
  p_close[1] = p_close[1] + to_add * incy;
}

/// The near point outside the border box: corrected onto the box along
/// x, then along y; true when it stays outside or the segment is then
/// shorter than 8 pixels.
template <typename B>
inline bool FixedCloseOutsideAfterCorrectionOf(const fx::Bfp& border, const fx::Bfp& width,
                                               const fx::Bfp& height, const B p_far[3],
                                               const B& incx, const B& incy, B p_close[3]) {
  const bool left = !(p_close[0] > border);
  const bool right = !(p_close[0] < width - border);
  if (left) {
    FixedCorrectCloseOf<B>(0, border, incx, incy, p_close);
  } else if (right) {
    FixedCorrectCloseOf<B>(0, width - border, incx, incy, p_close);
  }
  const bool top = !(p_close[1] > border);
  const bool bottom = !(p_close[1] < height - border);
  if (top) {
    FixedCorrectCloseOf<B>(1, border, incx, incy, p_close);
  } else if (bottom) {
    FixedCorrectCloseOf<B>(1, height - border, incx, incy, p_close);
  }
  const B fincx = p_close[0] - p_far[0];
  const B fincy = p_close[1] - p_far[1];
  // new length < 8 as its square < 64: no square root needed.
  const bool outside = FixedOutsideBoxOf(p_close[0], p_close[1], border, width, height);
  const bool too_short = fincx * fincx + fincy * fincy < fx::BfpFromInt(64);
  return outside || too_short;
}

/// SetupLineStereo; the search range (SearchRange) folded in.
template <typename A>
inline StereoStatus FixedSetupLineStereoOf(const DerivedParams& d, const ParamBlock& p,
                                           PointAction action, const MapPoint& point, int u, int v,
                                           const KeyframePatch& patch, const typename A::B& epxn,
                                           const typename A::B& epyn, ScanSetup* s) {
  typedef typename A::B B;
  const fx::Bfp zero = fx::BfpZero();
  const fx::Bfp two = fx::BfpFromInt(2);
  B min_idepth = zero;
  B prior_idepth = fx::BfpFromInt(1);
  B max_idepth = FixedConstant(d.max_idepth);
  if (action == PointAction::kUpdate) {
    const B smoothed = A::FromFloat(point.idepth_smoothed);
    const B sv = A::Sqrt(A::FromFloat(point.idepth_var_smoothed));
    const fx::Bfp var_fac = FixedConstant(p.stereo_epl_var_fac);
    B lo = smoothed - sv * var_fac;
    B hi = smoothed + sv * var_fac;
    if (lo < zero) lo = zero;
    if (hi > max_idepth) hi = max_idepth;
    min_idepth = lo;
    prior_idepth = smoothed;
    max_idepth = hi;
  }
  const B uf = A::FromInt(u);
  const B vf = A::FromInt(v);
  const fx::Bfp width = fx::BfpFromInt(d.width);
  const fx::Bfp height = fx::BfpFromInt(d.height);
  const B kinv_p[3] = {FixedConstant(d.fxi) * uf + FixedConstant(d.cxi),
                       FixedConstant(d.fyi) * vf + FixedConstant(d.cyi), fx::BfpFromInt(1)};
  for (int i = 0; i < 3; ++i) s->kinv_p[i] = A::ToFloat(kinv_p[i]);
  fx::Bfp k_t[3];
  B p_inf[3];
  B p_real[3];
  const B inv_prior = A::Reciprocal(prior_idepth);
  for (int i = 0; i < 3; ++i) {
    k_t[i] = FixedConstant(d.k_t[i]);
    p_inf[i] = FixedConstant(d.k_r[i][0]) * kinv_p[0] + FixedConstant(d.k_r[i][1]) * kinv_p[1] +
               FixedConstant(d.k_r[i][2]) * kinv_p[2];
    p_real[i] = p_inf[i] * inv_prior + k_t[i];
  }
  const B rescale = p_real[2] * prior_idepth;
  s->rescale_factor = A::ToFloat(rescale);
  s->epxn = A::ToFloat(epxn);
  s->epyn = A::ToFloat(epyn);

  const B ex = epxn * rescale;
  const B ey = epyn * rescale;
  const B first_x = uf - two * ex;
  const B first_y = vf - two * ey;
  const B last_x = uf + two * ex;
  const B last_y = vf + two * ey;
  const fx::Bfp width2 = width - two;
  const fx::Bfp height2 = height - two;
  if (!(first_x > zero && first_x < width2 && first_y > zero && first_y < height2 &&
        last_x > zero && last_x < width2 && last_y > zero && last_y < height2)) {
    return StereoStatus::kOutOfBounds;
  }
  if (!(rescale > FixedConstant(0.7f) && rescale < FixedConstant(1.4f))) {
    return StereoStatus::kOutOfBounds;
  }

  // The patch's top-left pixel (the point's pixel, 12 bits with the sign,
  // minus the radius): once per point, shared by the 5 samples.
  typedef typename A::I I;
  const I u0 = A::Int(u, 12) - I(kPatchRadius);
  const I v0 = A::Int(v, 12) - I(kPatchRadius);
  s->real_val[3] = FixedInterpolatePatchOf<A>(patch, u0, v0, uf + ex, vf + ey);
  s->real_val[1] = FixedInterpolatePatchOf<A>(patch, u0, v0, uf - ex, vf - ey);
  s->real_val[2] = FixedInterpolatePatchOf<A>(patch, u0, v0, uf, vf);
  s->real_val[0] = FixedInterpolatePatchOf<A>(patch, u0, v0, first_x, first_y);
  s->real_val[4] = FixedInterpolatePatchOf<A>(patch, u0, v0, last_x, last_y);
  // Half central differences: 8-bit pixels (9 bits as signed operands)
  // subtracted, halved exactly (Q.1 to float).
  const int r0 = kPatchRadius;
  s->kf_gx = A::FixedToFloat(A::Int(patch.px[r0][r0 + 1], 9) - A::Int(patch.px[r0][r0 - 1], 9), 1);
  s->kf_gy = A::FixedToFloat(A::Int(patch.px[r0 + 1][r0], 9) - A::Int(patch.px[r0 - 1][r0], 9), 1);

  const fx::Bfp min_z = FixedConstant(0.001f);
  B p_close[3];
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + k_t[i] * max_idepth;
  if (p_close[2] < min_z) FixedCloseAtMinDepthOf<B>(min_z, p_inf, k_t, &max_idepth, p_close);
  const B inv_close_z = A::Reciprocal(p_close[2]);
  for (int i = 0; i < 3; ++i) p_close[i] = p_close[i] * inv_close_z;

  B p_far[3];
  for (int i = 0; i < 3; ++i) p_far[i] = p_inf[i] + k_t[i] * min_idepth;
  if (p_far[2] < min_z || max_idepth < min_idepth) return StereoStatus::kOutOfBounds;
  const B inv_far_z = A::Reciprocal(p_far[2]);
  for (int i = 0; i < 3; ++i) p_far[i] = p_far[i] * inv_far_z;

  if (A::IsNan(p_far[0] + p_close[0])) return StereoStatus::kArithmetic;

  B incx = p_close[0] - p_far[0];
  B incy = p_close[1] - p_far[1];
  const B epl_length = A::Sqrt(incx * incx + incy * incy);
  if (!(epl_length > zero) || A::IsInf(epl_length)) return StereoStatus::kArithmetic;
  const B inv_length = A::Reciprocal(epl_length);

  const fx::Bfp max_crop = FixedConstant(p.max_epl_length_crop);
  if (epl_length > max_crop) FixedCropCloseOf<B>(p_far, incx, incy, max_crop, inv_length, p_close);
  const B step = FixedConstant(p.gradient_sample_dist) * inv_length;
  incx = incx * step;
  incy = incy * step;

  p_far[0] = p_far[0] - incx;
  p_far[1] = p_far[1] - incy;
  p_close[0] = p_close[0] + incx;
  p_close[1] = p_close[1] + incy;
  const fx::Bfp min_crop = FixedConstant(p.min_epl_length_crop);
  if (epl_length < min_crop) FixedPadSegmentOf<B>(min_crop, epl_length, incx, incy, p_far, p_close);

  const fx::Bfp border = FixedConstant(p.sample_point_to_border);
  if (FixedOutsideBoxOf(p_far[0], p_far[1], border, width, height)) {
    return StereoStatus::kOutOfBounds;
  }
  if (FixedOutsideBoxOf(p_close[0], p_close[1], border, width, height) &&
      FixedCloseOutsideAfterCorrectionOf<B>(border, width, height, p_far, incx, incy, p_close)) {
    return StereoStatus::kOutOfBounds;
  }
  s->p_far[0] = A::ToFloat(p_far[0]);
  s->p_far[1] = A::ToFloat(p_far[1]);
  s->p_close[0] = A::ToFloat(p_close[0]);
  s->p_close[1] = A::ToFloat(p_close[1]);
  s->inc[0] = A::ToFloat(incx);
  s->inc[1] = A::ToFloat(incy);
  s->epl_length = A::ToFloat(epl_length);
  return StereoStatus::kOk;
}

/// The Epipolar Line and 5-Point Unit's work for one point
/// (FixedEpipolarLinePoint) over A.
template <typename A>
inline EplPoint FixedEpipolarLinePointOf(const DerivedParams& d, const ParamBlock& p,
                                         const CheckedPoint& in) {
  typedef typename A::B B;
  EplPoint out = UnscannedEplPoint(in);
  if (in.action == PointAction::kNone) return out;
  B epxn = fx::BfpZero();
  B epyn = fx::BfpZero();
  PointOutcome failure = PointOutcome::kNotVisited;
  if (!FixedMakeAndCheckEplOf<A>(d, p, in.x, in.y, in.patch, &epxn, &epyn, &failure)) {
    out.point.outcome = static_cast<uint8_t>(failure);
    out.action = PointAction::kNone;
    return out;
  }
  out.status = FixedSetupLineStereoOf<A>(d, p, in.action, in.point, in.x, in.y, in.patch, epxn,
                                         epyn, &out.setup);
  out.scan = out.status == StereoStatus::kOk;
  return out;
}

/// The sub-pixel step towards the step before (sign -1) or after (+1) the
/// best match: dd = g_this / (g_this - g_other), the position moved by
/// dd * inc, the error by 2 dd g_this + (g_other - g_this) dd^2.
template <typename B>
inline void FixedSubpixelPreOf(const B inc[2], const B& grad_pre_pre, const B& grad_pre_this,
                               B* best_x, B* best_y, B* best_err) {
  const fx::Bfp two = fx::BfpFromInt(2);
  const B dd = grad_pre_this / (grad_pre_this - grad_pre_pre);
  *best_x = *best_x - dd * inc[0];
  *best_y = *best_y - dd * inc[1];
  *best_err = *best_err - two * dd * grad_pre_this - (grad_pre_pre - grad_pre_this) * dd * dd;
}
template <typename B>
inline void FixedSubpixelPostOf(const B inc[2], const B& grad_post_post, const B& grad_post_this,
                                B* best_x, B* best_y, B* best_err) {
  const fx::Bfp two = fx::BfpFromInt(2);
  const B dd = grad_post_this / (grad_post_this - grad_post_post);
  *best_x = *best_x + dd * inc[0];
  *best_y = *best_y + dd * inc[1];
  *best_err = *best_err + two * dd * grad_post_this + (grad_post_post - grad_post_this) * dd * dd;
}

/// The LPU result's sub-pixel refinement (SubpixelStereo); the four sign
/// tests made once each.
template <typename B>
inline bool FixedSubpixelStereoOf(const B inc[2], B* best_x, B* best_y, B* best_err,
                                  const B& err_pre, const B& err_post, const B& diff_pre,
                                  const B& diff_post) {
  const fx::Bfp zero = fx::BfpZero();
  const B grad_pre_pre = -(err_pre - diff_pre);
  const B grad_pre_this = *best_err - diff_pre;
  const B grad_post_this = -(*best_err - diff_post);
  const B grad_post_post = err_post - diff_post;
  const bool pre_pre_negative = grad_pre_pre < zero;
  const bool pre_this_negative = grad_pre_this < zero;
  const bool post_this_negative = grad_post_this < zero;
  const bool post_post_negative = grad_post_post < zero;
  bool interp_pre = false;
  bool interp_post = false;
  if (post_this_negative ^ pre_this_negative) {
    // zero crossing exactly in between: inconsistent
  } else if (pre_pre_negative ^ pre_this_negative) {
    if (!(post_post_negative ^ post_this_negative)) interp_pre = true;
  } else if (post_post_negative ^ post_this_negative) {
    interp_post = true;
  }
  if (interp_pre) {
    FixedSubpixelPreOf<B>(inc, grad_pre_pre, grad_pre_this, best_x, best_y, best_err);
    return true;
  }
  if (interp_post) {
    FixedSubpixelPostOf<B>(inc, grad_post_post, grad_post_this, best_x, best_y, best_err);
    return true;
  }
  return false;
}

/// The triangulation along the image axis a (0: x, 1: y) of the step.
template <typename B>
inline void FixedTriangulateAlongOf(int a, const DerivedParams& d, const B inc[2],
                                    const B kinv_p[3], const B& best, const B& dot2, B* idnew,
                                    B* alpha) {
  const fx::Bfp fi = FixedConstant(a == 0 ? d.fxi : d.fyi);
  const fx::Bfp ci = FixedConstant(a == 0 ? d.cxi : d.cyi);
  const fx::Bfp ta = FixedConstant(d.t[a]);
  const fx::Bfp t2 = FixedConstant(d.t[2]);
  const B old = fi * best + ci;
  const B nominator = old * t2 - ta;
  const B dot_a = FixedDot3Of(kinv_p, d.r_row[a]);
  *idnew = (dot_a - old * dot2) / nominator;
  *alpha = inc[a] * fi * (dot_a * t2 - dot2 * ta) / (nominator * nominator);
}

/// New Depth Calculation (FixedNewDepth) over A.
template <typename A>
inline StereoResult FixedNewDepthOf(const DerivedParams& d, const ParamBlock& p, const ScanSetup& s,
                                    const LpuResult& lpu) {
  typedef typename A::B B;
  StereoResult out;
  out.status = StereoStatus::kOk;
  out.idepth = 0.0f;
  out.var = 0.0f;
  out.epl_length = s.epl_length;

  B best_err = A::FromFloat(lpu.best_err);
  const B second_err = A::FromFloat(lpu.second_err);
  const fx::Bfp max_error = FixedConstant(p.max_error_stereo);
  if (best_err > fx::BfpFromInt(4) * max_error) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }
  const int loop_distance = lpu.loop_best - lpu.loop_second;
  const int abs_loop_distance = loop_distance < 0 ? -loop_distance : loop_distance;
  if (abs_loop_distance > 1 && FixedConstant(p.min_distance_error_stereo) * best_err > second_err) {
    out.status = StereoStatus::kUnclearWinner;
    return out;
  }
  const B inc[2] = {A::FromFloat(s.inc[0]), A::FromFloat(s.inc[1])};
  B best_x = A::FromFloat(lpu.best_x);
  B best_y = A::FromFloat(lpu.best_y);
  const bool did_subpixel =
      d.subpixel ? FixedSubpixelStereoOf<B>(
                       inc, &best_x, &best_y, &best_err, A::FromFloat(lpu.best_err_pre),
                       A::FromFloat(lpu.best_err_post), A::FromFloat(lpu.best_diff_err_pre),
                       A::FromFloat(lpu.best_diff_err_post))
                 : false;

  const B sample_dist = FixedConstant(p.gradient_sample_dist) * A::FromFloat(s.rescale_factor);
  B real[5];
  for (int i = 0; i < 5; ++i) real[i] = A::FromFloat(s.real_val[i]);
  B grad_along_line = fx::BfpZero();
  for (int i = 4; i > 0; --i) {
    const B t = real[i] - real[i - 1];
    grad_along_line = grad_along_line + t * t;
  }
  grad_along_line = grad_along_line / (sample_dist * sample_dist);
  if (best_err > max_error + A::Sqrt(grad_along_line) * fx::BfpFromInt(20)) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }

  const B kinv_p[3] = {A::FromFloat(s.kinv_p[0]), A::FromFloat(s.kinv_p[1]),
                       A::FromFloat(s.kinv_p[2])};
  B idnew;
  B alpha;
  const B dot2 = FixedDot3Of(kinv_p, d.r_row[2]);
  if (inc[0] * inc[0] > inc[1] * inc[1]) {
    FixedTriangulateAlongOf<B>(0, d, inc, kinv_p, best_x, dot2, &idnew, &alpha);
  } else {
    FixedTriangulateAlongOf<B>(1, d, inc, kinv_p, best_y, dot2, &idnew, &alpha);
  }
  if (idnew < fx::BfpZero() && !d.allow_negative) {
    out.status = StereoStatus::kNegativeDepth;
    return out;
  }

  const fx::Bfp eps = FixedConstant(p.division_eps);
  const B photo_disp_error =
      fx::BfpFromInt(4) * FixedConstant(p.camera_pixel_noise2) / (grad_along_line + eps);
  const fx::Bfp tracking_error_fac =
      FixedConstant(0.25f) * (fx::BfpFromInt(1) + FixedConstant(p.tracking_residual));
  const B gx = A::FromFloat(s.kf_gx);
  const B gy = A::FromFloat(s.kf_gy);
  const B geo = (gx * A::FromFloat(s.epxn) + gy * A::FromFloat(s.epyn)) + eps;
  const B geo_disp_error =
      tracking_error_fac * tracking_error_fac * (gx * gx + gy * gy) / (geo * geo);
  const B discretization = FixedConstant(did_subpixel ? 0.05f : 0.5f) * sample_dist * sample_dist;
  out.var = A::ToFloat(alpha * alpha * (discretization + geo_disp_error + photo_disp_error));
  out.idepth = A::ToFloat(idnew);
  return out;
}

/// SkipUpdatesAfter on the fixed datapath.
template <typename A>
inline uint8_t FixedSkipUpdatesAfterOf(const ParamBlock& p, const typename A::B& epl_length) {
  typedef typename A::B B;
  const fx::Bfp crop = FixedConstant(p.min_epl_length_crop);
  if (!(epl_length < crop)) return 0;
  // The base increment from the parameters only: a per-update constant.
  fx::Bfp base = FixedConstant(p.num_frames_tracked_on_keyframe) /
                 (FixedConstant(p.num_mapped_on_keyframe) + fx::BfpFromInt(5));
  const fx::Bfp three = fx::BfpFromInt(3);
  if (base < three) base = three;
  B inc = base + A::FromInt(A::TruncateToInt(epl_length * fx::BfpFromInt(10000)) % 2);
  if (epl_length < FixedConstant(0.5f) * crop) inc = inc * three;
  if (!(inc < fx::BfpFromInt(256))) return 255;
  const int skip = A::TruncateToInt(inc) - 1;
  return static_cast<uint8_t>(skip < 0 ? 0 : skip);
}

/// LSD-SLAM's UNZERO on a Bfp (|v| < 1e-10 becomes +-1e-10); its three
/// compares all made before the selects.
template <typename B>
inline B FixedUnzeroOf(const B& v) {
  const fx::Bfp eps = FixedConstant(1e-10f);
  const fx::Bfp zero = fx::BfpZero();
  const bool negative = v < zero;
  const bool above_minus_eps = v > -eps;
  const bool below_eps = v < eps;
  if (negative) return above_minus_eps ? B(-eps) : v;
  return below_eps ? B(eps) : v;
}

/// Depth Integration's create side: a new hypothesis from a good result.
template <typename A>
inline void FixedCreateDepthOf(const ParamBlock& p, const StereoResult& r, MapPoint* point) {
  if (r.status != StereoStatus::kOk) {
    if (r.status == StereoStatus::kErrorTooLarge || IsNotGoodForStereo(r.status)) {
      point->blacklisted = DecrementBlacklist(point->blacklisted);
    }
    point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
    return;
  }
  if (A::FromFloat(r.var) > FixedConstant(p.max_var)) {
    point->outcome = static_cast<uint8_t>(PointOutcome::kCreateVarianceTooLarge);
    return;
  }
  *point = MakeHypothesis(
      A::ToFloat(FixedUnzeroOf(A::FromFloat(r.idepth))), r.var,
      static_cast<float>(fx::BfpTruncateToInt(FixedConstant(p.validity_counter_initial_observe))));
  point->outcome = static_cast<uint8_t>(PointOutcome::kCreated);
}

/// The variance grown by fail_var_inc_fac and written out; true when it is
/// then above max_var.
template <typename A>
inline bool FixedGrowVarianceOf(const ParamBlock& p, typename A::B* var, MapPoint* point) {
  *var = *var * FixedConstant(p.fail_var_inc_fac);
  point->idepth_var = A::ToFloat(*var);
  return *var > FixedConstant(p.max_var);
}

/// Depth Integration's update after a failed stereo search.
template <typename A>
inline void FixedUpdateFailedOf(const ParamBlock& p, const StereoResult& r, typename A::B var,
                                MapPoint* point) {
  int32_t validity = A::TruncateToInt(A::FromFloat(point->validity_counter) -
                                      FixedConstant(p.validity_counter_dec));
  if (validity < 0) validity = 0;
  point->validity_counter = A::FixedToFloat(validity, 0);
  point->skip_updates = 0;
  if (FixedGrowVarianceOf<A>(p, &var, point)) {
    point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
    point->blacklisted = DecrementBlacklist(point->blacklisted);
  }
  point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
}

/// The observation inconsistent with the prior: diff_fac diff^2 above the
/// two variances' sum.
template <typename A>
inline bool FixedInconsistentOf(const ParamBlock& p, const typename A::B& obs_idepth,
                                const typename A::B& obs_var, const MapPoint& point) {
  typedef typename A::B B;
  const B diff = obs_idepth - A::FromFloat(point.idepth_smoothed);
  return FixedConstant(p.diff_fac_observe) * diff * diff >
         obs_var + A::FromFloat(point.idepth_var_smoothed);
}

/// The EKF fusion of a consistent observation, the validity counter and
/// its cap, the skip count of a short segment.
template <typename A>
inline void FixedUpdateFusedOf(const ParamBlock& p, const StereoResult& r, const typename A::B& var,
                               const typename A::B& obs_idepth, const typename A::B& obs_var,
                               float max_grad, MapPoint* point) {
  typedef typename A::B B;
  // The EKF update: gain w = var_obs / (var_obs + var_prior), one reciprocal.
  B id_var = var * FixedConstant(p.succ_var_inc_fac);
  const B w = obs_var / (obs_var + id_var);
  point->idepth = A::ToFloat(
      FixedUnzeroOf((fx::BfpFromInt(1) - w) * obs_idepth + w * A::FromFloat(point->idepth)));
  id_var = id_var * w;
  if (id_var < var) point->idepth_var = A::ToFloat(id_var);
  const int32_t validity = A::TruncateToInt(A::FromFloat(point->validity_counter) +
                                            FixedConstant(p.validity_counter_inc));
  B counter = A::FromInt(validity);
  // max_grad / 255: the divisor a constant (the product with its reciprocal).
  const B cap = FixedConstant(p.validity_counter_max) +
                A::FromFloat(max_grad) * FixedConstant(p.validity_counter_max_variable) *
                    fx::BfpReciprocal(fx::BfpFromInt(255));
  if (counter > cap) counter = A::FromInt(A::TruncateToInt(cap));
  point->validity_counter = A::ToFloat(counter);
  const B epl_length = A::FromFloat(r.epl_length);
  if (epl_length < FixedConstant(p.min_epl_length_crop)) {
    point->skip_updates = FixedSkipUpdatesAfterOf<A>(p, epl_length);
  }
  point->outcome = static_cast<uint8_t>(PointOutcome::kUpdated);
}

/// Depth Integration of one point (FixedIntegrateDepth) over A.
template <typename A>
inline void FixedIntegrateDepthOf(const ParamBlock& p, PointAction action, const StereoResult& r,
                                  float max_grad, MapPoint* point) {
  typedef typename A::B B;
  if (action == PointAction::kCreate) {
    FixedCreateDepthOf<A>(p, r, point);
    return;
  }
  if (action != PointAction::kUpdate) return;
  // The prior variance, converted once for every side.
  B var = A::FromFloat(point->idepth_var);
  if (IsNotGoodForStereo(r.status)) {
    FixedUpdateFailedOf<A>(p, r, var, point);
    return;
  }
  if (r.status != StereoStatus::kOk) {
    point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
    return;
  }
  const B obs_idepth = A::FromFloat(r.idepth);
  const B obs_var = A::FromFloat(r.var);
  if (FixedInconsistentOf<A>(p, obs_idepth, obs_var, *point)) {
    if (FixedGrowVarianceOf<A>(p, &var, point)) {
      point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
    }
    point->outcome = static_cast<uint8_t>(PointOutcome::kUpdateInconsistent);
    return;
  }
  FixedUpdateFusedOf<A>(p, r, var, obs_idepth, obs_var, max_grad, point);
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_OF_H_
