// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Operator counts measured from the kernel's own source: a unit written as
// a template over its lane type (hw/kernel/loop_processing_unit.h's
// LpuLanes<L>, epipolar_line_unit.h's EplLanes<L>) or its number type
// (regularize_filter.h's *Of<F>, gradient_check.h's) is instantiated over
// CountingLanes / CountedFloat, whose float type counts every IEEE operation
// it performs. The count is the unit's operators per iteration of its loop,
// as HLS instantiates them (one operator per operation of the unrolled
// body).
//
// Branches: HLS builds the operators of both sides of a branch. The lane
// forms have none (their branches are selects: every operation runs on
// every point); the number-type forms are run over one representative point
// that takes the side of every branch holding the arithmetic (the other
// sides hold none: an early return, a counter), and compares whose result
// selects between constants are all made before the select (UnzeroOf,
// ToScanFixedLanes). Operations on per-update constants only (float x
// float: K^-1, reg_dist_var * d^2) are loop-invariant, computed once per
// update, and not counted; a pixel converted to float is counted once per
// pixel (the same conversion of the same register is one operator).
//
// The fixed datapath's block-floating-point arithmetic written over its
// arithmetic type A (fx::BfpArith: fixed_slow_path.h's
// FixedRegularizeCentreOf, fill_holes_filter.h's FixedPointQuotientsOf and
// FixedFillHolesMeanOf, fixed_slow_path_of.h's Epipolar Line, New Depth and
// Depth Integration) is instantiated over CountingBfpArith, whose
// CountedBfp counts every fx::Bfp operation and forwards it to fx::Bfp's,
// under the same rules: the per-update constants are plain fx::Bfp there
// (an operation on them alone is not counted), and since the values are
// the kernel's, the representative point's path is checked (a measurement
// whose point leaves the path it stands for throws std::logic_error).
//
// The fixed scan units' integer arithmetic written over its integer type I
// (int32_t in the kernel: fixed_scan.h's FixedBilinearOf, FixedResidualsOf,
// FixedDot5Of, FixedRankOf) is instantiated over CountedInt, which carries
// each value's hardware width and counts adders and multiplies by the
// widths of their operands.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "fpga_depth_mapper/kernel_description.h"
#include "hw/kernel/depth_integration.h"
#include "hw/kernel/derived_params.h"
#include "hw/kernel/epipolar_line_unit.h"
#include "hw/kernel/fill_holes_filter.h"
#include "hw/kernel/fixed_point.h"
#include "hw/kernel/fixed_scan.h"
#include "hw/kernel/fixed_slow_path.h"
#include "hw/kernel/fixed_slow_path_of.h"
#include "hw/kernel/gradient_check.h"
#include "hw/kernel/loop_processing_unit.h"
#include "hw/kernel/new_depth.h"
#include "hw/kernel/param_block.h"
#include "hw/kernel/regularize_filter.h"
#include "hw/kernel/subpixel_intensity.h"

namespace fdm {
namespace {

// Not thread-safe by design: one measurement at a time, under CountScope.
OperatorCounts* g_counts = nullptr;

void Count(int OperatorCounts::*field) {
  if (g_counts != nullptr) ++(g_counts->*field);
}

/// A float that counts the operations done on it (the whole operator set,
/// for any unit instantiated over it; [[maybe_unused]]: the step measured
/// today uses some).
struct CountedFloat {
  float v = 0.0f;
  CountedFloat() = default;
  CountedFloat(float x) : v(x) {}  // NOLINT: implicit, as a float literal in the source
};
[[maybe_unused]] CountedFloat operator+(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fadd);
  return CountedFloat(a.v + b.v);
}
[[maybe_unused]] CountedFloat operator-(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fadd);
  return CountedFloat(a.v - b.v);
}
// A sign flip: no operator.
[[maybe_unused]] CountedFloat operator-(CountedFloat a) { return CountedFloat(-a.v); }
[[maybe_unused]] CountedFloat operator*(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fmul);
  return CountedFloat(a.v * b.v);
}
[[maybe_unused]] CountedFloat operator/(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fdiv);
  return CountedFloat(a.v / b.v);
}
[[maybe_unused]] bool operator<(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v < b.v;
}
[[maybe_unused]] bool operator>(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v > b.v;
}
[[maybe_unused]] bool operator<=(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v <= b.v;
}
[[maybe_unused]] bool operator>=(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v >= b.v;
}
[[maybe_unused]] bool operator==(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v == b.v;
}
[[maybe_unused]] bool operator!=(CountedFloat a, CountedFloat b) {
  Count(&OperatorCounts::fcmp);
  return a.v != b.v;
}
[[maybe_unused]] CountedFloat& operator+=(CountedFloat& a, CountedFloat b) {
  a = a + b;
  return a;
}
[[maybe_unused]] CountedFloat& operator-=(CountedFloat& a, CountedFloat b) {
  a = a - b;
  return a;
}
[[maybe_unused]] CountedFloat& operator*=(CountedFloat& a, CountedFloat b) {
  a = a * b;
  return a;
}
[[maybe_unused]] CountedFloat& operator/=(CountedFloat& a, CountedFloat b) {
  a = a / b;
  return a;
}
// No operator either.
[[maybe_unused]] CountedFloat operator+(CountedFloat a) { return a; }

