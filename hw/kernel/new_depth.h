// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// New Depth Calculation and Subpixel Stereo (paper section 4.1): from the
// Loop Processing Unit's best match, the match checks (error too large,
// unclear winner), the sub-pixel refinement of the match position, the
// inverse depth in the keyframe and its variance from the geometric and
// photometric disparity errors (the end of LSD-SLAM's doLineStereo).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_

#include "fdm_stream.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

// The unit's arithmetic over lanes L (ScalarLanes: one point, the kernel's
// and the emulation's; the counting lanes of src/core/operator_count.cpp,
// which measure the unit's operators from these functions): LSD-SLAM's
// code as IEEE operations in its order, the same for both.

/// a . b for 3-vectors, summed as (a0*b0 + a1*b1) + a2*b2 (derived_params.h's
/// Dot3 over F).
template <typename F>
inline F Dot3Of(const F a[3], const float b[3]) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/// The sub-pixel step towards the step before the best match.
template <typename F>
inline void SubpixelPreOf(const F inc[2], F grad_pre_pre, F grad_pre_this, LpuResultOf<F>* r) {
  const F dd = grad_pre_this / (grad_pre_this - grad_pre_pre);
  r->best_x -= dd * inc[0];
  r->best_y -= dd * inc[1];
  r->best_err =
      r->best_err - 2.0f * dd * grad_pre_this - (grad_pre_pre - grad_pre_this) * dd * dd;
}

/// The sub-pixel step towards the step after the best match.
template <typename F>
inline void SubpixelPostOf(const F inc[2], F grad_post_post, F grad_post_this,
                           LpuResultOf<F>* r) {
  const F dd = grad_post_this / (grad_post_this - grad_post_post);
  r->best_x += dd * inc[0];
  r->best_y += dd * inc[1];
  r->best_err =
      r->best_err + 2.0f * dd * grad_post_this + (grad_post_post - grad_post_this) * dd * dd;
}

/// SubpixelStereo over F (below); the four sign tests made once each.
template <typename F>
inline bool SubpixelStereoOf(const F inc[2], LpuResultOf<F>* r) {
  // Gradients of the error (half the real gradient) either side of the best.
  const F grad_pre_pre = -(r->best_err_pre - r->best_diff_err_pre);
  const F grad_pre_this = +(r->best_err - r->best_diff_err_pre);
  const F grad_post_this = -(r->best_err - r->best_diff_err_post);
  const F grad_post_post = +(r->best_err_post - r->best_diff_err_post);
  const bool pre_pre_negative = grad_pre_pre < 0.0f;
  const bool pre_this_negative = grad_pre_this < 0.0f;
  const bool post_this_negative = grad_post_this < 0.0f;
  const bool post_post_negative = grad_post_post < 0.0f;

  bool interp_pre = false;
  bool interp_post = false;
  // LSD-SLAM tests "best match at an end of the segment" (best_err_pre or
  // best_err_post < 0) only inside its debug statistics (enablePrintDebugInfo,
  // off by default), so with its defaults an end match goes on to the
  // crossing tests below (its NaN / -1 neighbours decide them). Kept so.
  if (post_this_negative ^ pre_this_negative) {
    // zero crossing exactly in between: inconsistent
  } else if (pre_pre_negative ^ pre_this_negative) {
    if (!(post_post_negative ^ post_this_negative)) interp_pre = true;  // else two crossings
  } else if (post_post_negative ^ post_this_negative) {
    interp_post = true;
  }

  if (interp_pre) {
    SubpixelPreOf(inc, grad_pre_pre, grad_pre_this, r);
    return true;
  }
  if (interp_post) {
    SubpixelPostOf(inc, grad_post_post, grad_post_this, r);
    return true;
  }
  return false;
}

