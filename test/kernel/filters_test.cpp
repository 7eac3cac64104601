// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The filters on hand-made windows, the streaming units (row buffers) against
// the whole-map functions of map_filters.h, the max gradient from row buffers
// against LSD-SLAM's two-pass definition, and the hls::stream shim.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "golden/plane_scene.h"
#include "hw/kernel/fill_holes_filter.h"
#include "hw/kernel/fp_environment.h"
#include "hw/kernel/gradient_check.h"
#include "hw/kernel/hls_stream_shim.h"
#include "hw/kernel/map_filters.h"
#include "hw/kernel/regularize_filter.h"

namespace fdm {
namespace {

MapWindow EmptyWindow() {
  MapWindow w;
  for (auto& row : w.p) {
    for (auto& p : row) p = EmptyMapPoint();
  }
  return w;
}

MapPoint& At(MapWindow& w, int dx, int dy) { return w.p[dy + 2][dx + 2]; }

TEST(FillHolesFilter, WeightedMeanOfConfidentNeighbours) {
  const ParamBlock p = DefaultParamBlock();  // create if val > 30 (unblacklist > 100)
  MapWindow w = EmptyWindow();
  const int ring[8][2] = {{-1, -1}, {0, -1}, {1, -1}, {-1, 0}, {1, 0}, {-1, 1}, {0, 1}, {1, 1}};
  for (const auto& o : ring) At(w, o[0], o[1]) = MakeHypothesis(0.5f, 0.01f, 5.9f);  // counts 5
  At(w, 2, 2) = MakeHypothesis(1.0f, 0.04f, 5.0f);
  At(w, 0, 0).outcome = static_cast<uint8_t>(PointOutcome::kStereoOutOfBounds);
  // val = 9*5 = 45 > 30: idepth = (8*50 + 25) / (8*100 + 25) = 425/825
  const MapPoint out = FillHolesPoint(p, w, 10.0f);
  ASSERT_TRUE(out.valid());
  EXPECT_NEAR(out.idepth, 425.0f / 825.0f, 1e-6f);
  EXPECT_EQ(out.idepth_var, p.var_random_init_initial);
  EXPECT_EQ(out.validity_counter, 0.0f);
  EXPECT_TRUE(out.flags & kPointFlagFilledHole);
  EXPECT_EQ(out.outcome, static_cast<uint8_t>(PointOutcome::kStereoOutOfBounds));
  // Too little gradient at the centre: unchanged.
  EXPECT_FALSE(FillHolesPoint(p, w, 4.0f).valid());
  // Blacklisted centre needs val > 100.
  At(w, 0, 0).blacklisted = -2;
  EXPECT_FALSE(FillHolesPoint(p, w, 10.0f).valid());
  for (int dx = -2; dx <= 2; ++dx) At(w, dx, -2) = MakeHypothesis(0.5f, 0.01f, 12.0f);
  // val = 45 + 60 = 105 > 100
  EXPECT_TRUE(FillHolesPoint(p, w, 10.0f).valid());
  // Exactly 30 is not enough.
  MapWindow few = EmptyWindow();
  for (int dx = -2; dx <= 2; ++dx) At(few, dx, 1) = MakeHypothesis(0.5f, 0.01f, 6.0f);
  EXPECT_FALSE(FillHolesPoint(p, few, 10.0f).valid());
  At(few, 0, 2) = MakeHypothesis(0.5f, 0.01f, 1.0f);
  EXPECT_TRUE(FillHolesPoint(p, few, 10.0f).valid());
  // A valid centre is never touched.
  At(few, 0, 0) = MakeHypothesis(0.7f, 0.02f, 3.0f);
  const MapPoint kept = FillHolesPoint(p, few, 10.0f);
  EXPECT_EQ(std::memcmp(&kept, &At(few, 0, 0), sizeof(MapPoint)), 0);
}

TEST(RegularizeFilter, SmoothingByHand) {
  const ParamBlock p = DefaultParamBlock();  // keep if val_sum >= 24, reg_dist_var 0.075^2
  MapWindow w = EmptyWindow();
  At(w, 0, 0) = MakeHypothesis(0.5f, 0.01f, 20.0f);
  At(w, 1, 0) = MakeHypothesis(0.6f, 0.01f, 10.0f);
  At(w, 0, 2) = MakeHypothesis(2.0f, 0.01f, 50.0f);  // 1.5^2 > 0.02: not compatible
  const MapPoint out = RegularizePoint(p, w, false);
  ASSERT_TRUE(out.valid());
  // ivar: centre 1/0.01 = 100, neighbour 1/(0.01 + 0.005625) = 64
  EXPECT_NEAR(out.idepth_smoothed, (50.0f + 0.6f * 64.0f) / 164.0f, 1e-6f);
  EXPECT_NEAR(out.idepth_var_smoothed, 1.0f / 164.0f, 1e-8f);
  EXPECT_EQ(out.idepth, 0.5f);  // the hypothesis itself is not touched
  EXPECT_TRUE(out.flags & kPointFlagSmoothed);

  // Not enough validity: 5 + 10 = 15 < 24.
  At(w, 0, 0).validity_counter = 5.0f;
  const MapPoint removed = RegularizePoint(p, w, false);
  EXPECT_FALSE(removed.valid());
  EXPECT_EQ(removed.blacklisted, -1);
  EXPECT_TRUE(removed.flags & kPointFlagRegRemoved);

  // Occlusion removal: 3 closer incompatible neighbours vs 2 compatible.
  At(w, 0, 0).validity_counter = 20.0f;
  At(w, -1, 0) = MakeHypothesis(2.0f, 0.01f, 50.0f);
  At(w, -2, 0) = MakeHypothesis(3.0f, 0.01f, 50.0f);
  EXPECT_TRUE(RegularizePoint(p, w, false).valid());
  const MapPoint occluded = RegularizePoint(p, w, true);
  EXPECT_FALSE(occluded.valid());
  EXPECT_EQ(occluded.blacklisted, 0);
  // Farther incompatible neighbours do not count as occluding.
  At(w, -1, 0).idepth = 0.1f;
  At(w, -2, 0).idepth = 0.05f;
  EXPECT_TRUE(RegularizePoint(p, w, true).valid());
}

std::vector<MapPoint> RandomMap(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<MapPoint> map(static_cast<size_t>(width) * height);
  for (MapPoint& p : map) {
    if (rng() % 3 != 0) {
      // One draw per statement: the order in which function arguments are
      // evaluated is unspecified (g++ goes right to left, clang left to
      // right). This is g++'s order, which the expectations below were made with.
      const float validity = 6.0f * u(rng);
      const float var = 0.001f + 0.05f * u(rng);
      const float idepth = 0.4f + 0.2f * u(rng);
      p = MakeHypothesis(idepth, var, validity);
    } else {
      p = EmptyMapPoint();
      p.blacklisted = static_cast<int8_t>(-static_cast<int>(rng() % 3));
    }
  }
  return map;
}

ParamBlock SizedParams(int width, int height) {
  ParamBlock p = DefaultParamBlock();
  p.width = static_cast<uint32_t>(width);
  p.height = static_cast<uint32_t>(height);
  return p;
}

// On both datapaths: the fixed streaming Regularize converts each window
// column as it enters its window (FixedRegularizeInputWindow), the
// whole-map one every point where it reads it (FixedRegularizeWindow).
class FiltersOnDatapath : public testing::TestWithParam<bool> {};

TEST_P(FiltersOnDatapath, StreamingUnitsEqualTheWholeMapFunctions) {
  const int width = 53;
  const int height = 37;
  ParamBlock p = SizedParams(width, height);
  if (GetParam()) p.options |= kOptionFixedDatapath;
  const scene::Camera cam{width, height, 40.0f, 40.0f, 26.0f, 18.0f};
  const std::vector<uint8_t> kf = scene::KeyframeImage(cam, 4);
  std::vector<float> grad(kf.size());
  ComputeMaxGradients(kf.data(), width, height, grad.data());
  const std::vector<MapPoint> in = RandomMap(width, height, 8);

  std::vector<MapPoint> filled(in.size());
  FillHolesMap(p, kf.data(), in.data(), filled.data());
  std::vector<MapPoint> filled_grad(in.size());
  FillHolesMapWithGradients(p, grad.data(), in.data(), filled_grad.data());
  // One row at a time (the emulation's calls: window sums from the points)
  // and in bands (keyframe creation's: from column sums) alike.
  std::vector<MapPoint> filled_rows(in.size()), filled_bands(in.size());
  for (int y = 0; y < height; ++y) FillHolesRows(p, grad.data(), in.data(), filled_rows.data(), y, y + 1);
  for (int y = 0; y < height; y += 5) {
    FillHolesRows(p, grad.data(), in.data(), filled_bands.data(), y, std::min(height, y + 5));
  }
  ASSERT_EQ(std::memcmp(filled_rows.data(), filled_grad.data(), sizeof(MapPoint) * in.size()), 0);
  ASSERT_EQ(std::memcmp(filled_bands.data(), filled_grad.data(), sizeof(MapPoint) * in.size()), 0);
  hls::stream<IntegratedPoint> fill_in("fill_in");
  hls::stream<MapPoint> fill_out("fill_out");
  for (size_t i = 0; i < in.size(); ++i) fill_in.write(IntegratedPoint{in[i], grad[i]});
  FillHolesFilter(p, fill_in, fill_out);
  ASSERT_EQ(fill_out.size(), in.size());
  int changed = 0;
  for (size_t i = 0; i < in.size(); ++i) {
    const MapPoint s = fill_out.read();
    ASSERT_EQ(std::memcmp(&s, &filled[i], sizeof(MapPoint)), 0) << "fill holes at " << i;
    ASSERT_EQ(std::memcmp(&s, &filled_grad[i], sizeof(MapPoint)), 0) << "fill holes at " << i;
    changed += (filled[i].flags & kPointFlagFilledHole) ? 1 : 0;
  }
  EXPECT_GT(changed, 20);

  std::vector<MapPoint> regularized(in.size());
  RegularizeMap(p, filled.data(), regularized.data(), false);
  hls::stream<MapPoint> reg_in("reg_in");
  hls::stream<MapPoint> reg_out("reg_out");
  for (const MapPoint& s : filled) reg_in.write(s);
  RegularizeFilter(p, reg_in, reg_out);
  ASSERT_EQ(reg_out.size(), in.size());
  int smoothed = 0;
  int removed = 0;
  for (size_t i = 0; i < in.size(); ++i) {
    const MapPoint s = reg_out.read();
    ASSERT_EQ(std::memcmp(&s, &regularized[i], sizeof(MapPoint)), 0) << "regularize at " << i;
    smoothed += (s.flags & kPointFlagSmoothed) ? 1 : 0;
    removed += (s.flags & kPointFlagRegRemoved) ? 1 : 0;
  }
  EXPECT_GT(smoothed, 100);
  EXPECT_GT(removed, 5);
  // Border rows and columns are copies.
  EXPECT_EQ(std::memcmp(&regularized[0], &filled[0], sizeof(MapPoint)), 0);
}

INSTANTIATE_TEST_SUITE_P(Filters, FiltersOnDatapath, testing::Values(false, true),
                         [](const testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "Fixed" : "Float");
                         });

// LSD-SLAM's two passes spelled out: |g| image, vertical max, horizontal max.
std::vector<float> TwoPassMaxGradients(const std::vector<uint8_t>& img, int w, int h) {
  std::vector<float> g(img.size(), 0.0f);
  for (int y = 1; y < h - 1; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      const float gx = 0.5f * (static_cast<float>(img[y * w + x + 1]) - img[y * w + x - 1]);
      const float gy = 0.5f * (static_cast<float>(img[(y + 1) * w + x]) - img[(y - 1) * w + x]);
      g[y * w + x] = std::sqrt(gx * gx + gy * gy);
    }
  }
  std::vector<float> v(img.size(), 0.0f);
  for (int y = 2; y < h - 2; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      v[y * w + x] = std::max(g[(y - 1) * w + x], std::max(g[y * w + x], g[(y + 1) * w + x]));
    }
  }
  std::vector<float> m(img.size(), 0.0f);
  for (int y = 2; y < h - 2; ++y) {
    for (int x = 2; x < w - 2; ++x) {
      m[y * w + x] = std::max(v[y * w + x - 1], std::max(v[y * w + x], v[y * w + x + 1]));
    }
  }
  return m;
}

