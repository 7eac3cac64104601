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
#include <cstring>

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

/// v * 2^s for 0 <= s < 63: the left shift of a signed value, which C++17
/// leaves undefined for a negative v, written as the multiplication it is
/// (the same bits; compilers emit the shift, HLS wires).
constexpr int64_t ShiftLeft(int64_t v, int s) { return v * (int64_t{1} << s); }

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

/// FromFloat computed on the IEEE fields with integer operations only (the
/// hardware form of the input edge: the 24-bit significand shifted by its
/// exponent plus `frac_bits`, rounded to nearest, ties away from zero, and
/// saturated to a signed `bits`-wide integer, bits <= 62; NaN gives 0).
/// Equal to FromFloat for every float (tested).
inline int64_t FromFloatBits(float v, int frac_bits, int bits) {
  uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  const bool neg = (u >> 31) != 0;
  const int32_t ef = static_cast<int32_t>((u >> 23) & 0xFFu);
  const int64_t frac = static_cast<int64_t>(u & 0x7FFFFFu);
  if (ef == 0xFF) return frac != 0 ? 0 : (neg ? MinSigned(bits) : MaxSigned(bits));
  const int64_t sig = ef == 0 ? frac : (frac | (int64_t{1} << 23));
  // |v| * 2^frac_bits = sig * 2^shift.
  const int shift = (ef == 0 ? 1 : ef) - 150 + frac_bits;
  int64_t mag;
  if (sig == 0 || shift < -40) {
    mag = 0;  // below half an LSB (sig < 2^24)
  } else if (shift < 0) {
    mag = ShiftRightRound(sig, -shift);
  } else if (shift <= 62 - 24) {
    mag = ShiftLeft(sig, shift);
  } else {
    mag = MaxSigned(63);  // saturates below
  }
  return neg ? (mag > -MinSigned(bits) ? MinSigned(bits) : -mag)
             : (mag > MaxSigned(bits) ? MaxSigned(bits) : mag);
}

/// v < 0 on the IEEE fields (sign set, neither zero nor NaN): the float
/// compare with zero as a fixed edge's sign test.
inline bool FloatBitsNegative(float v) {
  uint32_t u = 0;
  std::memcpy(&u, &v, sizeof u);
  const uint32_t mag = u & 0x7FFFFFFFu;
  return (u >> 31) != 0 && mag != 0 && mag <= 0x7F800000u;
}

/// a - b and whether a >= b: one subtractor, its borrow the compare (the
/// difference is unused when a < b). Over the integer type U (uint64_t:
/// the kernel's; src/core/operator_count.cpp gives its counting integer an
/// overload that counts the one adder).
template <typename U>
constexpr bool CompareSubtract(const U& a, const U& b, U* difference) {
  *difference = a - b;
  return !(a < b);
}

/// floor(sqrt(v)): the restoring bit-by-bit square root, one result bit per
/// iteration (32 iterations of a compare-subtract; pipelined, one stage per
/// bit). root's bits lie above bit's, and (root >> 1)'s too, so the
/// textbook root + bit and (root >> 1) + bit are ORs (wiring). Over the
/// integer type U (uint64_t: the kernel's; the counting integer of
/// src/core/operator_count.cpp).
template <typename U>
constexpr U SqrtFloorOf(const U& v) {
  U rem = v;
  U root = U(0);
  U bit = U(uint64_t{1} << 62);
  for (int i = 0; i < 32; ++i) {
    U rest = U(0);
    if (CompareSubtract(rem, root | bit, &rest)) {
      rem = rest;
      root = (root >> 1) | bit;
    } else {
      root = root >> 1;
    }
    bit = bit >> 2;
  }
  return root;
}
constexpr uint32_t SqrtFloor(uint64_t v) { return static_cast<uint32_t>(SqrtFloorOf<uint64_t>(v)); }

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
  const int e = 31 - lz;       // d in [2^e, 2^(e+1))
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
  if (shift <= 0) return ShiftLeft(static_cast<int64_t>(r.mantissa), -shift);
  return ShiftRightRound(static_cast<int64_t>(r.mantissa), shift);
}