/// The triangulation along image axis `a` (0: x, 1: y; the dominant
/// direction of the step): the new inverse depth and alpha.
template <typename F>
inline void TriangulateAlongOf(int a, const DerivedParams& d, const ScanSetupOf<F>& s,
                               const LpuResultOf<F>& r, F dot2, F* idnew, F* alpha) {
  const float fi = a == 0 ? d.fxi : d.fyi;
  const float ci = a == 0 ? d.cxi : d.cyi;
  const F best = a == 0 ? r.best_x : r.best_y;
  const F old = fi * best + ci;
  const F nominator = old * d.t[2] - d.t[a];
  const F dot_a = Dot3Of(s.kinv_p, d.r_row[a]);
  *idnew = (dot_a - old * dot2) / nominator;
  *alpha = s.inc[a] * fi * (dot_a * d.t[2] - dot2 * d.t[a]) / (nominator * nominator);
}

/// NewDepth (below) over lanes L: the status, and for kOk the inverse depth
/// and variance in *idepth, *var.
template <typename L>
inline StereoStatus NewDepthOf(const DerivedParams& d, const ParamBlock& p,
                               const ScanSetupOf<typename L::F>& s,
                               const LpuResultOf<typename L::F>& lpu_in, typename L::F* idepth,
                               typename L::F* var) {
  typedef typename L::F F;
  LpuResultOf<F> r = lpu_in;
  if (r.best_err > 4.0f * p.max_error_stereo) return StereoStatus::kErrorTooLarge;
  const int loop_distance = r.loop_best - r.loop_second;
  const int abs_loop_distance = loop_distance < 0 ? -loop_distance : loop_distance;
  if (abs_loop_distance > 1 && p.min_distance_error_stereo * r.best_err > r.second_err) {
    return StereoStatus::kUnclearWinner;
  }
  const bool did_subpixel = d.subpixel ? SubpixelStereoOf(s.inc, &r) : false;

  // Sampling distance of the keyframe pattern and the gradient along it.
  const F sample_dist = p.gradient_sample_dist * s.rescale_factor;
  F grad_along_line = 0.0f;
  F tmp = s.real_val[4] - s.real_val[3];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[3] - s.real_val[2];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[2] - s.real_val[1];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[1] - s.real_val[0];
  grad_along_line += tmp * tmp;
  grad_along_line /= sample_dist * sample_dist;

  if (r.best_err > p.max_error_stereo + L::Sqrt(grad_along_line) * 20.0f) {
    return StereoStatus::kErrorTooLarge;
  }

  // New Depth Calculation: triangulate along the dominant image direction.
  F idnew;
  F alpha;
  const F incx = s.inc[0];
  const F incy = s.inc[1];
  const F dot2 = Dot3Of(s.kinv_p, d.r_row[2]);
  if (incx * incx > incy * incy) {
    TriangulateAlongOf(0, d, s, r, dot2, &idnew, &alpha);
  } else {
    TriangulateAlongOf(1, d, s, r, dot2, &idnew, &alpha);
  }
  if (idnew < 0.0f && !d.allow_negative) return StereoStatus::kNegativeDepth;

  // Variance: discretization + geometric + photometric disparity error.
  const F photo_disp_error = 4.0f * p.camera_pixel_noise2 / (grad_along_line + p.division_eps);
  const float tracking_error_fac = 0.25f * (1.0f + p.tracking_residual);
  const F geo = (s.kf_gx * s.epxn + s.kf_gy * s.epyn) + p.division_eps;
  const F geo_disp_error = tracking_error_fac * tracking_error_fac *
                           (s.kf_gx * s.kf_gx + s.kf_gy * s.kf_gy) / (geo * geo);
  *var = alpha * alpha *
         ((did_subpixel ? 0.05f : 0.5f) * sample_dist * sample_dist + geo_disp_error +
          photo_disp_error);
  *idepth = idnew;
  return StereoStatus::kOk;
}

/// Sub-pixel refinement of an LPU result (LSD-SLAM's useSubpixelStereo
/// block): moves best_x/best_y by a fraction of a step and corrects best_err
/// when exactly one side of the minimum shows a zero crossing of the error
/// gradient. Returns true if it refined.
bool SubpixelStereo(const float inc[2], LpuResult* lpu);

/// The whole unit for one scanned point.
StereoResult NewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& setup,
                      const LpuResult& lpu);

/// The streaming unit: one DepthPoint per ScannedPoint.
void NewDepthUnit(const ParamBlock p, const DerivedParams d, hls::stream<ScannedPoint>& in,
                  hls::stream<DepthPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_NEW_DEPTH_H_
