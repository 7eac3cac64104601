// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The `fixed` datapath of the fast-rate scan pipeline (datapath.h): Subpixel
// Intensity and the Loop Processing Unit in integer arithmetic. The
// streams, the units and their order are the float datapath's; what
// changes is the arithmetic inside them and the Sample token's value
// (Sample::q, Q8.6, instead of Sample::value). Word lengths (hw/README.md,
// "Fixed-point datapath", with the measured ranges):
//
//   quantity                      format           range               bits
//   bilinear weight dx, dy        Q0.10 unsigned   [0, 1]              11
//   horizontal lerp (2 per sample) Q8.10 unsigned  [0, 255]            18
//   sample (new-frame intensity)  Q8.6 unsigned    [0, 255]            14
//   keyframe pattern real_val     Q8.6 unsigned    [0, 255]            14
//   residual e = sample - real    Q9.6 signed      [-255, 255]         15
//   SSD ee = sum of 5 e^2         Q21.12 unsigned  [0, 5*255^2]        31
//   residual dot product          Q21.12 signed    |.| <= 5*255^2      32
//
// Every bound holds by construction (an interpolation of 8-bit pixels with
// weights summing to one; five residuals), so nothing saturates. The
// LpuResult that New Depth reads stays float: the SSD values are converted
// at the unit's output (exact scaling by 2^-12 of a 31-bit integer, one
// IEEE rounding above 2^24), the conversion edge of this datapath.
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SCAN_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SCAN_H_

#include <cstdint>
#include <limits>

#include "fixed_point.h"
#include "kernel_types.h"
#include "scan_point_generator.h"
#include "stream_tokens.h"

