// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Bit-exactness of the emulation modes (DESIGN.md section 5): dataflow and
// parallel with 1, 2, 4 and 7 threads give byte-identical maps and stats on
// random inputs: random textures, poses (rotation and translation in all
// axes), maps with random valid hypotheses, blacklist and skip counters, and
// odd image sizes; on both datapaths (float, and fixed for seeds from 100).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "fpga_depth_mapper/emulation_backend.h"
#include "golden/plane_scene.h"
#include "hw/kernel/kernel_config.h"

namespace fdm {
namespace {

struct RandomCase {
  ParamBlock params;
  std::vector<uint8_t> keyframe;
  std::vector<uint8_t> frame;
  std::vector<MapPoint> map;
};

// Rotation matrix from a small axis-angle vector (first order, then
// Gram-Schmidt; exactness of the rotation does not matter here).
void SmallRotation(float ax, float ay, float az, float r[9]) {
  float m[9] = {1.0f, -az, ay, az, 1.0f, -ax, -ay, ax, 1.0f};
  auto norm = [](float* v) {
    const float n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (int i = 0; i < 3; ++i) v[i] /= n;
  };
  float* r0 = m;
  float* r1 = m + 3;
  norm(r0);
  const float d = r0[0] * r1[0] + r0[1] * r1[1] + r0[2] * r1[2];
  for (int i = 0; i < 3; ++i) r1[i] -= d * r0[i];
  norm(r1);
  float* r2 = m + 6;
  r2[0] = r0[1] * r1[2] - r0[2] * r1[1];
  r2[1] = r0[2] * r1[0] - r0[0] * r1[2];
  r2[2] = r0[0] * r1[1] - r0[1] * r1[0];
  for (int i = 0; i < 9; ++i) r[i] = m[i];
}

RandomCase MakeRandomCase(uint32_t seed, int width, int height) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  auto uniform = [&](float a, float b) { return a + (b - a) * u01(rng); };
  RandomCase c;
  const scene::Camera cam{width,
                          height,
                          uniform(0.6f, 1.2f) * width,
                          uniform(0.6f, 1.2f) * width,
                          uniform(0.4f, 0.6f) * width,
                          uniform(0.4f, 0.6f) * height};
  float r[9];
  SmallRotation(uniform(-0.03f, 0.03f), uniform(-0.03f, 0.03f), uniform(-0.03f, 0.03f), r);
  const float t[3] = {uniform(-0.15f, 0.15f), uniform(-0.1f, 0.1f), uniform(-0.1f, 0.1f)};
  const float depth = uniform(1.0f, 4.0f);
  c.params = scene::Params(cam, r, t);
  c.params.num_frames_tracked_on_keyframe = static_cast<float>(rng() % 40);
  c.params.num_mapped_on_keyframe = static_cast<float>(rng() % 10);
  if (rng() % 3 == 0) c.params.options &= ~kOptionAllowNegativeIdepths;
  if (rng() % 4 == 0) c.params.options &= ~kOptionSubpixelStereo;
  c.keyframe = scene::KeyframeImage(cam, seed);
  c.frame = scene::FrameImage(cam, r, t, depth, seed);
  // Sprinkle frame noise so matches are not perfect.
  for (auto& px : c.frame) {
    const int v = px + static_cast<int>(rng() % 7) - 3;
    px = static_cast<uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v));
  }
  c.map = scene::EmptyMap(cam);
  for (MapPoint& p : c.map) {
    const uint32_t kind = rng() % 10;
    if (kind < 5) {
      const float id = uniform(0.5f, 1.5f) / depth;
      p = MakeHypothesis(id, uniform(0.0005f, 0.2f), uniform(0.0f, 60.0f));
      p.idepth_smoothed = id * uniform(0.95f, 1.05f);
      p.idepth_var_smoothed = uniform(0.0005f, 0.1f);
      p.skip_updates = static_cast<uint8_t>(rng() % 3 == 0 ? rng() % 4 : 0);
    } else {
      p = EmptyMapPoint();
      p.blacklisted = static_cast<int8_t>(-static_cast<int>(rng() % 4));
    }
    p.flags = static_cast<uint8_t>(p.flags | (rng() % 2 ? kPointFlagSmoothed : 0));
    p.outcome = static_cast<uint8_t>(rng() % static_cast<uint32_t>(PointOutcome::kCount));
  }
  return c;
}

struct Output {
  std::vector<MapPoint> map;
  UpdateStats stats;
};

Output RunUpdate(const RandomCase& c, EmulationMode mode, int threads) {
  EmulationBackend backend(mode, threads);
  MapUpdateRequest r;
  r.params = &c.params;
  r.map_in = c.map.data();
  r.keyframe_image = c.keyframe.data();
  r.frame_image = c.frame.data();
  Output out;
  out.map.assign(c.map.size(), EmptyMapPoint());
  out.stats = backend.Update(r, out.map.data()).stats;
  return out;
}

