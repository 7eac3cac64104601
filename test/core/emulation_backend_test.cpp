// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The emulation backend over both modes (dataflow; parallel with 1, 2, 4
// threads): plane scenes are mapped accurately, every mode gives the same
// bytes, the FIFOs drain, bad requests throw and leave map_out untouched.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "fpga_depth_mapper/cycle_simulation.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/hardware_model_worker.h"
#include "fpga_depth_mapper/scan_workload.h"
#include "golden/plane_scene.h"
#include "hw/kernel/kernel_config.h"
#include "hw/kernel/hls_stream_shim.h"
#include "hw/kernel/stream_depths.h"

namespace fdm {
namespace {

struct ModeCase {
  EmulationMode mode;
  int threads;
};

std::string CaseName(const testing::TestParamInfo<ModeCase>& info) {
  return ToString(info.param.mode) + std::to_string(info.param.threads);
}

struct Scene {
  scene::Camera cam;
  ParamBlock params;
  std::vector<uint8_t> keyframe;
  std::vector<uint8_t> frame;
  std::vector<MapPoint> map;
  MapUpdateRequest Request() const {
    MapUpdateRequest r;
    r.params = &params;
    r.map_in = map.data();
    r.keyframe_image = keyframe.data();
    r.frame_image = frame.data();
    return r;
  }
};

Scene MakePlaneScene(int width, int height, float depth, float tx, uint32_t seed) {
  Scene s;
  s.cam = {width, height, 0.8f * width, 0.8f * width, 0.5f * (width - 1), 0.5f * (height - 1)};
  float r[9];
  scene::Identity(r);
  const float t[3] = {tx, 0.01f, 0.0f};
  s.params = scene::Params(s.cam, r, t);
  s.keyframe = scene::KeyframeImage(s.cam, seed);
  s.frame = scene::FrameImage(s.cam, r, t, depth, seed);
  s.map = scene::EmptyMap(s.cam);
  return s;
}

class EmulationModesTest : public testing::TestWithParam<ModeCase> {
 protected:
  std::unique_ptr<EmulationBackend> Backend() const {
    return std::make_unique<EmulationBackend>(GetParam().mode, GetParam().threads);
  }
};

TEST_P(EmulationModesTest, CreatesAccurateDepthOnAPlane) {
  const float depth = 2.0f;
  Scene s = MakePlaneScene(96, 72, depth, 0.2f, 7);
  std::vector<MapPoint> out(s.map.size());
  auto backend = Backend();
  const MapUpdateResult result = backend->Update(s.Request(), out.data());
  EXPECT_EQ(result.backend, "emulation/" + ToString(GetParam().mode));
  EXPECT_EQ(result.stats.magic, kUpdateStatsMagic);
  EXPECT_EQ(result.stats.points_in, 96u * 72u);
  EXPECT_GT(result.modelled_hw_ms, 0.0);
  int valid = 0;
  int accurate = 0;
  for (const MapPoint& p : out) {
    if (!p.valid()) continue;
    ++valid;
    if (std::fabs(p.idepth * depth - 1.0f) < 0.1f) ++accurate;
  }
  EXPECT_EQ(static_cast<uint32_t>(valid), result.stats.valid_points);
  EXPECT_GT(valid, 96 * 72 / 4) << "density too low";
  // One observation at ~9 px disparity (measured: 94 % within 10 %).
  EXPECT_GT(accurate, valid * 9 / 10) << accurate << " of " << valid << " within 10 %";
  EXPECT_GT(result.stats.outcome_counts[static_cast<int>(PointOutcome::kCreated)], 0u);
  EXPECT_GT(result.stats.points_scanned, 0u);
  EXPECT_GT(result.stats.scan_steps, result.stats.points_scanned);
}

TEST_P(EmulationModesTest, ConvergesOverUpdatesOnAPlane) {
  // Eight updates of one keyframe against frames moving away along a
  // diagonal with a slow rotation; the map is fed back each time.
  const float depth = 3.0f;
  const scene::Camera cam{160, 120, 144.0f, 144.0f, 79.5f, 59.5f};
  const std::vector<uint8_t> keyframe = scene::KeyframeImage(cam, 5);
  std::vector<MapPoint> map = scene::EmptyMap(cam);
  auto backend = Backend();
  float first_median = 0.0f;
  std::vector<float> errors;
  for (int k = 0; k < 8; ++k) {
    float r[9];
    scene::SmallRotationY(0.002f * (k + 1), r);
    const float t[3] = {0.04f * (k + 1), 0.016f * (k + 1), 0.012f * (k + 1)};
    const std::vector<uint8_t> frame = scene::FrameImage(cam, r, t, depth, 5);
    ParamBlock p = scene::Params(cam, r, t);
    p.num_frames_tracked_on_keyframe = static_cast<float>(k);
    p.num_mapped_on_keyframe = static_cast<float>(k);
    const MapUpdateRequest request{&p, map.data(), keyframe.data(), frame.data()};
    std::vector<MapPoint> out(map.size());
    backend->Update(request, out.data());
    map = out;
    errors.clear();
    for (const MapPoint& q : map) {
      if (!q.valid()) continue;
      ASSERT_TRUE(std::isfinite(q.idepth) && std::isfinite(q.idepth_var) && q.idepth_var > 0.0f);
      if (q.flags & kPointFlagSmoothed)
        errors.push_back(std::fabs(q.idepth_smoothed * depth - 1.0f));
    }
    std::sort(errors.begin(), errors.end());
    if (k == 0) first_median = errors[errors.size() / 2];
  }
  // Measured: density 0.73, median 0.35 %, 99.96 % within 10 % (first update 1.7 %).
  const float median = errors[errors.size() / 2];
  const size_t within =
      static_cast<size_t>(std::lower_bound(errors.begin(), errors.end(), 0.1f) - errors.begin());
  EXPECT_GT(errors.size(), map.size() * 6 / 10);
  EXPECT_LT(median, 0.006f);
  EXPECT_LT(median, first_median * 0.5f);
  EXPECT_GT(static_cast<double>(within) / errors.size(), 0.995);
}

// The cycle simulation can be switched off (its CPU time is of the order of
// the update's): the map stays the same, the modelled time is then 0.
TEST_P(EmulationModesTest, ModelledHardwareTimeCanBeSwitchedOff) {
  Scene s = MakePlaneScene(64, 48, 2.0f, 0.05f, 3);
  EmulationBackend with(GetParam().mode, GetParam().threads);
  EmulationBackend without(GetParam().mode, GetParam().threads);
  without.set_model_hardware(false);
  std::vector<MapPoint> a(s.map.size()), b(s.map.size());
  const MapUpdateResult ra = with.Update(s.Request(), a.data());
  const MapUpdateResult rb = without.Update(s.Request(), b.data());
  EXPECT_GT(ra.modelled_hw_ms, 0.0);
  EXPECT_EQ(rb.modelled_hw_ms, 0.0);
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MapPoint)), 0);
}