/// ---------------------------------------------------------------------
/// Block floating point: the slow path's number format (hw/README.md,
/// "Fixed-point datapath"). The slow-path quantities span many octaves
/// (inverse-depth variance 2.8e-7 ... 1343, epipolar length 4e-5 ... 2.7e6
/// px, EKF gain 1e-5 ... 1, measured with record_ranges), where a plain
/// fixed point would need 33-37 bits. Each value is an 18-bit signed
/// mantissa with its own exponent, value = m * 2^e, normalized so that
/// 2^16 <= |m| < 2^17 (or m = 0): 17 significant bits (relative step
/// 2^-17 = 7.6e-6) in the width of one DSP48E1 multiplier port (18 x 18
/// bits, one DSP per product). The operators are integer: a multiply is
/// one 18 x 18 product and a normalizing shift; an add aligns the smaller
/// operand by the exponent difference (a barrel shifter with 20 guard
/// bits), adds, and renormalizes (leading-zero count, shift, round to
/// nearest, ties away from zero); the reciprocal is the 64-entry table of
/// ReciprocalOf plus two Newton steps on 18-bit operands; the square root is fx::SqrtRound on the
/// mantissa with an even exponent. No IEEE rounding mode or subnormal enters: the same bits on
/// every platform. LSD-SLAM's float sentinels survive as flags: NaN (a flag; every compare with it
/// is false, every operation on it gives NaN, as IEEE) and +-inf (the largest exponent,
/// kBfpInfExponent; it compares above every finite value). Values below 2^-149 flush to zero.

/// Mantissa width in bits, sign included.
constexpr int kBfpMantissaBits = 18;
/// |m| lies in [kBfpNormMin, 2 * kBfpNormMin) for a nonzero value.
constexpr int32_t kBfpNormMin = int32_t{1} << (kBfpMantissaBits - 2);
/// The exponent of +-inf (and of every value at or above 2^128).
constexpr int32_t kBfpInfExponent = 128 - (kBfpMantissaBits - 2);
/// The smallest exponent of a nonzero value (2^-149, float's smallest).
constexpr int32_t kBfpMinExponent = -149 - (kBfpMantissaBits - 2);
/// Guard bits of the aligning adder: the smaller operand is rounded to 3
/// bits below the larger one's last mantissa bit before the add (exact for
/// exponent differences up to 3, where cancellation can remove more than
/// one leading bit).
constexpr int kBfpGuardBits = 3;

struct Bfp {
  int32_t m;  ///< signed mantissa, 18 bits
  int32_t e;  ///< exponent (9 bits in hardware)
  bool nan;   ///< not a number
};

/// A zero, a NaN, +-inf.
constexpr Bfp BfpZero() { return Bfp{0, 0, false}; }
constexpr Bfp BfpNan() { return Bfp{0, 0, true}; }
constexpr Bfp BfpInf(bool negative) {
  return Bfp{negative ? -(2 * kBfpNormMin - 1) : 2 * kBfpNormMin - 1, kBfpInfExponent, false};
}
constexpr bool BfpIsInf(const Bfp& a) { return !a.nan && a.e == kBfpInfExponent && a.m != 0; }

/// Bit length of v (0 for 0): a priority encoder, the form synthesis sees.
constexpr int BitLength64Serial(uint64_t v) {
  int n = 0;
  for (int b = 63; b >= 0; --b) {
    if ((v >> b) & 1u) {
      n = b + 1;
      break;
    }
  }
  return n;
}

/// Bit length of v (0 for 0). In the g++ / clang emulation a count of
/// leading zeros (one instruction on x86-64, ARMv7 and AArch64) gives the
/// same number as the serial priority encoder (tested for every length);
/// every Bfp result is normalized through it.
constexpr int BitLength64(uint64_t v) {
#if defined(__GNUC__) && !defined(__SYNTHESIS__)
  return v == 0 ? 0 : 64 - __builtin_clzll(static_cast<unsigned long long>(v));
#else
  return BitLength64Serial(v);
#endif
}