namespace fdm {

/// Fractional bits of a bilinear weight (Q0.10: 1/1024 pixel).
constexpr int kBilinearWeightBits = kSampleWeightBits;
/// Fractional bits of an intensity sample and of the keyframe pattern (Q8.6).
constexpr int kSampleFracBits = 6;
/// Fractional bits of the SSD and the residual dot products (Q21.12).
constexpr int kSsdFracBits = 2 * kSampleFracBits;
/// The largest sample value, 255 in Q8.6.
constexpr int32_t kSampleMax = 255 << kSampleFracBits;
static_assert(5LL * kSampleMax * kSampleMax <= fx::MaxSigned(32),
              "the SSD of five Q9.6 residuals fits an int32");

/// A fractional position d in [0, 1] as a Q0.10 bilinear weight, rounded
/// (the fractional part of the scan position, SampleAt's dx / dy).
/// Equal to fx::FromFloat(d, 10, 12) for finite |d| <= 1 (the scaling is
/// exact, so are the truncation and the remainder), without its NaN and
/// saturation tests.
inline int32_t BilinearWeight(float d) {
  const float scaled = d * fx::PowerOfTwo(kBilinearWeightBits);
  const int32_t t = static_cast<int32_t>(scaled);
  const float rest = scaled - static_cast<float>(t);
  return rest >= 0.5f ? t + 1 : (rest <= -0.5f ? t - 1 : t);
}

/// Bilinear interpolation of four 8-bit pixels with Q0.10 weights, as two
/// horizontal lerps a + wx*(b - a) (Q8.10) and one vertical lerp (Q8.20),
/// rounded to a Q8.6 sample: three multiplies. Written over its integer
/// type I (int32_t: the kernel's; src/core/operator_count.cpp instantiates
/// it over an integer that counts its operators); a product with the
/// power-of-two constant `one` is a shift.
template <typename I>
inline I FixedBilinearOf(const I& p00, const I& p10, const I& p01, const I& p11, const I& wx,
                         const I& wy) {
  const int32_t one = 1 << kBilinearWeightBits;
  const I top = p00 * one + wx * (p10 - p00);
  const I bottom = p01 * one + wx * (p11 - p01);
  const I value = top * one + wy * (bottom - top);  // Q8.20, < 2^28
  return RoundShift(value, 2 * kBilinearWeightBits - kSampleFracBits);
}
inline int32_t FixedBilinear(uint8_t p00, uint8_t p10, uint8_t p01, uint8_t p11, int32_t wx,
                             int32_t wy) {
  return FixedBilinearOf<int32_t>(p00, p10, p01, p11, wx, wy);
}

/// FixedBilinear of the four cached pixels (the fixed Subpixel Intensity).
inline int32_t FixedInterpolateCachedPixels(const CachedPixels& c) {
  return FixedBilinear(c.p00, c.p10, c.p01, c.p11, BilinearWeight(c.dx), BilinearWeight(c.dy));
}

// The Loop Processing Unit's step arithmetic over its integer type I
// (int32_t: the kernel's; src/core/operator_count.cpp instantiates it over
// an integer that counts its operators). Integer sums, so the order of
// their terms does not change the result.

/// The residuals p2, p1, 0, m1, m2 (Q9.6) of the step: the new-frame
/// samples at cp (val: m2, m1, 0, p1; val_p2) minus the keyframe pattern.
template <typename I>
inline void FixedResidualsOf(const I& val_p2, const I val[4], const I real[5], I e[5]) {
  e[0] = val_p2 - real[4];
  e[1] = val[3] - real[3];
  e[2] = val[2] - real[2];
  e[3] = val[1] - real[1];
  e[4] = val[0] - real[0];
}

/// sum_i a[i] * b[i] over the 5 residuals (Q21.12): the SSD (a = b) or the
/// dot product with the previous step's residuals.
template <typename I>
inline I FixedDot5Of(const I a[5], const I b[5]) {
  I sum = a[0] * b[0];
  for (int i = 1; i < 5; ++i) sum = sum + a[i] * b[i];
  return sum;
}

/// The step's SSD below the best and below the second best (both compares
/// made: HLS builds each).
template <typename I>
inline void FixedRankOf(const I& ee, const I& best_err, const I& second_err, bool* below_best,
                        bool* below_second) {
  *below_best = ee < best_err;
  *below_second = ee < second_err;
}

/// The Loop Processing Unit's scan state in fixed point: the same
/// recurrences as LoopProcessor (best / second best, the errors and residual
/// dot products either side of the best), on Q8.6 samples and Q21.12 sums.
/// LSD-SLAM's sentinels (+inf for "no error yet", -1 for "no neighbour",
/// NaN for the dot product of the first step) are kept as flags and
/// restored at the output, so New Depth sees the float datapath's cases.
class FixedLoopProcessor {
 public:
  void Start(const ScanSetup& setup, int32_t val_m2, int32_t val_m1, int32_t val_0, int32_t val_p1);
  void Step(int32_t val_p2);
  /// The result in the float LpuResult New Depth reads.
  LpuResult result() const;

 private:
  int32_t real_[5];                       // keyframe pattern m2, m1, 0, p1, p2 (Q8.6)
  int32_t val_[4];                        // new-frame samples m2, m1, 0, p1 at cp (Q8.6)
  int32_t e_a_[5];                        // residuals of even steps (Q9.6)
  int32_t e_b_[5];                        // residuals of odd steps
  int32_t ee_last_;                       // SSD of the previous step, -1 before the first
  int32_t best_err_, second_err_;         // Q21.12; kNoError until set
  int32_t best_err_pre_, best_err_post_;  // -1: none
  int32_t best_diff_pre_, best_diff_post_;
  bool best_diff_pre_valid_;  // false: the best is step 0 (float: NaN)
  bool best_post_valid_;      // false: nothing after the best yet (float: -1)
  int32_t loop_best_, loop_second_, steps_;
  bool best_was_last_;
  ScanFixed q_;

