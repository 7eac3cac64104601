// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The accelerator's per-point unit functions against hand computations of
// the formulas in notes/lsd_mapping_spec.md (LSD-SLAM's mapping).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <vector>

#include "golden/plane_scene.h"
#include "hw/kernel/axi_words.h"
#include "hw/kernel/depth_integration.h"
#include "hw/kernel/derived_params.h"
#include "hw/kernel/epipolar_line_unit.h"
#include "hw/kernel/frame_cache.h"
#include "hw/kernel/gradient_check.h"
#include "hw/kernel/loop_processing_unit.h"
#include "hw/kernel/new_depth.h"
#include "hw/kernel/scan_point_generator.h"
#include "hw/kernel/subpixel_intensity.h"

namespace fdm {
namespace {

// A 100x80 camera, fx = fy = 100, cx = 50, cy = 40, R = I, t = (tx, 0, 0).
ParamBlock TranslationParams(float tx) {
  ParamBlock p = DefaultParamBlock();
  p.width = 100;
  p.height = 80;
  p.fx = p.fy = 100.0f;
  p.cx = 50.0f;
  p.cy = 40.0f;
  p.t[0] = tx;
  return p;
}

// Patch whose intensity is gx*dx + gy*dy + base around the centre.
KeyframePatch RampPatch(float gx, float gy, float base) {
  KeyframePatch patch;
  for (int r = 0; r < kPatchSize; ++r) {
    for (int c = 0; c < kPatchSize; ++c) {
      const float v = base + gx * (c - kPatchRadius) + gy * (r - kPatchRadius);
      patch.px[r][c] = static_cast<uint8_t>(v);
    }
  }
  return patch;
}

TEST(SubpixelIntensity, BilinearByHand) {
  // dxdy = 0.125: 0.125*60 + 0.375*30 + 0.125*20 + 0.375*10 = 25
  EXPECT_FLOAT_EQ(Bilinear(10.0f, 20.0f, 30.0f, 60.0f, 0.25f, 0.5f), 25.0f);
  EXPECT_FLOAT_EQ(Bilinear(10.0f, 20.0f, 30.0f, 60.0f, 0.0f, 0.0f), 10.0f);
  EXPECT_FLOAT_EQ(Bilinear(10.0f, 20.0f, 30.0f, 60.0f, 1.0f, 0.0f), 20.0f);
  CachedPixels c{10, 20, 30, 60, 0.25f, 0.5f, false, false};
  EXPECT_FLOAT_EQ(InterpolateCachedPixels(c), 25.0f);
}

TEST(SubpixelIntensity, PatchAndCacheAgreeWithTheImage) {
  const scene::Camera cam{40, 30, 30.0f, 30.0f, 20.0f, 15.0f};
  const std::vector<uint8_t> img = scene::KeyframeImage(cam, 5);
  KeyframePatch patch;
  ExtractKeyframePatch(img.data(), 40, 30, 20, 15, &patch);
  for (float x = 17.0f; x < 23.0f; x += 0.37f) {
    for (float y = 12.5f; y < 18.0f; y += 0.41f) {
      const CachedPixels c = FetchCachedPixels(img.data(), 40, 30, x, y);
      const int ix = static_cast<int>(x);
      const int iy = static_cast<int>(y);
      EXPECT_EQ(c.p00, img[iy * 40 + ix]);
      EXPECT_EQ(c.p11, img[(iy + 1) * 40 + ix + 1]);
      EXPECT_EQ(InterpolatePatch(patch, 20, 15, x, y), InterpolateCachedPixels(c));
    }
  }
}

TEST(FrameCache, BankedFetchEqualsTheImageAtEverySizeParity) {
  // Odd and even widths/heights, a width that is not a multiple of the
  // 8-pixel word: the 2-D banked cache loaded from 64-bit words returns the
  // same four pixels as the plain image, everywhere, clamps included.
  for (const auto& wh : {std::pair<int, int>{40, 30}, {37, 23}, {16, 16}, {61, 17}}) {
    const int w = wh.first;
    const int h = wh.second;
    std::vector<uint8_t> img(static_cast<size_t>(w) * h);
    for (size_t i = 0; i < img.size(); ++i) img[i] = static_cast<uint8_t>((i * 131u + 7u) % 251u);
    ParamBlock p = DefaultParamBlock();
    p.width = static_cast<uint32_t>(w);
    p.height = static_cast<uint32_t>(h);
    static FrameCache cache;  // 360 kB: not on the test's stack
    LoadFrameCache(p, reinterpret_cast<const AxiWord*>(img.data()), cache);
    for (float y = -1.0f; y < h + 1.0f; y += 0.73f) {
      for (float x = -1.0f; x < w + 1.0f; x += 0.61f) {
        const CachedPixels a = FetchCachedPixels(img.data(), w, h, x, y);
        const CachedPixels b = FetchBankedPixels(cache, w, h, x, y);
        ASSERT_EQ(a.p00, b.p00) << w << "x" << h << " at " << x << "," << y;
        ASSERT_EQ(a.p10, b.p10);
        ASSERT_EQ(a.p01, b.p01);
        ASSERT_EQ(a.p11, b.p11);
        ASSERT_EQ(a.dx, b.dx);
        ASSERT_EQ(a.dy, b.dy);
      }
    }
  }
}

TEST(FrameCache, EveryPixelLandsInItsBankAtItsAddress) {
  // The load writes each bank from compile-time indices (the pixels of a
  // word picked per bank): every pixel of the image, at every word / row
  // alignment (widths 16..47, odd and even), is at [y & 1][x & 1]
  // [FrameCacheAddress] and nothing else is written.
  static FrameCache cache;
  static FrameCache expected;
  for (int w = 16; w < 48; ++w) {
    for (int h = 1; h <= 5; ++h) {
      std::vector<uint8_t> img(static_cast<size_t>(w) * h);
      for (size_t i = 0; i < img.size(); ++i) img[i] = static_cast<uint8_t>(1u + (i * 37u) % 254u);
      ParamBlock p = DefaultParamBlock();
      p.width = static_cast<uint32_t>(w);
      p.height = static_cast<uint32_t>(h);
      std::memset(cache, 0, sizeof(cache));
      std::memset(expected, 0, sizeof(expected));
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          expected[y & 1][x & 1][FrameCacheAddress((w + 1) / 2, x, y)] =
              img[static_cast<size_t>(y) * w + x];
        }
      }
      LoadFrameCache(p, reinterpret_cast<const AxiWord*>(img.data()), cache);
      ASSERT_EQ(0, std::memcmp(cache, expected, sizeof(cache))) << w << "x" << h;
    }
  }
}

