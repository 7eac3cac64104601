// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Regularize filter (paper section 4.1; LSD-SLAM's regularizeDepthMap):
// smoothed inverse depth and variance of every valid point from the
// compatible valid points of its 5x5 window, stored separately from the
// hypothesis; points without enough validity around them are invalidated.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_

#include "datapath.h"
#include "fdm_stream.h"
#include "fixed_slow_path.h"
#include "kernel_types.h"
#include "map_point.h"
#include "param_block.h"

namespace fdm {

/// Where the filter runs: 2 <= x < w-2, 2 <= y < h-2.
inline bool InRegularizeRegion(int x, int y, int width, int height) {
  return x >= 2 && x < width - 2 && y >= 2 && y < height - 2;
}

// The float filter's arithmetic is written over its number type F (float:
// the kernel's and the emulation's; the counting float of
// src/core/operator_count.cpp, which measures the unit's operators from
// these functions): the same operations in the same order for both.

/// The sums of the filter over a window, in LSD-SLAM's order.
template <typename F>
struct RegularizeSumsOf {
  F sum;       ///< sum of idepth / (var + dist)
  F val_sum;   ///< sum of the validity counters
  F sum_ivar;  ///< sum of 1 / (var + dist)
  int32_t num_occluding;
  int32_t num_not_occluding;
};
typedef RegularizeSumsOf<float> RegularizeSums;

/// Whether the window's validity is too low to keep its centre.
template <typename F>
inline bool RegularizeLacksValidity(const ParamBlock& p, const RegularizeSumsOf<F>& s) {
  return s.val_sum < p.val_sum_min_for_keep;
}

/// The smoothed inverse depth and variance of a kept centre.
template <typename F>
inline void RegularizeSmoothedOf(const RegularizeSumsOf<F>& s, F* idepth, F* var) {
  *idepth = UnzeroOf(s.sum / s.sum_ivar);
  *var = 1.0f / s.sum_ivar;
}

/// One valid neighbour `s` of `centre` into the sums (LSD-SLAM's loop body):
/// an incompatible one only counts as occluding (with remove_occlusions);
/// a compatible one adds its validity and, weighted by ivar(), its inverse
/// depth. Point: MapPoint, or any type with idepth, idepth_var and
/// validity_counter of type F.
template <typename F, typename Point, typename Ivar>
inline void AccumulateRegularizeNeighbour(const ParamBlock& p, const Point& centre, const Point& s,
                                          bool remove_occlusions, const Ivar& ivar,
                                          RegularizeSumsOf<F>* sums) {
  const F diff = s.idepth - centre.idepth;
  if (p.diff_fac_smoothing * diff * diff > s.idepth_var + centre.idepth_var) {
    if (remove_occlusions && s.idepth > centre.idepth) ++sums->num_occluding;
    return;
  }
  sums->val_sum += s.validity_counter;
  if (remove_occlusions) ++sums->num_not_occluding;
  const F w = ivar();
  sums->sum += s.idepth * w;
  sums->sum_ivar += w;
}

/// The filter's decision for a valid centre from its window's sums:
/// invalidated for lack of validity (or, with remove_occlusions, when more
/// neighbours occlude it than agree), else the smoothed values.
inline MapPoint RegularizeFromSums(const ParamBlock& p, const MapPoint& centre,
                                   const RegularizeSums& s, bool remove_occlusions) {
  MapPoint out = centre;
  if (RegularizeLacksValidity(p, s)) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    out.blacklisted = DecrementBlacklist(out.blacklisted);
    return out;
  }
  if (remove_occlusions && s.num_occluding > s.num_not_occluding) {
    out.flags = static_cast<uint8_t>((out.flags & ~kPointFlagValid) | kPointFlagRegRemoved);
    return out;
  }
  RegularizeSmoothedOf(s, &out.idepth_smoothed, &out.idepth_var_smoothed);
  out.flags = static_cast<uint8_t>(out.flags | kPointFlagSmoothed);
  return out;
}

/// The 6 distinct squared distances dx*dx + dy*dy of a 5x5 window position
/// from its centre (dx, dy in -2..2), and the index of each.
constexpr int kRegularizeDistances = 6;
constexpr int kRegularizeDistanceSquares[kRegularizeDistances] = {0, 1, 2, 4, 5, 8};
constexpr int RegularizeDistanceIndex(int d2) {
  return d2 == 0 ? 0 : d2 == 1 ? 1 : d2 == 2 ? 2 : d2 == 4 ? 3 : d2 == 5 ? 4 : 5;
}

