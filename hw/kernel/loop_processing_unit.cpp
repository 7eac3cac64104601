// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "loop_processing_unit.h"

#include <cstdio>
#include <cstdlib>
#include <limits>

#include "datapath.h"
#include "fixed_scan.h"
#include "hls_pragma.h"

namespace fdm {

void LoopProcessor::Start(const ScanSetup& setup, float val_m2, float val_m1, float val_0,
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

void LoopProcessor::Step(float val_p2) {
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
  const float diff_err = e_a_[0] * e_b_[0] + e_a_[1] * e_b_[1] + e_a_[2] * e_b_[2] +
                         e_a_[3] * e_b_[3] + e_a_[4] * e_b_[4];

  if (ee < r_.best_err) {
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
      r_.best_diff_err_post = diff_err;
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

LpuResult LoopProcessor::result() const {
  LpuResult r = r_;
  if (r.loop_best >= 0) ScanPosition(q_, r.loop_best, &r.best_x, &r.best_y);
  return r;
}

void LoopProcessingUnit(const ParamBlock& p, hls::stream<EplPoint>& points,
                        hls::stream<Sample>& samples, hls::stream<ScannedPoint>& out) {
  const int n = static_cast<int>(p.width * p.height);
  const bool fixed = DatapathOf(p) == Datapath::kFixed;
  LoopProcessor lpu;
  FixedLoopProcessor fixed_lpu;
  ScannedPoint sp;
  sp.lpu = LpuResult{};
  int consumed = 0;
  bool scanning = false;
  int k = 0;  // samples of the current scan so far
  float init[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  int32_t init_q[4] = {0, 0, 0, 0};
Loop_Scan:
  for (int t = 0; t < kMaxPixels + kMaxSampleTokens; ++t) {
    // clang-format off
    FDM_HLS(LOOP_TRIPCOUNT min = 256 max = 1000000)
    FDM_HLS(PIPELINE II = 1)
    // clang-format on
    if (!scanning) {
      if (consumed == n) break;
      sp.epl = points.read();
      sp.lpu = LpuResult{};
      ++consumed;
      if (sp.epl.scan) {
        scanning = true;
        k = 0;
      } else {
        out.write(sp);
      }
      continue;
    }
    const Sample s = samples.read();
    if (k < 4) {
      init[k] = s.value;
      init_q[k] = s.q;
      if (k == 3) {
        if (fixed) {
          fixed_lpu.Start(sp.epl.setup, init_q[0], init_q[1], init_q[2], init_q[3]);
        } else {
          lpu.Start(sp.epl.setup, init[0], init[1], init[2], init[3]);
        }
      }
      ++k;
      continue;
    }
    if (fixed) {
      fixed_lpu.Step(s.q);
    } else {
      lpu.Step(s.value);
    }
    if (s.last) {
      sp.lpu = fixed ? fixed_lpu.result() : lpu.result();
      out.write(sp);
      scanning = false;
    }
  }
  const Sample end = samples.read();
  if (!end.end) {
#ifndef __SYNTHESIS__
    std::fprintf(stderr, "LoopProcessingUnit: sample stream out of step (no end token)\n");
    std::abort();
#endif
  }
}

}  // namespace fdm
