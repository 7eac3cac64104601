// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/param_domain.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "hw/kernel/kernel_config.h"
#include "hw/kernel/kernel_types.h"

namespace fdm {
namespace {

[[noreturn]] void Bad(const char* name, double value, const std::string& domain) {
  std::ostringstream s;
  s.precision(9);
  s << "params." << name << " = " << value << ": must be " << domain;
  throw std::invalid_argument(s.str());
}

// value in [lo, hi] (closed) or (lo, hi] with open_low; finite always.
void Range(const char* name, double value, double lo, double hi, bool open_low = false) {
  const bool ok = std::isfinite(value) && (open_low ? value > lo : value >= lo) && value <= hi;
  if (ok) return;
  std::ostringstream d;
  d << "finite, in " << (open_low ? "(" : "[") << lo << ", " << hi << "]";
  Bad(name, value, d.str());
}

}  // namespace

void ValidateThresholds(const ParamBlock& p) {
  // Gradients of 8-bit images: differences of two pixels, at most 255.
  Range("min_abs_grad_create", p.min_abs_grad_create, 0, 255);
  Range("min_abs_grad_decrease", p.min_abs_grad_decrease, 0, 255);
  Range("min_epl_length_squared", p.min_epl_length_squared, 0, 1e6);
  Range("min_epl_grad_squared", p.min_epl_grad_squared, 0, 255.0 * 255.0 * 2);
  // The squared cosine of an angle.
  Range("min_epl_angle_squared", p.min_epl_angle_squared, 0, 1);
  // The 5-point pattern's step along the line (pixels): > 0, and the pattern
  // (+-2 steps) must stay inside the border margin.
  Range("gradient_sample_dist", p.gradient_sample_dist, 0, kMaxGradientSampleDist,
        /*open_low=*/true);
  Range("min_depth", p.min_depth, 0, 1e3, true);
  Range("stereo_epl_var_fac", p.stereo_epl_var_fac, 0, 100, true);
  Range("max_epl_length_crop", p.max_epl_length_crop, 0, 1e4, true);
  Range("min_epl_length_crop", p.min_epl_length_crop, 0, 1e4, true);
  if (p.min_epl_length_crop > p.max_epl_length_crop) {
    Bad("min_epl_length_crop", p.min_epl_length_crop, "<= max_epl_length_crop");
  }
  if (!(MaxScanStepsFor(p) <= static_cast<float>(kMaxScanSteps))) {
    Bad("max_epl_length_crop", p.max_epl_length_crop,
        "small enough for the kernel's " + std::to_string(kMaxScanSteps) +
            " scan steps at this gradient_sample_dist");
  }
  Range("sample_point_to_border", p.sample_point_to_border, 0, 1e3);
  if (p.sample_point_to_border < 2 * p.gradient_sample_dist + 1) {
    Bad("sample_point_to_border", p.sample_point_to_border,
        ">= 2 * gradient_sample_dist + 1 (the 5-point pattern and its interpolation)");
  }
  Range("max_error_stereo", p.max_error_stereo, 0, 1e7, true);
  Range("min_distance_error_stereo", p.min_distance_error_stereo, 0, 1e3);
  Range("camera_pixel_noise2", p.camera_pixel_noise2, 0, 1e4, true);
  Range("tracking_residual", p.tracking_residual, 0, 1e4);
  Range("division_eps", p.division_eps, 0, 1e-3, true);
  // Variances of the inverse depth (1/m^2 at mean inverse depth 1).
  Range("max_var", p.max_var, 0, 1e3, true);
  Range("var_random_init_initial", p.var_random_init_initial, 0, 1e3, true);
  // Multipliers of the variance per update.
  Range("succ_var_inc_fac", p.succ_var_inc_fac, 0, 100, true);
  Range("fail_var_inc_fac", p.fail_var_inc_fac, 0, 100, true);
  Range("diff_fac_observe", p.diff_fac_observe, 0, 1e6, true);
  // The validity counter (a float in the map point) counts successes.
  Range("validity_counter_inc", p.validity_counter_inc, 0, 1e4);
  Range("validity_counter_dec", p.validity_counter_dec, 0, 1e4);
  Range("validity_counter_max", p.validity_counter_max, 0, 1e4);
  Range("validity_counter_max_variable", p.validity_counter_max_variable, 0, 1e4);
  Range("validity_counter_initial_observe", p.validity_counter_initial_observe, 0, 1e4);
  // The blacklist counter is an int8 counting down from 0.
  Range("min_blacklist", p.min_blacklist, -127, 0);
  Range("num_frames_tracked_on_keyframe", p.num_frames_tracked_on_keyframe, 0, 1e9);
  Range("num_mapped_on_keyframe", p.num_mapped_on_keyframe, 0, 1e9);
  // Sums of validity counters over a 5x5 window.
  Range("val_sum_min_for_create", p.val_sum_min_for_create, 0, 25e4);
  Range("val_sum_min_for_unblacklist", p.val_sum_min_for_unblacklist, 0, 25e4);
  Range("val_sum_min_for_keep", p.val_sum_min_for_keep, 0, 25e4);
  Range("diff_fac_smoothing", p.diff_fac_smoothing, 0, 1e6, true);
  // Variance per squared pixel distance in the regularization (LSD-SLAM
  // 0.075^2): beyond 1 every neighbour weighs nothing.
  Range("reg_dist_var", p.reg_dist_var, 0, 1, true);
}

Datapath ParseDatapath(const std::string& name) {
  if (name == "float") return Datapath::kFloat;
  if (name == "fixed") return Datapath::kFixed;
  throw std::invalid_argument("unknown datapath '" + name + "' (expected float or fixed)");
}

void SetDatapath(Datapath datapath, ParamBlock* p) {
  p->options = datapath == Datapath::kFixed ? (p->options | kOptionFixedDatapath)
                                            : (p->options & ~kOptionFixedDatapath);
}

}  // namespace fdm
