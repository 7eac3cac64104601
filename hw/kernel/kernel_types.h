// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Types shared by the accelerator's units: compile-time bounds of the
// windows and of the scan, the stereo result status (LSD-SLAM's doLineStereo
// return codes as an enum), the per-point action decided by the Keypoint and
// Gradient Check, the keyframe patch and map windows held in row buffers, and
// the geometry derived once per update from the parameter block.
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_TYPES_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_TYPES_H_

#include <cstdint>

#include "hls_pragma.h"
#include "kernel_config.h"
#include "map_point.h"
#include "param_block.h"

namespace fdm {

/// Keyframe rows/columns within +-kPatchRadius of a point are held for it:
/// the 5-point pattern reaches offsets of magnitude 2*gradient_sample_dist*
/// rescale < 2.8 pixels (rescale < 1.4 is checked before the pattern is
/// sampled, gradient_sample_dist <= 1), so a bilinear sample's four pixels
/// lie at integer offsets floor(-2.8) = -3 ... floor(2.8) + 1 = 3; the
/// gradients need one. Radius 3 (a 7 x 7 patch of 49 bytes in the
/// CheckedPoint token, 6 keyframe rows in Gradient Check) holds every pixel
/// the pattern can read; the patch used to be 9 x 9 (81 bytes, 8 rows).
constexpr int kPatchRadius = 3;
constexpr int kPatchSize = 2 * kPatchRadius + 1;
/// Largest gradient_sample_dist the patch supports (validated by the host).
constexpr float kMaxGradientSampleDist = 1.0f;

/// The fill-holes and regularize windows are 5x5.
constexpr int kFilterRadius = 2;
constexpr int kFilterSize = 2 * kFilterRadius + 1;

/// Bound of the scan loop (Loop Processing Unit steps per point). The search
/// segment is at most max(max_epl_length_crop, padded min_epl_length_crop)
/// long plus one sample each side, i.e. MaxScanStepsFor(params) steps; the
/// host rejects parameter blocks for which that exceeds this bound.
constexpr int kMaxScanSteps = 96;
/// Average scan length measured in the paper (section 4.3), for
/// LOOP_TRIPCOUNT.
constexpr int kAverageScanSteps = 11;

/// Scan steps an epipolar segment can need with these parameters (an upper
/// bound, with two steps of margin for rounding).
inline float MaxScanStepsFor(const ParamBlock& p) {
  const float gsd = p.gradient_sample_dist;
  const float crop =
      p.max_epl_length_crop > p.min_epl_length_crop ? p.max_epl_length_crop : p.min_epl_length_crop;
  // Cropped length / gsd, +2 for the extension by one sample each side, +pad
  // (the padding is measured in samples), +1 for the inclusive end, +2 margin.
  return crop / gsd + 2.0f + p.min_epl_length_crop + 3.0f;
}

/// LSD-SLAM's doLineStereo outcome (its return codes -1..-4 and the
/// negative-depth case of -2, as distinct values).
enum class StereoStatus : uint8_t {
  kOk = 0,
  kOutOfBounds,    ///< -1: segment outside the image, bad rescale factor, empty range
  kArithmetic,     ///< -4: NaN / inf in the geometry
  kErrorTooLarge,  ///< -3: no match with small enough error
  kUnclearWinner,  ///< -2: second-best match too close to the best
  kNegativeDepth,  ///< -2: negative inverse depth while those are disallowed
};

/// The PointOutcome that reports a failed StereoStatus.
inline PointOutcome OutcomeOf(StereoStatus s) {
  switch (s) {
    case StereoStatus::kOutOfBounds:
      return PointOutcome::kStereoOutOfBounds;
    case StereoStatus::kArithmetic:
      return PointOutcome::kStereoArithmetic;
    case StereoStatus::kErrorTooLarge:
      return PointOutcome::kStereoErrorTooLarge;
    case StereoStatus::kUnclearWinner:
      return PointOutcome::kStereoUnclearWinner;
    case StereoStatus::kNegativeDepth:
      return PointOutcome::kStereoNegativeDepth;
    case StereoStatus::kOk:
      break;
  }
  return PointOutcome::kNotVisited;
}

/// LSD-SLAM's "not good for stereo" class (-2): unclear winner or negative.
inline bool IsNotGoodForStereo(StereoStatus s) {
  return s == StereoStatus::kUnclearWinner || s == StereoStatus::kNegativeDepth;
}

/// What the Keypoint and Gradient Check decided for a point.
enum class PointAction : uint8_t {
  kNone = 0,  ///< nothing to observe (outcome already set)
  kCreate,    ///< no hypothesis: full-range search
  kUpdate,    ///< existing hypothesis: search prior +- stereo_epl_var_fac sigma
};

/// Keyframe pixels within +-kPatchRadius of a point: px[dy + 4][dx + 4];
/// pixels outside the image are 0 (never read with a non-zero weight).
struct KeyframePatch {
  uint8_t px[kPatchSize][kPatchSize];
};

/// The 5x5 window of map points around a point: p[dy + 2][dx + 2].
struct MapWindow {
  MapPoint p[kFilterSize][kFilterSize];
  const MapPoint& at(int r, int c) const { return p[r][c]; }
};

/// The same 5x5 window read in place from a row-major map (no copy): at(r, c)
/// is the point at column x - 2 + c, row y - 2 + r of the map whose (x, y)
/// is `centre`. Host side only (the parallel emulation, the core's filters).
struct MapView {
  const MapPoint* centre;
  int stride;
  const MapPoint& at(int r, int c) const {
    return centre[(r - kFilterRadius) * stride + (c - kFilterRadius)];
  }
};

/// A filter's sliding 5x5 window over a raster stream of T (map points, or
/// values derived from them): 4 line buffers (line[r][x] = row yi-4+r at
/// column x, oldest first, shifted up one row per column) and the window
/// itself as a shift register of the last 5 columns. After Push(x, v) for
/// column x of row yi, window.p[r][c] is the value at (x-4+c, yi-4+r); its
/// centre window.p[2][2] is (x-2, yi-2). Every index is a constant after unrolling: no
/// modulo, no multiplexed reads (the old yo % 5 row buffers read 25 points
/// through 5-way multiplexers).
template <typename T, typename Window>
struct WindowShifter {
  T line[kFilterSize - 1][kMaxWidth];
  Window window;  ///< window.p[r][c]

