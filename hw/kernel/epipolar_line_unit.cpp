// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "epipolar_line_unit.h"

#include <cmath>

#include "derived_params.h"
#include "fixed_slow_path.h"
#include "hls_pragma.h"
#include "subpixel_intensity.h"

namespace fdm {
namespace {

float PatchPixel(const KeyframePatch& patch, int dx, int dy) {
  return static_cast<float>(patch.px[kPatchRadius + dy][kPatchRadius + dx]);
}

bool OutsideBox(float x, float y, float border, float width, float height) {
  return x <= border || x >= width - border || y <= border || y >= height - border;
}

}  // namespace

bool MakeAndCheckEpl(const DerivedParams& d, const ParamBlock& p, int x, int y,
                     const KeyframePatch& patch, float* epxn, float* epyn, PointOutcome* failure) {
  const float epx =
      -d.fx * d.this_to_other_t[0] + d.this_to_other_t[2] * (static_cast<float>(x) - d.cx);
  const float epy =
      -d.fy * d.this_to_other_t[1] + d.this_to_other_t[2] * (static_cast<float>(y) - d.cy);
  if (std::isnan(epx + epy)) {
    *failure = PointOutcome::kStereoArithmetic;
    return false;
  }
  const float epl_length_squared = epx * epx + epy * epy;
  if (epl_length_squared < p.min_epl_length_squared) {
    *failure = PointOutcome::kEplTooShort;
    return false;
  }
  // Full (not halved) central differences of the keyframe.
  const float gx = PatchPixel(patch, 1, 0) - PatchPixel(patch, -1, 0);
  const float gy = PatchPixel(patch, 0, 1) - PatchPixel(patch, 0, -1);
  float epl_grad_squared = gx * epx + gy * epy;
  epl_grad_squared = epl_grad_squared * epl_grad_squared / epl_length_squared;
  if (epl_grad_squared < p.min_epl_grad_squared) {
    *failure = PointOutcome::kEplGradientTooSmall;
    return false;
  }
  if (epl_grad_squared / (gx * gx + gy * gy) < p.min_epl_angle_squared) {
    *failure = PointOutcome::kEplAngleTooLarge;
    return false;
  }
  const float fac = p.gradient_sample_dist / std::sqrt(epl_length_squared);
  *epxn = epx * fac;
  *epyn = epy * fac;
  return true;
}

void SearchRange(const DerivedParams& d, const ParamBlock& p, PointAction action,
                 const MapPoint& point, float* min_idepth, float* prior_idepth, float* max_idepth) {
  if (action != PointAction::kUpdate) {
    *min_idepth = 0.0f;
    *prior_idepth = 1.0f;
    *max_idepth = d.max_idepth;
    return;
  }
  const float sv = std::sqrt(point.idepth_var_smoothed);
  float lo = point.idepth_smoothed - sv * p.stereo_epl_var_fac;
  float hi = point.idepth_smoothed + sv * p.stereo_epl_var_fac;
  if (lo < 0.0f) lo = 0.0f;
  if (hi > d.max_idepth) hi = d.max_idepth;
  *min_idepth = lo;
  *prior_idepth = point.idepth_smoothed;
  *max_idepth = hi;
}

StereoStatus SetupLineStereo(const DerivedParams& d, const ParamBlock& p, int u, int v,
                             const KeyframePatch& patch, float epxn, float epyn, float min_idepth,
                             float prior_idepth, float max_idepth, ScanSetup* s) {
  const float uf = static_cast<float>(u);
  const float vf = static_cast<float>(v);
  const float width = static_cast<float>(d.width);
  const float height = static_cast<float>(d.height);
  s->kinv_p[0] = d.fxi * uf + d.cxi;
  s->kinv_p[1] = d.fyi * vf + d.cyi;
  s->kinv_p[2] = 1.0f;
  float p_inf[3];
  float p_real[3];
  for (int i = 0; i < 3; ++i) {
    p_inf[i] = Dot3(d.k_r[i], s->kinv_p);
    p_real[i] = p_inf[i] / prior_idepth + d.k_t[i];
  }
  const float rescale = p_real[2] * prior_idepth;
  s->rescale_factor = rescale;
  s->epxn = epxn;
  s->epyn = epyn;

  const float first_x = uf - 2.0f * epxn * rescale;
  const float first_y = vf - 2.0f * epyn * rescale;
  const float last_x = uf + 2.0f * epxn * rescale;
  const float last_y = vf + 2.0f * epyn * rescale;
  // Written as "not inside" so that a NaN coordinate (a degenerate line) is
  // out of bounds too; for numbers it is the same test as LSD-SLAM's.
  if (!(first_x > 0.0f && first_x < width - 2.0f && first_y > 0.0f && first_y < height - 2.0f &&
        last_x > 0.0f && last_x < width - 2.0f && last_y > 0.0f && last_y < height - 2.0f)) {
    return StereoStatus::kOutOfBounds;
  }
  if (!(rescale > 0.7f && rescale < 1.4f)) return StereoStatus::kOutOfBounds;

  // The 5-point keyframe pattern along the epipolar direction.
  s->real_val[3] = InterpolatePatch(patch, u, v, uf + epxn * rescale, vf + epyn * rescale);
  s->real_val[1] = InterpolatePatch(patch, u, v, uf - epxn * rescale, vf - epyn * rescale);
  s->real_val[2] = InterpolatePatch(patch, u, v, uf, vf);
  s->real_val[0] =
      InterpolatePatch(patch, u, v, uf - 2.0f * epxn * rescale, vf - 2.0f * epyn * rescale);
  s->real_val[4] =
      InterpolatePatch(patch, u, v, uf + 2.0f * epxn * rescale, vf + 2.0f * epyn * rescale);
  // Half central-difference gradient at (u, v) for the geometric error.
  s->kf_gx = 0.5f * (PatchPixel(patch, 1, 0) - PatchPixel(patch, -1, 0));
  s->kf_gy = 0.5f * (PatchPixel(patch, 0, 1) - PatchPixel(patch, 0, -1));

  float p_close[3];
  for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + d.k_t[i] * max_idepth;
  if (p_close[2] < 0.001f) {
    max_idepth = (0.001f - p_inf[2]) / d.k_t[2];
    for (int i = 0; i < 3; ++i) p_close[i] = p_inf[i] + d.k_t[i] * max_idepth;
  }
  const float close_z = p_close[2];
  for (int i = 0; i < 3; ++i) p_close[i] = p_close[i] / close_z;

  float p_far[3];
  for (int i = 0; i < 3; ++i) p_far[i] = p_inf[i] + d.k_t[i] * min_idepth;
  if (p_far[2] < 0.001f || max_idepth < min_idepth) return StereoStatus::kOutOfBounds;
  const float far_z = p_far[2];
  for (int i = 0; i < 3; ++i) p_far[i] = p_far[i] / far_z;

  if (std::isnan(p_far[0] + p_close[0])) return StereoStatus::kArithmetic;

  float incx = p_close[0] - p_far[0];
  float incy = p_close[1] - p_far[1];
  const float epl_length = std::sqrt(incx * incx + incy * incy);
  if (!(epl_length > 0.0f) || std::isinf(epl_length)) return StereoStatus::kArithmetic;

  if (epl_length > p.max_epl_length_crop) {
    p_close[0] = p_far[0] + incx * p.max_epl_length_crop / epl_length;
    p_close[1] = p_far[1] + incy * p.max_epl_length_crop / epl_length;
  }
  incx *= p.gradient_sample_dist / epl_length;
  incy *= p.gradient_sample_dist / epl_length;

  // Extend one sample each side; pad short segments.
  p_far[0] -= incx;
  p_far[1] -= incy;
  p_close[0] += incx;
  p_close[1] += incy;
  if (epl_length < p.min_epl_length_crop) {
    const float pad = (p.min_epl_length_crop - epl_length) / 2.0f;
    p_far[0] -= incx * pad;
    p_far[1] -= incy * pad;
    p_close[0] += incx * pad;
    p_close[1] += incy * pad;
  }

  const float border = p.sample_point_to_border;
  if (OutsideBox(p_far[0], p_far[1], border, width, height)) return StereoStatus::kOutOfBounds;
  if (OutsideBox(p_close[0], p_close[1], border, width, height)) {
    if (p_close[0] <= border) {
      const float to_add = (border - p_close[0]) / incx;
      p_close[0] += to_add * incx;
      p_close[1] += to_add * incy;
    } else if (p_close[0] >= width - border) {
      const float to_add = (width - border - p_close[0]) / incx;
      p_close[0] += to_add * incx;
      p_close[1] += to_add * incy;
    }
    if (p_close[1] <= border) {
      const float to_add = (border - p_close[1]) / incy;
      p_close[0] += to_add * incx;
      p_close[1] += to_add * incy;
    } else if (p_close[1] >= height - border) {
      const float to_add = (height - border - p_close[1]) / incy;
      p_close[0] += to_add * incx;
      p_close[1] += to_add * incy;
    }
    const float fincx = p_close[0] - p_far[0];
    const float fincy = p_close[1] - p_far[1];
    const float new_epl_length = std::sqrt(fincx * fincx + fincy * fincy);
    if (OutsideBox(p_close[0], p_close[1], border, width, height) || new_epl_length < 8.0f) {
      return StereoStatus::kOutOfBounds;
    }
  }

  s->p_far[0] = p_far[0];
  s->p_far[1] = p_far[1];
  s->p_close[0] = p_close[0];
  s->p_close[1] = p_close[1];
  s->inc[0] = incx;
  s->inc[1] = incy;
  s->epl_length = epl_length;
  return StereoStatus::kOk;
}

EplPoint EpipolarLinePoint(const DerivedParams& d, const ParamBlock& p, const CheckedPoint& in) {
  if (d.fixed) return FixedEpipolarLinePoint(d, p, in);
  EplPoint out = UnscannedEplPoint(in);
  if (in.action == PointAction::kNone) return out;

  float epxn = 0.0f;
  float epyn = 0.0f;
  PointOutcome failure = PointOutcome::kNotVisited;
  if (!MakeAndCheckEpl(d, p, in.x, in.y, in.patch, &epxn, &epyn, &failure)) {
    out.point.outcome = static_cast<uint8_t>(failure);
    out.action = PointAction::kNone;
    return out;
  }
  float min_idepth = 0.0f;
  float prior_idepth = 0.0f;
  float max_idepth = 0.0f;
  SearchRange(d, p, in.action, in.point, &min_idepth, &prior_idepth, &max_idepth);
  out.status = SetupLineStereo(d, p, in.x, in.y, in.patch, epxn, epyn, min_idepth, prior_idepth,
                               max_idepth, &out.setup);
  out.scan = out.status == StereoStatus::kOk;
  return out;
}

void EpipolarLineUnit(const ParamBlock& p, hls::stream<CheckedPoint>& in,
                      hls::stream<EplPoint>& out) {
  const DerivedParams d = ComputeDerivedParams(p);
  const int n = static_cast<int>(p.width * p.height);
Loop_Points:
  for (int i = 0; i < n; ++i) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 360960)
    FDM_HLS(PIPELINE II = 5)
    // clang-format on
    out.write(EpipolarLinePoint(d, p, in.read()));
  }
}

}  // namespace fdm