/// v * 2^e normalized to the mantissa width, rounded to nearest (ties away
/// from zero); saturates to +-inf at kBfpInfExponent and flushes to zero
/// below kBfpMinExponent. |v| < 2^62.
constexpr Bfp BfpNormalize(int64_t v, int32_t e) {
  if (v == 0) return BfpZero();
  const bool neg = v < 0;
  int64_t a = neg ? -v : v;
  const int target = kBfpMantissaBits - 1;  // bit length of a normalized |m|
  const int len = BitLength64(static_cast<uint64_t>(a));
  if (len > target) {
    const int s = len - target;
    a = ShiftRightRound(a, s);
    e += s;
    if (a == 2 * int64_t{kBfpNormMin}) {  // rounding carried into a new bit
      a >>= 1;
      e += 1;
    }
  } else if (len < target) {
    a = ShiftLeft(a, target - len);
    e -= (target - len);
  }
  if (e >= kBfpInfExponent) return BfpInf(neg);
  if (e < kBfpMinExponent) return BfpZero();
  return Bfp{static_cast<int32_t>(neg ? -a : a), e, false};
}

/// A float as a Bfp: its 24-bit significand rounded to 17 bits (the
/// conversion at the slow path's input edge; integer operations on the
/// IEEE fields).
inline Bfp BfpFromFloat(float f) {
  uint32_t bits = 0;
  std::memcpy(&bits, &f, sizeof bits);
  const bool neg = (bits >> 31) != 0;
  const int32_t ef = static_cast<int32_t>((bits >> 23) & 0xFFu);
  const int64_t frac = static_cast<int64_t>(bits & 0x7FFFFFu);
  if (ef == 0xFF) return frac != 0 ? BfpNan() : BfpInf(neg);
  const int64_t sig = ef == 0 ? frac : (frac | (int64_t{1} << 23));
  const int32_t e = (ef == 0 ? 1 : ef) - 150;
  return BfpNormalize(neg ? -sig : sig, e);
}