  /// Shifts in column x with `v` as its newest entry (for a column inside
  /// the image; rows below the image push a filler value).
  void Push(int x, const T& v) {
    T column[kFilterSize];
  Loop_ShiftColumn:
    for (int r = 0; r < kFilterSize - 1; ++r) column[r] = line[r][x];
    column[kFilterSize - 1] = v;
    for (int r = 0; r < kFilterSize - 1; ++r) line[r][x] = column[r + 1];
    ShiftWindow(column);
  }
  /// Columns right of the image: the window moves on with `filler`.
  void PushOutside(const T& filler) {
    T column[kFilterSize];
    for (int r = 0; r < kFilterSize; ++r) column[r] = filler;
    ShiftWindow(column);
  }
  const T& centre() const { return window.p[kFilterRadius][kFilterRadius]; }

 private:
  void ShiftWindow(const T column[kFilterSize]) {
  Loop_ShiftWindow:
    for (int r = 0; r < kFilterSize; ++r) {
      for (int c = 0; c < kFilterSize - 1; ++c) window.p[r][c] = window.p[r][c + 1];
      window.p[r][kFilterSize - 1] = column[r];
    }
  }
};

/// The map-point window of both filters.
using MapWindowShifter = WindowShifter<MapPoint, MapWindow>;

/// Per-update geometry, computed once from the parameter block (float32).
/// Names follow LSD-SLAM's Frame::prepareForStereoWith.
struct DerivedParams {
  int width;
  int height;
  float fx, fy, cx, cy;
  float fxi, fyi, cxi, cyi;  ///< 1/fx, 1/fy, -cx/fx, -cy/fy
  float k_r[3][3];           ///< K * R          (K_otherToThis_R)
  float k_t[3];              ///< K * t          (K_otherToThis_t)
  float t[3];                ///< t              (otherToThis_t)
  float this_to_other_t[3];  ///< -R^T t         (thisToOther_t)
  float r_row[3][3];         ///< rows of R      (otherToThis_R_row0..2)
  float max_idepth;          ///< 1 / min_depth
  bool subpixel;             ///< kOptionSubpixelStereo
  bool allow_negative;       ///< kOptionAllowNegativeIdepths
  bool fixed;                ///< the fixed datapath (datapath.h)
};

/// What the Epipolar Line and 5-Point Unit hands to the fast-rate pipeline
/// for one point: LSD-SLAM's doLineStereo state before the scan loop. Over
/// the number type F (float: the token; the counting float of
/// src/core/operator_count.cpp measures New Depth's operators over it).
template <typename F>
struct ScanSetupOf {
  F kinv_p[3];       ///< K^-1 (u, v, 1)
  F rescale_factor;  ///< pReal[2] * prior_idepth
  F real_val[5];     ///< keyframe 5-point pattern: m2, m1, 0, p1, p2
  F kf_gx, kf_gy;    ///< keyframe half central-difference gradient at (u, v)
  F epxn, epyn;      ///< normalized epipolar direction in the keyframe
  F p_far[2];        ///< first scan position (extended and padded)
  F p_close[2];      ///< last scan position
  F inc[2];          ///< scan step (length gradient_sample_dist)
  F epl_length;      ///< segment length before cropping (pixels)
};
typedef ScanSetupOf<float> ScanSetup;

/// What the Loop Processing Unit found along the segment (over F as
/// ScanSetupOf).
template <typename F>
struct LpuResultOf {
  F best_err;
  F second_err;
  int32_t loop_best;
  int32_t loop_second;
  F best_err_pre;        ///< error one step before the best (-1 if none)
  F best_err_post;       ///< error one step after the best (-1 if none)
  F best_diff_err_pre;   ///< residual dot product with the previous step
  F best_diff_err_post;  ///< residual dot product of the next step
  F best_x, best_y;      ///< scan position of the best match
  int32_t steps;         ///< scan steps performed
};
typedef LpuResultOf<float> LpuResult;

/// The outcome of one line stereo (New Depth Calculation, Subpixel Stereo).
struct StereoResult {
  StereoStatus status;
  float idepth;      ///< result_idepth (valid for kOk)
  float var;         ///< result_var
  float epl_length;  ///< result_eplLength
};

/// LSD-SLAM's UNZERO: a value closer to zero than 1e-10 becomes +-1e-10,
/// keeping its sign (zero, +0 or -0, gives +1e-10: `v < 0` is false for -0,
/// as in LSD's macro). LSD compares the float with the double
/// 1e-10; no float lies strictly between 1e-10 and 1e-10f, so comparing with
/// 1e-10f is the same test.
/// Over the number type F (float: the kernel's; the counting float of
/// src/core/operator_count.cpp): its three compares made before the select,
/// as the hardware builds them.
template <typename F>
inline F UnzeroOf(F v) {
  const bool negative = v < 0.0f;
  const bool above_minus = v > -1e-10f;
  const bool below_plus = v < 1e-10f;
  if (negative) return above_minus ? F(-1e-10f) : v;
  return below_plus ? F(1e-10f) : v;
}
inline float Unzero(float v) { return UnzeroOf(v); }

/// LSD-SLAM's validity_counter is an int: every assignment truncates toward
/// zero. The map point keeps it as a float32 (the DMA format is unchanged)
/// holding integral values only; the counters are bounded by the cap
/// (validity_counter_max + validity_counter_max_variable), far inside int32.
inline float TruncateValidity(float v) { return static_cast<float>(static_cast<int32_t>(v)); }

/// Blacklist counter decrement, saturating at the int8 minimum.
inline int8_t DecrementBlacklist(int8_t b) {
  return b > -128 ? static_cast<int8_t>(b - 1) : static_cast<int8_t>(-128);
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_KERNEL_TYPES_H_
