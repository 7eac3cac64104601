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

/// What the fixed Regularize filter reads of a window point, in its number
/// type B (fx::Bfp in the kernel): converted once as the point enters the
/// unit's 5x5 window register (RegularizeFilter), not once per use.
template <typename B>
struct FixedRegularizeInputOfType {
  B idepth;
  B var;
  B validity;
  bool valid;
};
typedef FixedRegularizeInputOfType<fx::Bfp> FixedRegularizeInput;

/// The conversion over the arithmetic A (fx::BfpArith: the kernel's).
template <typename A>
inline FixedRegularizeInputOfType<typename A::B> FixedRegularizeInputOfArith(const MapPoint& s) {
  FixedRegularizeInputOfType<typename A::B> in;
  in.valid = s.valid();
  in.idepth = A::FromFloat(s.idepth);
  in.var = A::FromFloat(s.idepth_var);
  in.validity = A::FromFloat(s.validity_counter);
  return in;
}
inline FixedRegularizeInput FixedRegularizeInputOf(const MapPoint& s) {
  return FixedRegularizeInputOfArith<fx::BfpArith>(s);
}

/// The fixed Regularize filter's per-update constants, converted once per
/// update: the compatibility factor, the keep threshold and the distance
/// term dist_fac = (dx^2 + dy^2) * reg_dist_var per squared distance 0..8
/// (the 5x5 window has 6 distinct ones).
template <typename B>
struct FixedRegularizeConstantsOfType {
  B diff_fac;
  B val_sum_min;
  B dist_fac[2 * kFilterRadius * kFilterRadius + 1];
};
typedef FixedRegularizeConstantsOfType<fx::Bfp> FixedRegularizeConstants;
inline FixedRegularizeConstants MakeFixedRegularizeConstants(const ParamBlock& p) {
  FixedRegularizeConstants k;
  k.diff_fac = fx::BfpFromFloat(p.diff_fac_smoothing);
  k.val_sum_min = fx::BfpFromFloat(p.val_sum_min_for_keep);
  const fx::Bfp dist_var = fx::BfpFromFloat(p.reg_dist_var);
  for (int d2 = 0; d2 <= 2 * kFilterRadius * kFilterRadius; ++d2) {
    k.dist_fac[d2] = fx::BfpFromInt(d2) * dist_var;
  }
  return k;
}

/// The fixed Regularize filter for the centre of a window whose points'
/// inputs are given: `inputs.at(r, c)` is the FixedRegularizeInputOfType of
/// the point at row r, column c (FixedRegularizeInputOfArith of it). The
/// compatibility test, the inverse-variance weights (one reciprocal per
/// neighbour) and the weighted sums in A::B, over the arithmetic A
/// (fx::BfpArith: the kernel's; FixedRegularizeCentre).
template <typename A, typename Inputs>
inline MapPoint FixedRegularizeCentreOf(const FixedRegularizeConstantsOfType<typename A::B>& k,
                                        const MapPoint& centre, const Inputs& inputs,
                                        bool remove_occlusions) {
  typedef typename A::B B;
  if (!centre.valid()) return centre;
  const FixedRegularizeInputOfType<B> c = inputs.at(kFilterRadius, kFilterRadius);
  B sum = fx::BfpZero();
  B sum_ivar = fx::BfpZero();
  B val_sum = fx::BfpZero();
  int32_t num_occluding = 0;
  int32_t num_not_occluding = 0;
Loop_Dx:
  for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
  Loop_Dy:
    for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
      const FixedRegularizeInputOfType<B> s = inputs.at(dy + kFilterRadius, dx + kFilterRadius);
      if (!s.valid) continue;
      const B diff = s.idepth - c.idepth;
      if (k.diff_fac * diff * diff > s.var + c.var) {
        if (remove_occlusions && s.idepth > c.idepth) ++num_occluding;
        continue;
      }
      val_sum = val_sum + s.validity;
      if (remove_occlusions) ++num_not_occluding;
      const B ivar = A::Reciprocal(s.var + k.dist_fac[dx * dx + dy * dy]);
      sum = sum + s.idepth * ivar;
      sum_ivar = sum_ivar + ivar;
    }
  }
  MapPoint out = centre;
  if (val_sum < k.val_sum_min) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    out.blacklisted = DecrementBlacklist(out.blacklisted);
    return out;
  }
  if (remove_occlusions && num_occluding > num_not_occluding) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    return out;
  }
  const B var_smoothed = A::Reciprocal(sum_ivar);
  out.idepth_smoothed = Unzero(A::ToFloat(sum * var_smoothed));
  out.idepth_var_smoothed = A::ToFloat(var_smoothed);
  out.flags = static_cast<uint8_t>(out.flags | kPointFlagSmoothed);
  return out;
}
template <typename Inputs>
inline MapPoint FixedRegularizeCentre(const FixedRegularizeConstants& k, const MapPoint& centre,
                                      const Inputs& inputs, bool remove_occlusions) {
  return FixedRegularizeCentreOf<fx::BfpArith>(k, centre, inputs, remove_occlusions);
}

/// The 5x5 window of FixedRegularizeInput the streaming unit keeps beside
/// its map-point window: p[dy + 2][dx + 2].
struct FixedRegularizeInputWindow {
  FixedRegularizeInput p[kFilterSize][kFilterSize];
  const FixedRegularizeInput& at(int r, int c) const { return p[r][c]; }
};

/// A map window's points converted where they are read (host side: the
/// row form over a map in place, and tests).
template <typename Window>
struct FixedRegularizeInputsOf {
  const Window& window;
  FixedRegularizeInput at(int r, int c) const {
    const MapPoint& s = window.at(r, c);
    // An invalid point's fields are never read: not converted.
    if (!s.valid()) return FixedRegularizeInput{fx::BfpZero(), fx::BfpZero(), fx::BfpZero(), false};
    return FixedRegularizeInputOf(s);
  }
};

/// The Regularize filter's window (RegularizeWindow) on the fixed
/// datapath, every point converted where it is read: the same operations
/// on the same operands as the streaming unit's, so the same bits.
template <typename Window>
inline MapPoint FixedRegularizeWindow(const ParamBlock& p, const Window& window,
                                      bool remove_occlusions) {
  const MapPoint& centre = window.at(kFilterRadius, kFilterRadius);
  if (!centre.valid()) return centre;
  return FixedRegularizeCentre(MakeFixedRegularizeConstants(p), centre,
                               FixedRegularizeInputsOf<Window>{window}, remove_occlusions);
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SLOW_PATH_H_