TEST(AxiWords, MapPointPackingIsTheDmaLayout) {
  MapPoint p = MakeHypothesis(0.25f, -1.5e-3f, 17.0f);
  p.idepth_smoothed = 3.0f;
  p.idepth_var_smoothed = 1e-30f;
  p.blacklisted = -7;
  p.skip_updates = 200;
  p.flags = 0x1D;
  p.outcome = 16;
  AxiWord w[kWordsPerMapPoint];
  PackMapPoint(p, w);
  // The words' little-endian bytes are the struct's bytes (map_point.h).
  unsigned char bytes[24];
  for (int b = 0; b < 24; ++b) bytes[b] = static_cast<unsigned char>(w[b / 8] >> (8 * (b % 8)));
  EXPECT_EQ(std::memcmp(bytes, &p, sizeof(MapPoint)), 0);
  const MapPoint q = UnpackMapPoint(w);
  EXPECT_EQ(std::memcmp(&q, &p, sizeof(MapPoint)), 0);
}

TEST(GradientCheck, MagnitudeByHand) {
  // gx = 0.5*(16-10) = 3, gy = 0.5*(12-4) = 4
  EXPECT_FLOAT_EQ(GradientMagnitude(10, 16, 4, 12), 5.0f);
}

TEST(GradientCheck, FixedMagnitudeIsTheFloatOneBitForBit) {
  // Every value 4|g|^2 can take (two squares of differences in [-255, 255]):
  // the integer root rounded to 24 bits is IEEE's sqrtf of the exact |g|^2.
  for (uint32_t s = 0; s <= 2u * 255u * 255u; ++s) {
    const float expected = std::sqrt(static_cast<float>(s) * 0.25f);
    const float got = HalfSqrtToFloat(s);
    uint32_t a, b;
    std::memcpy(&a, &expected, sizeof a);
    std::memcpy(&b, &got, sizeof b);
    ASSERT_EQ(a, b) << "4|g|^2 = " << s;
  }
  // The float assembled from its IEEE fields equals the run-time scaling's
  // (fx::ToFloat) over the whole 32-bit range (sampled above 2^20).
  for (uint64_t s = 0; s <= 0xFFFFFFFFull; s += (s < (1u << 20) ? 1 : 65521)) {
    const float by_fields = HalfSqrtToFloat(static_cast<uint32_t>(s));
    const float by_scaling = HalfSqrtToFloatByScaling(static_cast<uint32_t>(s));
    ASSERT_EQ(std::memcmp(&by_fields, &by_scaling, sizeof by_fields), 0) << "s = " << s;
  }
  EXPECT_EQ(SquaredGradient4(0, 255, 255, 0), 2 * 255 * 255);
  EXPECT_EQ(SquaredGradient4(10, 14, 7, 4), 16 + 9);
  // The fixed 3x3 max over random patches equals the float one.
  uint32_t state = 12345u;
  for (int t = 0; t < 20000; ++t) {
    KeyframePatch patch;
    for (int r = 0; r < kPatchSize; ++r) {
      for (int c = 0; c < kPatchSize; ++c) {
        state = state * 1664525u + 1013904223u;
        // Mostly smooth patches with some edges, and the full range.
        patch.px[r][c] = static_cast<uint8_t>(t % 3 == 0 ? (state >> 24) : 100 + ((state >> 24) & 15));
      }
    }
    ASSERT_EQ(FixedMaxGradientFromPatch(patch), MaxGradientFromPatch(patch)) << t;
  }
}

TEST(GradientCheck, FitnessDecisions) {
  const ParamBlock p = DefaultParamBlock();  // create 5, decrease 5, min_blacklist -1
  MapPoint valid = MakeHypothesis(0.5f, 0.01f, 10.0f);
  MapPoint pt = valid;
  EXPECT_EQ(CheckPointFitness(p, 4.0f, &pt), PointAction::kNone);
  EXPECT_FALSE(pt.valid());
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kInvalidatedLowGradient));
  pt = valid;
  EXPECT_EQ(CheckPointFitness(p, 6.0f, &pt), PointAction::kUpdate);
  pt = valid;
  pt.skip_updates = 2;
  EXPECT_EQ(CheckPointFitness(p, 6.0f, &pt), PointAction::kNone);
  EXPECT_EQ(pt.skip_updates, 1);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kSkippedRecentlyObserved));
  MapPoint empty = EmptyMapPoint();
  pt = empty;
  EXPECT_EQ(CheckPointFitness(p, 4.9f, &pt), PointAction::kNone);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kNoGradient));
  pt = empty;
  EXPECT_EQ(CheckPointFitness(p, 5.0f, &pt), PointAction::kCreate);
  pt = empty;
  pt.blacklisted = -2;
  EXPECT_EQ(CheckPointFitness(p, 50.0f, &pt), PointAction::kNone);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kBlacklisted));
}

