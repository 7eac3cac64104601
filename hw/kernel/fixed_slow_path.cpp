// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fixed_slow_path.h"

#include <cstdint>

#include "fixed_point.h"
#include "fixed_scan.h"

namespace fdm {
namespace {

using fx::Bfp;

/// The input edge: a float token field or parameter as a Bfp.
Bfp In(float v) { return fx::BfpFromFloat(v); }
/// The output edge.
float Out(const Bfp& v) { return fx::BfpToFloat(v); }

/// v truncated toward zero to an integer (LSD-SLAM's int assignment of the
/// validity counter); |v| < 2^31.
int32_t TruncateToInt(const Bfp& v) {
  if (v.nan || v.m == 0) return 0;
  const int64_t mag = v.m < 0 ? -int64_t{v.m} : int64_t{v.m};
  int64_t t = 0;
  if (v.e >= 0) {
    t = v.e > 14 ? (int64_t{1} << 31) - 1 : mag << v.e;
  } else {
    t = -v.e >= 62 ? 0 : mag >> (-v.e);
  }
  if (t > (int64_t{1} << 31) - 1) t = (int64_t{1} << 31) - 1;
  return static_cast<int32_t>(v.m < 0 ? -t : t);
}

/// Dot product (a0*b0 + a1*b1) + a2*b2 of a float 3-vector with a Bfp one.
Bfp Dot3(const Bfp a[3], const float b[3]) {
  return a[0] * In(b[0]) + a[1] * In(b[1]) + a[2] * In(b[2]);
}

/// v in the fixed-point format with frac_bits fractional bits, rounded to
/// nearest (a shift of the mantissa by the exponent); |v| < 2^40.
int64_t ToFixed(const Bfp& v, int frac_bits) {
  if (v.nan || v.m == 0) return 0;
  const int s = v.e + frac_bits;
  if (s >= 0) return fx::ShiftLeft(v.m, s > 40 ? 40 : s);
  return -s >= 62 ? 0 : fx::ShiftRightRound(v.m, -s);
}

/// A keyframe patch pixel (dx, dy from the centre) as a Bfp.
Bfp PatchPixel(const KeyframePatch& patch, int dx, int dy) {
  return fx::BfpFromInt(patch.px[kPatchRadius + dy][kPatchRadius + dx]);
}

bool OutsideBox(const Bfp& x, const Bfp& y, const Bfp& border, const Bfp& width,
                const Bfp& height) {
  return !(x > border) || !(x < width - border) || !(y > border) || !(y < height - border);
}

/// The keyframe at (x, y) from the patch centred on (u, v): the position in
/// Q.10 (the integer pixel and the Q0.10 bilinear weights), FixedBilinear to
/// a Q8.6 sample; the pattern value handed to the Loop Processing Unit,
/// which takes Q8.6 (exact as a float).
float FixedInterpolatePatch(const KeyframePatch& patch, int u, int v, const Bfp& x, const Bfp& y) {
  const int64_t xq = ToFixed(x, kBilinearWeightBits);
  const int64_t yq = ToFixed(y, kBilinearWeightBits);
  const int ix = static_cast<int>(xq >> kBilinearWeightBits);
  const int iy = static_cast<int>(yq >> kBilinearWeightBits);
  const int32_t wx = static_cast<int32_t>(xq & ((1 << kBilinearWeightBits) - 1));
  const int32_t wy = static_cast<int32_t>(yq & ((1 << kBilinearWeightBits) - 1));
  int c = ix - u + kPatchRadius;
  int r = iy - v + kPatchRadius;
  c = c < 0 ? 0 : (c > kPatchSize - 2 ? kPatchSize - 2 : c);
  r = r < 0 ? 0 : (r > kPatchSize - 2 ? kPatchSize - 2 : r);
  const int32_t q = FixedBilinear(patch.px[r][c], patch.px[r][c + 1], patch.px[r + 1][c],
                                  patch.px[r + 1][c + 1], wx, wy);
  return fx::ToFloat(q, kSampleFracBits);
}

/// makeAndCheckEPL (MakeAndCheckEpl).
bool FixedMakeAndCheckEpl(const DerivedParams& d, const ParamBlock& p, int x, int y,
                          const KeyframePatch& patch, Bfp* epxn, Bfp* epyn, PointOutcome* failure) {
  const Bfp t0 = In(d.this_to_other_t[0]);
  const Bfp t1 = In(d.this_to_other_t[1]);
  const Bfp t2 = In(d.this_to_other_t[2]);
  const Bfp epx = -In(d.fx) * t0 + t2 * (fx::BfpFromInt(x) - In(d.cx));
  const Bfp epy = -In(d.fy) * t1 + t2 * (fx::BfpFromInt(y) - In(d.cy));
  if ((epx + epy).nan) {
    *failure = PointOutcome::kStereoArithmetic;
    return false;
  }
  const Bfp epl_length_squared = epx * epx + epy * epy;
  if (epl_length_squared < In(p.min_epl_length_squared)) {
    *failure = PointOutcome::kEplTooShort;
    return false;
  }
  const Bfp gx = PatchPixel(patch, 1, 0) - PatchPixel(patch, -1, 0);
  const Bfp gy = PatchPixel(patch, 0, 1) - PatchPixel(patch, 0, -1);
  Bfp epl_grad_squared = gx * epx + gy * epy;
  epl_grad_squared = epl_grad_squared * epl_grad_squared / epl_length_squared;
  if (epl_grad_squared < In(p.min_epl_grad_squared)) {
    *failure = PointOutcome::kEplGradientTooSmall;
    return false;
  }
  if (epl_grad_squared / (gx * gx + gy * gy) < In(p.min_epl_angle_squared)) {
    *failure = PointOutcome::kEplAngleTooLarge;
    return false;
  }
  const Bfp fac = In(p.gradient_sample_dist) / fx::BfpSqrt(epl_length_squared);
  *epxn = epx * fac;
  *epyn = epy * fac;
  return true;
}

/// SetupLineStereo; the search range (SearchRange) folded in.
StereoStatus FixedSetupLineStereo(const DerivedParams& d, const ParamBlock& p, PointAction action,
                                  const MapPoint& point, int u, int v, const KeyframePatch& patch,
                                  const Bfp& epxn, const Bfp& epyn, ScanSetup* s) {
  const Bfp zero = fx::BfpZero();
  const Bfp two = fx::BfpFromInt(2);
  Bfp min_idepth = zero;
  Bfp prior_idepth = fx::BfpFromInt(1);
  Bfp max_idepth = In(d.max_idepth);
  if (action == PointAction::kUpdate) {
    const Bfp smoothed = In(point.idepth_smoothed);
    const Bfp sv = fx::BfpSqrt(In(point.idepth_var_smoothed));
    const Bfp var_fac = In(p.stereo_epl_var_fac);
    Bfp lo = smoothed - sv * var_fac;
    Bfp hi = smoothed + sv * var_fac;
    if (lo < zero) lo = zero;
    if (hi > max_idepth) hi = max_idepth;
    min_idepth = lo;
    prior_idepth = smoothed;
    max_idepth = hi;
  }
  const Bfp uf = fx::BfpFromInt(u);
  const Bfp vf = fx::BfpFromInt(v);
  const Bfp width = fx::BfpFromInt(d.width);
  const Bfp height = fx::BfpFromInt(d.height);
  const Bfp kinv_p[3] = {In(d.fxi) * uf + In(d.cxi), In(d.fyi) * vf + In(d.cyi), fx::BfpFromInt(1)};
  for (int i = 0; i < 3; ++i) s->kinv_p[i] = Out(kinv_p[i]);
  Bfp k_t[3];
  Bfp p_inf[3];
  Bfp p_real[3];
  const Bfp inv_prior = fx::BfpReciprocal(prior_idepth);
  for (int i = 0; i < 3; ++i) {
    k_t[i] = In(d.k_t[i]);
    p_inf[i] =
        In(d.k_r[i][0]) * kinv_p[0] + In(d.k_r[i][1]) * kinv_p[1] + In(d.k_r[i][2]) * kinv_p[2];
    p_real[i] = p_inf[i] * inv_prior + k_t[i];
  }
  const Bfp rescale = p_real[2] * prior_idepth;
  s->rescale_factor = Out(rescale);
  s->epxn = Out(epxn);
  s->epyn = Out(epyn);

  const Bfp ex = epxn * rescale;
  const Bfp ey = epyn * rescale;
  const Bfp first_x = uf - two * ex;
  const Bfp first_y = vf - two * ey;
  const Bfp last_x = uf + two * ex;
  const Bfp last_y = vf + two * ey;
  const Bfp width2 = width - two;
  const Bfp height2 = height - two;
  if (!(first_x > zero && first_x < width2 && first_y > zero && first_y < height2 &&
        last_x > zero && last_x < width2 && last_y > zero && last_y < height2)) {
    return StereoStatus::kOutOfBounds;
  }
  if (!(rescale > In(0.7f) && rescale < In(1.4f))) return StereoStatus::kOutOfBounds;

  s->real_val[3] = FixedInterpolatePatch(patch, u, v, uf + ex, vf + ey);
  s->real_val[1] = FixedInterpolatePatch(patch, u, v, uf - ex, vf - ey);
  s->real_val[2] = FixedInterpolatePatch(patch, u, v, uf, vf);
  s->real_val[0] = FixedInterpolatePatch(patch, u, v, first_x, first_y);
  s->real_val[4] = FixedInterpolatePatch(patch, u, v, last_x, last_y);
  // Half central differences: integers, halved exactly.
  s->kf_gx = 0.5f * static_cast<float>(patch.px[kPatchRadius][kPatchRadius + 1] -
                                       patch.px[kPatchRadius][kPatchRadius - 1]);
  s->kf_gy = 0.5f * static_cast<float>(patch.px[kPatchRadius + 1][kPatchRadius] -
                                       patch.px[kPatchRadius - 1][kPatchRadius]);

  const Bfp min_z = In(0.001f);
  Bfp p_close[3];
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + k_t[i] * max_idepth;
  if (p_close[2] < min_z) {
    max_idepth = (min_z - p_inf[2]) / k_t[2];
    for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + k_t[i] * max_idepth;
  }
  const Bfp inv_close_z = fx::BfpReciprocal(p_close[2]);
  for (int i = 0; i < 3; ++i) p_close[i] = p_close[i] * inv_close_z;

  Bfp p_far[3];
  for (int i = 0; i < 3; ++i) p_far[i] = p_inf[i] + k_t[i] * min_idepth;
  if (p_far[2] < min_z || max_idepth < min_idepth) return StereoStatus::kOutOfBounds;
  const Bfp inv_far_z = fx::BfpReciprocal(p_far[2]);
  for (int i = 0; i < 3; ++i) p_far[i] = p_far[i] * inv_far_z;

  if ((p_far[0] + p_close[0]).nan) return StereoStatus::kArithmetic;

  Bfp incx = p_close[0] - p_far[0];
  Bfp incy = p_close[1] - p_far[1];
  const Bfp epl_length = fx::BfpSqrt(incx * incx + incy * incy);
  if (!(epl_length > zero) || fx::BfpIsInf(epl_length)) return StereoStatus::kArithmetic;
  const Bfp inv_length = fx::BfpReciprocal(epl_length);

  const Bfp max_crop = In(p.max_epl_length_crop);
  if (epl_length > max_crop) {
    p_close[0] = p_far[0] + incx * max_crop * inv_length;
    p_close[1] = p_far[1] + incy * max_crop * inv_length;
  }
  const Bfp step = In(p.gradient_sample_dist) * inv_length;
  incx = incx * step;
  incy = incy * step;

  p_far[0] = p_far[0] - incx;
  p_far[1] = p_far[1] - incy;
  p_close[0] = p_close[0] + incx;
  p_close[1] = p_close[1] + incy;
  const Bfp min_crop = In(p.min_epl_length_crop);
  if (epl_length < min_crop) {
    const Bfp pad = (min_crop - epl_length) * In(0.5f);
    p_far[0] = p_far[0] - incx * pad;
    p_far[1] = p_far[1] - incy * pad;
    p_close[0] = p_close[0] + incx * pad;
    p_close[1] = p_close[1] + incy * pad;
  }

  const Bfp border = In(p.sample_point_to_border);
  if (OutsideBox(p_far[0], p_far[1], border, width, height)) return StereoStatus::kOutOfBounds;
  if (OutsideBox(p_close[0], p_close[1], border, width, height)) {
    if (!(p_close[0] > border)) {
      const Bfp to_add = (border - p_close[0]) / incx;
      p_close[0] = p_close[0] + to_add * incx;
      p_close[1] = p_close[1] + to_add * incy;
    } else if (!(p_close[0] < width - border)) {
      const Bfp to_add = (width - border - p_close[0]) / incx;
      p_close[0] = p_close[0] + to_add * incx;
      p_close[1] = p_close[1] + to_add * incy;
    }
    if (!(p_close[1] > border)) {
      const Bfp to_add = (border - p_close[1]) / incy;
      p_close[0] = p_close[0] + to_add * incx;
      p_close[1] = p_close[1] + to_add * incy;
    } else if (!(p_close[1] < height - border)) {
      const Bfp to_add = (height - border - p_close[1]) / incy;
      p_close[0] = p_close[0] + to_add * incx;
      p_close[1] = p_close[1] + to_add * incy;
    }
    const Bfp fincx = p_close[0] - p_far[0];
    const Bfp fincy = p_close[1] - p_far[1];
    // new length < 8 as its square < 64: no square root needed.
    if (OutsideBox(p_close[0], p_close[1], border, width, height) ||
        fincx * fincx + fincy * fincy < fx::BfpFromInt(64)) {
      return StereoStatus::kOutOfBounds;
    }
  }
  s->p_far[0] = Out(p_far[0]);
  s->p_far[1] = Out(p_far[1]);
  s->p_close[0] = Out(p_close[0]);
  s->p_close[1] = Out(p_close[1]);
  s->inc[0] = Out(incx);
  s->inc[1] = Out(incy);
  s->epl_length = Out(epl_length);
  return StereoStatus::kOk;
}

/// The LPU result's sub-pixel refinement (SubpixelStereo).
bool FixedSubpixelStereo(const Bfp inc[2], Bfp* best_x, Bfp* best_y, Bfp* best_err,
                         const Bfp& err_pre, const Bfp& err_post, const Bfp& diff_pre,
                         const Bfp& diff_post) {
  const Bfp zero = fx::BfpZero();
  const Bfp two = fx::BfpFromInt(2);
  const Bfp grad_pre_pre = -(err_pre - diff_pre);
  const Bfp grad_pre_this = *best_err - diff_pre;
  const Bfp grad_post_this = -(*best_err - diff_post);
  const Bfp grad_post_post = err_post - diff_post;
  bool interp_pre = false;
  bool interp_post = false;
  if ((grad_post_this < zero) ^ (grad_pre_this < zero)) {
    // zero crossing exactly in between: inconsistent
  } else if ((grad_pre_pre < zero) ^ (grad_pre_this < zero)) {
    if (!((grad_post_post < zero) ^ (grad_post_this < zero))) interp_pre = true;
  } else if ((grad_post_post < zero) ^ (grad_post_this < zero)) {
    interp_post = true;
  }
  if (interp_pre) {
    const Bfp dd = grad_pre_this / (grad_pre_this - grad_pre_pre);
    *best_x = *best_x - dd * inc[0];
    *best_y = *best_y - dd * inc[1];
    *best_err = *best_err - two * dd * grad_pre_this - (grad_pre_pre - grad_pre_this) * dd * dd;
    return true;
  }
  if (interp_post) {
    const Bfp dd = grad_post_this / (grad_post_this - grad_post_post);
    *best_x = *best_x + dd * inc[0];
    *best_y = *best_y + dd * inc[1];
    *best_err = *best_err + two * dd * grad_post_this + (grad_post_post - grad_post_this) * dd * dd;
    return true;
  }
  return false;
}

/// SkipUpdatesAfter on the fixed datapath.
uint8_t FixedSkipUpdatesAfter(const ParamBlock& p, const Bfp& epl_length) {
  const Bfp crop = In(p.min_epl_length_crop);
  if (!(epl_length < crop)) return 0;
  Bfp inc =
      In(p.num_frames_tracked_on_keyframe) / (In(p.num_mapped_on_keyframe) + fx::BfpFromInt(5));
  const Bfp three = fx::BfpFromInt(3);
  if (inc < three) inc = three;
  inc = inc + fx::BfpFromInt(TruncateToInt(epl_length * fx::BfpFromInt(10000)) % 2);
  if (epl_length < In(0.5f) * crop) inc = inc * three;
  if (!(inc < fx::BfpFromInt(256))) return 255;
  const int skip = TruncateToInt(inc) - 1;
  return static_cast<uint8_t>(skip < 0 ? 0 : skip);
}

/// LSD-SLAM's UNZERO on a Bfp (|v| < 1e-10 becomes +-1e-10).
Bfp FixedUnzero(const Bfp& v) {
  const Bfp eps = In(1e-10f);
  const Bfp zero = fx::BfpZero();
  if (v < zero) return v > -eps ? -eps : v;
  return v < eps ? eps : v;
}

}  // namespace

EplPoint FixedEpipolarLinePoint(const DerivedParams& d, const ParamBlock& p,
                                const CheckedPoint& in) {
  EplPoint out = UnscannedEplPoint(in);
  if (in.action == PointAction::kNone) return out;
  Bfp epxn = fx::BfpZero();
  Bfp epyn = fx::BfpZero();
  PointOutcome failure = PointOutcome::kNotVisited;
  if (!FixedMakeAndCheckEpl(d, p, in.x, in.y, in.patch, &epxn, &epyn, &failure)) {
    out.point.outcome = static_cast<uint8_t>(failure);
    out.action = PointAction::kNone;
    return out;
  }
  out.status =
      FixedSetupLineStereo(d, p, in.action, in.point, in.x, in.y, in.patch, epxn, epyn, &out.setup);
  out.scan = out.status == StereoStatus::kOk;
  return out;
}

StereoResult FixedNewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& s,
                           const LpuResult& lpu) {
  StereoResult out;
  out.status = StereoStatus::kOk;
  out.idepth = 0.0f;
  out.var = 0.0f;
  out.epl_length = s.epl_length;

  Bfp best_err = In(lpu.best_err);
  const Bfp second_err = In(lpu.second_err);
  const Bfp max_error = In(p.max_error_stereo);
  if (best_err > fx::BfpFromInt(4) * max_error) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }
  const int loop_distance = lpu.loop_best - lpu.loop_second;
  const int abs_loop_distance = loop_distance < 0 ? -loop_distance : loop_distance;
  if (abs_loop_distance > 1 && In(p.min_distance_error_stereo) * best_err > second_err) {
    out.status = StereoStatus::kUnclearWinner;
    return out;
  }
  const Bfp inc[2] = {In(s.inc[0]), In(s.inc[1])};
  Bfp best_x = In(lpu.best_x);
  Bfp best_y = In(lpu.best_y);
  const bool did_subpixel =
      d.subpixel ? FixedSubpixelStereo(inc, &best_x, &best_y, &best_err, In(lpu.best_err_pre),
                                       In(lpu.best_err_post), In(lpu.best_diff_err_pre),
                                       In(lpu.best_diff_err_post))
                 : false;

  const Bfp sample_dist = In(p.gradient_sample_dist) * In(s.rescale_factor);
  Bfp real[5];
  for (int i = 0; i < 5; ++i) real[i] = In(s.real_val[i]);
  Bfp grad_along_line = fx::BfpZero();
  for (int i = 4; i > 0; --i) {
    const Bfp t = real[i] - real[i - 1];
    grad_along_line = grad_along_line + t * t;
  }
  grad_along_line = grad_along_line / (sample_dist * sample_dist);
  if (best_err > max_error + fx::BfpSqrt(grad_along_line) * fx::BfpFromInt(20)) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }

  const Bfp kinv_p[3] = {In(s.kinv_p[0]), In(s.kinv_p[1]), In(s.kinv_p[2])};
  const Bfp t0 = In(d.t[0]);
  const Bfp t1 = In(d.t[1]);
  const Bfp t2 = In(d.t[2]);
  Bfp idnew;
  Bfp alpha;
  const Bfp dot2 = Dot3(kinv_p, d.r_row[2]);
  if (inc[0] * inc[0] > inc[1] * inc[1]) {
    const Bfp fxi = In(d.fxi);
    const Bfp old_x = fxi * best_x + In(d.cxi);
    const Bfp nominator = old_x * t2 - t0;
    const Bfp dot0 = Dot3(kinv_p, d.r_row[0]);
    idnew = (dot0 - old_x * dot2) / nominator;
    alpha = inc[0] * fxi * (dot0 * t2 - dot2 * t0) / (nominator * nominator);
  } else {
    const Bfp fyi = In(d.fyi);
    const Bfp old_y = fyi * best_y + In(d.cyi);
    const Bfp nominator = old_y * t2 - t1;
    const Bfp dot1 = Dot3(kinv_p, d.r_row[1]);
    idnew = (dot1 - old_y * dot2) / nominator;
    alpha = inc[1] * fyi * (dot1 * t2 - dot2 * t1) / (nominator * nominator);
  }
  if (idnew < fx::BfpZero() && !d.allow_negative) {
    out.status = StereoStatus::kNegativeDepth;
    return out;
  }

  const Bfp eps = In(p.division_eps);
  const Bfp photo_disp_error =
      fx::BfpFromInt(4) * In(p.camera_pixel_noise2) / (grad_along_line + eps);
  const Bfp tracking_error_fac = In(0.25f) * (fx::BfpFromInt(1) + In(p.tracking_residual));
  const Bfp gx = In(s.kf_gx);
  const Bfp gy = In(s.kf_gy);
  const Bfp geo = (gx * In(s.epxn) + gy * In(s.epyn)) + eps;
  const Bfp geo_disp_error =
      tracking_error_fac * tracking_error_fac * (gx * gx + gy * gy) / (geo * geo);
  const Bfp discretization = In(did_subpixel ? 0.05f : 0.5f) * sample_dist * sample_dist;
  out.var = Out(alpha * alpha * (discretization + geo_disp_error + photo_disp_error));
  out.idepth = Out(idnew);
  return out;
}