  /// "No error yet" (LSD-SLAM's 1e50): above every SSD (< 2^31 - 1 by the
  /// static_assert above), so the first step always wins.
  static constexpr int32_t kNoError = std::numeric_limits<int32_t>::max();
  static float SsdToFloat(int32_t q) { return fx::ToFloat(q, kSsdFracBits); }
};

inline void FixedLoopProcessor::Start(const ScanSetup& setup, int32_t val_m2, int32_t val_m1,
                                      int32_t val_0, int32_t val_p1) {
  for (int i = 0; i < 5; ++i) {
    // The keyframe pattern comes from the (float) Epipolar Line unit: the
    // input edge of this datapath. It is an interpolation of 8-bit pixels,
    // so it lies in [0, 255].
    real_[i] = static_cast<int32_t>(fx::FromFloat(setup.real_val[i], kSampleFracBits, 16));
    e_a_[i] = 0;
    e_b_[i] = 0;
  }
  val_[0] = val_m2;
  val_[1] = val_m1;
  val_[2] = val_0;
  val_[3] = val_p1;
  ee_last_ = -1;
  best_err_ = kNoError;
  second_err_ = kNoError;
  best_err_pre_ = -1;
  best_err_post_ = -1;
  best_diff_pre_ = 0;
  best_diff_post_ = 0;
  best_diff_pre_valid_ = false;
  best_post_valid_ = false;
  loop_best_ = -1;
  loop_second_ = -1;
  steps_ = 0;
  best_was_last_ = false;
  q_ = MakeScanFixed(setup);
}

inline void FixedLoopProcessor::Step(int32_t val_p2) {
  const int32_t loop = steps_;
  // Residuals p2, p1, 0, m1, m2 (Q9.6) and their squares summed (Q21.12):
  // integer sums, so the order does not matter.
  int32_t e[5];
  FixedResidualsOf(val_p2, val_, real_, e);
  const int32_t ee = FixedDot5Of(e, e);
  int32_t* store = loop % 2 == 0 ? e_a_ : e_b_;
Loop_Residuals:
  for (int i = 0; i < 5; ++i) store[i] = e[i];
  const int32_t diff_err = FixedDot5Of(e_a_, e_b_);
  const bool diff_valid = loop > 0;  // float: NaN residuals before step 0

  bool below_best = false;
  bool below_second = false;
  FixedRankOf(ee, best_err_, second_err_, &below_best, &below_second);
  if (below_best) {
    second_err_ = best_err_;
    loop_second_ = loop_best_;
    best_err_ = ee;
    loop_best_ = loop;
    best_err_pre_ = ee_last_;
    best_diff_pre_ = diff_err;
    best_diff_pre_valid_ = diff_valid;
    best_post_valid_ = false;
    best_was_last_ = true;
  } else {
    if (best_was_last_) {
      best_err_post_ = ee;
      best_diff_post_ = diff_err;
      best_post_valid_ = true;
      best_was_last_ = false;
    }
    if (below_second) {
      second_err_ = ee;
      loop_second_ = loop;
    }
  }
  ee_last_ = ee;
  val_[0] = val_[1];
  val_[1] = val_[2];
  val_[2] = val_[3];
  val_[3] = val_p2;
  steps_ = loop + 1;
}

inline LpuResult FixedLoopProcessor::result() const {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  LpuResult r;
  r.best_err = best_err_ == kNoError ? inf : SsdToFloat(best_err_);
  r.second_err = second_err_ == kNoError ? inf : SsdToFloat(second_err_);
  r.loop_best = loop_best_;
  r.loop_second = loop_second_;
  // ee_last_ is -1 before the first step: LSD-SLAM's -1 for "no error before".
  r.best_err_pre = loop_best_ < 0 ? nan : (best_err_pre_ < 0 ? -1.0f : SsdToFloat(best_err_pre_));
  r.best_diff_err_pre = best_diff_pre_valid_ ? SsdToFloat(best_diff_pre_) : nan;
  r.best_err_post = best_post_valid_ ? SsdToFloat(best_err_post_) : (loop_best_ < 0 ? nan : -1.0f);
  r.best_diff_err_post =
      best_post_valid_ ? SsdToFloat(best_diff_post_) : (loop_best_ < 0 ? nan : -1.0f);
  r.best_x = -1.0f;
  r.best_y = -1.0f;
  r.steps = steps_;
  if (loop_best_ >= 0) ScanPosition(q_, loop_best_, &r.best_x, &r.best_y);
  return r;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_SCAN_H_