TEST(EpipolarLineUnit, EplAndChecksByHand) {
  // thisToOther_t = -R^T t = (0.1, 0, 0): epx = -fx*0.1 = -10, epy = 0.
  const ParamBlock p = TranslationParams(-0.1f);
  const DerivedParams d = ComputeDerivedParams(p);
  EXPECT_FLOAT_EQ(d.this_to_other_t[0], 0.1f);
  float epxn = 0.0f;
  float epyn = 0.0f;
  PointOutcome failure = PointOutcome::kNotVisited;
  // Horizontal ramp: gx = 2*10 = 20 (full difference), |grad along epl|^2 = 400.
  ASSERT_TRUE(
      MakeAndCheckEpl(d, p, 30, 30, RampPatch(10.0f, 0.0f, 100.0f), &epxn, &epyn, &failure));
  EXPECT_FLOAT_EQ(epxn, -1.0f);  // normalized to gradient_sample_dist
  EXPECT_FLOAT_EQ(epyn, 0.0f);
  // Vertical ramp: no gradient along the line.
  EXPECT_FALSE(
      MakeAndCheckEpl(d, p, 30, 30, RampPatch(0.0f, 10.0f, 100.0f), &epxn, &epyn, &failure));
  EXPECT_EQ(failure, PointOutcome::kEplGradientTooSmall);
  // gx = 2, gy = 20: (2*-10)^2/100 = 4 >= 4 passes, angle 4/404 < 0.09 fails.
  EXPECT_FALSE(
      MakeAndCheckEpl(d, p, 30, 30, RampPatch(1.0f, 10.0f, 100.0f), &epxn, &epyn, &failure));
  EXPECT_EQ(failure, PointOutcome::kEplAngleTooLarge);
  // Tiny baseline: |epl|^2 = (100*0.005)^2 = 0.25 < 1.
  const ParamBlock p_short = TranslationParams(-0.005f);
  EXPECT_FALSE(MakeAndCheckEpl(ComputeDerivedParams(p_short), p_short, 30, 30,
                               RampPatch(10.0f, 0.0f, 100.0f), &epxn, &epyn, &failure));
  EXPECT_EQ(failure, PointOutcome::kEplTooShort);
}

TEST(EpipolarLineUnit, SearchRangeByHand) {
  const ParamBlock p = TranslationParams(0.1f);
  const DerivedParams d = ComputeDerivedParams(p);
  float lo, prior, hi;
  MapPoint pt = MakeHypothesis(0.5f, 0.01f, 5.0f);
  pt.idepth_smoothed = 0.5f;
  pt.idepth_var_smoothed = 0.01f;  // sigma 0.1, +-2 sigma
  SearchRange(d, p, PointAction::kUpdate, pt, &lo, &prior, &hi);
  EXPECT_FLOAT_EQ(lo, 0.3f);
  EXPECT_FLOAT_EQ(prior, 0.5f);
  EXPECT_FLOAT_EQ(hi, 0.7f);
  pt.idepth_smoothed = 0.1f;
  pt.idepth_var_smoothed = 0.04f;  // 0.1 - 0.4 clamps to 0
  SearchRange(d, p, PointAction::kUpdate, pt, &lo, &prior, &hi);
  EXPECT_EQ(lo, 0.0f);
  EXPECT_FLOAT_EQ(hi, 0.5f);
  pt.idepth_smoothed = 19.9f;  // clamps to 1/min_depth = 20
  SearchRange(d, p, PointAction::kUpdate, pt, &lo, &prior, &hi);
  EXPECT_FLOAT_EQ(hi, 20.0f);
  SearchRange(d, p, PointAction::kCreate, pt, &lo, &prior, &hi);
  EXPECT_EQ(lo, 0.0f);
  EXPECT_EQ(prior, 1.0f);
  EXPECT_FLOAT_EQ(hi, 20.0f);
}

