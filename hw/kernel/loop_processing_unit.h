// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Loop Processing Unit (paper section 4.1): the scan itself. Rebuilds the
// 5-point pattern of new-frame samples, computes the sum of squared errors
// against the keyframe pattern per step, and keeps the best and second-best
// match with what sub-pixel refinement needs (LSD-SLAM's doLineStereo loop).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "fdm_stream.h"
#include "hls_pragma.h"
#include "scalar_lanes.h"
#include "scan_point_generator.h"
#include "kernel_types.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// The scan state of the Loop Processing Unit, over lanes `L` (ScalarLanes:
/// one scan; the host's vector lanes: one scan per lane). Step is LSD-SLAM's
/// doLineStereo loop body as IEEE operations in a fixed order, its branches
/// written as selects, so every lane computes what the scalar step computes,
/// bit for bit: the lane type changes how many scans run, never an
/// operation or its order.
template <typename L>
struct LpuLanes {
  typedef typename L::F F;
  typedef typename L::I I;
  typedef typename L::M M;
  F real[5];    // keyframe pattern m2, m1, 0, p1, p2
  F val[4];     // new-frame samples m2, m1, 0, p1 at cp
  F e_last[5];  // the previous step's residuals (NaN before the first step)
  F ee_last;
  M best_was_last;
  F best_err, second_err;
  I loop_best, loop_second;
  F best_err_pre, best_err_post, best_diff_err_pre, best_diff_err_post;
  I steps;

  /// One scan step on the new cp+2inc sample.
  void Step(F val_p2);
};

template <typename L>
FDM_LANE_INLINE void LpuLanes<L>::Step(F val_p2) {
  const I loop = steps;
  // Residuals of this step (p2, p1, 0, m1, m2), accumulated in that order
  // (the sum starts from 0.0f as LSD-SLAM's does).
  F e[5];
  e[0] = val_p2 - real[4];
  F ee = 0.0f + e[0] * e[0];
  e[1] = val[3] - real[3];
  ee = ee + e[1] * e[1];
  e[2] = val[2] - real[2];
  ee = ee + e[2] * e[2];
  e[3] = val[1] - real[1];
  ee = ee + e[3] * e[3];
  e[4] = val[0] - real[0];
  ee = ee + e[4] * e[4];
  // The dot product of this step's and the previous step's residuals (NaN
  // at the first step), summed over the five in LSD-SLAM's order. LSD-SLAM
  // keeps two residual sets by loop parity and multiplies even by odd; each
  // product here is the same two factors (IEEE multiplication commutes; a
  // residual is never NaN, so not even a NaN payload can differ). Kept only
  // on a new best match and the step after it (computed on every step: the
  // same expression, so the same value where it is kept).
  const F diff_err = e[0] * e_last[0] + e[1] * e_last[1] + e[2] * e_last[2] +
                     e[3] * e_last[3] + e[4] * e_last[4];
  // ee, best_err and second_err lie in [+0, +inf]: ee is a sum of squares
  // starting from +0.0f of finite residuals, the errors start at +inf.
  const M better = L::LessNonNegative(ee, best_err);
  const M not_best = L::Not(better);
  // The step after a new best records its error; a new second best (both
  // can happen on one step).
  const M post = L::And(not_best, best_was_last);
  const M new_second = L::And(not_best, L::LessNonNegative(ee, second_err));
  second_err = L::Select(better, best_err, L::Select(new_second, ee, second_err));
  loop_second = L::Select(better, loop_best, L::Select(new_second, loop, loop_second));
  best_err = L::Select(better, ee, best_err);
  loop_best = L::Select(better, loop, loop_best);
  best_err_pre = L::Select(better, ee_last, best_err_pre);
  best_diff_err_pre = L::Select(better, diff_err, best_diff_err_pre);
  const F minus_one = L::SplatF(-1.0f);
  best_err_post = L::Select(better, minus_one, L::Select(post, ee, best_err_post));
  best_diff_err_post = L::Select(better, minus_one, L::Select(post, diff_err, best_diff_err_post));
  best_was_last = better;
  ee_last = ee;
Loop_Residuals:
  for (int i = 0; i < 5; ++i) e_last[i] = e[i];
  val[0] = val[1];
  val[1] = val[2];
  val[2] = val[3];
  val[3] = val_p2;
  steps = loop + L::SplatI(1);
}

/// The scan state of one point: Start with the four samples before the
/// first step, then one Step per scan step with the new cp+2inc sample.
class LoopProcessor {
 public:
  void Start(const ScanSetup& setup, float val_m2, float val_m1, float val_0, float val_p1);
  void Step(float val_p2) { s_.Step(val_p2); }
  /// The result; best_x/best_y are the step's position p_far + loop_best*inc
  /// in the scan's fixed point (scan_point_generator.h), -1 if none.
  LpuResult result() const;
  /// The state after Start (the host's vector lanes start each lane from it).
  const LpuLanes<ScalarLanes>& state() const { return s_; }
  /// The result of a scan whose state is `s` (a lane's, back from the vector
  /// lanes) with positions `q`.
  static LpuResult ResultOf(const LpuLanes<ScalarLanes>& s, const ScanFixed& q);

 private:
  LpuLanes<ScalarLanes> s_ = {};  // zero before Start: no uninitialized read after an empty scan
  ScanFixed q_ = {};              // positions of the steps
};

// Inline: the emulation's scan loop calls Step once per sample.
inline void LoopProcessor::Start(const ScanSetup& setup, float val_m2, float val_m1, float val_0,
                                 float val_p1) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    s_.real[i] = setup.real_val[i];
    s_.e_last[i] = nan;
  }
  s_.val[0] = val_m2;
  s_.val[1] = val_m1;
  s_.val[2] = val_0;
  s_.val[3] = val_p1;
  s_.ee_last = -1.0f;
  q_ = MakeScanFixed(setup);
  s_.best_was_last = false;
  // LSD-SLAM initialises the errors with 1e50, which is +inf in float.
  s_.best_err = std::numeric_limits<float>::infinity();
  s_.second_err = std::numeric_limits<float>::infinity();
  s_.loop_best = -1;
  s_.loop_second = -1;
  s_.best_err_pre = nan;
  s_.best_err_post = nan;
  s_.best_diff_err_pre = nan;
  s_.best_diff_err_post = nan;
  s_.steps = 0;
}

inline LpuResult LoopProcessor::ResultOf(const LpuLanes<ScalarLanes>& s, const ScanFixed& q) {
  LpuResult r;
  r.best_err = s.best_err;
  r.second_err = s.second_err;
  r.loop_best = s.loop_best;
  r.loop_second = s.loop_second;
  r.best_err_pre = s.best_err_pre;
  r.best_err_post = s.best_err_post;
  r.best_diff_err_pre = s.best_diff_err_pre;
  r.best_diff_err_post = s.best_diff_err_post;
  r.best_x = -1.0f;
  r.best_y = -1.0f;
  r.steps = s.steps;
  if (r.loop_best >= 0) ScanPosition(q, r.loop_best, &r.best_x, &r.best_y);
  return r;
}

inline LpuResult LoopProcessor::result() const { return ResultOf(s_, q_); }

/// The streaming unit: every point from the bypass; for scanning points the
/// samples up to the one marked last; finally the end token. One flattened
/// loop (II = 1): each iteration takes either the next point or one sample,
/// so a scanned point costs no pipeline drain.
void LoopProcessingUnit(const ParamBlock p, hls::stream<EplPoint>& points,
                        hls::stream<Sample>& samples, hls::stream<ScannedPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
