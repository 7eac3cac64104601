// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Operator counts measured from the kernel's own source: a unit written as
// a template over its lane type (hw/kernel/loop_processing_unit.h's
// LpuLanes<L>) is instantiated over CountingLanes, whose float type counts
// every IEEE operation it performs. The count is the unit's operators per
// iteration of its loop, as HLS instantiates them (one operator per
// operation of the unrolled body).
#include <cstdint>
#include <cstring>

#include "fpga_depth_mapper/kernel_description.h"
#include "hw/kernel/loop_processing_unit.h"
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
    return static_cast<int32_t>(v.v);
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

}  // namespace fdm