TEST(EpipolarLineUnit, SegmentByHand) {
  // R = I, t = (0.1, 0, 0): a keyframe point (u, v) at inverse depth d maps
  // to (u + fx*0.1*d, v). Full range [0, 20] -> 200 px, cropped to 30, plus
  // one sample each side.
  const ParamBlock p = TranslationParams(0.1f);
  const DerivedParams d = ComputeDerivedParams(p);
  const KeyframePatch patch = RampPatch(10.0f, 0.0f, 100.0f);
  ScanSetup s;
  ASSERT_EQ(SetupLineStereo(d, p, 20, 30, patch, 1.0f, 0.0f, 0.0f, 1.0f, 20.0f, &s),
            StereoStatus::kOk);
  EXPECT_NEAR(s.p_far[0], 19.0f, 1e-4f);
  EXPECT_NEAR(s.p_far[1], 30.0f, 1e-4f);
  EXPECT_NEAR(s.p_close[0], 51.0f, 1e-4f);
  EXPECT_NEAR(s.inc[0], 1.0f, 1e-6f);
  EXPECT_NEAR(s.inc[1], 0.0f, 1e-6f);
  EXPECT_NEAR(s.epl_length, 200.0f, 1e-3f);
  EXPECT_NEAR(s.rescale_factor, 1.0f, 1e-6f);
  // Pattern along the epl on the ramp: 100 + 10*k for k = -2..2.
  EXPECT_NEAR(s.real_val[0], 80.0f, 1e-4f);
  EXPECT_NEAR(s.real_val[2], 100.0f, 1e-4f);
  EXPECT_NEAR(s.real_val[4], 120.0f, 1e-4f);
  EXPECT_FLOAT_EQ(s.kf_gx, 10.0f);  // half central difference

  // Prior 0.5 +- 0.2: [0.3, 0.7] -> x in [23, 27], 4 px >= min crop, +-1.
  ASSERT_EQ(SetupLineStereo(d, p, 20, 30, patch, 1.0f, 0.0f, 0.3f, 0.5f, 0.7f, &s),
            StereoStatus::kOk);
  EXPECT_NEAR(s.p_far[0], 22.0f, 1e-4f);
  EXPECT_NEAR(s.p_close[0], 28.0f, 1e-4f);
  EXPECT_NEAR(s.epl_length, 4.0f, 1e-4f);
  // [0.45, 0.55]: 1 px < min crop 3 -> padded by (3-1)/2 = 1 each side.
  ASSERT_EQ(SetupLineStereo(d, p, 20, 30, patch, 1.0f, 0.0f, 0.45f, 0.5f, 0.55f, &s),
            StereoStatus::kOk);
  EXPECT_NEAR(s.p_far[0], 24.5f - 2.0f, 1e-4f);
  EXPECT_NEAR(s.p_close[0], 25.5f + 2.0f, 1e-4f);
  // Near the right border the far point itself is outside: out of bounds.
  EXPECT_EQ(SetupLineStereo(d, p, 94, 30, patch, 1.0f, 0.0f, 0.0f, 1.0f, 20.0f, &s),
            StereoStatus::kOutOfBounds);
  // Near point beyond the border: LSD-SLAM moves it onto the border
  // (x = 100 - 7 = 93) and then tests "x >= width - border" again, so an
  // axis-aligned segment moved exactly onto the border still counts as out.
  EXPECT_EQ(SetupLineStereo(d, p, 70, 30, patch, 1.0f, 0.0f, 0.0f, 1.0f, 20.0f, &s),
            StereoStatus::kOutOfBounds);
  // Up to 20 px of disparity range fit: [0, 2] -> x in [70, 90] (+-1) is inside.
  ASSERT_EQ(SetupLineStereo(d, p, 70, 30, patch, 1.0f, 0.0f, 0.0f, 1.0f, 2.0f, &s),
            StereoStatus::kOk);
  EXPECT_NEAR(s.p_close[0], 91.0f, 1e-3f);
  // Empty range.
  EXPECT_EQ(SetupLineStereo(d, p, 20, 30, patch, 1.0f, 0.0f, 0.6f, 0.5f, 0.4f, &s),
            StereoStatus::kOutOfBounds);
}

TEST(ScanPointGenerator, SamplesAlongTheSegment) {
  ScanSetup s{};
  s.p_far[0] = 10.0f;
  s.p_far[1] = 20.0f;
  s.p_close[0] = 14.0f;
  s.p_close[1] = 20.0f;
  s.inc[0] = 1.0f;
  s.inc[1] = 0.0f;
  std::vector<float> xs;
  std::vector<bool> last;
  const int steps = GenerateScanPoints(s, [&](float x, float y, bool l) {
    EXPECT_EQ(y, 20.0f);
    xs.push_back(x);
    last.push_back(l);
  });
  // cp = 10..14 (loop runs while cp <= 14): 5 steps, samples cp+2.
  EXPECT_EQ(steps, 5);
  const std::vector<float> expected = {8, 9, 10, 11, 12, 13, 14, 15, 16};
  EXPECT_EQ(xs, expected);
  EXPECT_TRUE(last.back());
  EXPECT_FALSE(last[7]);
  // A single step always runs.
  s.p_close[0] = 9.0f;
  EXPECT_EQ(GenerateScanPoints(s, [](float, float, bool) {}), 1);
}

