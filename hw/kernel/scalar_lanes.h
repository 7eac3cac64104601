// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The scalar lane type: the arithmetic of the units written as templates over
// their lanes (the Loop Processing Unit's step, the Epipolar Line Unit, the
// scan's fixed-point conversion) instantiated for one point, as the
// accelerator builds it.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_SCALAR_LANES_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_SCALAR_LANES_H_

#include <cmath>
#include <cstdint>
#include <cstring>

namespace fdm {

/// The lane operations of the scan step for one scan: plain float / int32 /
/// bool (the accelerator's form; selects are multiplexers). The host's
/// vector form (several scans in the lanes of GCC/Clang vector types,
/// scan_lanes.cpp) provides the same members over vector types.
struct ScalarLanes {
  typedef float F;
  typedef int32_t I;
  typedef bool M;
  static F Select(M m, F a, F b) { return m ? a : b; }
  static I Select(M m, I a, I b) { return m ? a : b; }
  static M Select(M m, M a, M b) { return m ? a : b; }
  static M And(M a, M b) { return a && b; }
  static M Not(M a) { return !a; }
  static M Or(M a, M b) { return a || b; }
  static F SplatF(float v) { return v; }
  static I SplatI(int32_t v) { return v; }
  static F ToFloat(I v) { return static_cast<float>(v); }
  static I Truncate(F v) { return static_cast<int32_t>(v); }
  static F Sqrt(F v) { return std::sqrt(v); }
  /// a < b for a, b in [+0, +inf] (no NaN, no negative, no -0): the IEEE
  /// bit patterns ordered as unsigned integers are the values' order, so an
  /// integer comparator replaces the float one (closes the best-error
  /// recurrence in one cycle); bit-exact by that order.
  static M LessNonNegative(F a, F b) {
    uint32_t ua, ub;
    std::memcpy(&ua, &a, sizeof ua);
    std::memcpy(&ub, &b, sizeof ub);
    return ua < ub;
  }
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_SCALAR_LANES_H_
