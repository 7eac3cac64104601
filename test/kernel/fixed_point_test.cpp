// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The kernel's fixed-point library (hw/kernel/fixed_point.h) against exact
// integer / double references: rounding, saturation, the edge conversions,
// square root and the LUT + Newton reciprocal.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

#include "hw/kernel/fixed_point.h"

namespace fdm {
namespace {

TEST(FixedPoint, ShiftRightRoundsToNearestTiesAwayFromZero) {
  EXPECT_EQ(fx::ShiftRightRound(5, 1), 3);    // 2.5 -> 3
  EXPECT_EQ(fx::ShiftRightRound(-5, 1), -3);  // -2.5 -> -3
  EXPECT_EQ(fx::ShiftRightRound(4, 1), 2);
  EXPECT_EQ(fx::ShiftRightRound(7, 2), 2);    // 1.75 -> 2
  EXPECT_EQ(fx::ShiftRightRound(5, 2), 1);    // 1.25 -> 1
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
  EXPECT_EQ(fx::FromFloat(3.140625f, 6, 16), 201);  // exact in Q.6
  EXPECT_EQ(fx::FromFloat(1.0f / 3.0f, 6, 16), 21);  // 21.33 -> 21
  EXPECT_EQ(fx::FromFloat(1000.0f, 6, 16), 32767);    // saturates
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
  EXPECT_NEAR(static_cast<double>(fx::ReciprocalFixed(3, 16)), 65536.0 / 3.0, 65536.0 / 3.0 / 8192.0);
  EXPECT_NEAR(static_cast<double>(fx::ReciprocalFixed(1, 20)), 1048576.0, 1048576.0 / 8192.0);
  EXPECT_EQ(fx::ReciprocalFixed(0, 20), fx::MaxSigned(62));
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