TEST(ScanPointGenerator, FixedConversionAndAccumulationEqualTheProductForm) {
  // MakeScanFixedBits (integer, on the IEEE fields) equals MakeScanFixed,
  // and the walker's accumulated positions equal p_far + (j-2)*inc with
  // the same end test, on random segments.
  uint32_t state = 99u;
  auto uniform = [&](float lo, float hi) {
    state = state * 1664525u + 1013904223u;
    return lo + (hi - lo) * static_cast<float>(state >> 8) / 16777216.0f;
  };
  for (int t = 0; t < 20000; ++t) {
    ScanSetup s{};
    for (int a = 0; a < 2; ++a) {
      s.p_far[a] = uniform(5.0f, 700.0f);
      s.inc[a] = t % 17 == 0 ? (a == 0 ? -0.0f : 0.0f) : uniform(-1.0f, 1.0f);
      s.p_close[a] = s.p_far[a] + s.inc[a] * uniform(0.0f, 120.0f);
    }
    const ScanFixed q = MakeScanFixed(s);
    const ScanFixed b = MakeScanFixedBits(s);
    for (int a = 0; a < 2; ++a) {
      ASSERT_EQ(q.p_far[a], b.p_far[a]);
      ASSERT_EQ(q.inc[a], b.inc[a]);
      ASSERT_EQ(q.p_close[a], b.p_close[a]);
      ASSERT_EQ(q.inc_negative[a], b.inc_negative[a]);
    }
    std::vector<int32_t> got;
    const int steps = GenerateScanPositions(s, true, [&](int32_t x, int32_t y, bool last) {
      got.push_back(x);
      got.push_back(y);
      got.push_back(last ? 1 : 0);
    });
    std::vector<int32_t> expected;
    for (int j = 0; j < kMaxScanSteps + 4; ++j) {
      bool last = false;
      if (j >= 4) {
        const int k = j - 4;
        last = !(k + 1 < kMaxScanSteps &&
                 ScanContinues(q, q.p_far[0] + (k + 1) * q.inc[0], q.p_far[1] + (k + 1) * q.inc[1]));
      }
      expected.push_back(q.p_far[0] + (j - 2) * q.inc[0]);
      expected.push_back(q.p_far[1] + (j - 2) * q.inc[1]);
      expected.push_back(last ? 1 : 0);
      if (last) {
        ASSERT_EQ(steps, j - 3);
        break;
      }
    }
    ASSERT_EQ(got, expected) << t;
  }
}

TEST(CacheRequestHandler, FixedAddressSplitsTheQ1120Position) {
  // Integer part by a shift, the fraction rounded to Q0.10 (1024 at the
  // top end), the same clamps as the float address.
  const int32_t one = 1 << kScanFracBits;
  SampleAddress a = FixedSampleAt(40, 30, 12 * one + one / 4, 7 * one + (one >> 11));
  EXPECT_EQ(a.cx, 12);
  EXPECT_EQ(a.cy, 7);
  EXPECT_EQ(a.dx, 0.25f);
  EXPECT_EQ(a.dy, 1.0f / 1024.0f);  // 2^-11 rounds up (ties away) to 2^-10
  a = FixedSampleAt(40, 30, 3 * one + one - 1, 50 * one);
  EXPECT_EQ(a.cx, 3);
  EXPECT_EQ(a.dx, 1.0f);  // rounds to the full weight, pixel kept
  EXPECT_EQ(a.cy, 28);    // clamped to height - 2
  a = FixedSampleAt(40, 30, -5, 0);
  EXPECT_EQ(a.cx, 0);
  EXPECT_EQ(a.dx, 0.0f);
  // Within half a Q0.10 step of the float address's fraction.
  uint32_t state = 5u;
  for (int t = 0; t < 100000; ++t) {
    state = state * 1664525u + 1013904223u;
    const int32_t qx = static_cast<int32_t>(state % (600u << kScanFracBits)) + 2 * one;
    const SampleAddress f = SampleAt(640, 480, FromScanFixed(qx), 5.0f);
    const SampleAddress x = FixedSampleAt(640, 480, qx, 5 * one);
    ASSERT_LE(std::abs((x.cx + x.dx) - (f.cx + f.dx)), 0.5f / 1024.0f + 1e-4f) << qx;
  }
}

TEST(LoopProcessingUnit, BestAndSecondBestByHand) {
  ScanSetup s{};
  const float pattern[5] = {1, 2, 3, 4, 5};  // m2 .. p2
  for (int i = 0; i < 5; ++i) s.real_val[i] = pattern[i];
  s.p_far[0] = 10.0f;
  s.p_far[1] = 5.0f;
  s.inc[0] = 1.0f;
  s.inc[1] = 0.0f;
  // Samples; the window at step k is samples[k..k+4] (m2 .. p2).
  const float samples[9] = {0, 0, 1, 2, 3, 4, 5, 0, 0};
  LoopProcessor lpu;
  lpu.Start(s, samples[0], samples[1], samples[2], samples[3]);
  for (int k = 4; k < 9; ++k) lpu.Step(samples[k]);
  const LpuResult& r = lpu.result();
  EXPECT_EQ(r.steps, 5);
  EXPECT_EQ(r.loop_best, 2);  // exact match
  EXPECT_EQ(r.best_err, 0.0f);
  EXPECT_EQ(r.best_x, 12.0f);
  EXPECT_EQ(r.best_err_pre, 5.0f);    // (-1)^2 * 5 at step 1
  EXPECT_EQ(r.best_err_post, 29.0f);  // (1,1,1,1,-5) at step 3
  EXPECT_EQ(r.second_err, 5.0f);
  EXPECT_EQ(r.loop_second, 1);
  EXPECT_EQ(r.best_diff_err_pre, 0.0f);
  EXPECT_EQ(r.best_diff_err_post, 0.0f);
}

TEST(LoopProcessingUnit, FirstStepHasNoPredecessor) {
  ScanSetup s{};
  LoopProcessor lpu;
  lpu.Start(s, 0, 0, 0, 0);
  lpu.Step(0);
  EXPECT_EQ(lpu.result().loop_best, 0);
  EXPECT_EQ(lpu.result().best_err_pre, -1.0f);
  EXPECT_TRUE(std::isnan(lpu.result().best_diff_err_pre));
  EXPECT_TRUE(std::isinf(lpu.result().second_err));
}

