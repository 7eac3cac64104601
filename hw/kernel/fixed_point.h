// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The kernel's own small fixed-point library for the `fixed` datapath
// (hw/README.md, "Fixed-point datapath"). A fixed-point value is a plain
// integer q holding q * 2^-F for a format with F fractional bits; the
// format is stated at every use (the Q-format constants of the unit that
// owns the quantity), never hidden in a class. Everything here is integer
// arithmetic of explicit width with explicit shifts, rounding and
// saturation, so Vitis HLS maps it to LUTs, carry chains and DSP48 slices
// as written and the g++ build gives the same bits on every platform (no
// floating-point rounding mode, no subnormals). The only floating-point
// operations are the conversions at the datapath's edges (FromFloat,
// ToFloat), which are exact scalings by powers of two plus one IEEE
// conversion.
//
// Standard headers only: part of the synthesizable kernel.
#ifndef FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_POINT_H_
#define FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_POINT_H_

#include <cstdint>

namespace fdm {
namespace fx {

/// 2^e as a float for 0 <= e < 64, exactly (repeated doubling).
constexpr float PowerOfTwo(int e) {
  float v = 1.0f;
  for (int i = 0; i < e; ++i) v *= 2.0f;
  return v;
}

/// The largest value of a signed `bits`-wide integer (2 <= bits <= 63).
constexpr int64_t MaxSigned(int bits) { return (int64_t{1} << (bits - 1)) - 1; }
/// The smallest value of a signed `bits`-wide integer.
constexpr int64_t MinSigned(int bits) { return -(int64_t{1} << (bits - 1)); }

/// v saturated to a signed `bits`-wide integer.
constexpr int64_t SaturateSigned(int64_t v, int bits) {
  return v > MaxSigned(bits) ? MaxSigned(bits) : (v < MinSigned(bits) ? MinSigned(bits) : v);
}
/// v saturated to an unsigned `bits`-wide integer (negative values give 0).
constexpr int64_t SaturateUnsigned(int64_t v, int bits) {
  return v < 0 ? 0 : (v > (int64_t{1} << bits) - 1 ? (int64_t{1} << bits) - 1 : v);
}

/// v * 2^-s rounded to nearest, ties away from zero (s >= 1): the rounding
/// of every narrowing shift in the datapath. In hardware an adder of the
/// half LSB (minus one for negative values) before the arithmetic shift.
constexpr int64_t ShiftRightRound(int64_t v, int s) {
  const int64_t half = int64_t{1} << (s - 1);
  // Arithmetic shift of a negative value rounds toward -inf; the bias makes
  // the result symmetric (round(-x) = -round(x)).
  return v >= 0 ? (v + half) >> s : -((-v + half) >> s);
}

/// A float in the format with `frac_bits` fractional bits, rounded to
/// nearest (ties away from zero) and saturated to a signed `bits`-wide
/// integer (bits <= 62); NaN gives 0. The datapath's input edge: v * 2^F is
/// exact, its truncation and the remainder are exact (the remainder is
/// below one, so below 2^24 both are float-exact; above it is an integer).
inline int64_t FromFloat(float v, int frac_bits, int bits) {
  if (!(v == v)) return 0;
  const float scaled = v * PowerOfTwo(frac_bits);
  const float limit = PowerOfTwo(bits - 1);
  if (!(scaled < limit)) return MaxSigned(bits);
  if (!(scaled > -limit)) return MinSigned(bits);
  const int64_t t = static_cast<int64_t>(scaled);
  const float rest = scaled - static_cast<float>(t);
  const int64_t r = rest >= 0.5f ? t + 1 : (rest <= -0.5f ? t - 1 : t);
  return SaturateSigned(r, bits);
}

/// q * 2^-frac_bits as a float: one IEEE conversion (round to nearest even
/// for |q| >= 2^24), then an exact power-of-two scaling. The datapath's
/// output edge.
inline float ToFloat(int64_t q, int frac_bits) {
  return static_cast<float>(q) * (1.0f / PowerOfTwo(frac_bits));
}

/// floor(sqrt(v)): the restoring bit-by-bit square root, one result bit per
/// iteration (32 iterations of a compare and a subtract; pipelined, one
/// stage per bit).
constexpr uint32_t SqrtFloor(uint64_t v) {
  uint64_t rem = v;
  uint64_t root = 0;
  uint64_t bit = uint64_t{1} << 62;
  for (int i = 0; i < 32; ++i) {
    if (rem >= root + bit) {
      rem -= root + bit;
      root = (root >> 1) + bit;
    } else {
      root >>= 1;
    }
    bit >>= 2;
  }
  return static_cast<uint32_t>(root);
}

/// sqrt(v) rounded to nearest: floor, plus one where v lies above
/// (root + 1/2)^2, i.e. v - root^2 > root (integers, so exact).
constexpr uint32_t SqrtRound(uint64_t v) {
  const uint64_t r = SqrtFloor(v);
  return static_cast<uint32_t>(v - r * r > r ? r + 1 : r);
}

/// Reciprocal by look-up table and one Newton step: the divider of the
/// fixed datapath. Bits of the normalized operand that index the table,
/// and the table's precision.
constexpr int kReciprocalLutBits = 6;
constexpr int kReciprocalLutFracBits = 12;
/// A reciprocal as a mantissa and a block exponent: 1/d = mantissa *
/// 2^-(30 + exponent), mantissa in (2^29, 2^30] (Q1.30 of 1/m, m in [1, 2)).
struct Reciprocal {
  uint32_t mantissa;
  int exponent;
};
/// The mantissa's fractional bits (Q1.30).
constexpr int kReciprocalFracBits = 30;

/// Entry i: 1/m at the centre of the interval m in [1 + i/64, 1 + (i+1)/64),
/// 128 / (128 + 2i + 1), rounded to Q1.12 (a 64 x 13-bit ROM).
constexpr uint32_t ReciprocalLutEntry(int i) {
  const uint64_t num = uint64_t{128} << (kReciprocalLutFracBits + 1);
  const uint64_t den = static_cast<uint64_t>(128 + 2 * i + 1);
  return static_cast<uint32_t>((num / den + 1) >> 1);
}

/// Number of leading zeros of a 32-bit value (32 for 0; a priority encoder).
constexpr int LeadingZeros32(uint32_t v) {
  int n = 0;
  for (int b = 31; b >= 0; --b) {
    if ((v >> b) & 1u) break;
    ++n;
  }
  return n;
}

/// 1/d for an integer d > 0: d = m * 2^e with m in [1, 2) (leading-zero
/// count, shift), y0 = LUT(top 6 fraction bits of m), one Newton step
/// y1 = y0 * (2 - m * y0) in Q1.30. Relative error below 2^-13 (the
/// table's ~2^-7, squared by the step, plus the final rounding; tested over
/// every 16-bit d and at random 32-bit d). Callers test d = 0 first.
constexpr Reciprocal ReciprocalOf(uint32_t d) {
  const int lz = LeadingZeros32(d);
  const int e = 31 - lz;        // d in [2^e, 2^(e+1))
  const uint32_t m = d << lz;  // Q1.31: m in [1, 2)
  const int index =
      static_cast<int>((m >> (31 - kReciprocalLutBits)) & ((1u << kReciprocalLutBits) - 1u));
  const uint64_t y0 = uint64_t{ReciprocalLutEntry(index)}
                      << (kReciprocalFracBits - kReciprocalLutFracBits);
  // m * y0: Q1.31 x Q1.30 -> Q2.30 after the shift; 2 - m*y0 in Q2.30.
  const uint64_t my0 = (uint64_t{m} * y0) >> 31;
  const uint64_t corr = (uint64_t{2} << kReciprocalFracBits) - my0;
  const uint64_t y1 =
      (y0 * corr + (uint64_t{1} << (kReciprocalFracBits - 1))) >> kReciprocalFracBits;
  return Reciprocal{static_cast<uint32_t>(y1), e};
}

/// 1/d in the format with `frac_bits` fractional bits (frac_bits <= 32),
/// rounded to nearest; d = 0 saturates to the largest 62-bit value.
constexpr int64_t ReciprocalFixed(uint32_t d, int frac_bits) {
  if (d == 0) return MaxSigned(62);
  const Reciprocal r = ReciprocalOf(d);
  const int shift = kReciprocalFracBits + r.exponent - frac_bits;
  if (shift <= 0) return static_cast<int64_t>(r.mantissa) << (-shift);
  return ShiftRightRound(static_cast<int64_t>(r.mantissa), shift);
}

}  // namespace fx
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_POINT_H_
