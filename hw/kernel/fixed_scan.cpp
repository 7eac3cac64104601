// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fixed_scan.h"

#include <limits>

namespace fdm {
namespace {

/// "No error yet" (LSD-SLAM's 1e50): above every SSD (< 2^31 - 1 by the
/// static_assert in fixed_scan.h), so the first step always wins.
constexpr int32_t kNoError = std::numeric_limits<int32_t>::max();

float SsdToFloat(int32_t q) { return fx::ToFloat(q, kSsdFracBits); }

}  // namespace

void FixedLoopProcessor::Start(const ScanSetup& setup, int32_t val_m2, int32_t val_m1,
                               int32_t val_0, int32_t val_p1) {
  for (int i = 0; i < 5; ++i) {
    // The keyframe pattern comes from the (float) Epipolar Line unit: the
    // input edge of this datapath. It is an interpolation of 8-bit pixels,
    // so it lies in [0, 255].
    real_[i] = static_cast<int32_t>(fx::FromFloat(setup.real_val[i], kSampleFracBits, 16));
    e_a_[i] = 0;
    e_b_[i] = 0;
  }
  val_[0] = val_m2;
  val_[1] = val_m1;
  val_[2] = val_0;
  val_[3] = val_p1;
  ee_last_ = -1;
  best_err_ = kNoError;
  second_err_ = kNoError;
  best_err_pre_ = -1;
  best_err_post_ = -1;
  best_diff_pre_ = 0;
  best_diff_post_ = 0;
  best_diff_pre_valid_ = false;
  best_post_valid_ = false;
  loop_best_ = -1;
  loop_second_ = -1;
  steps_ = 0;
  best_was_last_ = false;
  q_ = MakeScanFixed(setup);
}

void FixedLoopProcessor::Step(int32_t val_p2) {
  const int32_t loop = steps_;
  // Residuals p2, p1, 0, m1, m2 (Q9.6) and their squares summed (Q21.12):
  // integer sums, so the order does not matter.
  int32_t e[5];
  e[0] = val_p2 - real_[4];
  e[1] = val_[3] - real_[3];
  e[2] = val_[2] - real_[2];
  e[3] = val_[1] - real_[1];
  e[4] = val_[0] - real_[0];
  int32_t ee = 0;
  int32_t* store = loop % 2 == 0 ? e_a_ : e_b_;
Loop_Residuals:
  for (int i = 0; i < 5; ++i) {
    ee += e[i] * e[i];
    store[i] = e[i];
  }
  int32_t diff_err = 0;
  for (int i = 0; i < 5; ++i) diff_err += e_a_[i] * e_b_[i];
  const bool diff_valid = loop > 0;  // float: NaN residuals before step 0

  if (ee < best_err_) {
    second_err_ = best_err_;
    loop_second_ = loop_best_;
    best_err_ = ee;
    loop_best_ = loop;
    best_err_pre_ = ee_last_;
    best_diff_pre_ = diff_err;
    best_diff_pre_valid_ = diff_valid;
    best_post_valid_ = false;
    best_was_last_ = true;
  } else {
    if (best_was_last_) {
      best_err_post_ = ee;
      best_diff_post_ = diff_err;
      best_post_valid_ = true;
      best_was_last_ = false;
    }
    if (ee < second_err_) {
      second_err_ = ee;
      loop_second_ = loop;
    }
  }
  ee_last_ = ee;
  val_[0] = val_[1];
  val_[1] = val_[2];
  val_[2] = val_[3];
  val_[3] = val_p2;
  steps_ = loop + 1;
}

LpuResult FixedLoopProcessor::result() const {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  LpuResult r;
  r.best_err = best_err_ == kNoError ? inf : SsdToFloat(best_err_);
  r.second_err = second_err_ == kNoError ? inf : SsdToFloat(second_err_);
  r.loop_best = loop_best_;
  r.loop_second = loop_second_;
  // ee_last_ is -1 before the first step: LSD-SLAM's -1 for "no error before".
  r.best_err_pre = loop_best_ < 0 ? nan : (best_err_pre_ < 0 ? -1.0f : SsdToFloat(best_err_pre_));
  r.best_diff_err_pre = best_diff_pre_valid_ ? SsdToFloat(best_diff_pre_) : nan;
  r.best_err_post = best_post_valid_ ? SsdToFloat(best_err_post_) : (loop_best_ < 0 ? nan : -1.0f);
  r.best_diff_err_post =
      best_post_valid_ ? SsdToFloat(best_diff_post_) : (loop_best_ < 0 ? nan : -1.0f);
  r.best_x = -1.0f;
  r.best_y = -1.0f;
  r.steps = steps_;
  if (loop_best_ >= 0) ScanPosition(q_, loop_best_, &r.best_x, &r.best_y);
  return r;
}

}  // namespace fdm