size_t FirstDifference(const std::vector<MapPoint>& a, const std::vector<MapPoint>& b) {
  for (size_t i = 0; i < a.size(); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(MapPoint)) != 0) return i;
  }
  return a.size();
}

class BitExactTest : public testing::TestWithParam<uint32_t> {};

TEST_P(BitExactTest, AllModesAndThreadCountsGiveIdenticalBytes) {
  const uint32_t seed = GetParam();
  const int sizes[][2] = {{64, 48}, {97, 61}, {131, 77}};
  const int* size = sizes[seed % 3];
  RandomCase c = MakeRandomCase(seed, size[0], size[1]);
  // Seeds from 100 on run the fixed datapath (hw/kernel/datapath.h).
  if (seed >= 100) c.params.options |= kOptionFixedDatapath;
  const Output reference = RunUpdate(c, EmulationMode::kDataflow, 1);
  // The case must exercise the pipeline, not just pass points through.
  EXPECT_GT(reference.stats.points_scanned, 50u);
  EXPECT_GT(reference.stats.outcome_counts[static_cast<int>(PointOutcome::kUpdated)] +
                reference.stats.outcome_counts[static_cast<int>(PointOutcome::kCreated)],
            20u);
  {
    const Output out = RunUpdate(c, EmulationMode::kConcurrent, 1);
    const size_t diff = FirstDifference(reference.map, out.map);
    EXPECT_EQ(diff, reference.map.size()) << "concurrent differs from dataflow at point " << diff;
    EXPECT_EQ(std::memcmp(&reference.stats, &out.stats, sizeof(UpdateStats)), 0)
        << "stats differ, concurrent";
  }
  for (int threads : {1, 2, 4, 7}) {
    const Output out = RunUpdate(c, EmulationMode::kParallel, threads);
    const size_t diff = FirstDifference(reference.map, out.map);
    EXPECT_EQ(diff, reference.map.size())
        << "parallel/" << threads << " differs from dataflow at point " << diff << " (x "
        << diff % size[0] << ", y " << diff / size[0] << ")";
    EXPECT_EQ(std::memcmp(&reference.stats, &out.stats, sizeof(UpdateStats)), 0)
        << "stats differ, parallel/" << threads;
  }
}

INSTANTIATE_TEST_SUITE_P(RandomInputs, BitExactTest, testing::Values(1u, 2u, 3u, 4u, 5u, 6u, 101u,
                                                                   102u, 103u));

class ChainedBitExactTest : public testing::TestWithParam<bool> {};

TEST_P(ChainedBitExactTest, ChainedUpdatesStayIdentical) {
  // Several updates feeding each map back, as the mapper does; float
  // (false) and fixed (true) datapath.
  RandomCase c = MakeRandomCase(11, 80, 60);
  if (GetParam()) c.params.options |= kOptionFixedDatapath;
  std::vector<MapPoint> dataflow_map = c.map;
  std::vector<MapPoint> parallel_map = c.map;
  std::vector<MapPoint> concurrent_map = c.map;
  for (int k = 0; k < 4; ++k) {
    RandomCase step = c;
    step.map = dataflow_map;
    const Output a = RunUpdate(step, EmulationMode::kDataflow, 1);
    step.map = parallel_map;
    const Output b = RunUpdate(step, EmulationMode::kParallel, 3);
    step.map = concurrent_map;
    const Output d = RunUpdate(step, EmulationMode::kConcurrent, 1);
    ASSERT_EQ(FirstDifference(a.map, b.map), a.map.size()) << "update " << k;
    ASSERT_EQ(FirstDifference(a.map, d.map), a.map.size()) << "concurrent, update " << k;
    dataflow_map = a.map;
    parallel_map = b.map;
    concurrent_map = d.map;
    c.params.t[0] *= 1.2f;
  }
}

INSTANTIATE_TEST_SUITE_P(Datapaths, ChainedBitExactTest, testing::Bool());

TEST(BitExact, LargestImageSize) {
  const RandomCase c = MakeRandomCase(21, kMaxWidth, kMaxHeight);
  const Output a = RunUpdate(c, EmulationMode::kDataflow, 1);
  const Output b = RunUpdate(c, EmulationMode::kParallel, 2);
  EXPECT_EQ(FirstDifference(a.map, b.map), a.map.size());
  EXPECT_EQ(std::memcmp(&a.stats, &b.stats, sizeof(UpdateStats)), 0);
  const Output d = RunUpdate(c, EmulationMode::kConcurrent, 1);
  EXPECT_EQ(FirstDifference(a.map, d.map), a.map.size());
  EXPECT_EQ(std::memcmp(&a.stats, &d.stats, sizeof(UpdateStats)), 0);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
