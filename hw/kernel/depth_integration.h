// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Depth Integration (paper section 4.1): puts the stereo result into the
// map point: create a hypothesis, EKF-fuse it with the prior, or record the
// failure (variance growth, validity counter, blacklisting, skip counter),
// as LSD-SLAM's observeDepthCreate / observeDepthUpdate.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_

#include <cstdint>

#include "fdm_stream.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "scalar_lanes.h"
#include "stream_tokens.h"

namespace fdm {

// The unit's float arithmetic over lanes L (ScalarLanes: the kernel's and
// the emulation's; the counting lanes of src/core/operator_count.cpp, which
// measure the unit's operators from these functions): one function per side
// of each branch, the same operations in the same order for both.

/// The float fields of a map point the unit computes on.
template <typename F>
struct IntegratedFieldsOf {
  F idepth, idepth_var, idepth_smoothed, idepth_var_smoothed, validity_counter;
};

/// TruncateValidity (kernel_types.h) over L.
template <typename L>
inline typename L::F TruncateValidityOf(typename L::F v) {
  return L::ToFloat(L::Truncate(v));
}

/// SkipUpdatesAfter (below) over L; the increment's start from the
/// per-update counts is a constant of the update.
template <typename L>
inline uint8_t SkipUpdatesAfterOf(const ParamBlock& p, typename L::F epl_length) {
  typedef typename L::F F;
  if (!(epl_length < p.min_epl_length_crop)) return 0;
  float inc_start = p.num_frames_tracked_on_keyframe / (p.num_mapped_on_keyframe + 5.0f);
  if (inc_start < 3.0f) inc_start = 3.0f;
  F inc = inc_start;
  inc += L::ToFloat(L::Truncate(epl_length * 10000.0f) % 2);
  if (epl_length < 0.5f * p.min_epl_length_crop) inc *= 3.0f;
  // nextStereoFrameMinID = refFrameID + inc: the next (int)inc - 1 updates skip.
  if (!(inc < 256.0f)) return 255;
  const int skip = static_cast<int>(L::Truncate(inc)) - 1;
  return static_cast<uint8_t>(skip < 0 ? 0 : skip);
}

/// Create's arithmetic: false if the variance is too large, else the new
/// hypothesis' inverse depth in *idepth.
template <typename F>
inline bool CreateDepthOf(const ParamBlock& p, F idepth_in, F var, F* idepth) {
  if (var > p.max_var) return false;
  *idepth = UnzeroOf(idepth_in);
  return true;
}

/// The variance grown after a failed or inconsistent observation; true if it
/// exceeds max_var.
template <typename F>
inline bool GrowVarianceOf(const ParamBlock& p, IntegratedFieldsOf<F>* f) {
  f->idepth_var *= p.fail_var_inc_fac;
  return f->idepth_var > p.max_var;
}

/// Update's side for a result not good for stereo: the validity decremented
/// (not below 0), then GrowVarianceOf.
template <typename L>
inline bool UpdateFailedOf(const ParamBlock& p, IntegratedFieldsOf<typename L::F>* f) {
  f->validity_counter = TruncateValidityOf<L>(f->validity_counter - p.validity_counter_dec);
  if (f->validity_counter < 0.0f) f->validity_counter = 0.0f;
  return GrowVarianceOf(p, f);
}

/// Update's consistency test of the stereo result against the prior: true
/// if inconsistent.
template <typename F>
inline bool UpdateInconsistentOf(const ParamBlock& p, F idepth, F var,
                                 const IntegratedFieldsOf<F>& f) {
  const F diff = idepth - f.idepth_smoothed;
  return p.diff_fac_observe * diff * diff > var + f.idepth_var_smoothed;
}

/// Update's fused side: the textbook EKF update with a little prediction
/// uncertainty, the validity increment and its cap (LSD-SLAM's int counter:
/// the sum and the fractional cap truncate on assignment; the comparison is
/// in float, as LSD's int > float), and for a short segment the updates to
/// skip (*short_segment, *skip).
template <typename L>
inline void UpdateFusedOf(const ParamBlock& p, typename L::F idepth, typename L::F var,
                          typename L::F epl_length, typename L::F max_grad,
                          IntegratedFieldsOf<typename L::F>* f, bool* short_segment,
                          uint8_t* skip) {
  typedef typename L::F F;
  F id_var = f->idepth_var * p.succ_var_inc_fac;
  const F w = var / (var + id_var);
  f->idepth = UnzeroOf((1.0f - w) * idepth + w * f->idepth);
  id_var = id_var * w;
  if (id_var < f->idepth_var) f->idepth_var = id_var;
  f->validity_counter = TruncateValidityOf<L>(f->validity_counter + p.validity_counter_inc);
  const F cap = p.validity_counter_max + max_grad * p.validity_counter_max_variable / 255.0f;
  if (f->validity_counter > cap) f->validity_counter = TruncateValidityOf<L>(cap);
  *short_segment = epl_length < p.min_epl_length_crop;
  if (*short_segment) *skip = SkipUpdatesAfterOf<L>(p, epl_length);
}

/// Updates skipped on this point after a successful update with a short
/// epipolar segment (LSD-SLAM's nextStereoFrameMinID increment minus one,
/// saturated to uint8); 0 if the segment was long enough.
uint8_t SkipUpdatesAfter(const ParamBlock& p, float epl_length);

/// Integrates one point. action kNone leaves it as it is. For kCreate and
/// kUpdate, stereo is the line-stereo result (status != kOk for points whose
/// scan did not run or failed). Sets point->outcome, and kPointFlagScanned if
/// scanned.
void IntegrateDepth(const ParamBlock& p, PointAction action, bool scanned,
                    const StereoResult& stereo, float max_grad, MapPoint* point);

/// The streaming unit; after the last point writes the total scan steps of
/// the update on scan_steps.
void DepthIntegration(const ParamBlock p, hls::stream<DepthPoint>& in,
                      hls::stream<IntegratedPoint>& out, hls::stream<uint32_t>& scan_steps);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_DEPTH_INTEGRATION_H_