/// ScalarLanes with the counting float: selects are multiplexers (no
/// operator), an integer compare of bit patterns an integer comparator.
/// (The mask and integer members are ScalarLanes' own.)
struct CountingLanes : ScalarLanes {
  typedef CountedFloat F;
  using ScalarLanes::Select;
  static F Select(M m, F a, F b) { return m ? a : b; }
  static F SplatF(float v) { return F(v); }
  static F ToFloat(I v) {
    Count(&OperatorCounts::fconv);
    return F(static_cast<float>(v));
  }
  static I Truncate(F v) {
    Count(&OperatorCounts::fconv);
    // The measurement's values are placeholders (Sqrt above returns its
    // argument): a NaN or an out-of-range value converts to 0 rather than
    // being undefined behaviour; the count is the same.
    return std::fabs(v.v) < 2147483520.0f ? static_cast<int32_t>(v.v) : 0;
  }
  static F Sqrt(F v) {
    Count(&OperatorCounts::fsqrt);
    return F(v.v);
  }
  static M LessNonNegative(F a, F b) {
    Count(&OperatorCounts::iadd);
    return ScalarLanes::LessNonNegative(a.v, b.v);
  }
};

/// A keyframe pixel converted to float, counted once per pixel of the patch
/// (row r, column c) however often the source reads it.
class CountingPatchPixels {
 public:
  CountedFloat operator()(int r, int c) const {
    if (!converted_[r][c]) {
      converted_[r][c] = true;
      Count(&OperatorCounts::fconv);
    }
    return CountedFloat(static_cast<float>(r * kPatchSize + c));
  }

 private:
  mutable bool converted_[kPatchSize][kPatchSize] = {};
};

/// The Epipolar Line Unit's patch reads (epipolar_line_unit.cpp's
/// PatchPixels): the 4 centre neighbours once each; the 5 bilinear samples
/// read 4 pixels each at run-time positions, through multiplexers, each its
/// own conversion.
struct CountingEplPixels {
  CountingPatchPixels centre;
  CountedFloat Centre(int dx, int dy) const { return centre(kPatchRadius + dy, kPatchRadius + dx); }
  void Quad(int32_t, int32_t, CountedFloat* p00, CountedFloat* p10, CountedFloat* p01,
            CountedFloat* p11) const {
    for (CountedFloat* v : {p00, p10, p01, p11}) {
      Count(&OperatorCounts::fconv);
      *v = CountedFloat(100.0f);
    }
  }
};

/// The fields of a map point the regularize filter computes on, as counted
/// floats (AccumulateRegularizeNeighbour's Point).
struct CountedMapPoint {
  CountedFloat idepth, idepth_var, validity_counter;
};

/// An integer of the fixed datapath's integer code with its hardware width
/// (bits, sign included) that counts the operators done on it: an add,
/// subtract or compare is one iadd, a product of two values a DSP48E1
/// multiply (imul_dsp) if its operands fit the DSP48E1's 25 x 18 bits, else
/// a wide one (imul); a product with a power-of-two constant is a shift (no
/// operator). Widths grow as the operations make them (an add by one bit, a
/// product to the operands' sum), from the widths the measurement gives the
/// unit's inputs.
struct CountedInt {
  int64_t v = 0;
  int bits = 0;
  CountedInt() = default;
  CountedInt(int64_t value, int width) : v(value), bits(width) {}
  /// A constant of the source (I(0), I(4)): the bits it needs.
  explicit CountedInt(int64_t constant) : v(constant), bits(SignedBits(constant)) {}
  static int SignedBits(int64_t c) {
    int b = 1;
    while (b < 63 && (c >= (int64_t{1} << (b - 1)) || c < -(int64_t{1} << (b - 1)))) ++b;
    return b;
  }
};
int Wider(const CountedInt& a, const CountedInt& b) { return (a.bits > b.bits ? a.bits : b.bits) + 1; }
[[maybe_unused]] CountedInt operator+(const CountedInt& a, const CountedInt& b) {
  Count(&OperatorCounts::iadd);
  return CountedInt(a.v + b.v, Wider(a, b));
}
[[maybe_unused]] CountedInt operator-(const CountedInt& a, const CountedInt& b) {
  Count(&OperatorCounts::iadd);
  return CountedInt(a.v - b.v, Wider(a, b));
}
[[maybe_unused]] CountedInt operator*(const CountedInt& a, const CountedInt& b) {
  const int wide = a.bits > b.bits ? a.bits : b.bits;
  const int narrow = a.bits > b.bits ? b.bits : a.bits;
  Count(wide <= 25 && narrow <= 18 ? &OperatorCounts::imul_dsp : &OperatorCounts::imul);
  return CountedInt(a.v * b.v, a.bits + b.bits);
}
/// A product with a constant: a shift for a power of two (the only
/// constants the measured code multiplies by), else a DSP multiply.
[[maybe_unused]] CountedInt operator*(const CountedInt& a, int32_t c) {
  int shift = 0;
  while (shift < 31 && (int64_t{1} << shift) < c) ++shift;
  if ((int64_t{1} << shift) != c) Count(&OperatorCounts::imul_dsp);
  return CountedInt(a.v * c, a.bits + shift);
}
[[maybe_unused]] bool operator<(const CountedInt& a, const CountedInt& b) {
  Count(&OperatorCounts::iadd);
  return a.v < b.v;
}
// Shifts by a constant, a mask, a flip of the low bit: wiring, no operator.
[[maybe_unused]] CountedInt operator>>(const CountedInt& a, int s) {
  return CountedInt(a.v >> s, a.bits - s > 1 ? a.bits - s : 1);
}
[[maybe_unused]] CountedInt operator&(const CountedInt& a, int32_t mask) {
  const int bits = CountedInt::SignedBits(mask);
  return CountedInt(a.v & mask, bits < a.bits ? bits : a.bits);
}
[[maybe_unused]] CountedInt operator^(const CountedInt& a, int32_t b) {
  return CountedInt(a.v ^ b, a.bits);
}
// An OR of values whose set bits do not overlap (fx::SqrtFloorOf's root and
// its trial bit): wiring.
[[maybe_unused]] CountedInt operator|(const CountedInt& a, const CountedInt& b) {
  return CountedInt(a.v | b.v, a.bits > b.bits ? a.bits : b.bits);
}
/// fx::CompareSubtract over the counting integer: one subtractor, its
/// borrow the compare.
[[maybe_unused]] bool CompareSubtract(const CountedInt& a, const CountedInt& b,
                                      CountedInt* difference) {
  Count(&OperatorCounts::iadd);
  *difference = CountedInt(a.v - b.v, a.bits);
  return a.v >= b.v;
}
/// RoundShift (scan_point_generator.h) over the counting integer: its
/// rounding add.
[[maybe_unused]] CountedInt RoundShift(const CountedInt& v, int s) {
  Count(&OperatorCounts::iadd);
  return CountedInt(fx::ShiftRightRound(v.v, s), v.bits - s + 1);
}

