// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Loop Processing Unit (paper section 4.1): the scan itself. Rebuilds the
// 5-point pattern of new-frame samples, computes the sum of squared errors
// against the keyframe pattern per step, and keeps the best and second-best
// match with what sub-pixel refinement needs (LSD-SLAM's doLineStereo loop).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_

#include <limits>

#include "fdm_stream.h"
#include "scan_point_generator.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// The scan state of one point: Start with the four samples before the
/// first step, then one Step per scan step with the new cp+2inc sample.
class LoopProcessor {
 public:
  void Start(const ScanSetup& setup, float val_m2, float val_m1, float val_0, float val_p1);
  void Step(float val_p2);
  /// The result; best_x/best_y are the step's position p_far + loop_best*inc
  /// in the scan's fixed point (scan_point_generator.h), -1 if none.
  LpuResult result() const;

 private:
  /// The dot product of this step's and the previous step's residuals (NaN
  /// at the first step), in LSD-SLAM's order.
  float DiffErr() const {
    return e_a_[0] * e_b_[0] + e_a_[1] * e_b_[1] + e_a_[2] * e_b_[2] + e_a_[3] * e_b_[3] +
           e_a_[4] * e_b_[4];
  }

  float real_[5];  // keyframe pattern m2, m1, 0, p1, p2
  float val_[4];   // new-frame samples m2, m1, 0, p1 at cp
  float e_a_[5];   // residuals of even steps
  float e_b_[5];   // residuals of odd steps
  float ee_last_;
  ScanFixed q_ = {};  // positions of the steps
  bool best_was_last_;
  LpuResult r_{};  // set by Start (zero before: no uninitialized read after an empty scan)
};

// Inline: the emulation's scan loop calls Step once per sample.
inline void LoopProcessor::Start(const ScanSetup& setup, float val_m2, float val_m1, float val_0,
                          float val_p1) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    real_[i] = setup.real_val[i];
    e_a_[i] = nan;
    e_b_[i] = nan;
  }
  val_[0] = val_m2;
  val_[1] = val_m1;
  val_[2] = val_0;
  val_[3] = val_p1;
  ee_last_ = -1.0f;
  q_ = MakeScanFixed(setup);
  best_was_last_ = false;
  // LSD-SLAM initialises the errors with 1e50, which is +inf in float.
  r_.best_err = std::numeric_limits<float>::infinity();
  r_.second_err = std::numeric_limits<float>::infinity();
  r_.loop_best = -1;
  r_.loop_second = -1;
  r_.best_err_pre = nan;
  r_.best_err_post = nan;
  r_.best_diff_err_pre = nan;
  r_.best_diff_err_post = nan;
  r_.best_x = -1.0f;
  r_.best_y = -1.0f;
  r_.steps = 0;
}

inline void LoopProcessor::Step(float val_p2) {
  const int loop = r_.steps;
  // Residuals of this step (p2, p1, 0, m1, m2), accumulated in that order.
  float e[5];
  float ee = 0.0f;
  e[0] = val_p2 - real_[4];
  ee += e[0] * e[0];
  e[1] = val_[3] - real_[3];
  ee += e[1] * e[1];
  e[2] = val_[2] - real_[2];
  ee += e[2] * e[2];
  e[3] = val_[1] - real_[1];
  ee += e[3] * e[3];
  e[4] = val_[0] - real_[0];
  ee += e[4] * e[4];
  // LSD-SLAM alternates two residual sets by loop parity; the dot product of
  // this step's and the previous step's residuals (NaN at the first step).
Loop_Residuals:
  for (int i = 0; i < 5; ++i) {
    if (loop % 2 == 0) {
      e_a_[i] = e[i];
    } else {
      e_b_[i] = e[i];
    }
  }
  // Only a new best match and the step after it keep the dot product: it is
  // computed there (the same expression; on the CPU most steps skip it).
  if (ee < r_.best_err) {
    const float diff_err = DiffErr();
    r_.second_err = r_.best_err;
    r_.loop_second = r_.loop_best;
    r_.best_err = ee;
    r_.loop_best = loop;
    r_.best_err_pre = ee_last_;
    r_.best_diff_err_pre = diff_err;
    r_.best_err_post = -1.0f;
    r_.best_diff_err_post = -1.0f;
    best_was_last_ = true;
  } else {
    if (best_was_last_) {
      r_.best_err_post = ee;
      r_.best_diff_err_post = DiffErr();
      best_was_last_ = false;
    }
    if (ee < r_.second_err) {
      r_.second_err = ee;
      r_.loop_second = loop;
    }
  }
  ee_last_ = ee;
  val_[0] = val_[1];
  val_[1] = val_[2];
  val_[2] = val_[3];
  val_[3] = val_p2;
  r_.steps = loop + 1;
}

inline LpuResult LoopProcessor::result() const {
  LpuResult r = r_;
  if (r.loop_best >= 0) ScanPosition(q_, r.loop_best, &r.best_x, &r.best_y);
  return r;
}

/// The streaming unit: every point from the bypass; for scanning points the
/// samples up to the one marked last; finally the end token. One flattened
/// loop (II = 1): each iteration takes either the next point or one sample,
/// so a scanned point costs no pipeline drain.
void LoopProcessingUnit(const ParamBlock& p, hls::stream<EplPoint>& points,
                        hls::stream<Sample>& samples, hls::stream<ScannedPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