// The whole-map regularize (the host's lane-vector path for interior rows)
// against the per-point filter read in place, byte for byte, on maps built
// to hit every branch and every awkward value: holes, near-equal and
// far-apart neighbours (occluding and not), zero, negative, tiny (subnormal
// after the products), huge, infinite and NaN inverse depths and variances,
// validity sums around the threshold, widths that leave lanes and tiles
// partly filled; with and without occlusion removal, with and without the
// kernel's subnormal flushing.
std::string Describe(const MapPoint& m) {
  char b[200];
  std::snprintf(b, sizeof(b), "{%a %a %a %a %a b%d s%d f%d o%d}", m.idepth, m.idepth_var,
                m.idepth_smoothed, m.idepth_var_smoothed, m.validity_counter, m.blacklisted,
                m.skip_updates, m.flags, m.outcome);
  return b;
}

// Byte for byte, except that a NaN may carry any sign and payload: which
// operand's NaN an addition propagates depends on the operand order the
// compiler picks for a commutative operation (x86 returns the first), in the
// scalar code as in the vector code. Maps never hold NaN in practice (the
// update rejects non-finite geometry); the NaN inputs here check the lanes'
// masking, not NaN payloads.
bool SameUpToNanPayload(const MapPoint& a, const MapPoint& b) {
  const float fa[] = {a.idepth, a.idepth_var, a.idepth_smoothed, a.idepth_var_smoothed,
                      a.validity_counter};
  const float fb[] = {b.idepth, b.idepth_var, b.idepth_smoothed, b.idepth_var_smoothed,
                      b.validity_counter};
  for (int k = 0; k < 5; ++k) {
    if (std::isnan(fa[k]) && std::isnan(fb[k])) continue;
    if (std::memcmp(&fa[k], &fb[k], sizeof(float)) != 0) return false;
  }
  return a.blacklisted == b.blacklisted && a.skip_updates == b.skip_updates && a.flags == b.flags &&
         a.outcome == b.outcome;
}