/// PatchQuadAt (fixed_slow_path_of.h) over the counting integer: the
/// kernel's pixels (8 bits, 9 as signed operands) read through
/// multiplexers at run-time indices, no operator.
[[maybe_unused]] void PatchQuadAt(const KeyframePatch& patch, const CountedInt& r,
                                  const CountedInt& c, CountedInt* p00, CountedInt* p10,
                                  CountedInt* p01, CountedInt* p11) {
  *p00 = CountedInt(patch.px[r.v][c.v], 9);
  *p10 = CountedInt(patch.px[r.v][c.v + 1], 9);
  *p01 = CountedInt(patch.px[r.v + 1][c.v], 9);
  *p11 = CountedInt(patch.px[r.v + 1][c.v + 1], 9);
}

/// An fx::Bfp that counts the operations done on it and forwards each to
/// fx::Bfp's own, so the values (and every decision on them) are the
/// kernel's. The fixed slow path's arithmetic written over its arithmetic A
/// (fx::BfpArith) is instantiated over CountingBfpArith.
struct CountedBfp {
  fx::Bfp v = fx::BfpZero();
  CountedBfp() = default;
  CountedBfp(const fx::Bfp& x) : v(x) {}  // NOLINT: implicit, as fx::BfpZero() in the source
};
[[maybe_unused]] CountedBfp operator+(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::badd);
  return CountedBfp(a.v + b.v);
}
[[maybe_unused]] CountedBfp operator-(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::badd);
  return CountedBfp(a.v - b.v);
}
// A sign flip of the mantissa: no operator.
[[maybe_unused]] CountedBfp operator-(CountedBfp a) { return CountedBfp(-a.v); }
[[maybe_unused]] CountedBfp operator*(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::bmul);
  return CountedBfp(a.v * b.v);
}
// fx::Bfp's division: a reciprocal and a multiply.
[[maybe_unused]] CountedBfp operator/(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::brecip);
  Count(&OperatorCounts::bmul);
  return CountedBfp(a.v / b.v);
}
[[maybe_unused]] bool operator<(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::bcmp);
  return a.v < b.v;
}
[[maybe_unused]] bool operator>(CountedBfp a, CountedBfp b) {
  Count(&OperatorCounts::bcmp);
  return a.v > b.v;
}

/// fx::BfpArith over the counting Bfp: every conversion at the unit's
/// edges, reciprocal and square root counted, then fx::BfpArith's.
struct CountingBfpArith {
  typedef CountedBfp B;
  /// The slow path's integer code over the counting integer, each integer
  /// entering it at its hardware width.
  typedef CountedInt I;
  static I Int(int64_t v, int bits) { return CountedInt(v, bits); }
  static B FromFloat(float f) {
    Count(&OperatorCounts::bconv);
    return B(fx::BfpArith::FromFloat(f));
  }
  static float ToFloat(const B& a) {
    Count(&OperatorCounts::bconv);
    return fx::BfpArith::ToFloat(a.v);
  }
  static B Reciprocal(const B& a) {
    Count(&OperatorCounts::brecip);
    return B(fx::BfpArith::Reciprocal(a.v));
  }
  static B Sqrt(const B& a) {
    Count(&OperatorCounts::bsqrt);
    return B(fx::BfpArith::Sqrt(a.v));
  }
  // A point's integer into Bfp, a Bfp out to an integer, an integer result
  // out to its float field: edge conversions (a normalization or a shift).
  static B FromInt(int64_t v) {
    Count(&OperatorCounts::bconv);
    return B(fx::BfpArith::FromInt(v));
  }
  static int32_t TruncateToInt(const B& a) {
    Count(&OperatorCounts::bconv);
    return fx::BfpArith::TruncateToInt(a.v);
  }
  static int64_t ToFixed(const B& a, int frac_bits) {
    Count(&OperatorCounts::bconv);
    return fx::BfpArith::ToFixed(a.v, frac_bits);
  }
  static float FixedToFloat(int64_t q, int frac_bits) {
    Count(&OperatorCounts::bconv);
    return fx::BfpArith::FixedToFloat(q, frac_bits);
  }
  static float FixedToFloat(const CountedInt& q, int frac_bits) {
    return FixedToFloat(q.v, frac_bits);
  }
  // Flags: no operator.
  static bool IsNan(const B& a) { return fx::BfpArith::IsNan(a.v); }
  static bool IsInf(const B& a) { return fx::BfpArith::IsInf(a.v); }
};