// A backend serves keyframe after keyframe: whatever it keeps from one update
// to the next (the parallel mode reuses the max gradients while the keyframe
// image is unchanged) must never leak into another keyframe's update, even
// when the new keyframe image arrives in the same buffer (a flat patch, then
// a flat left half: no gradient there, so no new depth; stale gradients would
// scan them).
TEST_P(EmulationModesTest, ReusedBackendEqualsAFreshOneAcrossKeyframes) {
  Scene s = MakePlaneScene(96, 64, 2.0f, 0.05f, 3);
  auto reused = Backend();
  std::vector<MapPoint> out(s.map.size()), fresh_out(s.map.size());
  for (int step = 0; step < 4; ++step) {
    for (int y = 0; y < 64; ++y) {
      for (int x = 0; x < 96; ++x) {
        const bool flat = (step == 2 && x >= 40 && x < 56 && y >= 20 && y < 36) ||
                          (step == 3 && x < 48);
        if (flat) s.keyframe[static_cast<size_t>(y) * 96 + x] = 128;
      }
    }
    reused->Update(s.Request(), out.data());
    Backend()->Update(s.Request(), fresh_out.data());
    ASSERT_EQ(std::memcmp(out.data(), fresh_out.data(), out.size() * sizeof(MapPoint)), 0)
        << "step " << step;
  }
}

