// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/depth_mapper.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/plane_frames.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/thread_pool.h"

namespace fdm {
namespace {

std::shared_ptr<MapUpdateBackend> Emulation() {
  return std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
}

// Fault injection: a backend whose updates fail after writing garbage into
// the output buffer (as a hardware timeout might).
class FailingBackend : public MapUpdateBackend {
 public:
  std::string Name() const override { return "failing"; }
  MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) override {
    std::memset(map_out, 0xAB, sizeof(MapPoint) * request.params->width * request.params->height);
    throw std::runtime_error("injected failure");
  }
};

// Everything observable about the mapper's state.
struct Snapshot {
  size_t keyframes = 0;
  int id = -1, num_mapped = 0, num_tracked = 0;
  std::vector<MapPoint> map;
  explicit Snapshot(const DepthMapper& m) {
    keyframes = m.all_keyframes().size();
    if (auto kf = m.current_keyframe()) {
      id = kf->id;
      num_mapped = kf->num_mapped;
      num_tracked = kf->num_frames_tracked;
      map = kf->map;
    }
  }
  bool operator==(const Snapshot& o) const {
    return keyframes == o.keyframes && id == o.id && num_mapped == o.num_mapped &&
           num_tracked == o.num_tracked && map.size() == o.map.size() &&
           std::memcmp(map.data(), o.map.data(), map.size() * sizeof(MapPoint)) == 0;
  }
};

template <typename F>
void ExpectInvalid(F f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no exception (expected one mentioning '" << needle << "')";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(DepthMapperTest, ConstructorRejectsBadCameraOptionsAndBackend) {
  PinholeCamera c = TestCamera();
  c.fx = 0;
  ExpectInvalid([&] { DepthMapper(c, MappingOptions(), Emulation()); }, "fx");
  c = TestCamera();
  c.distortion.k1 = 0.1;
  ExpectInvalid([&] { DepthMapper(c, MappingOptions(), Emulation()); }, "undistorted");
  ExpectInvalid([&] { DepthMapper(TestCamera(), MappingOptions(), nullptr); }, "backend");
  MappingOptions o;
  o.kf_dist_weight = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid([&] { DepthMapper(TestCamera(), o, Emulation()); }, "kf_dist_weight");
  EXPECT_THROW(ParseInitMode("zero"), std::invalid_argument);
  EXPECT_EQ(ParseInitMode(ToString(InitMode::kRandom)), InitMode::kRandom);
}

TEST(DepthMapperTest, BadInputThrowsAndLeavesTheStateUnchanged) {
  const PinholeCamera c = TestCamera();
  DepthMapper mapper(c, MappingOptions(), Emulation());
  EXPECT_TRUE(mapper.ProcessFrame(PlaneFrame(c, 1.0, 0.0)).new_keyframe);
  EXPECT_TRUE(mapper.ProcessFrame(PlaneFrame(c, 1.1, 0.02)).mapped);
  const Snapshot before(mapper);

  Frame f = PlaneFrame(c, 1.2, 0.04);
  Frame wrong_size = f;
  wrong_size.image = cv::Mat(c.height, c.width - 1, CV_8UC1, cv::Scalar(0));
  ExpectInvalid([&] { mapper.ProcessFrame(wrong_size); }, "127x96");
  Frame wrong_type = f;
  wrong_type.image = cv::Mat(c.height, c.width, CV_8UC3, cv::Scalar(0, 0, 0));
  ExpectInvalid([&] { mapper.ProcessFrame(wrong_type); }, "CV_8UC1");
  Frame empty = f;
  empty.image = cv::Mat();
  ExpectInvalid([&] { mapper.ProcessFrame(empty); }, "empty");
  Frame nan_pose = f;
  nan_pose.camera_to_world.translation().x() = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid([&] { mapper.ProcessFrame(nan_pose); }, "non-finite");
  Frame bad_rotation = f;
  bad_rotation.camera_to_world.linear() *= 2.0;
  ExpectInvalid([&] { mapper.ProcessFrame(bad_rotation); }, "orthonormal");
  Frame repeated = f;
  repeated.timestamp = 1.1;
  ExpectInvalid([&] { mapper.ProcessFrame(repeated); }, "stale");
  Frame older = f;
  older.timestamp = 0.5;  // back by 0.6 s < 1 s: stale, not a reset
  ExpectInvalid([&] { mapper.ProcessFrame(older); }, "stale");
  Frame nan_time = f;
  nan_time.timestamp = std::numeric_limits<double>::quiet_NaN();
  ExpectInvalid([&] { mapper.ProcessFrame(nan_time); }, "not finite");
  EXPECT_TRUE(Snapshot(mapper) == before);

  // And the mapper goes on as if nothing happened.
  const FrameResult r = mapper.ProcessFrame(f);
  EXPECT_TRUE(r.mapped);
  EXPECT_EQ(mapper.current_keyframe()->num_mapped, before.num_mapped + 1);
}

TEST(DepthMapperTest, FailedUpdateNeverDestroysTheKeyframe) {
  const PinholeCamera c = TestCamera();
  auto failing = std::make_shared<FailingBackend>();
  MappingOptions o;
  o.init_mode = InitMode::kRandom;  // a keyframe with content
  DepthMapper mapper(c, o, failing);
  mapper.ProcessFrame(PlaneFrame(c, 1.0, 0.0));
  const Snapshot before(mapper);
  ASSERT_GT(mapper.current_keyframe()->CountValid(), 0);
  EXPECT_THROW(mapper.ProcessFrame(PlaneFrame(c, 1.1, 0.02)), std::runtime_error);
  EXPECT_TRUE(Snapshot(mapper) == before);
  // The failed frame's timestamp was not taken: it may come again.
  EXPECT_THROW(mapper.ProcessFrame(PlaneFrame(c, 1.1, 0.02)), std::runtime_error);
}

TEST(DepthMapperTest, JumpBackInTimeResets) {
  const PinholeCamera c = TestCamera();
  DepthMapper mapper(c, MappingOptions(), Emulation());
  mapper.ProcessFrame(PlaneFrame(c, 10.0, 0.0));
  mapper.ProcessFrame(PlaneFrame(c, 10.1, 0.02));
  const FrameResult r = mapper.ProcessFrame(PlaneFrame(c, 2.0, 0.0));  // bag loop
  EXPECT_TRUE(r.reset);
  EXPECT_TRUE(r.new_keyframe);
  EXPECT_EQ(mapper.all_keyframes().size(), 1u);
  EXPECT_DOUBLE_EQ(mapper.current_keyframe()->timestamp, 2.0);
  EXPECT_FALSE(mapper.ProcessFrame(PlaneFrame(c, 2.1, 0.02)).reset);
}

TEST(DepthMapperTest, InitializationModes) {
  const PinholeCamera c = TestCamera();
  {
    DepthMapper mapper(c, MappingOptions(), Emulation());  // kEmpty
    mapper.ProcessFrame(PlaneFrame(c, 1.0, 0.0));
    EXPECT_EQ(mapper.current_keyframe()->CountValid(), 0);
    EXPECT_EQ(mapper.current_keyframe()->mean_idepth, 0.0);
  }
  {
    MappingOptions o;
    o.init_mode = InitMode::kRandom;
    DepthMapper mapper(c, o, Emulation());
    mapper.ProcessFrame(PlaneFrame(c, 1.0, 0.0));
    const auto kf = mapper.current_keyframe();
    EXPECT_GT(kf->CountValid(), c.width * c.height / 4);
    for (const MapPoint& p : kf->map) {
      if (!p.valid()) continue;
      EXPECT_GE(p.idepth, 0.5f);
      EXPECT_LE(p.idepth, 1.5f);
      EXPECT_EQ(p.validity_counter, 20.0f);
    }
  }
  {
    MappingOptions o;
    o.init_mode = InitMode::kGroundTruth;
    DepthMapper mapper(c, o, Emulation());
    Frame f = PlaneFrame(c, 1.0, 0.0);
    ExpectInvalid([&] { mapper.ProcessFrame(f); }, "gt_depth");
    EXPECT_EQ(mapper.current_keyframe(), nullptr);
    f.gt_depth = cv::Mat(c.height, c.width, CV_32FC1, cv::Scalar(kPlaneDepth));
    f.gt_depth.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
    mapper.ProcessFrame(f);
    const auto kf = mapper.current_keyframe();
    EXPECT_EQ(kf->CountValid(), c.width * c.height - 1);
    EXPECT_NEAR(kf->mean_idepth, 1 / kPlaneDepth, 1e-6);
  }
}

TEST(DepthMapperTest, HandedOutKeyframesNeverChange) {
  const PinholeCamera c = TestCamera();
  DepthMapper mapper(c, MappingOptions(), Emulation());
  mapper.ProcessFrame(PlaneFrame(c, 1.0, 0.0));
  mapper.ProcessFrame(PlaneFrame(c, 1.1, 0.02));
  const std::shared_ptr<const Keyframe> held = mapper.current_keyframe();
  const Snapshot before(mapper);
  ASSERT_TRUE(mapper.ProcessFrame(PlaneFrame(c, 1.2, 0.04)).mapped);
  EXPECT_EQ(held->num_mapped, before.num_mapped);
  EXPECT_EQ(std::memcmp(held->map.data(), before.map.data(), before.map.size() * sizeof(MapPoint)),
            0);
  EXPECT_EQ(mapper.current_keyframe()->num_mapped, before.num_mapped + 1);
  EXPECT_NE(mapper.current_keyframe().get(), held.get());
  mapper.Finish();
  EXPECT_FALSE(held->finalized);
  EXPECT_TRUE(mapper.current_keyframe()->finalized);
}

TEST(DepthMapperTest, MaxKeyframesBoundsTheStore) {
  const PinholeCamera c = TestCamera();
  MappingOptions o;
  o.max_keyframes = 1;
  DepthMapper mapper(c, o, Emulation());
  int new_keyframes = 0;
  for (int i = 0; i < 24; ++i) {
    new_keyframes += mapper.ProcessFrame(PlaneFrame(c, 1.0 + 0.05 * i, 0.02 * i)).new_keyframe;
  }
  EXPECT_GE(new_keyframes, 2);
  ASSERT_EQ(mapper.all_keyframes().size(), 1u);
  EXPECT_EQ(mapper.all_keyframes().front(), mapper.current_keyframe());
  o.max_keyframes = -1;
  EXPECT_THROW(mapper.SetOptions(o), std::invalid_argument);
}

// MappingOptions::threads runs keyframe creation's filters on a pool: every
// keyframe (finalized and propagated) is byte-identical at 1, 2 and 3.
TEST(DepthMapperTest, KeyframesAreByteIdenticalAtAnyFilterThreadCount) {
  const PinholeCamera c = TestCamera();
  std::vector<std::vector<MapPoint>> reference;
  for (int threads : {1, 2, 3}) {
    MappingOptions o;
    o.threads = threads;
    DepthMapper mapper(c, o, Emulation());
    for (int i = 0; i < 24; ++i) mapper.ProcessFrame(PlaneFrame(c, 1.0 + 0.05 * i, 0.02 * i));
    mapper.Finish();
    const auto kfs = mapper.all_keyframes();
    ASSERT_GE(kfs.size(), 2u);
    if (reference.empty()) {
      for (const auto& kf : kfs) reference.push_back(kf->map);
      continue;
    }
    ASSERT_EQ(kfs.size(), reference.size()) << threads << " threads";
    for (size_t k = 0; k < kfs.size(); ++k) {
      ASSERT_EQ(kfs[k]->map.size(), reference[k].size());
      EXPECT_EQ(std::memcmp(kfs[k]->map.data(), reference[k].data(),
                            reference[k].size() * sizeof(MapPoint)),
                0)
          << "keyframe " << k << ", " << threads << " threads";
    }
  }
  MappingOptions o;
  o.threads = 0;
  ExpectInvalid([&] { DepthMapper(c, o, Emulation()); }, "threads");
}

TEST(DepthMapperTest, TrackerAndFiltersShareTheBackendsPool) {
  // A backend with a pool of options.threads: the mapper's filters and its
  // tracker run on it (no second pool); another count: a pool of their own.
  for (int threads : {2, 3}) {
    auto backend = std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
    const std::shared_ptr<ThreadPool> pool = backend->thread_pool();
    ASSERT_TRUE(pool);
    const long before = pool.use_count();
    MappingOptions o;
    o.pose_mode = PoseMode::kTrack;
    o.init_mode = InitMode::kRandom;
    o.threads = threads;
    o.tracker.threads = threads;
    DepthMapper mapper(TestCamera(), o, backend);
    EXPECT_EQ(pool.use_count(), threads == 2 ? before + 2 : before) << threads << " threads";
    o.threads = 1;  // SetOptions: no pool for the mapper, the tracker's own of 2
    o.tracker.threads = 2;
    mapper.SetOptions(o);
    EXPECT_EQ(pool.use_count(), before) << threads << " threads";
  }
  EXPECT_FALSE(EmulationBackend(EmulationMode::kDataflow).thread_pool());
}

TEST(DepthMapperTest, TrackModeIsByteIdenticalAtAnyThreadCount) {
  // The tracker's blocks, its reference's row bands on the mapper's pool and
  // its kept buffers: the same poses and maps at 1, 2 and 3 threads (level 0
  // tracked too, so that the 128x96 frames give several blocks of points).
  const PinholeCamera c = TestCamera();
  std::vector<Pose> reference_poses;
  std::vector<std::vector<MapPoint>> reference_maps;
  for (int threads : {1, 2, 3}) {
    MappingOptions o;
    o.pose_mode = PoseMode::kTrack;
    o.init_mode = InitMode::kRandom;
    o.threads = threads;
    o.tracker.threads = threads;
    o.tracker.min_level = 0;
    DepthMapper mapper(c, o, Emulation());
    std::vector<Pose> poses;
    int tracked = 0;
    for (int i = 0; i < 16; ++i) {
      const FrameResult r = mapper.ProcessFrame(PlaneFrame(c, 1.0 + 0.05 * i, 0.01 * i));
      poses.push_back(r.camera_to_world);
      tracked += r.pose_outcome == PoseOutcome::kTracked ? 1 : 0;
      if (i > 0) EXPECT_TRUE(r.tracking_ran) << "frame " << i;
    }
    EXPECT_GT(tracked, 10) << threads << " threads";
    mapper.Finish();
    const auto kfs = mapper.all_keyframes();
    if (reference_poses.empty()) {
      reference_poses = poses;
      for (const auto& kf : kfs) reference_maps.push_back(kf->map);
      continue;
    }
    for (size_t i = 0; i < poses.size(); ++i) {
      EXPECT_EQ(std::memcmp(poses[i].matrix().data(), reference_poses[i].matrix().data(),
                            16 * sizeof(double)),
                0)
          << "frame " << i << ", " << threads << " threads";
    }
    ASSERT_EQ(kfs.size(), reference_maps.size()) << threads << " threads";
    for (size_t k = 0; k < kfs.size(); ++k) {
      ASSERT_EQ(kfs[k]->map.size(), reference_maps[k].size());
      EXPECT_EQ(std::memcmp(kfs[k]->map.data(), reference_maps[k].data(),
                            reference_maps[k].size() * sizeof(MapPoint)),
                0)
          << "keyframe " << k << ", " << threads << " threads";
    }
  }
}

TEST(DepthMapperTest, EmptyStartConvergesOnAPlaneAndMakesKeyframes) {
  const PinholeCamera c = TestCamera();
  DepthMapper mapper(c, MappingOptions(), Emulation());
  int new_keyframes = 0, updates = 0;
  for (int i = 0; i < 24; ++i) {
    const FrameResult r = mapper.ProcessFrame(PlaneFrame(c, 1.0 + 0.05 * i, 0.02 * i));
    new_keyframes += r.new_keyframe ? 1 : 0;
    updates += r.mapped ? 1 : 0;
    if (r.mapped) {
      EXPECT_GT(r.update.stats.magic, 0u);
      EXPECT_GE(r.point_usage, 0.0);
      EXPECT_LE(r.point_usage, 1.0);
    }
    if (r.new_keyframe && i > 0) {
      EXPECT_GT(r.propagated_points, 0) << "frame " << i;
    }
  }
  mapper.Finish();
  EXPECT_GE(new_keyframes, 2);  // the first one and at least one by selection
  EXPECT_EQ(updates + new_keyframes, 24);
  const auto kfs = mapper.all_keyframes();
  for (const auto& kf : kfs) {
    EXPECT_TRUE(kf->finalized);
    if (kf != kfs.back()) {
      EXPECT_GE(kf->num_mapped, MappingOptions().min_updates_per_keyframe);
    }
    // Metric and never rescaled: the plane is at 2 m.
    const cv::Mat d = kf->DepthMeters();
    int n = 0, good = 0;
    for (int y = 0; y < d.rows; ++y)
      for (int x = 0; x < d.cols; ++x) {
        const float v = d.at<float>(y, x);
        if (!std::isfinite(v)) continue;
        ++n;
        good += std::abs(v - kPlaneDepth) < 0.1 * kPlaneDepth ? 1 : 0;
      }
    std::printf("keyframe %d: %d updates, %d points, %d within 10%%\n", kf->id, kf->num_mapped, n,
                good);
    EXPECT_GT(n, c.width * c.height / 10) << "keyframe " << kf->id;
    EXPECT_GT(good, 0.9 * n) << "keyframe " << kf->id;
  }
}

// LSD-SLAM's mapping is scale-free: it normalizes every keyframe to mean
// inverse depth 1, and its length-carrying thresholds (MAX_VAR, REG_DIST_VAR,
// MIN_DEPTH, ...) are meant in that scale. The metric mapper expresses them in
// the keyframe's scale, so the same images with the world scaled by 4 (a
// power of two: every scaling is exact in floating point) must give the same
// maps with every inverse depth / 4 and every variance / 16, bit for bit.
TEST(DepthMapperTest, ScalingTheWorldScalesTheMapsExactly) {
  const PinholeCamera c = TestCamera();
  std::vector<std::vector<std::shared_ptr<const Keyframe>>> runs;
  for (const double k : {1.0, 4.0}) {
    MappingOptions o;
    o.init_mode = InitMode::kGroundTruth;
    o.var_gt_init_initial = static_cast<float>(MappingOptions().var_gt_init_initial / (k * k));
    DepthMapper mapper(c, o, Emulation());
    for (int i = 0; i < 24; ++i) {
      Frame f = PlaneFrame(c, 1.0 + 0.05 * i, 0.02 * i);  // the images do not change with k
      f.camera_to_world.translation() *= k;
      if (i == 0) f.gt_depth = cv::Mat(c.height, c.width, CV_32FC1, cv::Scalar(kPlaneDepth * k));
      mapper.ProcessFrame(f);
    }
    mapper.Finish();
    runs.push_back(mapper.all_keyframes());
  }
  ASSERT_EQ(runs[0].size(), runs[1].size());
  ASSERT_GE(runs[0].size(), 2u);
  for (size_t j = 0; j < runs[0].size(); ++j) {
    const Keyframe &a = *runs[0][j], &b = *runs[1][j];
    EXPECT_EQ(a.timestamp, b.timestamp);
    ASSERT_EQ(a.map.size(), b.map.size());
    int valid = 0, differ = 0;
    for (size_t i = 0; i < a.map.size(); ++i) {
      const MapPoint &p = a.map[i], &q = b.map[i];
      valid += p.valid() ? 1 : 0;
      const bool same = p.flags == q.flags && p.outcome == q.outcome &&
                        p.validity_counter == q.validity_counter &&
                        p.blacklisted == q.blacklisted && p.skip_updates == q.skip_updates &&
                        (!p.valid() || (q.idepth == p.idepth / 4 && q.idepth_var == p.idepth_var / 16 &&
                                        q.idepth_smoothed == p.idepth_smoothed / 4 &&
                                        q.idepth_var_smoothed == p.idepth_var_smoothed / 16));
      differ += same ? 0 : 1;
    }
    EXPECT_GT(valid, c.width * c.height / 10) << "keyframe " << j;
    EXPECT_EQ(differ, 0) << "keyframe " << j << ": points that are not the scaled copy, of "
                         << valid << " valid";
  }
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