/// A fixed Regularize window whose 25 points are all `point` (already
/// converted: the window's registers, no operator).
struct CountingFixedRegularizeWindow {
  FixedRegularizeInputOfType<CountedBfp> point;
  const FixedRegularizeInputOfType<CountedBfp>& at(int, int) const { return point; }
};

/// New Depth's representative point (float or counting float fields): one
/// that passes every check and refines towards the step before its best
/// match (the gradient signs: pre_pre < 0 < pre_this, post_this,
/// post_post), with a step dominant in x.
template <typename F>
void RepresentativeStereoPoint(ScanSetupOf<F>* s, LpuResultOf<F>* r) {
  for (int i = 0; i < 3; ++i) s->kinv_p[i] = F(0.1f * static_cast<float>(i + 1));
  s->rescale_factor = 1.0f;
  for (int i = 0; i < 5; ++i) s->real_val[i] = F(10.0f * static_cast<float>(i));
  s->kf_gx = 3.0f;
  s->kf_gy = 1.0f;
  s->epxn = 0.9f;
  s->epyn = 0.1f;
  s->inc[0] = 1.0f;
  s->inc[1] = 0.1f;
  r->best_err = 1.0f;
  r->second_err = 100.0f;
  r->loop_best = 5;
  r->loop_second = 0;
  r->best_err_pre = 3.0f;
  r->best_err_post = 3.0f;
  r->best_diff_err_pre = 0.5f;
  r->best_diff_err_post = 2.0f;
  r->best_x = 100.0f;
  r->best_y = 50.0f;
}

class CountScope {
 public:
  explicit CountScope(OperatorCounts* counts) { g_counts = counts; }
  ~CountScope() { g_counts = nullptr; }
  CountScope(const CountScope&) = delete;
  CountScope& operator=(const CountScope&) = delete;
};

}  // namespace

OperatorCounts MeasureLoopProcessingUnitStep() {
  LpuLanes<CountingLanes> s;
  for (int i = 0; i < 5; ++i) {
    s.real[i] = 0.0f;
    s.e_last[i] = 0.0f;
  }
  for (int i = 0; i < 4; ++i) s.val[i] = 0.0f;
  s.ee_last = 0.0f;
  s.best_was_last = false;
  s.best_err = 1.0f;
  s.second_err = 1.0f;
  s.loop_best = s.loop_second = -1;
  s.best_err_pre = s.best_err_post = s.best_diff_err_pre = s.best_diff_err_post = 0.0f;
  s.steps = 0;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    s.Step(CountedFloat(1.0f));
  }
  return counts;
}

OperatorCounts MeasureSubpixelIntensitySample() {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // InterpolateCachedPixels: its four 8-bit pixels to float, then
    // Bilinear over the counting float.
    CountedFloat px[4];
    for (CountedFloat& v : px) {
      Count(&OperatorCounts::fconv);
      v = CountedFloat(static_cast<float>(uint8_t{0}));
    }
    const CountedFloat r =
        Bilinear(px[0], px[1], px[2], px[3], CountedFloat(0.25f), CountedFloat(0.5f));
    (void)r;
  }
  return counts;
}

OperatorCounts MeasureEpipolarLinePoint() {
  const ParamBlock p = DefaultParamBlock();
  const DerivedParams d = ComputeDerivedParams(p);
  const CountingEplPixels px;
  EplLanes<CountingLanes> s;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    EpipolarLineLanes<CountingLanes>(d, p, 100, 80, true, CountedFloat(0.5f),
                                     CountedFloat(0.01f), px, &s);
    // The scan's start, step and end in Q11.20 (EpipolarLineUnit, at its II).
    const ScanFixed q = MakeScanFixedLanes<CountingLanes>(s.p_far, s.inc, s.p_close);
    (void)q;
  }
  return counts;
}

OperatorCounts MeasureGradientCheckPoint() {
  const ParamBlock p = DefaultParamBlock();
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    const CountingPatchPixels px;
    const CountedFloat max_grad = CountingLanes::Sqrt(MaxSquaredGradientOf<CountedFloat>(px));
    // A valid point: both gradient thresholds are compared.
    MapPoint point = EmptyMapPoint();
    point.flags = kPointFlagValid;
    point.blacklisted = 0;
    (void)CheckPointFitnessOf(p, max_grad, &point);
  }
  return counts;
}

OperatorCounts MeasureRegularizeFilterPoint() {
  ParamBlock p = DefaultParamBlock();
  p.val_sum_min_for_keep = 0.0f;  // the centre is kept: the smoothed values are computed
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // The point entering the window: its 6 weights (PointReciprocalsOf).
    CountedFloat ivar[kRegularizeDistances];
    PointReciprocalsOf(p, CountedFloat(0.01f), ivar);
    // The window: 25 valid neighbours, all compatible with the centre (equal
    // inverse depths), so every one adds to the sums; remove_occlusions is
    // false in the streaming unit. Their weights are read from the carried
    // table (no operator).
    const CountedMapPoint centre{CountedFloat(0.5f), CountedFloat(0.01f), CountedFloat(5.0f)};
    RegularizeSumsOf<CountedFloat> sums = {0.0f, 0.0f, 0.0f, 0, 0};
    for (int k = 0; k < kFilterSize * kFilterSize; ++k) {
      AccumulateRegularizeNeighbour(p, centre, centre, false, [&ivar]() { return ivar[0]; },
                                    &sums);
    }
    if (!RegularizeLacksValidity(p, sums)) {
      CountedFloat idepth, var;
      RegularizeSmoothedOf(sums, &idepth, &var);
    }
  }
  return counts;
}