// The handed-out workload is the per-point one of RecordScanWorkload, also
// when it was recorded into a recycled buffer (the parallel mode does not
// clear it: every point is written). A textured keyframe (scans), then two
// flat ones (no scan anywhere), so that the buffers trade places and a flat
// update records into the textured one's (a point left unwritten would keep
// its steps).
TEST_P(EmulationModesTest, HandedOutWorkloadEqualsTheRecordedOneInRecycledBuffers) {
  Scene textured = MakePlaneScene(64, 48, 2.0f, 0.05f, 5);
  Scene flat = textured;
  std::fill(flat.keyframe.begin(), flat.keyframe.end(), 128);
  EmulationBackend backend(GetParam().mode, GetParam().threads);
  backend.set_defer_hardware_model(true);
  std::vector<MapPoint> out(textured.map.size());
  uint64_t scanned_total = 0;
  for (int update = 0; update < 6; ++update) {
    const Scene& s = update % 3 == 0 ? textured : flat;
    MapUpdateResult r = backend.Update(s.Request(), out.data());
    ASSERT_NE(r.workload, nullptr);
    const ScanWorkload expected = RecordScanWorkload(s.Request(), 1);
    EXPECT_EQ(r.workload->width, expected.width);
    EXPECT_EQ(r.workload->height, expected.height);
    EXPECT_EQ(r.workload->steps, expected.steps) << "update " << update;
    EXPECT_EQ(r.workload->scanned, expected.scanned) << "update " << update;
    scanned_total += expected.scanned_points();
    if (update % 3 != 0) EXPECT_EQ(expected.scanned_points(), 0u);
    r.workload.reset();  // back to the backend's pool for a later update
  }
  EXPECT_GT(scanned_total, 0u);
}

// Deferred (the node): the workload is handed out instead of simulated; the
// map is the same, and simulating the workload later gives exactly the
// inline figure, also on its own thread (HardwareModelWorker). A released
// workload's buffer is recycled without changing the next update's figure.
TEST_P(EmulationModesTest, DeferredModelHandsOutTheSameWorkload) {
  Scene s = MakePlaneScene(64, 48, 2.0f, 0.05f, 3);
  EmulationBackend inline_model(GetParam().mode, GetParam().threads);
  EmulationBackend deferred(GetParam().mode, GetParam().threads);
  deferred.set_defer_hardware_model(true);
  HardwareModelWorker worker(false);
  std::vector<MapPoint> a(s.map.size()), b(s.map.size());
  for (int update = 0; update < 3; ++update) {
    const MapUpdateResult ra = inline_model.Update(s.Request(), a.data());
    const MapUpdateResult rb = deferred.Update(s.Request(), b.data());
    ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(MapPoint)), 0);
    EXPECT_EQ(ra.workload, nullptr);
    ASSERT_NE(rb.workload, nullptr);
    EXPECT_EQ(rb.modelled_hw_ms, 0.0);
    ASSERT_GT(ra.modelled_hw_ms, 0.0);
    EXPECT_EQ(ModelledHardwareMs(*rb.workload), ra.modelled_hw_ms);
    worker.Submit(100.0 + update, rb.workload);
    ASSERT_TRUE(worker.WaitIdle(60.0));
    const HardwareModelWorker::Figure f = worker.latest();
    ASSERT_TRUE(f.valid);
    EXPECT_EQ(f.key, 100.0 + update);
    EXPECT_EQ(f.ms, ra.modelled_hw_ms);
    s.map = a;  // the next update refines this one's map
  }
  EXPECT_EQ(worker.counts().modelled, 3u);
  EXPECT_EQ(worker.counts().failed, 0u);
  // Off wins over deferred: no workload, no figure.
  deferred.set_model_hardware(false);
  const MapUpdateResult off = deferred.Update(s.Request(), b.data());
  EXPECT_EQ(off.workload, nullptr);
  EXPECT_EQ(off.modelled_hw_ms, 0.0);
}

