// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// End to end: a rendered sequence (tools/lib/renderer.h) through the whole
// keyframe pipeline with the emulation backend, default parameters, metric
// ground-truth poses, the first keyframe starting empty, no ground-truth
// depth used; the final state of every keyframe is scored against the
// rendered depth (tools/lib/depth_evaluation.h). Issue 3's targets are for
// 640x480; this runs at 320x240 to stay fast, with some margin.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "lib/depth_evaluation.h"
#include "lib/renderer.h"

namespace fdm {
namespace {

struct SceneCase {
  std::string scene;
  int frames;
  double min_density;       // pooled; LSD-SLAM's own density on such scenes (issue 3)
  double max_median_error;  // pooled
};

struct Outcome {
  DepthErrorStats pooled, first;
  size_t keyframes = 0;
  double seconds = 0;
};

// The keyframes' final maps of a rendered sequence mapped with `backend`.
std::vector<std::vector<MapPoint>> MapSequence(const std::string& scene, int frames, int width,
                                               int height,
                                               std::shared_ptr<MapUpdateBackend> backend) {
  const double fps = 30;
  const render::SceneSetup setup = render::BuildScene(scene, 1, frames / fps);
  const PinholeCamera camera = render::DefaultCamera(width, height);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, camera, ro);
  DepthMapper mapper(camera, MappingOptions(), backend);
  for (int i = 0; i < frames; ++i) {
    const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, i / fps);
    Frame f;
    f.timestamp = i / fps;
    f.image = rf.image;
    f.camera_to_world = rf.camera_to_world;
    mapper.ProcessFrame(f);
  }
  mapper.Finish();
  std::vector<std::vector<MapPoint>> maps;
  for (const auto& kf : mapper.all_keyframes()) maps.push_back(kf->map);
  return maps;
}

Outcome MapRenderedScene(const std::string& scene, int frames, int width, int height) {
  const double fps = 30;
  const render::SceneSetup setup = render::BuildScene(scene, 1, frames / fps);
  const PinholeCamera camera = render::DefaultCamera(width, height);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, camera, ro);
  DepthMapper mapper(camera, MappingOptions(),
                     std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  std::map<double, cv::Mat> gt;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i) {
    const double t = i / fps;
    const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, t);
    Frame f;
    f.timestamp = t;
    f.image = rf.image;
    f.camera_to_world = rf.camera_to_world;
    mapper.ProcessFrame(f);
    gt[t] = rf.depth;
  }
  mapper.Finish();
  Outcome out;
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  DepthErrorAccumulator pooled;
  const auto kfs = mapper.all_keyframes();
  out.keyframes = kfs.size();
  for (const auto& kf : kfs) {
    pooled.Add(kf->DepthMeters(), gt.at(kf->timestamp));
    if (kf == kfs.front()) out.first = EvaluateDepth(kf->DepthMeters(), gt.at(kf->timestamp));
  }
  out.pooled = pooled.Stats();
  return out;
}

class EndToEndTest : public ::testing::TestWithParam<SceneCase> {};

TEST_P(EndToEndTest, RenderedSequenceMeetsTheTargets) {
  const SceneCase& c = GetParam();
  const Outcome o = MapRenderedScene(c.scene, c.frames, 320, 240);
  std::printf("E2E scene=%s frames=%d keyframes=%zu density=%.4f median_rel=%.5f within10=%.4f "
              "first_kf: density=%.4f median_rel=%.5f within10=%.4f seconds=%.1f\n",
              c.scene.c_str(), c.frames, o.keyframes, o.pooled.density, o.pooled.median_rel_error,
              o.pooled.within10, o.first.density, o.first.median_rel_error, o.first.within10,
              o.seconds);
  EXPECT_GE(o.keyframes, 2u);
  // Targets at 640x480: within10 >= 0.95, median <= 0.005. At half the
  // resolution the disparity per pixel halves, and 30 frames are a short
  // baseline; margins accordingly (the corridor reaches 12 m with forward
  // motion: more). Measured (320x240): room ~0.37 %, desk ~0.34 %, corridor ~1.1 %.
  EXPECT_GE(o.pooled.within10, 0.90);
  EXPECT_LE(o.pooled.median_rel_error, c.max_median_error);
  EXPECT_GE(o.pooled.density, c.min_density);
  // The first keyframe (empty start, metric poses) converges too.
  EXPECT_GE(o.first.within10, 0.85);
  EXPECT_LE(o.first.median_rel_error, 1.5 * c.max_median_error);
  EXPECT_GT(o.first.density, 0.5 * c.min_density);
}

INSTANTIATE_TEST_SUITE_P(Scenes, EndToEndTest,
                         ::testing::Values(SceneCase{"room", 30, 0.41, 0.01},
                                           SceneCase{"desk", 30, 0.23, 0.01},
                                           SceneCase{"corridor", 30, 0.23, 0.015}),
                         [](const ::testing::TestParamInfo<SceneCase>& info) {
                           return info.param.scene;
                         });

// The concurrent emulation (one thread per dataflow process, FIFOs bounded
// at their declared depths) maps a short rendered sequence without deadlock
// and byte-identical to the parallel emulation.
TEST(EndToEndModes, ConcurrentEqualsParallelOnARenderedSequence) {
  const auto concurrent = MapSequence("desk", 8, 320, 240,
                                      std::make_shared<EmulationBackend>(EmulationMode::kConcurrent));
  const auto parallel = MapSequence("desk", 8, 320, 240,
                                    std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  ASSERT_EQ(concurrent.size(), parallel.size());
  ASSERT_GE(concurrent.size(), 1u);
  for (size_t k = 0; k < concurrent.size(); ++k) {
    ASSERT_EQ(concurrent[k].size(), parallel[k].size());
    EXPECT_EQ(std::memcmp(concurrent[k].data(), parallel[k].data(),
                          concurrent[k].size() * sizeof(MapPoint)),
              0)
        << "keyframe " << k;
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