OperatorCounts MeasureNewDepthPoint() {
  const ParamBlock p = DefaultParamBlock();
  DerivedParams d = ComputeDerivedParams(p);
  d.subpixel = true;
  d.allow_negative = true;
  ScanSetupOf<CountedFloat> s = {};
  LpuResultOf<CountedFloat> r = {};
  RepresentativeStereoPoint(&s, &r);
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    CountedFloat idepth, var;
    (void)NewDepthOf<CountingLanes>(d, p, s, r, &idepth, &var);
    // The sides the point did not take: the step towards the step after
    // the best match, the triangulation along y.
    LpuResultOf<CountedFloat> post = r;
    SubpixelPostOf(s.inc, CountedFloat(1.0f), CountedFloat(2.0f), &post);
    TriangulateAlongOf(1, d, s, r, CountedFloat(1.0f), &idepth, &var);
  }
  return counts;
}

namespace {

/// Fill Holes' validity sums over the counting integer (ValiditySumOf): the
/// entering column's 5 truncated counters (int32_t), summed once as it
/// enters (the window's other 4 column sums are shifted registers), and the
/// window's sum of the 5 column sums.
void CountValiditySums() {
  CountedInt terms[kFilterSize];
  for (CountedInt& t : terms) t = CountedInt(5, 32);
  const CountedInt entering = ValiditySumOf(terms);
  CountedInt columns[kFilterSize];
  for (CountedInt& c : columns) c = CountedInt(entering.v, entering.bits);
  (void)ValiditySumOf(columns);
}

}  // namespace

OperatorCounts MeasureFillHolesFilterPoint() {
  const ParamBlock p = DefaultParamBlock();
  MapPoint centre = EmptyMapPoint();  // invalid: a hole
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // The point entering the window: its quotients (PointQuotientsOf); the
    // column entering the window: its 5 counters truncated
    // (PointValidityOf) and summed, the window's sum of its 5 column sums.
    CountedFloat idepth_over_var, inv_var;
    PointQuotientsOf(CountedFloat(0.5f), CountedFloat(0.01f), &idepth_over_var, &inv_var);
    for (int r = 0; r < kFilterSize; ++r) {
      (void)PointValidityOf<CountingLanes>(true, CountedFloat(5.0f));
    }
    CountValiditySums();
    // The centre: a candidate (its gradient compared), then the weighted
    // mean of 25 valid points and the new hypothesis' UNZERO.
    if (FillHolesCandidate(p, centre, CountedFloat(100.0f))) {
      const CountedFloat mean = FillHolesMeanOf<CountedFloat>(
          [](int, int) { return true; },
          [&](int, int, CountedFloat* a, CountedFloat* b) {
            *a = idepth_over_var;
            *b = inv_var;
          });
      (void)UnzeroOf(mean);
    }
  }
  return counts;
}

OperatorCounts MeasureDepthIntegrationPoint() {
  ParamBlock p = DefaultParamBlock();
  p.min_epl_length_crop = 10.0f;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // Every side of the unit's branches once: create; update after a failed
    // stereo, after an inconsistent one, and fused (a counter above its cap,
    // a segment shorter than half min_epl_length_crop: every operator of
    // the fused side and of SkipUpdatesAfterOf runs).
    CountedFloat idepth;
    (void)CreateDepthOf(p, CountedFloat(0.5f), CountedFloat(0.01f), &idepth);
    const IntegratedFieldsOf<CountedFloat> prior = {CountedFloat(0.5f), CountedFloat(0.01f),
                                                    CountedFloat(0.5f), CountedFloat(0.01f),
                                                    CountedFloat(1000.0f)};
    IntegratedFieldsOf<CountedFloat> f = prior;
    (void)UpdateFailedOf<CountingLanes>(p, &f);
    f = prior;
    if (UpdateInconsistentOf(p, CountedFloat(0.5f), CountedFloat(0.01f), f)) {
      // Not taken by this result; its operators are counted below.
    }
    (void)GrowVarianceOf(p, &f);
    f = prior;
    bool short_segment = false;
    uint8_t skip = 0;
    UpdateFusedOf<CountingLanes>(p, CountedFloat(0.5f), CountedFloat(0.01f), CountedFloat(1.0f),
                                 CountedFloat(0.0f), &f, &short_segment, &skip);
  }
  return counts;
}

namespace {

/// A non-negative quantity below `bound` as a counted integer (sign bit
/// included, as the kernel's int holds it).
CountedInt Below(int64_t value, int64_t bound) {
  return CountedInt(value, CountedInt::SignedBits(bound - 1));
}

/// The four bank addresses of a sample (BankAddressesOf) for a kernel of at
/// most max_width x max_height pixels: the clamped pixel and the per-update
/// half width at their widths.
void CountBankAddresses(int max_width, int max_height) {
  const CountedInt half_width = Below(max_width / 2, max_width / 2 + 1);
  const CountedInt cx = Below(max_width / 2, max_width - 1);
  const CountedInt cy = Below(max_height / 2, max_height - 1);
  CountedInt address[2][2];
  BankAddressesOf(half_width, cx, cy, address);
}

}  // namespace

OperatorCounts MeasureCacheRequestSample(int max_width, int max_height) {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // The float datapath's sample: the Q11.20 position to float
    // (FromScanFixedLanes), its integer pixel and fraction (SampleAtLanes).
    const CountedFloat x = FromScanFixedLanes<CountingLanes>(100 << kScanFracBits);
    const CountedFloat y = FromScanFixedLanes<CountingLanes>(50 << kScanFracBits);
    CountedFloat dx, dy;
    int cx = 0;
    int cy = 0;
    SampleAtLanes<CountingLanes>(max_width, max_height, x, y, &dx, &dy, &cx, &cy);
    // Its integer part over the counting integer: the truncated pixel (a
    // Q11.20 position's 12-bit integer part with its sign) clamped into
    // [0, width - 2] and [0, height - 2] (ClampPixelOf, as SampleAtLanes
    // calls it), the four bank addresses.
    (void)ClampPixelOf(CountedInt(cx, 12), Below(max_width - 2, max_width - 1));
    (void)ClampPixelOf(CountedInt(cy, 12), Below(max_height - 2, max_height - 1));
    CountBankAddresses(max_width, max_height);
  }
  return counts;
}

