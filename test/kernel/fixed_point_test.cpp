// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The kernel's fixed-point library (hw/kernel/fixed_point.h) against exact
// integer / double references: rounding, saturation, the edge conversions,
// square root and the LUT + Newton reciprocal.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "hw/kernel/fixed_point.h"

namespace fdm {
namespace {

// The emulation's count-leading-zeros bit length equals the serial priority
// encoder that synthesis builds: 0, every power of two, its neighbours, and
// random words of every length.
TEST(FixedPoint, BitLengthEqualsTheSerialPriorityEncoder) {
  EXPECT_EQ(fx::BitLength64(0), 0);
  EXPECT_EQ(fx::BitLength64Serial(0), 0);
  static_assert(fx::BitLength64(1) == 1 && fx::BitLength64(~uint64_t{0}) == 64, "constexpr");
  for (int b = 0; b < 64; ++b) {
    const uint64_t p = uint64_t{1} << b;
    for (const uint64_t v : {p, p - 1, p + 1, p | (p >> 1)}) {
      EXPECT_EQ(fx::BitLength64(v), fx::BitLength64Serial(v)) << v;
    }
    EXPECT_EQ(fx::BitLength64(p), b + 1);
  }
  std::mt19937_64 rng(7);
  for (int i = 0; i < 100000; ++i) {
    const uint64_t v = rng() >> (i % 64);
    ASSERT_EQ(fx::BitLength64(v), fx::BitLength64Serial(v)) << v;
  }
}

TEST(FixedPoint, ShiftRightRoundsToNearestTiesAwayFromZero) {
  EXPECT_EQ(fx::ShiftRightRound(5, 1), 3);    // 2.5 -> 3
  EXPECT_EQ(fx::ShiftRightRound(-5, 1), -3);  // -2.5 -> -3
  EXPECT_EQ(fx::ShiftRightRound(4, 1), 2);
  EXPECT_EQ(fx::ShiftRightRound(7, 2), 2);  // 1.75 -> 2
  EXPECT_EQ(fx::ShiftRightRound(5, 2), 1);  // 1.25 -> 1
  EXPECT_EQ(fx::ShiftRightRound(-5, 2), -1);
  EXPECT_EQ(fx::ShiftRightRound(-7, 2), -2);
  // Against the double reference over a range of values and shifts.
  for (int s = 1; s <= 20; ++s) {
    for (int64_t v = -5000; v <= 5000; v += 7) {
      const double x = static_cast<double>(v) / std::ldexp(1.0, s);
      const double expected = x >= 0 ? std::floor(x + 0.5) : -std::floor(-x + 0.5);
      ASSERT_EQ(fx::ShiftRightRound(v, s), static_cast<int64_t>(expected)) << v << " >> " << s;
    }
  }
}

TEST(FixedPoint, SaturatesToTheWordLength) {
  EXPECT_EQ(fx::MaxSigned(16), 32767);
  EXPECT_EQ(fx::MinSigned(16), -32768);
  EXPECT_EQ(fx::SaturateSigned(40000, 16), 32767);
  EXPECT_EQ(fx::SaturateSigned(-40000, 16), -32768);
  EXPECT_EQ(fx::SaturateSigned(-123, 16), -123);
  EXPECT_EQ(fx::SaturateUnsigned(-1, 8), 0);
  EXPECT_EQ(fx::SaturateUnsigned(256, 8), 255);
  EXPECT_EQ(fx::SaturateUnsigned(17, 8), 17);
}

TEST(FixedPoint, FromFloatRoundsAndSaturates) {
  EXPECT_EQ(fx::FromFloat(1.5f, 0, 16), 2);
  EXPECT_EQ(fx::FromFloat(-1.5f, 0, 16), -2);
  EXPECT_EQ(fx::FromFloat(0.49999997f, 0, 16), 0);
  EXPECT_EQ(fx::FromFloat(3.140625f, 6, 16), 201);   // exact in Q.6
  EXPECT_EQ(fx::FromFloat(1.0f / 3.0f, 6, 16), 21);  // 21.33 -> 21
  EXPECT_EQ(fx::FromFloat(1000.0f, 6, 16), 32767);   // saturates
  EXPECT_EQ(fx::FromFloat(-1000.0f, 6, 16), -32768);
  EXPECT_EQ(fx::FromFloat(std::numeric_limits<float>::quiet_NaN(), 6, 16), 0);
  EXPECT_EQ(fx::FromFloat(std::numeric_limits<float>::infinity(), 6, 16), 32767);
  // Against the double reference on random floats.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-300.0f, 300.0f);
  for (int i = 0; i < 100000; ++i) {
    const float v = u(rng);
    const double x = static_cast<double>(v) * 64.0;
    const double expected = x >= 0 ? std::floor(x + 0.5) : -std::floor(-x + 0.5);
    ASSERT_EQ(fx::FromFloat(v, 6, 24), static_cast<int64_t>(expected)) << v;
  }
}

TEST(FixedPoint, FromFloatBitsEqualsFromFloatOnEveryKindOfFloat) {
  // The integer conversion on the IEEE fields gives FromFloat's result:
  // specials, zeros, subnormals, ties, saturation, and random bit patterns
  // over the whole float range, for several formats.
  const float inf = std::numeric_limits<float>::infinity();
  const float specials[] = {0.0f,  -0.0f,   0.5f,         -0.5f,  1.5f,         -2.5f,
                            1e-45f, -1e-45f, 1e-39f,       1e30f,  -1e30f,       inf,
                            -inf,   std::numeric_limits<float>::quiet_NaN(), 2047.9999f,
                            -1.0f,  0.9999999f, 1048575.5f, 8388607.5f, 16777215.0f};
  const int formats[][2] = {{0, 16}, {6, 16}, {10, 12}, {20, 32}, {12, 62}, {30, 40}};
  for (const auto& f : formats) {
    for (float v : specials) {
      ASSERT_EQ(fx::FromFloatBits(v, f[0], f[1]), fx::FromFloat(v, f[0], f[1]))
          << v << " Q." << f[0] << " in " << f[1] << " bits";
    }
  }
  std::mt19937 rng(11);
  for (int i = 0; i < 400000; ++i) {
    const uint32_t u = static_cast<uint32_t>(rng());
    float v;
    std::memcpy(&v, &u, sizeof v);
    const auto& f = formats[i % 6];
    ASSERT_EQ(fx::FromFloatBits(v, f[0], f[1]), fx::FromFloat(v, f[0], f[1]))
        << v << " Q." << f[0] << " in " << f[1] << " bits";
  }
  // Scan positions: Q11.20 of floats in [-2048, 2048).
  std::uniform_real_distribution<float> pos(-2048.0f, 2047.0f);
  for (int i = 0; i < 200000; ++i) {
    const float v = pos(rng);
    ASSERT_EQ(fx::FromFloatBits(v, 20, 32), fx::FromFloat(v, 20, 32)) << v;
  }
}

TEST(FixedPoint, FloatBitsNegativeIsTheCompareWithZero) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float values[] = {0.0f, -0.0f, 1e-45f, -1e-45f, -1.0f, 3.0f, -std::numeric_limits<float>::infinity(),
                          std::numeric_limits<float>::infinity(), nan, -nan};
  for (float v : values) EXPECT_EQ(fx::FloatBitsNegative(v), v < 0.0f) << v;
}

TEST(FixedPoint, ToFloatScalesExactly) {
  EXPECT_EQ(fx::ToFloat(201, 6), 3.140625f);
  EXPECT_EQ(fx::ToFloat(-64, 6), -1.0f);
  EXPECT_EQ(fx::ToFloat(0, 12), 0.0f);
  // Round trip for every value a Q8.6 sample can take.
  for (int64_t q = -16320; q <= 16320; ++q) ASSERT_EQ(fx::FromFloat(fx::ToFloat(q, 6), 6, 16), q);
}

TEST(FixedPoint, SqrtFloorAndRoundAreExact) {
  EXPECT_EQ(fx::SqrtFloor(0), 0u);
  EXPECT_EQ(fx::SqrtFloor(1), 1u);
  EXPECT_EQ(fx::SqrtFloor(15), 3u);
  EXPECT_EQ(fx::SqrtFloor(16), 4u);
  EXPECT_EQ(fx::SqrtFloor(std::numeric_limits<uint64_t>::max()), 0xFFFFFFFFu);
  EXPECT_EQ(fx::SqrtRound(12), 3u);  // 3.46
  EXPECT_EQ(fx::SqrtRound(13), 4u);  // 3.61
  for (uint64_t v = 0; v < 200000; ++v) {
    const uint64_t r = fx::SqrtFloor(v);
    ASSERT_TRUE(r * r <= v && (r + 1) * (r + 1) > v) << v;
    const uint64_t n = fx::SqrtRound(v);
    // n is the integer nearest sqrt(v): |n^2 - v| minimal, i.e. (n-1/2)^2 < v <= (n+1/2)^2.
    ASSERT_TRUE(4 * v < (2 * n + 1) * (2 * n + 1) && (n == 0 || 4 * v > (2 * n - 1) * (2 * n - 1)))
        << v;
  }
  std::mt19937_64 rng(3);
  for (int i = 0; i < 100000; ++i) {
    const uint64_t v = rng() >> (rng() % 64);
    const uint64_t r = fx::SqrtFloor(v);
    ASSERT_LE(r * r, v);
    ASSERT_TRUE(r == 0xFFFFFFFFu || (r + 1) * (r + 1) > v) << v;
  }
}

double RelativeReciprocalError(uint32_t d) {
  const fx::Reciprocal r = fx::ReciprocalOf(d);
  const double value = static_cast<double>(r.mantissa) / std::ldexp(1.0, 30 + r.exponent);
  return std::abs(value * static_cast<double>(d) - 1.0);
}

TEST(FixedPoint, ReciprocalByTableAndNewtonStep) {
  EXPECT_EQ(fx::ReciprocalOf(1).exponent, 0);
  EXPECT_EQ(fx::ReciprocalOf(1024).exponent, 10);
  double worst = 0.0;
  for (uint32_t d = 1; d < 65536; ++d) {
    const fx::Reciprocal r = fx::ReciprocalOf(d);
    ASSERT_GT(r.mantissa, 1u << 29) << d;
    ASSERT_LE(r.mantissa, 1u << 30) << d;
    const double e = RelativeReciprocalError(d);
    worst = e > worst ? e : worst;
  }
  EXPECT_LT(worst, std::ldexp(1.0, -13));
  std::mt19937 rng(5);
  for (int i = 0; i < 100000; ++i) {
    const uint32_t d = rng() | 1u;
    ASSERT_LT(RelativeReciprocalError(d), std::ldexp(1.0, -13)) << d;
  }
  // In a format: 1/3 in Q.16 and 1/1 in Q.20, rounded.
  EXPECT_NEAR(static_cast<double>(fx::ReciprocalFixed(3, 16)), 65536.0 / 3.0,
              65536.0 / 3.0 / 8192.0);
  EXPECT_NEAR(static_cast<double>(fx::ReciprocalFixed(1, 20)), 1048576.0, 1048576.0 / 8192.0);
  EXPECT_EQ(fx::ReciprocalFixed(0, 20), fx::MaxSigned(62));
}

// Block floating point (fx::Bfp), the slow path's format.

double BfpValue(const fx::Bfp& a) { return std::ldexp(static_cast<double>(a.m), a.e); }

bool Normalized(const fx::Bfp& a) {
  const int32_t mag = a.m < 0 ? -a.m : a.m;
  return a.m == 0 || (mag >= fx::kBfpNormMin && mag < 2 * fx::kBfpNormMin);
}

TEST(Bfp, FloatEdgesRoundTo17BitsAndBack) {
  // Floats with at most 17 significant bits convert exactly both ways.
  for (float v : {1.0f, -1.0f, 0.5f, 3.0f, 255.0f, 131071.0f, 1e-10f * 0.0f, 0.25f, -6.0f}) {
    EXPECT_EQ(fx::BfpToFloat(fx::BfpFromFloat(v)), v) << v;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mant(1.0, 2.0);
  std::uniform_int_distribution<int> ex(-120, 120);
  for (int i = 0; i < 20000; ++i) {
    const float v = static_cast<float>(std::ldexp(mant(rng), ex(rng)) * (i % 2 ? -1 : 1));
    const fx::Bfp b = fx::BfpFromFloat(v);
    ASSERT_TRUE(Normalized(b));
    EXPECT_LE(std::fabs(BfpValue(b) - v), std::fabs(v) * std::ldexp(1.0, -17)) << v;
    // The output edge is exact.
    EXPECT_EQ(static_cast<double>(fx::BfpToFloat(b)), BfpValue(b));
  }
  EXPECT_TRUE(fx::BfpFromFloat(std::numeric_limits<float>::quiet_NaN()).nan);
  EXPECT_TRUE(std::isnan(fx::BfpToFloat(fx::BfpNan())));
  EXPECT_EQ(fx::BfpToFloat(fx::BfpFromFloat(std::numeric_limits<float>::infinity())),
            std::numeric_limits<float>::infinity());
  EXPECT_EQ(fx::BfpToFloat(fx::BfpFromFloat(-std::numeric_limits<float>::infinity())),
            -std::numeric_limits<float>::infinity());
  EXPECT_EQ(fx::BfpToFloat(fx::BfpFromFloat(0.0f)), 0.0f);
}

TEST(Bfp, NormalizeRoundsTiesAwayAndCarries) {
  // 2^17 - 1/2 rounds up into a new bit: mantissa 2^16, exponent + 1.
  const fx::Bfp b = fx::BfpNormalize((int64_t{1} << 18) - 1, -1);
  EXPECT_EQ(b.m, fx::kBfpNormMin);
  EXPECT_EQ(BfpValue(b), 131072.0);
  EXPECT_EQ(BfpValue(fx::BfpNormalize(-((int64_t{1} << 18) - 1), -1)), -131072.0);
  EXPECT_EQ(BfpValue(fx::BfpFromInt(3)), 3.0);
  EXPECT_EQ(fx::BfpFromInt(0).m, 0);
}

TEST(Bfp, ArithmeticAgainstDouble) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> mant(1.0, 2.0);
  std::uniform_int_distribution<int> ex(-40, 40);
  const double tol = std::ldexp(1.0, -16);
  for (int i = 0; i < 50000; ++i) {
    const fx::Bfp a =
        fx::BfpFromFloat(static_cast<float>(std::ldexp(mant(rng), ex(rng)) * (i % 3 ? 1 : -1)));
    const fx::Bfp b =
        fx::BfpFromFloat(static_cast<float>(std::ldexp(mant(rng), ex(rng)) * (i % 5 ? 1 : -1)));
    const double x = BfpValue(a);
    const double y = BfpValue(b);
    const fx::Bfp p = a * b;
    ASSERT_TRUE(Normalized(p));
    EXPECT_LE(std::fabs(BfpValue(p) - x * y), std::fabs(x * y) * std::ldexp(1.0, -17));
    const fx::Bfp s = a + b;
    ASSERT_TRUE(Normalized(s));
    // The sum is rounded to 17 bits, the aligned smaller operand to 3 bits
    // below the larger one's last bit (2^-20 of it).
    EXPECT_LE(std::fabs(BfpValue(s) - (x + y)),
              std::fabs(x + y) * std::ldexp(1.0, -17) +
                  std::max(std::fabs(x), std::fabs(y)) * std::ldexp(1.0, -20))
        << x << " + " << y;
    EXPECT_EQ(a < b, x < y) << x << " < " << y;
    EXPECT_EQ(a > b, x > y);
    const fx::Bfp q = a / b;
    // The reciprocal (< 2^-16) and the product's rounding (2^-17).
    EXPECT_LE(std::fabs(BfpValue(q) - x / y), std::fabs(x / y) * 2 * tol) << x << " / " << y;
    const fx::Bfp r = fx::BfpSqrt(fx::BfpFromFloat(static_cast<float>(std::fabs(x))));
    EXPECT_LE(std::fabs(BfpValue(r) - std::sqrt(std::fabs(x))), std::sqrt(std::fabs(x)) * tol);
  }
}

TEST(Bfp, ReciprocalOverEveryMantissa) {
  // LUT + two Newton steps on 18-bit operands: within 2^-16 of 1/m for
  // every normalized mantissa (and the sign and exponent carry over).
  double worst = 0.0;
  for (int32_t m = fx::kBfpNormMin; m < 2 * fx::kBfpNormMin; ++m) {
    for (int32_t sign : {1, -1}) {
      const fx::Bfp a{sign * m, -3, false};
      const double x = BfpValue(a);
      const double rel = std::fabs(BfpValue(fx::BfpReciprocal(a)) * x - 1.0);
      worst = std::max(worst, rel);
    }
  }
  EXPECT_LT(worst, std::ldexp(1.0, -16));
  EXPECT_GT(worst, 0.0);  // not exact: the test can fail
}

TEST(Bfp, SentinelsBehaveAsIeee) {
  const fx::Bfp nan = fx::BfpNan();
  const fx::Bfp one = fx::BfpFromInt(1);
  const fx::Bfp zero = fx::BfpZero();
  const fx::Bfp inf = fx::BfpInf(false);
  EXPECT_FALSE(nan < one);
  EXPECT_FALSE(one < nan);
  EXPECT_FALSE(nan > zero);
  EXPECT_TRUE((nan + one).nan);
  EXPECT_TRUE((nan * one).nan);
  EXPECT_TRUE((zero * inf).nan);
  EXPECT_TRUE((inf - inf).nan);
  EXPECT_TRUE(fx::BfpSqrt(-one).nan);
  EXPECT_TRUE(fx::BfpIsInf(fx::BfpReciprocal(zero)));
  EXPECT_EQ(fx::BfpReciprocal(inf).m, 0);
  EXPECT_TRUE(inf > fx::BfpFromFloat(3e38f));
  EXPECT_TRUE(-inf < fx::BfpFromFloat(-3e38f));
  EXPECT_TRUE(fx::BfpIsInf(inf + one));
  EXPECT_EQ(fx::BfpToFloat(inf * -one), -std::numeric_limits<float>::infinity());
  // Overflow saturates to inf, underflow flushes to zero.
  const fx::Bfp big = fx::BfpFromFloat(1e30f);
  EXPECT_TRUE(fx::BfpIsInf(big * big));
  const fx::Bfp tiny = fx::BfpFromFloat(1e-30f);
  EXPECT_EQ((tiny * tiny).m, 0);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