TEST(NewDepth, SubpixelByHand) {
  // grads: pre_pre = -(10-1) = -9, pre_this = 2-1 = 1, post_this = -(2-3) = 1,
  // post_post = 8-3 = 5: crossing on the pre side only.
  LpuResult r{};
  r.best_err = 2.0f;
  r.best_err_pre = 10.0f;
  r.best_diff_err_pre = 1.0f;
  r.best_err_post = 8.0f;
  r.best_diff_err_post = 3.0f;
  r.best_x = 30.0f;
  r.best_y = 20.0f;
  const float inc[2] = {0.8f, 0.6f};
  ASSERT_TRUE(SubpixelStereo(inc, &r));
  // d = 1/(1+9) = 0.1: x -= 0.08, y -= 0.06; err = 2 - 0.2 + 0.1 = 1.9
  EXPECT_FLOAT_EQ(r.best_x, 29.92f);
  EXPECT_FLOAT_EQ(r.best_y, 19.94f);
  EXPECT_FLOAT_EQ(r.best_err, 1.9f);
  // Best at an end of the segment: no refinement.
  LpuResult end{};
  end.best_err_pre = -1.0f;
  EXPECT_FALSE(SubpixelStereo(inc, &end));
}

ScanSetup VarianceSetup() {
  // u = 40, v = 30 in the 100x80 camera: KinvP = (-0.1, -0.1, 1).
  ScanSetup s{};
  s.kinv_p[0] = -0.1f;
  s.kinv_p[1] = -0.1f;
  s.kinv_p[2] = 1.0f;
  s.rescale_factor = 1.0f;
  const float pattern[5] = {10, 20, 30, 40, 50};
  for (int i = 0; i < 5; ++i) s.real_val[i] = pattern[i];
  s.kf_gx = 5.0f;
  s.kf_gy = 0.0f;
  s.epxn = 1.0f;
  s.epyn = 0.0f;
  s.inc[0] = 1.0f;
  s.inc[1] = 0.0f;
  s.epl_length = 20.0f;
  return s;
}

TEST(NewDepth, DepthAndVarianceByHand) {
  const ParamBlock p = TranslationParams(0.1f);
  const DerivedParams d = ComputeDerivedParams(p);
  const ScanSetup s = VarianceSetup();
  LpuResult r{};
  r.best_err = 100.0f;
  r.second_err = 1000.0f;
  r.loop_best = 3;
  r.loop_second = 4;
  r.best_err_pre = -1.0f;  // no sub-pixel step
  r.best_x = 45.0f;        // disparity 5 px
  r.best_y = 30.0f;
  const StereoResult out = NewDepth(d, p, s, r);
  ASSERT_EQ(out.status, StereoStatus::kOk);
  // oldX = 0.45 - 0.5 = -0.05, nominator = -0.1, idnew = (-0.1 + 0.05)/-0.1
  EXPECT_NEAR(out.idepth, 0.5f, 1e-6f);
  // alpha = 1*0.01*(0 - 0.1)/0.01 = -0.1; gradAlongLine = 400;
  // photo = 4*16/400 = 0.16; geo = 0.5^2*25/25 = 0.25; disc = 0.5
  // var = 0.01*(0.5 + 0.25 + 0.16) = 0.0091
  EXPECT_NEAR(out.var, 0.0091f, 1e-7f);
  EXPECT_EQ(out.epl_length, 20.0f);

  // Sub-pixel refined matches use the smaller discretization error 0.05.
  r.best_err_pre = 300.0f;
  r.best_diff_err_pre = 200.0f;  // pre_pre = -100, pre_this = -100: no crossing
  r.best_err_post = 300.0f;
  r.best_diff_err_post = 250.0f;  // post_this = 150, post_post = 50: no crossing
  const StereoResult inconsistent = NewDepth(d, p, s, r);
  EXPECT_NEAR(inconsistent.var, 0.0091f, 1e-7f);  // crossing test fails: no refinement

  // Errors and ambiguity.
  r.best_err_pre = -1.0f;
  r.best_err = 5300.0f;
  EXPECT_EQ(NewDepth(d, p, s, r).status, StereoStatus::kErrorTooLarge);  // > 4*1300
  r.best_err = 1800.0f;  // > 1300 + sqrt(400)*20 = 1700
  EXPECT_EQ(NewDepth(d, p, s, r).status, StereoStatus::kErrorTooLarge);
  r.best_err = 100.0f;
  r.second_err = 140.0f;  // < 1.5 * 100, and 7 steps apart
  r.loop_second = 10;
  EXPECT_EQ(NewDepth(d, p, s, r).status, StereoStatus::kUnclearWinner);
  r.second_err = 1000.0f;
  r.best_x = 35.0f;  // disparity -5: negative inverse depth
  ParamBlock no_negative = p;
  no_negative.options &= ~kOptionAllowNegativeIdepths;
  EXPECT_EQ(NewDepth(ComputeDerivedParams(no_negative), no_negative, s, r).status,
            StereoStatus::kNegativeDepth);
  EXPECT_EQ(NewDepth(d, p, s, r).status, StereoStatus::kOk);
}

