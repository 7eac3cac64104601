// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Loop Processing Unit (paper section 4.1): the scan itself. Rebuilds the
// 5-point pattern of new-frame samples, computes the sum of squared errors
// against the keyframe pattern per step, and keeps the best and second-best
// match with what sub-pixel refinement needs (LSD-SLAM's doLineStereo loop).
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_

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
  float real_[5];  // keyframe pattern m2, m1, 0, p1, p2
  float val_[4];   // new-frame samples m2, m1, 0, p1 at cp
  float e_a_[5];   // residuals of even steps
  float e_b_[5];   // residuals of odd steps
  float ee_last_;
  ScanFixed q_;  // positions of the steps
  bool best_was_last_;
  LpuResult r_;
};

/// The streaming unit: every point from the bypass; for scanning points the
/// samples up to the one marked last; finally the end token. One flattened
/// loop (II = 1): each iteration takes either the next point or one sample,
/// so a scanned point costs no pipeline drain.
void LoopProcessingUnit(const ParamBlock& p, hls::stream<EplPoint>& points,
                        hls::stream<Sample>& samples, hls::stream<ScannedPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_LOOP_PROCESSING_UNIT_H_
