// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Fill-holes filter (paper section 4.1; LSD-SLAM's
// regularizeDepthMapFillHoles): an invalid pixel with enough gradient and
// confident neighbours in its 5x5 window becomes a hypothesis at the
// inverse-variance weighted mean of its valid neighbours.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FILL_HOLES_FILTER_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FILL_HOLES_FILTER_H_

#include "fdm_stream.h"
#include "fixed_point.h"
#include "kernel_types.h"
#include "map_point.h"
#include "scalar_lanes.h"
#include "param_block.h"
#include "stream_tokens.h"

namespace fdm {

/// Where the filter runs: 3 <= x < w-2, 3 <= y < h-2.
inline bool InFillHolesRegion(int x, int y, int width, int height) {
  return x >= 3 && x < width - 2 && y >= 3 && y < height - 2;
}

/// The filter for the centre of a window (of the map before the filter),
/// with the centre's max gradient. Returns the centre unchanged or the new
/// hypothesis (kPointFlagFilledHole; outcome and kPointFlagScanned kept).
MapPoint FillHolesPoint(const ParamBlock& p, const MapWindow& window, float max_grad);

/// A point's two quotients in the fill-holes weighted mean, idepth/var and
/// 1/var: the streaming filter computes them once per point as it enters
/// the window (2 fdiv per point instead of 50 per hole candidate) and
/// carries them in a shift register beside it. Same operations on the same
/// operands, so the result is bit-exact with computing them per window.
struct HoleQuotients {
  float idepth_over_var;
  float inv_var;
};
/// Over the number type F (float: the kernel's and the emulation's; the
/// counting float of src/core/operator_count.cpp, which measures the unit's
/// operators from these functions).
template <typename F>
inline void PointQuotientsOf(F idepth, F idepth_var, F* idepth_over_var, F* inv_var) {
  *idepth_over_var = idepth / idepth_var;
  *inv_var = 1.0f / idepth_var;
}
inline HoleQuotients PointQuotients(const MapPoint& s) {
  HoleQuotients q;
  PointQuotientsOf(s.idepth, s.idepth_var, &q.idepth_over_var, &q.inv_var);
  return q;
}
/// PointQuotients on the fixed datapath over the arithmetic A
/// (fx::BfpArith: the kernel's; the counting one of operator_count.cpp):
/// one reciprocal and one multiply, held as floats (exact: 17 significant
/// bits).
template <typename A>
inline HoleQuotients FixedPointQuotientsOf(float idepth, float idepth_var) {
  const typename A::B inv_var = A::Reciprocal(A::FromFloat(idepth_var));
  HoleQuotients q;
  q.idepth_over_var = A::ToFloat(A::FromFloat(idepth) * inv_var);
  q.inv_var = A::ToFloat(inv_var);
  return q;
}
/// PointQuotients on the parameter block's datapath: on `fixed`
/// FixedPointQuotientsOf.
HoleQuotients PointQuotients(const ParamBlock& p, const MapPoint& s);
struct QuotientWindow {
  HoleQuotients p[kFilterSize][kFilterSize];
};

/// PointQuotients of every valid point of the window (zero for the others).
void WindowQuotients(const ParamBlock& p, const MapWindow& window, QuotientWindow* quotients);

/// FillHolesPoint with the window's quotients given (PointQuotients of each
/// window point; only the valid points' are read).
MapPoint FillHolesPointWithQuotients(const ParamBlock& p, const MapWindow& window,
                                     const QuotientWindow& quotients, float max_grad);

/// A point's share of the window's validity sum (LSD-SLAM's validity
/// integral buffer): its integer-truncated counter if valid, else 0.
/// Over lanes L (ScalarLanes: the kernel's; the counting lanes).
template <typename L>
inline typename L::I PointValidityOf(bool valid, typename L::F validity_counter) {
  return valid ? L::Truncate(validity_counter) : typename L::I(0);
}
inline int32_t PointValidity(const MapPoint& s) {
  return PointValidityOf<ScalarLanes>(s.valid(), s.validity_counter);
}

/// The sum of kFilterSize validity terms (a column's 5 points, the window's
/// 5 column sums): 4 adds. Over the integer type I (int32_t: the kernel's;
/// src/core/operator_count.cpp instantiates it over an integer that counts
/// its operators).
template <typename I>
inline I ValiditySumOf(const I v[kFilterSize]) {
  I sum = v[0];
  for (int i = 1; i < kFilterSize; ++i) sum = sum + v[i];
  return sum;
}

/// The validity sum of one window column (5 points, top to bottom, the
/// first at map row `first_row`; rows above the map, not yet held by the
/// streaming unit's line buffers, count 0): the streaming unit sums each
/// column once as it enters the window and the window's sum from its 5
/// column sums (integer adds: the same sum as the 25 terms in any order).
inline int32_t ColumnValidity(const MapPoint column[kFilterSize], int first_row) {
  int32_t v[kFilterSize];
  for (int r = 0; r < kFilterSize; ++r) v[r] = first_row + r >= 0 ? PointValidity(column[r]) : 0;
  return ValiditySumOf<int32_t>(v);
}

/// True if a hole candidate (FillHolesCandidate) whose window has this
/// validity sum becomes a hypothesis: LSD-SLAM's create condition, the only
/// decision of the filter after the candidate check.
inline bool FillHolesCreates(const ParamBlock& p, const MapPoint& centre, int32_t validity_sum) {
  return (centre.blacklisted >= p.min_blacklist && validity_sum > p.val_sum_min_for_create) ||
         validity_sum > p.val_sum_min_for_unblacklist;
}

/// The inverse-variance weighted mean of the window's valid points, row by
/// row, over the number type F: valid(r, c) says whether the point at row r,
/// column c is valid, quotients(r, c, &idepth_over_var, &inv_var) gives its
/// quotients (PointQuotientsOf).
template <typename F, typename Valid, typename Quotients>
inline F FillHolesMeanOf(const Valid& valid, const Quotients& quotients) {
  F sum_idepth_obs = 0.0f;
  F sum_ivar_obs = 0.0f;
Loop_WeightedMean:
  for (int r = 0; r < kFilterSize; ++r) {
    for (int c = 0; c < kFilterSize; ++c) {
      if (!valid(r, c)) continue;
      F idepth_over_var, inv_var;
      quotients(r, c, &idepth_over_var, &inv_var);
      sum_idepth_obs += idepth_over_var;
      sum_ivar_obs += inv_var;
    }
  }
  return sum_idepth_obs / sum_ivar_obs;
}

/// The weighted mean on the fixed datapath over the arithmetic A
/// (fx::BfpArith: the kernel's): each valid point's quotients (as
/// `quotients(r, c)` gives them, HoleQuotients) into A::B, the two 25-term
/// sums and one division, the mean out to float.
template <typename A, typename Valid, typename Quotients>
inline float FixedFillHolesMeanOf(const Valid& valid, const Quotients& quotients) {
  typedef typename A::B B;
  B sum_idepth = fx::BfpZero();
  B sum_ivar = fx::BfpZero();
  for (int r = 0; r < kFilterSize; ++r) {
    for (int c = 0; c < kFilterSize; ++c) {
      if (!valid(r, c)) continue;
      const HoleQuotients q = quotients(r, c);
      sum_idepth = sum_idepth + A::FromFloat(q.idepth_over_var);
      sum_ivar = sum_ivar + A::FromFloat(q.inv_var);
    }
  }
  return A::ToFloat(sum_idepth / sum_ivar);
}

/// The new hypothesis at a hole: the weighted mean's inverse depth, the
/// centre's outcome and scanned flag kept.
inline MapPoint FilledHole(const ParamBlock& p, const MapPoint& centre, float mean_idepth) {
  MapPoint filled = MakeHypothesis(Unzero(mean_idepth), p.var_random_init_initial, 0.0f);
  filled.outcome = centre.outcome;
  filled.flags = static_cast<uint8_t>(filled.flags | (centre.flags & kPointFlagScanned) |
                                      kPointFlagFilledHole);
  return filled;
}

/// FillHolesPointWithQuotients with the window's validity sum given.
MapPoint FillHolesPointWithSums(const ParamBlock& p, const MapWindow& window,
                                const QuotientWindow& quotients, float max_grad,
                                int32_t validity_sum);

/// True if FillHolesPoint can change the centre at all (it is invalid and has
/// enough gradient): lets callers skip building the window.
/// Over the number type F of the max gradient (float: the kernel's).
template <typename F>
inline bool FillHolesCandidate(const ParamBlock& p, const MapPoint& centre, F max_grad) {
  return !centre.valid() && !(max_grad < p.min_abs_grad_decrease);
}

/// The streaming unit: line buffers and shift-register windows of the map
/// points and of their quotients; output lags the input by kFilterRadius
/// rows and columns.
void FillHolesFilter(const ParamBlock p, hls::stream<IntegratedPoint>& in,
                     hls::stream<MapPoint>& out);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FILL_HOLES_FILTER_H_