TEST(RegularizeFilter, WholeMapEqualsThePerPointFilterOnAdversarialMaps) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const float specials[] = {0.0f,  -0.0f,    1e-39f,    -1e-39f, 1e-20f, 3e38f,
                            -2.0f, INFINITY, -INFINITY, NAN,     1e-10f, 0.5f};
  const int sizes[][2] = {{5, 5}, {9, 7}, {37, 11}, {131, 9}, {136, 6}, {263, 13}, {143, 7}};
  // Every lane width this CPU runs (1: the per-point filter row by row; 4;
  // 8 with AVX2), each forced.
  int widths[3];
  const int num_widths = RegularizeLaneWidths(widths, 3);
  ASSERT_GE(num_widths, 1);
  {
    ParamBlock p = DefaultParamBlock();
    p.width = 9;
    p.height = 7;
    std::vector<MapPoint> in(63, EmptyMapPoint()), out(63);
    EXPECT_THROW(RegularizeMap(p, in.data(), out.data(), false, 3), std::invalid_argument);
  }
  for (const auto& size : sizes) {
    const int w = size[0], h = size[1];
    ParamBlock p = DefaultParamBlock();
    p.width = static_cast<uint32_t>(w);
    p.height = static_cast<uint32_t>(h);
    for (int trial = 0; trial < 6; ++trial) {
      std::vector<MapPoint> in(static_cast<size_t>(w) * h, EmptyMapPoint());
      const float density = trial == 0 ? 1.0f : 0.3f + 0.6f * u(rng);
      for (MapPoint& m : in) {
        m.idepth = u(rng);  // invalid points carry values too: they must not count
        m.idepth_var = u(rng);
        m.validity_counter = static_cast<float>(static_cast<int>(12 * u(rng)));
        m.blacklisted = static_cast<int8_t>(static_cast<int>(256 * u(rng)) - 128);
        m.flags = static_cast<uint8_t>(static_cast<int>(32 * u(rng)) & ~kPointFlagValid);
        if (u(rng) >= density) continue;
        m.flags |= kPointFlagValid;
        const float r = u(rng);
        m.idepth = r < 0.7f ? 0.5f + 0.02f * u(rng) : 0.2f + 2.0f * u(rng);
        m.idepth_var = 0.0005f + 0.01f * u(rng);
        if (u(rng) < 0.08f) m.idepth = specials[static_cast<int>(12 * u(rng)) % 12];
        if (u(rng) < 0.08f) m.idepth_var = specials[static_cast<int>(12 * u(rng)) % 12];
      }
      for (bool occlusions : {false, true}) {
        for (bool flush : {false, true}) {
          std::vector<MapPoint> ref(in.size()), got(in.size());
          {
            std::unique_ptr<KernelFpEnvironment> env(flush ? new KernelFpEnvironment : nullptr);
            for (int y = 0; y < h; ++y) {
              for (int x = 0; x < w; ++x) {
                const size_t i = static_cast<size_t>(y) * w + x;
                ref[i] = InRegularizeRegion(x, y, w, h)
                             ? RegularizeWindow(p, MapView{in.data() + i, w}, occlusions)
                             : in[i];
              }
            }
          }
          for (int k = 0; k < num_widths; ++k) {
            {
              std::unique_ptr<KernelFpEnvironment> env(flush ? new KernelFpEnvironment : nullptr);
              RegularizeMap(p, in.data(), got.data(), occlusions, widths[k]);
            }
            for (size_t i = 0; i < in.size(); ++i) {
              ASSERT_TRUE(SameUpToNanPayload(ref[i], got[i]))
                  << w << "x" << h << " trial " << trial << " lanes " << widths[k]
                  << " occlusions " << occlusions << " flush " << flush << " at (" << i % w << ", "
                  << i / w << "): expected " << Describe(ref[i]) << ", got " << Describe(got[i]);
            }
          }
        }
      }
    }
  }
}