TEST(NewDepth, ScanFindsAKnownSubpixelDisparity) {
  // Textured plane at depth 2, t = (0.106, 0, 0), fx = 100: every keyframe
  // point moves by 100*0.106/2 = 5.3 px along x in the new frame.
  const scene::Camera cam{120, 60, 100.0f, 100.0f, 60.0f, 30.0f};
  float r[9];
  scene::Identity(r);
  const float t[3] = {0.106f, 0.0f, 0.0f};
  const std::vector<uint8_t> kf = scene::KeyframeImage(cam, 9);
  const std::vector<uint8_t> frame = scene::FrameImage(cam, r, t, 2.0f, 9);
  const ParamBlock p = scene::Params(cam, r, t);
  const DerivedParams d = ComputeDerivedParams(p);
  int found = 0;
  int accurate = 0;
  std::vector<float> errors;
  for (int y = 10; y < 50; y += 3) {
    for (int x = 10; x < 60; x += 3) {
      CheckedPoint c;
      c.point = EmptyMapPoint();
      c.x = static_cast<uint16_t>(x);
      c.y = static_cast<uint16_t>(y);
      c.action = PointAction::kCreate;
      ExtractKeyframePatch(kf.data(), cam.width, cam.height, x, y, &c.patch);
      c.max_grad = MaxGradientFromPatch(c.patch);
      const EplPoint e = EpipolarLinePoint(d, p, c);
      if (!e.scan) continue;
      LoopProcessor lpu;
      float init[4];
      int index = 0;
      GenerateScanPoints(e.setup, [&](float sx, float sy, bool) {
        const float v =
            InterpolateCachedPixels(FetchCachedPixels(frame.data(), cam.width, cam.height, sx, sy));
        if (index < 4) {
          init[index] = v;
          if (index == 3) lpu.Start(e.setup, init[0], init[1], init[2], init[3]);
        } else {
          lpu.Step(v);
        }
        ++index;
      });
      LpuResult refined = lpu.result();
      SubpixelStereo(e.setup.inc, &refined);
      const StereoResult s = NewDepth(d, p, e.setup, lpu.result());
      if (s.status != StereoStatus::kOk) continue;
      ++found;
      errors.push_back(std::fabs(refined.best_x - (x + 5.3f)));
      if (std::fabs(refined.best_x - (x + 5.3f)) < 0.15f && std::fabs(s.idepth - 0.5f) < 0.015f) {
        ++accurate;
      }
    }
  }
  EXPECT_GT(found, 150);
  // Measured: 157 of 177 within 0.15 px and 3 %; median error 0.051 px.
  EXPECT_GT(accurate, found * 8 / 10) << accurate << " of " << found;
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.08f);
}

TEST(DepthIntegration, EkfFusionByHand) {
  const ParamBlock p = DefaultParamBlock();
  MapPoint pt = MakeHypothesis(0.4f, 0.02f, 10.0f);
  pt.idepth_smoothed = 0.45f;
  pt.idepth_var_smoothed = 0.02f;
  const StereoResult obs{StereoStatus::kOk, 0.5f, 0.01f, 20.0f};
  IntegrateDepth(p, PointAction::kUpdate, true, obs, 51.0f, &pt);
  // id_var = 0.0202, w = 0.01/0.0302, idepth = (1-w)*0.5 + w*0.4
  const double w = 0.01 / (0.02 * 1.01 + 0.01);
  EXPECT_NEAR(pt.idepth, (1 - w) * 0.5 + w * 0.4, 1e-6);
  EXPECT_NEAR(pt.idepth_var, 0.0202 * w, 1e-8);
  EXPECT_FLOAT_EQ(pt.validity_counter, 15.0f);
  EXPECT_EQ(pt.skip_updates, 0);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kUpdated));
  EXPECT_TRUE(pt.flags & kPointFlagScanned);
  // Validity capped at 5 + 51*250/255 = 55.
  pt.validity_counter = 54.0f;
  IntegrateDepth(p, PointAction::kUpdate, true, obs, 51.0f, &pt);
  EXPECT_FLOAT_EQ(pt.validity_counter, 55.0f);
}

TEST(DepthIntegration, FailuresByHand) {
  const ParamBlock p = DefaultParamBlock();
  MapPoint base = MakeHypothesis(0.4f, 0.02f, 10.0f);
  base.idepth_smoothed = 0.45f;
  base.idepth_var_smoothed = 0.02f;
  // Inconsistent: 0.55^2 > 0.01 + 0.02 -> var * 1.1.
  MapPoint pt = base;
  IntegrateDepth(p, PointAction::kUpdate, true, {StereoStatus::kOk, 1.0f, 0.01f, 20.0f}, 50, &pt);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kUpdateInconsistent));
  EXPECT_FLOAT_EQ(pt.idepth_var, 0.022f);
  EXPECT_TRUE(pt.valid());
  pt = base;
  pt.idepth_var = 0.24f;  // * 1.1 > max_var 0.25
  IntegrateDepth(p, PointAction::kUpdate, true, {StereoStatus::kOk, 1.0f, 0.01f, 20.0f}, 50, &pt);
  EXPECT_FALSE(pt.valid());
  EXPECT_EQ(pt.blacklisted, 0);
  // Not good for stereo: validity - 5, var * 1.1, skip reset.
  pt = base;
  pt.skip_updates = 0;
  IntegrateDepth(p, PointAction::kUpdate, true, {StereoStatus::kUnclearWinner, 0, 0, 0}, 50, &pt);
  EXPECT_FLOAT_EQ(pt.validity_counter, 5.0f);
  EXPECT_FLOAT_EQ(pt.idepth_var, 0.022f);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kStereoUnclearWinner));
  pt.idepth_var = 0.24f;
  pt.validity_counter = 3.0f;
  IntegrateDepth(p, PointAction::kUpdate, true, {StereoStatus::kNegativeDepth, 0, 0, 0}, 50, &pt);
  EXPECT_EQ(pt.validity_counter, 0.0f);
  EXPECT_FALSE(pt.valid());
  EXPECT_EQ(pt.blacklisted, -1);
  // Out of bounds / not found: unchanged but for the outcome.
  pt = base;
  IntegrateDepth(p, PointAction::kUpdate, false, {StereoStatus::kOutOfBounds, 0, 0, 0}, 50, &pt);
  EXPECT_EQ(pt.idepth_var, base.idepth_var);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kStereoOutOfBounds));
  EXPECT_FALSE(pt.flags & kPointFlagScanned);
}

