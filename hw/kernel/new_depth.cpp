// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "new_depth.h"

#include <cmath>

#include "derived_params.h"
#include "fixed_slow_path.h"
#include "hls_pragma.h"

namespace fdm {

bool SubpixelStereo(const float inc[2], LpuResult* r) {
  // Gradients of the error (half the real gradient) either side of the best.
  const float grad_pre_pre = -(r->best_err_pre - r->best_diff_err_pre);
  const float grad_pre_this = +(r->best_err - r->best_diff_err_pre);
  const float grad_post_this = -(r->best_err - r->best_diff_err_post);
  const float grad_post_post = +(r->best_err_post - r->best_diff_err_post);

  bool interp_pre = false;
  bool interp_post = false;
  // LSD-SLAM tests "best match at an end of the segment" (best_err_pre or
  // best_err_post < 0) only inside its debug statistics (enablePrintDebugInfo,
  // off by default), so with its defaults an end match goes on to the
  // crossing tests below (its NaN / -1 neighbours decide them). Kept so.
  if ((grad_post_this < 0.0f) ^ (grad_pre_this < 0.0f)) {
    // zero crossing exactly in between: inconsistent
  } else if ((grad_pre_pre < 0.0f) ^ (grad_pre_this < 0.0f)) {
    if (!((grad_post_post < 0.0f) ^ (grad_post_this < 0.0f)))
      interp_pre = true;  // else two crossings
  } else if ((grad_post_post < 0.0f) ^ (grad_post_this < 0.0f)) {
    interp_post = true;
  }

  if (interp_pre) {
    const float dd = grad_pre_this / (grad_pre_this - grad_pre_pre);
    r->best_x -= dd * inc[0];
    r->best_y -= dd * inc[1];
    r->best_err =
        r->best_err - 2.0f * dd * grad_pre_this - (grad_pre_pre - grad_pre_this) * dd * dd;
    return true;
  }
  if (interp_post) {
    const float dd = grad_post_this / (grad_post_this - grad_post_post);
    r->best_x += dd * inc[0];
    r->best_y += dd * inc[1];
    r->best_err =
        r->best_err + 2.0f * dd * grad_post_this + (grad_post_post - grad_post_this) * dd * dd;
    return true;
  }
  return false;
}

StereoResult NewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& s,
                      const LpuResult& lpu_in) {
  if (d.fixed) return FixedNewDepth(d, p, s, lpu_in);
  StereoResult out;
  out.status = StereoStatus::kOk;
  out.idepth = 0.0f;
  out.var = 0.0f;
  out.epl_length = s.epl_length;

  LpuResult r = lpu_in;
  if (r.best_err > 4.0f * p.max_error_stereo) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }
  const int loop_distance = r.loop_best - r.loop_second;
  const int abs_loop_distance = loop_distance < 0 ? -loop_distance : loop_distance;
  if (abs_loop_distance > 1 && p.min_distance_error_stereo * r.best_err > r.second_err) {
    out.status = StereoStatus::kUnclearWinner;
    return out;
  }
  const bool did_subpixel = d.subpixel ? SubpixelStereo(s.inc, &r) : false;

  // Sampling distance of the keyframe pattern and the gradient along it.
  const float sample_dist = p.gradient_sample_dist * s.rescale_factor;
  float grad_along_line = 0.0f;
  float tmp = s.real_val[4] - s.real_val[3];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[3] - s.real_val[2];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[2] - s.real_val[1];
  grad_along_line += tmp * tmp;
  tmp = s.real_val[1] - s.real_val[0];
  grad_along_line += tmp * tmp;
  grad_along_line /= sample_dist * sample_dist;

  if (r.best_err > p.max_error_stereo + std::sqrt(grad_along_line) * 20.0f) {
    out.status = StereoStatus::kErrorTooLarge;
    return out;
  }

  // New Depth Calculation: triangulate along the dominant image direction.
  float idnew;
  float alpha;
  const float incx = s.inc[0];
  const float incy = s.inc[1];
  const float dot2 = Dot3(s.kinv_p, d.r_row[2]);
  if (incx * incx > incy * incy) {
    const float old_x = d.fxi * r.best_x + d.cxi;
    const float nominator = old_x * d.t[2] - d.t[0];
    const float dot0 = Dot3(s.kinv_p, d.r_row[0]);
    idnew = (dot0 - old_x * dot2) / nominator;
    alpha = incx * d.fxi * (dot0 * d.t[2] - dot2 * d.t[0]) / (nominator * nominator);
  } else {
    const float old_y = d.fyi * r.best_y + d.cyi;
    const float nominator = old_y * d.t[2] - d.t[1];
    const float dot1 = Dot3(s.kinv_p, d.r_row[1]);
    idnew = (dot1 - old_y * dot2) / nominator;
    alpha = incy * d.fyi * (dot1 * d.t[2] - dot2 * d.t[1]) / (nominator * nominator);
  }
  if (idnew < 0.0f && !d.allow_negative) {
    out.status = StereoStatus::kNegativeDepth;
    return out;
  }

  // Variance: discretization + geometric + photometric disparity error.
  const float photo_disp_error = 4.0f * p.camera_pixel_noise2 / (grad_along_line + p.division_eps);
  const float tracking_error_fac = 0.25f * (1.0f + p.tracking_residual);
  const float geo = (s.kf_gx * s.epxn + s.kf_gy * s.epyn) + p.division_eps;
  const float geo_disp_error = tracking_error_fac * tracking_error_fac *
                               (s.kf_gx * s.kf_gx + s.kf_gy * s.kf_gy) / (geo * geo);
  out.var = alpha * alpha *
            ((did_subpixel ? 0.05f : 0.5f) * sample_dist * sample_dist + geo_disp_error +
             photo_disp_error);
  out.idepth = idnew;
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