OperatorCounts MeasureFixedCacheRequestSample(int max_width, int max_height) {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // FixedSampleAt's coordinates over the counting integer: the Q11.20
    // position (32 bits), its clamps and Q0.10 weight; the four bank
    // addresses.
    for (int axis = 0; axis < 2; ++axis) {
      const int size = axis == 0 ? max_width : max_height;
      CountedInt pixel, weight;
      FixedSampleAxisOf(CountedInt(int64_t{50} << kScanFracBits, 32), Below(size - 2, size - 1),
                        &pixel, &weight);
    }
    CountBankAddresses(max_width, max_height);
  }
  // The two Q0.10 weights into the token's float fields (FixedSampleAt's
  // fx::ToFloat, an exact scaling; integer code outside the counting type):
  // one edge conversion each, by hand.
  counts.bconv += 2;
  return counts;
}

OperatorCounts MeasureScanPointGeneratorSample() {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // ScanWalkerOf over the counting integer: Q11.20 positions and the
    // step (32 bits), the direction flags; its setup (a point's first
    // sample) and one sample, the unit's II = 1 loop building both.
    const CountedInt p_far[2] = {CountedInt(int64_t{100} << kScanFracBits, 32),
                                 CountedInt(int64_t{50} << kScanFracBits, 32)};
    const CountedInt inc[2] = {CountedInt(int64_t{1} << kScanFracBits, 32), CountedInt(0, 32)};
    const CountedInt p_close[2] = {CountedInt(int64_t{110} << kScanFracBits, 32),
                                   CountedInt(int64_t{50} << kScanFracBits, 32)};
    const bool inc_negative[2] = {false, false};
    ScanWalkerOf<CountedInt> walker(p_far, inc, p_close, inc_negative);
    CountedInt qx, qy;
    (void)walker.Next(&qx, &qy);
  }
  return counts;
}

OperatorCounts MeasureFixedRegularizeFilterPoint() {
  ParamBlock p = DefaultParamBlock();
  p.val_sum_min_for_keep = 0.0f;  // the centre is kept: the smoothed values are computed
  // The per-update constants (MakeFixedRegularizeConstants): computed once
  // per update, not counted.
  const FixedRegularizeConstants real = MakeFixedRegularizeConstants(p);
  FixedRegularizeConstantsOfType<CountedBfp> k;
  k.diff_fac = real.diff_fac;
  k.val_sum_min = real.val_sum_min;
  for (int d2 = 0; d2 <= 2 * kFilterRadius * kFilterRadius; ++d2) k.dist_fac[d2] = real.dist_fac[d2];
  const MapPoint point = MakeHypothesis(0.5f, 0.01f, 5.0f);
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // The column entering the window: its 5 points' 3 fields converted
    // (FixedRegularizeInputOfArith).
    CountingFixedRegularizeWindow window;
    for (int r = 0; r < kFilterSize; ++r) {
      window.point = FixedRegularizeInputOfArith<CountingBfpArith>(point);
    }
    // The centre: 25 valid neighbours, all compatible with it (equal
    // inverse depths), so every one adds to the sums; remove_occlusions is
    // false in the streaming unit.
    (void)FixedRegularizeCentreOf<CountingBfpArith>(k, point, window, false);
    // Its float UNZERO of the smoothed inverse depth (kernel_types.h).
    (void)UnzeroOf(CountedFloat(0.5f));
  }
  return counts;
}

OperatorCounts MeasureFixedFillHolesFilterPoint() {
  const ParamBlock p = DefaultParamBlock();
  const MapPoint centre = EmptyMapPoint();  // invalid: a hole
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // The point entering the window: its quotients (FixedPointQuotientsOf);
    // the column entering the window: its 5 counters truncated
    // (PointValidityOf, float) and the validity sums, as on the float
    // datapath.
    const HoleQuotients q = FixedPointQuotientsOf<CountingBfpArith>(0.5f, 0.01f);
    for (int r = 0; r < kFilterSize; ++r) {
      (void)PointValidityOf<CountingLanes>(true, CountedFloat(5.0f));
    }
    CountValiditySums();
    // The centre: a candidate (its float gradient compared), then the
    // weighted mean of 25 valid points in Bfp and the new hypothesis'
    // float UNZERO.
    if (FillHolesCandidate(p, centre, CountedFloat(100.0f))) {
      const float mean = FixedFillHolesMeanOf<CountingBfpArith>([](int, int) { return true; },
                                                                [&q](int, int) { return q; });
      (void)UnzeroOf(CountedFloat(mean));
    }
  }
  return counts;
}

namespace {

void ExpectPath(bool ok, const char* what) {
  if (!ok) {
    throw std::logic_error(std::string("operator count: the representative point ") + what);
  }
}

/// The representative camera of the fixed slow-path measurements: 640x480,
/// f = 500, the other frame 5 cm to the side (an epipolar line along x).
ParamBlock FixedMeasurementParams() {
  ParamBlock p = DefaultParamBlock();
  p.width = 640;
  p.height = 480;
  p.fx = p.fy = 500.0f;
  p.cx = 320.0f;
  p.cy = 240.0f;
  p.t[0] = 0.05f;
  p.t[1] = 0.0f;
  p.t[2] = 0.0f;
  return p;
}

}  // namespace