/// A Bfp as a float (exact: 17 significant bits; the output edge). Values
/// below float's smallest normal, 2^-126, flush to zero.
inline float BfpToFloat(const Bfp& a) {
  if (a.nan) {
    const uint32_t q = 0x7FC00000u;
    float f;
    std::memcpy(&f, &q, sizeof f);
    return f;
  }
  if (a.m == 0) return 0.0f;
  const bool neg = a.m < 0;
  const uint32_t mag = static_cast<uint32_t>(neg ? -a.m : a.m);
  const int32_t biased = a.e + (kBfpMantissaBits - 2) + 127;
  uint32_t bits;
  if (a.e >= kBfpInfExponent) {
    bits = 0xFFu << 23;
  } else if (biased <= 0) {
    bits = 0;
  } else {
    bits = (static_cast<uint32_t>(biased) << 23) |
           ((mag - static_cast<uint32_t>(kBfpNormMin)) << (23 - (kBfpMantissaBits - 2)));
  }
  if (neg) bits |= 0x80000000u;
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

/// A small integer (|v| < 2^62) as a Bfp.
constexpr Bfp BfpFromInt(int64_t v) { return BfpNormalize(v, 0); }

constexpr Bfp operator-(const Bfp& a) { return Bfp{-a.m, a.e, a.nan}; }

/// Product: one 18 x 18 multiply and a normalization.
constexpr Bfp operator*(const Bfp& a, const Bfp& b) {
  if (a.nan || b.nan) return BfpNan();
  if (BfpIsInf(a) || BfpIsInf(b)) {
    if (a.m == 0 || b.m == 0) return BfpNan();  // 0 * inf
    return BfpInf((a.m < 0) != (b.m < 0));
  }
  return BfpNormalize(int64_t{a.m} * b.m, a.e + b.e);
}

/// Sum: the smaller exponent's mantissa shifted right by the exponent
/// difference (kBfpGuardBits guard bits, rounded), an add and a
/// normalization.
constexpr Bfp operator+(const Bfp& a, const Bfp& b) {
  if (a.nan || b.nan) return BfpNan();
  if (BfpIsInf(a) || BfpIsInf(b)) {
    if (BfpIsInf(a) && BfpIsInf(b) && (a.m < 0) != (b.m < 0)) return BfpNan();  // inf - inf
    return BfpIsInf(a) ? a : b;
  }
  if (a.m == 0) return b;
  if (b.m == 0) return a;
  const Bfp& big = a.e >= b.e ? a : b;
  const Bfp& small = a.e >= b.e ? b : a;
  const int d = big.e - small.e;
  const int64_t hi = ShiftLeft(big.m, kBfpGuardBits);
  const int64_t lo_full = ShiftLeft(small.m, kBfpGuardBits);
  const int64_t lo =
      d == 0 ? lo_full : (d > kBfpMantissaBits + kBfpGuardBits ? 0 : ShiftRightRound(lo_full, d));
  return BfpNormalize(hi + lo, big.e - kBfpGuardBits);
}

constexpr Bfp operator-(const Bfp& a, const Bfp& b) { return a + (-b); }

/// a < b (false when either is NaN, as IEEE): the sign of the difference.
constexpr bool operator<(const Bfp& a, const Bfp& b) {
  if (a.nan || b.nan) return false;
  if (BfpIsInf(a) || BfpIsInf(b)) {
    if (BfpIsInf(a) && BfpIsInf(b)) return a.m < b.m;
    return BfpIsInf(a) ? a.m < 0 : b.m > 0;
  }
  return (a - b).m < 0;
}
constexpr bool operator>(const Bfp& a, const Bfp& b) { return b < a; }

/// Fractional bits of the slow path's reciprocal iterate (Q1.17, 18 bits).
constexpr int kBfpReciprocalFracBits = kBfpMantissaBits - 1;
/// Newton steps of the slow path's reciprocal: the 64-entry table gives
/// about 7 bits, each step doubles them (7 -> 14 -> 17, the iterate's
/// width).
constexpr int kBfpReciprocalNewtonSteps = 2;

/// 1/a: the mantissa m in [1, 2) (Q1.16) indexes the 64 x 13-bit table of
/// ReciprocalOf (its top 6 fraction bits), then kBfpReciprocalNewtonSteps
/// Newton steps y <- y * (2 - m * y) on 18-bit operands (two 18 x 18
/// products per step, one DSP48E1 each); 1/0 = +inf, 1/inf = 0, as IEEE.
constexpr Bfp BfpReciprocal(const Bfp& a) {
  if (a.nan) return BfpNan();
  if (a.m == 0) return BfpInf(false);
  if (BfpIsInf(a)) return BfpZero();
  const bool neg = a.m < 0;
  const int64_t mag = neg ? -int64_t{a.m} : int64_t{a.m};  // Q1.16 in [1, 2)
  const int norm = kBfpMantissaBits - 2;                   // 16
  const int index = static_cast<int>((mag >> (norm - kReciprocalLutBits)) &
                                     ((int64_t{1} << kReciprocalLutBits) - 1));
  int64_t y = int64_t{ReciprocalLutEntry(index)}
              << (kBfpReciprocalFracBits - kReciprocalLutFracBits);  // Q1.17
  for (int i = 0; i < kBfpReciprocalNewtonSteps; ++i) {
    const int64_t my = (mag * y) >> norm;  // Q1.17, about 1
    const int64_t corr = (int64_t{2} << kBfpReciprocalFracBits) - my;
    y = ShiftRightRound(y * corr, kBfpReciprocalFracBits);
  }
  // 1/a = y * 2^-17 * 2^-(e + 16).
  return BfpNormalize(neg ? -y : y, -kBfpReciprocalFracBits - norm - a.e);
}

/// a / b as a * (1/b): the divider of the slow path.
constexpr Bfp operator/(const Bfp& a, const Bfp& b) { return a * BfpReciprocal(b); }

/// sqrt(a): fx::SqrtRound of the mantissa shifted left by 20 (plus one for
/// an odd exponent), half the exponent; sqrt of a negative value is NaN.
/// The root has 18-19 bits, so the restoring square root needs 19 of
/// SqrtFloor's iterations in hardware (the leading ones find nothing).
constexpr Bfp BfpSqrt(const Bfp& a) {
  if (a.nan || a.m < 0) return BfpNan();
  if (a.m == 0) return BfpZero();
  if (BfpIsInf(a)) return a;
  const int odd = (a.e % 2 + 2) % 2;
  const int pre = 20;  // the root gets 18-19 bits, one more than the mantissa
  const uint64_t v = static_cast<uint64_t>(a.m) << (pre + odd);
  const int32_t e = (a.e - odd - pre) / 2;
  return BfpNormalize(static_cast<int64_t>(SqrtRound(v)), e);
}

/// v truncated toward zero to an integer (LSD-SLAM's int assignment of the
/// validity counter); |v| < 2^31 (saturates at 2^31 - 1). A shift of the
/// mantissa by the exponent: an edge conversion.
constexpr int32_t BfpTruncateToInt(const Bfp& v) {
  if (v.nan || v.m == 0) return 0;
  const int64_t mag = v.m < 0 ? -int64_t{v.m} : int64_t{v.m};
  int64_t t = 0;
  if (v.e >= 0) {
    t = v.e > 14 ? (int64_t{1} << 31) - 1 : mag << v.e;
  } else {
    t = -v.e >= 62 ? 0 : mag >> (-v.e);
  }
  if (t > (int64_t{1} << 31) - 1) t = (int64_t{1} << 31) - 1;
  return static_cast<int32_t>(v.m < 0 ? -t : t);
}

/// v in the fixed-point format with frac_bits fractional bits, rounded to
/// nearest (a shift of the mantissa by the exponent); |v| < 2^40.
constexpr int64_t BfpToFixed(const Bfp& v, int frac_bits) {
  if (v.nan || v.m == 0) return 0;
  const int s = v.e + frac_bits;
  if (s >= 0) return ShiftLeft(v.m, s > 40 ? 40 : s);
  return -s >= 62 ? 0 : ShiftRightRound(v.m, -s);
}

/// The Bfp operations that are not C++ operators, for slow-path arithmetic
/// written over its number type (a template over A, computing in A::B): the
/// kernel's A. src/core/operator_count.cpp instantiates the same code over a
/// type that counts every operation and forwards here (the same bits).
struct BfpArith {
  typedef Bfp B;
  /// The integer type of the slow path's integer code (the pattern
  /// samples' positions and interpolation), and an integer entering it with
  /// its hardware width in bits, sign included (src/core/operator_count.cpp's
  /// counting arithmetic carries the width; here it is documentation).
  typedef int32_t I;
  static I Int(int64_t v, int /*bits*/) { return static_cast<I>(v); }
  /// The input edge (a float token field).
  static B FromFloat(float f) { return BfpFromFloat(f); }
  /// The output edge.
  static float ToFloat(const B& a) { return BfpToFloat(a); }
  static B Reciprocal(const B& a) { return BfpReciprocal(a); }
  static B Sqrt(const B& a) { return BfpSqrt(a); }
  /// An integer of the point (a pixel, a coordinate) as a Bfp: a
  /// normalization, the input edge's.
  static B FromInt(int64_t v) { return BfpFromInt(v); }
  /// The output edges to integers: truncated (BfpTruncateToInt) and to a
  /// fixed-point format (BfpToFixed).
  static int32_t TruncateToInt(const B& a) { return BfpTruncateToInt(a); }
  static int64_t ToFixed(const B& a, int frac_bits) { return BfpToFixed(a, frac_bits); }
  /// A fixed-point integer result to its float token field (fx::ToFloat).
  static float FixedToFloat(int64_t q, int frac_bits) { return fx::ToFloat(q, frac_bits); }
  /// The NaN flag and the infinity test: flags, no operator.
  static bool IsNan(const B& a) { return a.nan; }
  static bool IsInf(const B& a) { return BfpIsInf(a); }
};

}  // namespace fx
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_HW_KERNEL_FIXED_POINT_H_