// Host-side maps wider than the kernel's maximum (the parallel emulation and
// keyframe creation at 1280x720) take the same row-buffer passes with
// buffers on the heap.
TEST(GradientCheck, MaxGradientWiderThanTheKernelEqualsTheTwoPassDefinition) {
  std::mt19937 rng(5);
  const int w = kMaxWidth + 37;
  const int h = 13;
  std::vector<uint8_t> img(static_cast<size_t>(w) * h);
  for (auto& px : img) px = static_cast<uint8_t>(rng() % 256);
  const std::vector<float> expected = TwoPassMaxGradients(img, w, h);
  for (int band : {1, 2, 5, 8, h}) {
    std::vector<float> banded(img.size(), -1.0f);
    for (int y = 0; y < h; y += band) {
      ComputeMaxGradientsRows(img.data(), w, h, banded.data(), y, std::min(h, y + band));
    }
    ASSERT_EQ(banded, expected) << "bands of " << band << " rows";
  }
}

TEST(GradientCheck, MaxGradientFromRowBuffersEqualsTheTwoPassDefinition) {
  std::mt19937 rng(3);
  for (const auto& size : {std::pair<int, int>{41, 29}, std::pair<int, int>{16, 16}}) {
    const int w = size.first;
    const int h = size.second;
    std::vector<uint8_t> img(static_cast<size_t>(w) * h);
    for (auto& px : img) px = static_cast<uint8_t>(rng() % 256);
    const std::vector<float> expected = TwoPassMaxGradients(img, w, h);

    std::vector<float> whole(img.size());
    ComputeMaxGradients(img.data(), w, h, whole.data());
    // In bands (each band computes the gradient rows it reads itself).
    for (int band : {1, 2, 3, 5, 8}) {
      std::vector<float> banded(img.size(), -1.0f);
      for (int y = 0; y < h; y += band) {
        ComputeMaxGradientsRows(img.data(), w, h, banded.data(), y, std::min(h, y + band));
      }
      ASSERT_EQ(banded, expected) << "bands of " << band << " rows";
    }
    hls::stream<uint8_t> pixels("pixels");
    hls::stream<MapPoint> points("points");
    hls::stream<CheckedPoint> out("out");
    for (uint8_t px : img) pixels.write(px);
    for (size_t i = 0; i < img.size(); ++i) points.write(EmptyMapPoint());
    GradientCheck(SizedParams(w, h), pixels, points, out);
    ASSERT_EQ(out.size(), img.size());
    for (size_t i = 0; i < img.size(); ++i) {
      const CheckedPoint c = out.read();
      ASSERT_EQ(c.x + c.y * w, static_cast<int>(i));
      ASSERT_EQ(c.max_grad, expected[i]) << "row buffers at " << i;
      ASSERT_EQ(whole[i], expected[i]) << "ComputeMaxGradients at " << i;
      // The patch holds the image around the point (0 outside).
      const int x = static_cast<int>(i) % w;
      const int y = static_cast<int>(i) / w;
      KeyframePatch direct;
      ExtractKeyframePatch(img.data(), w, h, x, y, &direct);
      ASSERT_EQ(std::memcmp(&direct, &c.patch, sizeof(KeyframePatch)), 0) << "patch at " << i;
    }
  }
}

TEST(StreamShim, ReadFromAnEmptyStreamAbortsWithItsName) {
  EXPECT_DEATH(
      {
        hls::stream<int> s("my_fifo");
        s.read();
      },
      "my_fifo.*empty");
}

TEST(StreamShim, LeftoversAreReported) {
  hls::StreamAudit audit;
  {
    hls::stream<int> drained("drained");
    drained.write(1);
    drained.read();
    hls::stream<int> full("full");
    full.write(1);
    full.write(2);
    EXPECT_EQ(full.size(), 2u);
    EXPECT_FALSE(full.empty());
  }
  EXPECT_EQ(audit.streams_checked(), 2u);
  ASSERT_EQ(audit.leftovers().size(), 1u);
  EXPECT_EQ(audit.leftovers()[0].first, "full");
  EXPECT_EQ(audit.leftovers()[0].second, 2u);
  EXPECT_DEATH(
      {
        hls::StreamAudit* none = nullptr;
        hls::StreamAudit::Current() = none;
        hls::stream<int> s("leaky");
        s.write(3);
      },
      "leaky.*unread");
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