OperatorCounts MeasureFixedEpipolarLinePoint() {
  const ParamBlock p = FixedMeasurementParams();
  const DerivedParams d = ComputeDerivedParams(p);
  // An update at the image centre: a horizontal gradient (the patch rises
  // 10 per column), a prior 0.5 +- 0.1, so a 10-pixel segment inside the
  // image: every check passes, neither crop nor pad, the near point in the
  // border box.
  CheckedPoint in = {};
  in.action = PointAction::kUpdate;
  in.x = 320;
  in.y = 240;
  for (int r = 0; r < kPatchSize; ++r) {
    for (int c = 0; c < kPatchSize; ++c) in.patch.px[r][c] = static_cast<uint8_t>(50 + 10 * c);
  }
  in.point = MakeHypothesis(0.5f, 0.01f, 5.0f);
  in.point.idepth_smoothed = 0.5f;
  in.point.idepth_var_smoothed = 0.01f;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    const EplPoint out = FixedEpipolarLinePointOf<CountingBfpArith>(d, p, in);
    ExpectPath(out.scan && out.status == StereoStatus::kOk, "passes every check");
    const ScanSetup& s = out.setup;
    ExpectPath(s.epl_length > p.min_epl_length_crop && s.epl_length < p.max_epl_length_crop,
               "is neither cropped nor padded");
    const float border = p.sample_point_to_border + 2.0f;
    ExpectPath(s.p_close[0] > border && s.p_close[0] < 640.0f - border &&
                   s.p_close[1] > border && s.p_close[1] < 480.0f - border,
               "has its near point inside the border box");
    // The sides the point does not take: the near point moved to the
    // minimum depth, the crop, the pad, and the near point corrected onto
    // the border box (a point beyond the left and the top border: its
    // four edge compares, the left and top corrections and the final
    // test; then the right and bottom corrections).
    typedef CountedBfp B;
    const fx::Bfp k_t[3] = {fx::BfpFromFloat(0.1f), fx::BfpFromFloat(0.0f),
                            fx::BfpFromFloat(0.1f)};
    B p_inf[3] = {fx::BfpFromFloat(0.1f), fx::BfpFromFloat(0.0f), fx::BfpFromFloat(-0.1f)};
    B p_far[3] = {fx::BfpFromInt(100), fx::BfpFromInt(100), fx::BfpFromInt(1)};
    B p_close[3] = {fx::BfpFromInt(2), fx::BfpFromInt(3), fx::BfpFromInt(1)};
    B max_idepth = fx::BfpFromInt(20);
    const B incx = fx::BfpFromFloat(-0.7f);
    const B incy = fx::BfpFromFloat(-0.7f);
    const B length = fx::BfpFromInt(10);
    FixedCloseAtMinDepthOf<B>(fx::BfpFromFloat(0.001f), p_inf, k_t, &max_idepth, p_close);
    FixedCropCloseOf<B>(p_far, incx, incy, fx::BfpFromInt(30), fx::BfpFromFloat(0.1f), p_close);
    FixedPadSegmentOf<B>(fx::BfpFromInt(3), length, incx, incy, p_far, p_close);
    p_close[0] = fx::BfpFromInt(2);
    p_close[1] = fx::BfpFromInt(1);
    const fx::Bfp edge = fx::BfpFromInt(7);
    (void)FixedCloseOutsideAfterCorrectionOf<B>(edge, fx::BfpFromInt(640), fx::BfpFromInt(480),
                                                p_far, incx, incy, p_close);
    FixedCorrectCloseOf<B>(0, fx::BfpFromInt(633), incx, incy, p_close);
    FixedCorrectCloseOf<B>(1, fx::BfpFromInt(473), incx, incy, p_close);
  }
  // The scan's start, step and end to Q11.20 on their IEEE fields
  // (MakeScanFixedBits into EplPoint::scan_fixed, epipolar_line_unit.cpp):
  // integer code, not over the counting type; 6 fields, one edge
  // conversion each.
  counts.bconv += 6;
  return counts;
}

OperatorCounts MeasureFixedNewDepthPoint() {
  const ParamBlock p = FixedMeasurementParams();
  DerivedParams d = ComputeDerivedParams(p);
  d.subpixel = true;
  d.allow_negative = true;
  ScanSetup s = {};
  LpuResult r = {};
  RepresentativeStereoPoint(&s, &r);
  s.epl_length = 10.0f;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    const StereoResult out = FixedNewDepthOf<CountingBfpArith>(d, p, s, r);
    ExpectPath(out.status == StereoStatus::kOk, "passes every match check");
    // The sides the point did not take: the step towards the step after
    // the best match, the triangulation along y.
    typedef CountedBfp B;
    const B inc[2] = {fx::BfpFromFloat(1.0f), fx::BfpFromFloat(0.1f)};
    const B kinv_p[3] = {fx::BfpFromFloat(0.1f), fx::BfpFromFloat(0.2f), fx::BfpFromFloat(0.3f)};
    B x = fx::BfpFromInt(100);
    B y = fx::BfpFromInt(50);
    B err = fx::BfpFromInt(1);
    FixedSubpixelPostOf<B>(inc, fx::BfpFromInt(1), fx::BfpFromInt(2), &x, &y, &err);
    B idnew, alpha;
    FixedTriangulateAlongOf<B>(1, d, inc, kinv_p, y, fx::BfpFromFloat(0.3f), &idnew, &alpha);
  }
  return counts;
}