void FixedIntegrateDepth(const ParamBlock& p, PointAction action, const StereoResult& r,
                         float max_grad, MapPoint* point) {
  const Bfp max_var = In(p.max_var);
  if (action == PointAction::kCreate) {
    if (r.status != StereoStatus::kOk) {
      if (r.status == StereoStatus::kErrorTooLarge || IsNotGoodForStereo(r.status)) {
        point->blacklisted = DecrementBlacklist(point->blacklisted);
      }
      point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
      return;
    }
    if (In(r.var) > max_var) {
      point->outcome = static_cast<uint8_t>(PointOutcome::kCreateVarianceTooLarge);
      return;
    }
    *point =
        MakeHypothesis(Out(FixedUnzero(In(r.idepth))), r.var,
                       static_cast<float>(TruncateToInt(In(p.validity_counter_initial_observe))));
    point->outcome = static_cast<uint8_t>(PointOutcome::kCreated);
    return;
  }
  if (action != PointAction::kUpdate) return;

  const Bfp fail_fac = In(p.fail_var_inc_fac);
  Bfp var = In(point->idepth_var);
  if (IsNotGoodForStereo(r.status)) {
    int32_t validity = TruncateToInt(In(point->validity_counter) - In(p.validity_counter_dec));
    if (validity < 0) validity = 0;
    point->validity_counter = static_cast<float>(validity);
    point->skip_updates = 0;
    var = var * fail_fac;
    point->idepth_var = Out(var);
    if (var > max_var) {
      point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
      point->blacklisted = DecrementBlacklist(point->blacklisted);
    }
    point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
    return;
  }
  if (r.status != StereoStatus::kOk) {
    point->outcome = static_cast<uint8_t>(OutcomeOf(r.status));
    return;
  }
  const Bfp obs_idepth = In(r.idepth);
  const Bfp obs_var = In(r.var);
  const Bfp diff = obs_idepth - In(point->idepth_smoothed);
  if (In(p.diff_fac_observe) * diff * diff > obs_var + In(point->idepth_var_smoothed)) {
    var = var * fail_fac;
    point->idepth_var = Out(var);
    if (var > max_var) point->flags = static_cast<uint8_t>(point->flags & ~kPointFlagValid);
    point->outcome = static_cast<uint8_t>(PointOutcome::kUpdateInconsistent);
    return;
  }
  // The EKF update: gain w = var_obs / (var_obs + var_prior), one reciprocal.
  Bfp id_var = var * In(p.succ_var_inc_fac);
  const Bfp w = obs_var / (obs_var + id_var);
  point->idepth = Out(FixedUnzero((fx::BfpFromInt(1) - w) * obs_idepth + w * In(point->idepth)));
  id_var = id_var * w;
  if (id_var < var) point->idepth_var = Out(id_var);
  const int32_t validity = TruncateToInt(In(point->validity_counter) + In(p.validity_counter_inc));
  Bfp counter = fx::BfpFromInt(validity);
  const Bfp cap = In(p.validity_counter_max) +
                  In(max_grad) * In(p.validity_counter_max_variable) / fx::BfpFromInt(255);
  if (counter > cap) counter = fx::BfpFromInt(TruncateToInt(cap));
  point->validity_counter = Out(counter);
  const Bfp epl_length = In(r.epl_length);
  if (epl_length < In(p.min_epl_length_crop))
    point->skip_updates = FixedSkipUpdatesAfter(p, epl_length);
  point->outcome = static_cast<uint8_t>(PointOutcome::kUpdated);
}

}  // namespace fdm