TEST(DepthIntegration, CreateByHand) {
  const ParamBlock p = DefaultParamBlock();
  MapPoint pt = EmptyMapPoint();
  pt.blacklisted = -1;
  IntegrateDepth(p, PointAction::kCreate, true, {StereoStatus::kOk, 0.5f, 0.01f, 20.0f}, 30, &pt);
  EXPECT_TRUE(pt.valid());
  EXPECT_EQ(pt.idepth, 0.5f);
  EXPECT_EQ(pt.idepth_var, 0.01f);
  EXPECT_EQ(pt.validity_counter, 5.0f);
  EXPECT_EQ(pt.idepth_smoothed, -1.0f);
  EXPECT_EQ(pt.blacklisted, 0);
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kCreated));
  pt = EmptyMapPoint();
  IntegrateDepth(p, PointAction::kCreate, true, {StereoStatus::kOk, 0.5f, 0.3f, 20.0f}, 30, &pt);
  EXPECT_FALSE(pt.valid());
  EXPECT_EQ(pt.outcome, static_cast<uint8_t>(PointOutcome::kCreateVarianceTooLarge));
  IntegrateDepth(p, PointAction::kCreate, true, {StereoStatus::kErrorTooLarge, 0, 0, 0}, 30, &pt);
  IntegrateDepth(p, PointAction::kCreate, true, {StereoStatus::kUnclearWinner, 0, 0, 0}, 30, &pt);
  EXPECT_EQ(pt.blacklisted, -2);
  IntegrateDepth(p, PointAction::kCreate, false, {StereoStatus::kOutOfBounds, 0, 0, 0}, 30, &pt);
  EXPECT_EQ(pt.blacklisted, -2);
  pt.blacklisted = -128;
  IntegrateDepth(p, PointAction::kCreate, true, {StereoStatus::kErrorTooLarge, 0, 0, 0}, 30, &pt);
  EXPECT_EQ(pt.blacklisted, -128);  // saturates
  // LSD-SLAM's UNZERO keeps the sign.
  EXPECT_EQ(Unzero(0.0f), 1e-10f);
  EXPECT_EQ(Unzero(-0.0f), 1e-10f);
  EXPECT_EQ(Unzero(2e-11f), 1e-10f);
  EXPECT_EQ(Unzero(-2e-11f), -1e-10f);
  EXPECT_EQ(Unzero(-3e-10f), -3e-10f);
  EXPECT_EQ(Unzero(1e-10f), 1e-10f);
  EXPECT_EQ(Unzero(0.5f), 0.5f);
}

TEST(DepthIntegration, ValidityCounterHasLsdIntSemantics) {
  // LSD-SLAM's validity_counter is an int: the fractional cap
  // 5 + grad * 250 / 255 truncates on assignment.
  const ParamBlock p = DefaultParamBlock();
  MapPoint pt = MakeHypothesis(0.4f, 0.02f, 10.0f);
  pt.idepth_smoothed = 0.45f;
  pt.idepth_var_smoothed = 0.02f;
  const StereoResult obs{StereoStatus::kOk, 0.5f, 0.01f, 20.0f};
  pt.validity_counter = 20.0f;
  IntegrateDepth(p, PointAction::kUpdate, true, obs, 20.0f, &pt);  // cap 24.607...
  EXPECT_EQ(pt.validity_counter, 24.0f);
  IntegrateDepth(p, PointAction::kUpdate, true, obs, 20.0f, &pt);  // 29 > cap again
  EXPECT_EQ(pt.validity_counter, 24.0f);
  EXPECT_EQ(TruncateValidity(24.9f), 24.0f);
  EXPECT_EQ(TruncateValidity(-0.5f), 0.0f);
}

TEST(DepthIntegration, SkipCountByHand) {
  ParamBlock p = DefaultParamBlock();  // min_epl_length_crop 3, no frames tracked
  EXPECT_EQ(SkipUpdatesAfter(p, 20.0f), 0);
  EXPECT_EQ(SkipUpdatesAfter(p, 2.0f), 2);     // inc 3 (+ 20000 % 2 = 0) -> skip 2
  EXPECT_EQ(SkipUpdatesAfter(p, 2.0625f), 3);  // + 20625 % 2 = 1 -> inc 4
  EXPECT_EQ(SkipUpdatesAfter(p, 1.0f), 8);     // < 1.5: inc 3*3 = 9
  p.num_frames_tracked_on_keyframe = 50.0f;
  p.num_mapped_on_keyframe = 5.0f;  // 50/10 = 5
  EXPECT_EQ(SkipUpdatesAfter(p, 2.0f), 4);
  p.num_frames_tracked_on_keyframe = 5000.0f;
  EXPECT_EQ(SkipUpdatesAfter(p, 1.0f), 255);  // saturates
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