OperatorCounts MeasureFixedDepthIntegrationPoint() {
  ParamBlock p = FixedMeasurementParams();
  p.min_epl_length_crop = 10.0f;
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // Every side of the unit's branches once: a created hypothesis; an
    // update fused (a counter above its cap, a segment shorter than half
    // min_epl_length_crop: every operator of the fused side and of the
    // skip count runs), then the sides it does not take: the failed
    // update, the inconsistent one's variance growth.
    StereoResult good;
    good.status = StereoStatus::kOk;
    good.idepth = 0.5f;
    good.var = 0.01f;
    good.epl_length = 1.0f;
    MapPoint created = EmptyMapPoint();
    FixedCreateDepthOf<CountingBfpArith>(p, good, &created);
    ExpectPath(created.outcome == static_cast<uint8_t>(PointOutcome::kCreated),
               "creates a hypothesis");
    MapPoint fused = MakeHypothesis(0.5f, 0.01f, 1000.0f);
    fused.idepth_smoothed = 0.5f;
    fused.idepth_var_smoothed = 0.01f;
    FixedIntegrateDepthOf<CountingBfpArith>(p, PointAction::kUpdate, good, 0.0f, &fused);
    ExpectPath(fused.outcome == static_cast<uint8_t>(PointOutcome::kUpdated) &&
                   fused.validity_counter < 1000.0f && fused.idepth_var < 0.01f,
               "fuses, capped, its variance smaller");
    StereoResult failed = good;
    failed.status = StereoStatus::kUnclearWinner;
    // Its prior variance: the register the fused run converted.
    MapPoint point = MakeHypothesis(0.5f, 0.01f, 5.0f);
    CountedBfp var = fx::BfpFromFloat(0.01f);
    FixedUpdateFailedOf<CountingBfpArith>(p, failed, var, &point);
    (void)FixedGrowVarianceOf<CountingBfpArith>(p, &var, &point);
  }
  return counts;
}

OperatorCounts MeasureFixedSubpixelIntensitySample() {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // FixedBilinearOf over the counting integer: the four 8-bit pixels (9
    // bits as signed operands) and the Q0.10 weights in [0, 1] (12 bits).
    const CountedInt p00(10, 9), p10(20, 9), p01(30, 9), p11(40, 9);
    const CountedInt wx(256, 12), wy(512, 12);
    (void)FixedBilinearOf(p00, p10, p01, p11, wx, wy);
  }
  // BilinearWeight (fixed_scan.h), dx and dy to Q0.10 on the float token's
  // fields: float code, not over the counting type; by hand per weight one
  // conversion and one rounding add.
  counts.fconv += 2;
  counts.iadd += 2;
  return counts;
}

OperatorCounts MeasureFixedGradientCheckPoint() {
  const ParamBlock p = DefaultParamBlock();
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // MaxSquaredGradient4Of over the counting integer: the patch's 8-bit
    // pixels (9 bits as signed operands), rising 10 per column.
    const CountedInt g = MaxSquaredGradient4Of<CountedInt>(
        [](int r, int c) { return CountedInt(50 + 10 * c + r, 9); });
    // The root of the normalized s << 2k in [2^60, 2^62) (63 bits with the
    // sign): RoundedHalfSqrtRootOf's 32 stages and the rounding.
    int k = 0;
    while ((g.v << (2 * (k + 1))) < (int64_t{1} << 62)) ++k;
    (void)RoundedHalfSqrtRootOf(CountedInt(g.v << (2 * k), 63));
    // A valid point: the float token against both gradient thresholds.
    MapPoint point = EmptyMapPoint();
    point.flags = kPointFlagValid;
    point.blacklisted = 0;
    (void)CheckPointFitnessOf(p, CountedFloat(5.0f), &point);
  }
  // HalfSqrtToFloat's integer code outside the counting type, by hand: the
  // normalizing shift by 2k (a leading-zero count and a shifter, an edge
  // conversion) and the float token assembled from the rounded root and
  // 127 + 29 - k (an edge conversion); the zero test selects 0 (an OR
  // reduction, no adder).
  counts.bconv += 2;
  return counts;
}

OperatorCounts MeasureFixedLoopProcessingUnitStep() {
  OperatorCounts counts;
  {
    const CountScope scope(&counts);
    // FixedLoopProcessor::Step's arithmetic over the counting integer: the
    // Q8.6 samples and pattern values in [0, 255] (15 bits as signed
    // operands), the previous step's Q9.6 residuals (16 bits).
    const CountedInt sample(100 << kSampleFracBits, 15);
    const CountedInt val[4] = {sample, sample, sample, sample};
    const CountedInt real[5] = {sample, sample, sample, sample, sample};
    CountedInt e[5];
    FixedResidualsOf(sample, val, real, e);
    const CountedInt ee = FixedDot5Of(e, e);
    const CountedInt previous[5] = {CountedInt(0, 16), CountedInt(0, 16), CountedInt(0, 16),
                                    CountedInt(0, 16), CountedInt(0, 16)};
    (void)FixedDot5Of(e, previous);
    const CountedInt none(fx::MaxSigned(32), 32);
    bool below_best = false;
    bool below_second = false;
    FixedRankOf(ee, none, none, &below_best, &below_second);
  }
  // Integer code outside the counting type, by hand: the step counter's
  // increment (1 iadd); per point the keyframe pattern into Q8.6 (5
  // conversions) and the result out to float (6 conversions), instantiated
  // since a point takes one iteration of the II=1 loop.
  counts.iadd += 1;
  counts.fconv += 5 + 6;
  return counts;
}

}  // namespace fdm