TEST_P(EmulationModesTest, FifosAreEmptyAfterEveryUpdate) {
  Scene s = MakePlaneScene(64, 48, 2.0f, 0.05f, 3);
  std::vector<MapPoint> out(s.map.size());
  auto backend = Backend();
  hls::StreamAudit audit;
  backend->Update(s.Request(), out.data());
  s.map = out;
  backend->Update(s.Request(), out.data());
  if (GetParam().mode != EmulationMode::kParallel) {
    EXPECT_EQ(audit.streams_checked(), 2u * kNumChannels) << "the top's channels were not audited";
  }
  EXPECT_TRUE(audit.leftovers().empty()) << audit.leftovers().front().first;
}

TEST_P(EmulationModesTest, BadRequestsThrowAndLeaveMapOutUntouched) {
  Scene s = MakePlaneScene(64, 48, 2.0f, 0.05f, 3);
  auto backend = Backend();
  MapPoint marker = EmptyMapPoint();
  marker.idepth = 42.0f;
  std::vector<MapPoint> out(s.map.size(), marker);
  auto expect_rejected = [&](const ParamBlock& bad, const char* what) {
    MapUpdateRequest r = s.Request();
    r.params = &bad;
    try {
      backend->Update(r, out.data());
      ADD_FAILURE() << what << ": no exception";
    } catch (const MapUpdateError& e) {
      EXPECT_NE(std::string(e.what()).find("invalid map update request"), std::string::npos);
    }
    for (const MapPoint& p : out) ASSERT_EQ(p.idepth, 42.0f) << what << ": map_out touched";
  };
  ParamBlock bad = s.params;
  bad.t[1] = std::nanf("");
  expect_rejected(bad, "non-finite translation");
  bad = s.params;
  bad.r[4] = INFINITY;
  expect_rejected(bad, "non-finite rotation");
  bad = s.params;
  bad.fx = 0.0f;
  expect_rejected(bad, "zero focal length");
  bad = s.params;
  // One pixel wider than the backend serves: the design point for dataflow
  // and concurrent, the software limit for parallel.
  bad.width = static_cast<uint32_t>(
      (backend->size_limit() == ImageSizeLimit::kSoftware ? kMaxSoftwareWidth : kMaxWidth) + 1);
  expect_rejected(bad, "too wide");
  bad = s.params;
  bad.height = 8;
  expect_rejected(bad, "too low");
  bad = s.params;
  bad.magic = 0;
  expect_rejected(bad, "magic");
  bad = s.params;
  bad.max_epl_length_crop = 500.0f;
  expect_rejected(bad, "scan longer than the kernel's bound");

  MapUpdateRequest r = s.Request();
  r.frame_image = nullptr;
  EXPECT_THROW(backend->Update(r, out.data()), MapUpdateError);
  r = s.Request();
  EXPECT_THROW(backend->Update(r, nullptr), MapUpdateError);
  std::vector<MapPoint> same = s.map;
  r.map_in = same.data();
  EXPECT_THROW(backend->Update(r, same.data()), MapUpdateError);
}

INSTANTIATE_TEST_SUITE_P(Modes, EmulationModesTest,
                         testing::Values(ModeCase{EmulationMode::kDataflow, 1},
                                         ModeCase{EmulationMode::kConcurrent, 1},
                                         ModeCase{EmulationMode::kParallel, 1},
                                         ModeCase{EmulationMode::kParallel, 2},
                                         ModeCase{EmulationMode::kParallel, 4}),
                         CaseName);

TEST(EmulationModeNames, ParseAndPrint) {
  EXPECT_EQ(ParseEmulationMode("dataflow"), EmulationMode::kDataflow);
  EXPECT_EQ(ParseEmulationMode("parallel"), EmulationMode::kParallel);
  EXPECT_EQ(ParseEmulationMode("concurrent"), EmulationMode::kConcurrent);
  EXPECT_EQ(ToString(EmulationMode::kConcurrent), "concurrent");
  EXPECT_EQ(ToString(EmulationMode::kDataflow), "dataflow");
  EXPECT_THROW(ParseEmulationMode("fast"), std::invalid_argument);
  EXPECT_EQ(ToString(EmulationMode::kParallel), "parallel");
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
