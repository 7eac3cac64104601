// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The `fixed` datapath of the slow path's stereo and fusion units: New
// Depth Calculation with Subpixel Stereo, and Depth Integration (create /
// EKF update / failure), in the block-floating-point format of
// fixed_point.h (fx::Bfp: an 18-bit mantissa with its own exponent, integer
// operators; hw/README.md "Fixed-point datapath"). The formulas, their
// order and the decisions are the float units' (new_depth.cpp,
// depth_integration.cpp); every division is fx::BfpReciprocal (LUT + Newton)
// and a multiply, every square root fx::BfpSqrt. The edges: the float
// tokens (ScanSetup, LpuResult, the 24-byte map point) convert into Bfp at
// the unit's input and back at its output, so the streams and the DMA map
// format stay those of the float datapath.
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_H_

#include <cstdint>

#include "fixed_point.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// The Epipolar Line and 5-Point Unit's work for one point
/// (EpipolarLinePoint) on the fixed datapath. The keyframe pattern is the
/// fixed bilinear (FixedBilinear, Q8.6) of the patch, so the Loop Processing
/// Unit takes it without rounding.
EplPoint FixedEpipolarLinePoint(const DerivedParams& d, const ParamBlock& p,
                                const CheckedPoint& in);

/// New Depth Calculation (NewDepth) on the fixed datapath.
StereoResult FixedNewDepth(const DerivedParams& d, const ParamBlock& p, const ScanSetup& setup,
                           const LpuResult& lpu);

/// Depth Integration of one point (IntegrateDepth) on the fixed datapath.
void FixedIntegrateDepth(const ParamBlock& p, PointAction action, const StereoResult& stereo,
                         float max_grad, MapPoint* point);

/// The Regularize filter's window (RegularizeWindow) on the fixed
/// datapath: the compatibility test, the inverse-variance weights (one
/// reciprocal per neighbour) and the weighted sums in fx::Bfp; the validity
/// sum is an integer (the counters hold integers).
template <typename Window>
inline MapPoint FixedRegularizeWindow(const ParamBlock& p, const Window& window,
                                      bool remove_occlusions) {
  const MapPoint& centre = window.at(kFilterRadius, kFilterRadius);
  if (!centre.valid()) return centre;
  const fx::Bfp diff_fac = fx::BfpFromFloat(p.diff_fac_smoothing);
  const fx::Bfp dist_var = fx::BfpFromFloat(p.reg_dist_var);
  const fx::Bfp c_idepth = fx::BfpFromFloat(centre.idepth);
  const fx::Bfp c_var = fx::BfpFromFloat(centre.idepth_var);
  fx::Bfp sum = fx::BfpZero();
  fx::Bfp sum_ivar = fx::BfpZero();
  fx::Bfp val_sum = fx::BfpZero();
  int32_t num_occluding = 0;
  int32_t num_not_occluding = 0;
Loop_Dx:
  for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
  Loop_Dy:
    for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
      const MapPoint& s = window.at(dy + kFilterRadius, dx + kFilterRadius);
      if (!s.valid()) continue;
      const fx::Bfp s_idepth = fx::BfpFromFloat(s.idepth);
      const fx::Bfp s_var = fx::BfpFromFloat(s.idepth_var);
      const fx::Bfp diff = s_idepth - c_idepth;
      if (diff_fac * diff * diff > s_var + c_var) {
        if (remove_occlusions && s_idepth > c_idepth) ++num_occluding;
        continue;
      }
      val_sum = val_sum + fx::BfpFromFloat(s.validity_counter);
      if (remove_occlusions) ++num_not_occluding;
      const fx::Bfp dist_fac = fx::BfpFromInt(dx * dx + dy * dy) * dist_var;
      const fx::Bfp ivar = fx::BfpReciprocal(s_var + dist_fac);
      sum = sum + s_idepth * ivar;
      sum_ivar = sum_ivar + ivar;
    }
  }
  MapPoint out = centre;
  if (val_sum < fx::BfpFromFloat(p.val_sum_min_for_keep)) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    out.blacklisted = DecrementBlacklist(out.blacklisted);
    return out;
  }
  if (remove_occlusions && num_occluding > num_not_occluding) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    return out;
  }
  const fx::Bfp var_smoothed = fx::BfpReciprocal(sum_ivar);
  out.idepth_smoothed = Unzero(fx::BfpToFloat(sum * var_smoothed));
  out.idepth_var_smoothed = fx::BfpToFloat(var_smoothed);
  out.flags = static_cast<uint8_t>(out.flags | kPointFlagSmoothed);
  return out;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_H_