/// A point's inverse-variance weights at the 6 distances,
/// 1 / (idepth_var + d2 * reg_dist_var): the streaming filter computes them
/// once per point as it enters (6 fdiv per point instead of 25 per window)
/// and carries them through the window beside it. Same operations on the
/// same operands as RegularizeWindow's, so the result is bit-exact.
struct RegularizeReciprocals {
  float ivar[kRegularizeDistances];
};
template <typename F>
inline void PointReciprocalsOf(const ParamBlock& p, F idepth_var, F ivar[kRegularizeDistances]) {
Loop_Distances:
  for (int k = 0; k < kRegularizeDistances; ++k) {
    const float dist_fac = static_cast<float>(kRegularizeDistanceSquares[k]) * p.reg_dist_var;
    ivar[k] = 1.0f / (idepth_var + dist_fac);
  }
}
inline RegularizeReciprocals PointReciprocals(const ParamBlock& p, const MapPoint& s) {
  RegularizeReciprocals r;
  PointReciprocalsOf(p, s.idepth_var, r.ivar);
  return r;
}
struct ReciprocalWindow {
  RegularizeReciprocals p[kFilterSize][kFilterSize];
};

/// The float filter's sums over a window; ivar_of(r, c, dx, dy, s) is the
/// weight 1 / (s.idepth_var + (dx*dx + dy*dy) * reg_dist_var) of the valid,
/// compatible point s at window row r, column c.
template <typename Window, typename IvarOf>
inline MapPoint RegularizeWindowWith(const ParamBlock& p, const Window& window,
                                     bool remove_occlusions, const IvarOf& ivar_of) {
  const MapPoint& centre = window.at(kFilterRadius, kFilterRadius);
  if (!centre.valid()) return centre;

  RegularizeSums sums = {0.0f, 0.0f, 0.0f, 0, 0};
  // LSD-SLAM's order: dx outer, dy inner.
Loop_Dx:
  for (int dx = -kFilterRadius; dx <= kFilterRadius; ++dx) {
  Loop_Dy:
    for (int dy = -kFilterRadius; dy <= kFilterRadius; ++dy) {
      const MapPoint& s = window.at(dy + kFilterRadius, dx + kFilterRadius);
      if (!s.valid()) continue;
      AccumulateRegularizeNeighbour(
          p, centre, s, remove_occlusions,
          [&]() { return ivar_of(dy + kFilterRadius, dx + kFilterRadius, dx, dy, s); }, &sums);
    }
  }
  return RegularizeFromSums(p, centre, sums, remove_occlusions);
}

/// The filter for the centre of a window (of the map before the filter).
/// Invalid centres are returned unchanged. remove_occlusions is LSD-SLAM's
/// removeOcclusions; validityTH is p.val_sum_min_for_keep.
/// Window is MapWindow (the streaming unit's shift register) or MapView (a
/// map read in place); at(r, c) is the point at row r, column c.
template <typename Window>
inline MapPoint RegularizeWindow(const ParamBlock& p, const Window& window,
                                 bool remove_occlusions) {
  if (DatapathOf(p) == Datapath::kFixed) return FixedRegularizeWindow(p, window, remove_occlusions);
  return RegularizeWindowWith(p, window, remove_occlusions,
                              [&p](int, int, int dx, int dy, const MapPoint& s) {
                                const float dist_fac =
                                    static_cast<float>(dx * dx + dy * dy) * p.reg_dist_var;
                                return 1.0f / (s.idepth_var + dist_fac);
                              });
}

/// The float filter with the window's weights given (PointReciprocals of
/// each window point; only the valid points' are read).
inline MapPoint RegularizePointWithReciprocals(const ParamBlock& p, const MapWindow& window,
                                               const ReciprocalWindow& reciprocals,
                                               bool remove_occlusions) {
  return RegularizeWindowWith(
      p, window, remove_occlusions,
      [&reciprocals](int r, int c, int dx, int dy, const MapPoint&) {
        return reciprocals.p[r][c].ivar[RegularizeDistanceIndex(dx * dx + dy * dy)];
      });
}

inline MapPoint RegularizePoint(const ParamBlock& p, const MapWindow& window,
                                bool remove_occlusions) {
  return RegularizeWindow(p, window, remove_occlusions);
}

/// The streaming unit (remove_occlusions = false, as in the map update), with
/// kFilterSize map rows in row buffers; output lags by kFilterRadius rows and
/// columns.
void RegularizeFilter(const ParamBlock p, hls::stream<MapPoint>& in,
                      hls::stream<MapPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_REGULARIZE_FILTER_H_
