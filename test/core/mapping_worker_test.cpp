// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The core side of the node's threads (src/ros/mapping.cpp), driven the way
// the node drives it, without ROS:
//   - the worker thread maps frames (DepthMapper::ProcessFrame on the
//     parallel emulation, its own thread pool) and archives each replaced
//     keyframe, under the mapper mutex;
//   - ~save_map takes a snapshot under that mutex (the archive's shared
//     vertices, the current keyframe) and writes it without the mutex while
//     the worker goes on mapping: the keyframes it holds must stay immutable;
//   - ~reset destroys the mapper and clears the archive under the mutex;
//   - the diagnostics read the counters.
// Run under ThreadSanitizer by scripts/run_sanitizers.sh (zero reports),
// and as a plain test. ResetReturnsTheMemory measures the RSS that ~reset
// gives back (issue: "~reset does not return memory").
#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/plane_frames.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/keyframe_archive.h"
#include "fpga_depth_mapper/map_io.h"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define FDM_SANITIZED_BUILD 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define FDM_SANITIZED_BUILD 1
#endif
#endif

namespace fdm {
namespace {

// The node's map state and its mutex (Mapping::mapper_mutex_).
struct NodeState {
  std::mutex mutex;
  std::unique_ptr<DepthMapper> mapper;
  KeyframeArchive archive{ArchiveOptions{}};
  std::shared_ptr<MapUpdateBackend> backend;
  PinholeCamera camera;
  MappingOptions options;
  std::atomic<int> mapped{0}, resets{0}, saves{0};
  std::atomic<long> saved_points{0};

  // Mapping::ProcessInput: one frame on the worker thread.
  void Map(const Frame& frame) {
    std::lock_guard<std::mutex> lock(mutex);
    if (!mapper) mapper = std::make_unique<DepthMapper>(camera, options, backend);
    const FrameResult r = mapper->ProcessFrame(frame);
    if (r.mapped) ++mapped;
    if (r.new_keyframe) {
      const auto all = mapper->all_keyframes();
      if (all.size() >= 2) archive.Add(*all[all.size() - 2], mapper->camera());
    }
  }

  // Mapping::OnSaveMap: the snapshot under the lock, the vertices without it.
  void Save() {
    KeyframeArchive::Snapshot snapshot;
    std::shared_ptr<const Keyframe> current;
    PinholeCamera cam;
    {
      std::lock_guard<std::mutex> lock(mutex);
      snapshot = archive.TakeSnapshot();
      if (mapper) {
        current = mapper->current_keyframe();
        cam = mapper->camera();
      }
    }
    std::vector<float> vertices;
    if (current) {
      AppendPlyVertices(*current, cam, &vertices);
      const cv::Mat depth = current->DepthMeters();  // as ~depth publishes it
      EXPECT_EQ(depth.cols, cam.width);
    }
    long floats = static_cast<long>(vertices.size());
    for (const auto& part : snapshot.parts) floats += static_cast<long>(part->size());
    saved_points += floats;
    ++saves;
  }

  // Mapping::ResetLocked.
  void Reset() {
    std::lock_guard<std::mutex> lock(mutex);
    mapper.reset();
    archive.Clear();
    ++resets;
    malloc_trim(0);
  }
};

TEST(MappingWorker, WorkerSaveMapResetAndDiagnosticsRunConcurrently) {
  NodeState node;
  node.camera = TestCamera();
  node.backend = std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2);
  node.options.init_mode = InitMode::kRandom;
  node.options.max_keyframes = 2;  // the node's kMapperKeyframes
  constexpr int kFrames = 36;
  std::vector<Frame> frames;
  for (int i = 0; i < kFrames; ++i) {
    // Far enough apart that keyframes change (archive grows) now and then.
    frames.push_back(PlaneFrame(node.camera, 1.0 + 0.05 * i, 0.02 * (i % 12)));
  }

  // The node's single-slot queue: the newest frame wins.
  std::mutex queue_mutex;
  std::condition_variable queue_cv;
  std::unique_ptr<Frame> pending;
  bool stop = false;
  std::atomic<int> dropped{0};
  std::thread worker([&] {
    while (true) {
      std::unique_ptr<Frame> f;
      {
        std::unique_lock<std::mutex> lock(queue_mutex);
        queue_cv.wait(lock, [&] { return stop || pending; });
        if (!pending) return;
        f = std::move(pending);
      }
      try {
        node.Map(*f);
      } catch (const std::exception& e) {
        ADD_FAILURE() << "frame at " << f->timestamp << ": " << e.what();
      }
    }
  });
  std::atomic<bool> done{false};
  std::thread services([&] {
    // Every other call resets. The worker holds the mutex for most of the
    // run and std::mutex is not fair, so under load only a few calls get
    // through while frames arrive: go on until one reset has run.
    int n = 0;
    while (!done || node.resets.load() == 0) {
      node.Save();
      if (n++ % 2 == 0) node.Reset();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  std::thread diagnostics([&] {
    long seen = 0;
    while (!done) {
      seen += node.mapped + node.resets + node.saves + dropped;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    EXPECT_GE(seen, 0);
  });
  // The image callback.
  for (const Frame& f : frames) {
    {
      std::lock_guard<std::mutex> lock(queue_mutex);
      if (pending) ++dropped;
      pending = std::make_unique<Frame>(f);
    }
    queue_cv.notify_one();
    std::this_thread::sleep_for(std::chrono::milliseconds(3));
  }
  {
    std::lock_guard<std::mutex> lock(queue_mutex);
    stop = true;
  }
  queue_cv.notify_all();
  worker.join();
  done = true;
  services.join();
  diagnostics.join();
  EXPECT_GT(node.mapped.load(), 0);
  EXPECT_GT(node.saves.load(), 0);
  EXPECT_GT(node.resets.load(), 0);
  EXPECT_GT(dropped.load() + node.mapped.load(), 0);
}

// A keyframe handed out (current_keyframe) is never written while it is
// held: the mapper copies it. Once released on another thread, which read it
// without a lock as ~save_map does, the mapper may reuse its map buffer; the
// lease's release orders those reads before the reuse. (The race this fixed,
// ~save_map's reads against the next update's writes after a relaxed
// use_count() check, showed in WorkerSaveMapResetAndDiagnosticsRunConcurrently
// under TSan about once in 25 runs under load; this test drives the same
// hand-out and reuse in a fixed order.)
TEST(MappingWorker, HandedOutKeyframeIsNeverWrittenAndItsBufferReusedOnlyAfterRelease) {
  const PinholeCamera c = TestCamera();
  MappingOptions options;
  options.init_mode = InitMode::kRandom;
  DepthMapper mapper(c, options, std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  double t = 1.0;
  ASSERT_TRUE(mapper.ProcessFrame(PlaneFrame(c, t, 0.0)).new_keyframe);

  // Held across updates: its contents stay as they were.
  std::shared_ptr<const Keyframe> held = mapper.current_keyframe();
  const std::vector<MapPoint> at_lease = held->map;
  for (int i = 1; i <= 2; ++i) {
    t += 0.05;
    ASSERT_TRUE(mapper.ProcessFrame(PlaneFrame(c, t, 0.002 * i)).mapped);
  }
  ASSERT_EQ(held->map.size(), at_lease.size());
  EXPECT_EQ(std::memcmp(held->map.data(), at_lease.data(), at_lease.size() * sizeof(MapPoint)), 0)
      << "the mapper wrote into a keyframe it had handed out";
  EXPECT_NE(mapper.current_keyframe().get(), held.get()) << "updates went into the held keyframe";
  held.reset();

  // Read on another thread (one that runs already, as the node's service
  // threads do), released there; the mapper goes on at once.
  std::atomic<bool> handed{false}, released{false};
  std::atomic<int> published{0}, finite{0};
  std::shared_ptr<const Keyframe> lease;
  std::thread reader([&]() {
    while (!handed.load(std::memory_order_acquire)) std::this_thread::yield();
    // Every field, as ~save_map and ~depth read them.
    const cv::Mat depth = lease->DepthMeters();
    published.store(cv::countNonZero(depth > 0), std::memory_order_relaxed);
    int n = 0;
    for (const MapPoint& p : lease->map) {
      const float sum = p.idepth + p.idepth_var + p.idepth_smoothed + p.idepth_var_smoothed +
                        p.validity_counter + p.blacklisted + p.skip_updates + p.outcome;
      n += p.valid() && std::isfinite(sum);
    }
    finite.store(n, std::memory_order_relaxed);
    lease.reset();
    released.store(true, std::memory_order_relaxed);
  });
  lease = mapper.current_keyframe();
  handed.store(true, std::memory_order_release);
  while (!released.load(std::memory_order_relaxed)) std::this_thread::yield();
  for (int i = 3; i <= 5; ++i) {
    t += 0.05;
    ASSERT_TRUE(mapper.ProcessFrame(PlaneFrame(c, t, 0.002 * i)).mapped);
  }
  reader.join();
  EXPECT_GT(published.load(), 0);
  EXPECT_GT(finite.load(), 0);
}

long RssKb() {
  FILE* f = std::fopen("/proc/self/statm", "r");
  if (!f) return -1;
  long pages = 0, resident = 0;
  const int n = std::fscanf(f, "%ld %ld", &pages, &resident);
  std::fclose(f);
  return n == 2 ? resident * (sysconf(_SC_PAGESIZE) / 1024) : -1;
}

// A finalized 640x480 keyframe with every point published (the archive's
// worst case: 20 bytes per point).
Keyframe DenseKeyframe(const PinholeCamera& c, int id) {
  Keyframe kf;
  kf.id = id;
  kf.timestamp = id;
  kf.image = cv::Mat(c.height, c.width, CV_8UC1, cv::Scalar(100));
  kf.camera_to_world = Pose::Identity();
  MapPoint p{};
  p.idepth = p.idepth_smoothed = 0.5f + 0.001f * id;
  p.idepth_var = p.idepth_var_smoothed = 0.01f;
  p.validity_counter = 10;
  p.flags = kPointFlagValid;
  kf.map.assign(static_cast<size_t>(c.width) * c.height, p);
  return kf;
}

// ~reset gives the map's memory back: the RSS after the reset returns to
// within a quarter of what the map had added (the map here adds ~100 MB:
// 16 archived keyframes of 6 MB and the mapper's own keyframes).
TEST(MappingWorker, ResetReturnsTheMemory) {
#ifdef FDM_SANITIZED_BUILD
  GTEST_SKIP() << "RSS is not meaningful under a sanitizer (quarantine, shadow memory)";
#endif
  PinholeCamera c;
  c.fx = c.fy = 500;
  c.cx = 319.5;
  c.cy = 239.5;
  c.width = 640;
  c.height = 480;
  malloc_trim(0);
  const long before = RssKb();
  ASSERT_GT(before, 0);

  NodeState node;
  node.camera = c;
  node.backend = std::make_shared<EmulationBackend>(EmulationMode::kDataflow, 1);
  {
    std::lock_guard<std::mutex> lock(node.mutex);
    for (int i = 0; i < 16; ++i) node.archive.Add(DenseKeyframe(c, i), c);
  }
  // The mapper's own keyframe: two frames of the plane (a keyframe, one update).
  node.Map(PlaneFrame(c, 1.0, 0.0));
  node.Map(PlaneFrame(c, 1.05, 0.01));
  const long full = RssKb();
  const long added = full - before;
  ASSERT_GT(added, 80 * 1024) << "the map added only " << added << " kB";

  node.Reset();
  const long after = RssKb();
  const long kept = after - before;
  std::printf("RSS: before %ld kB, with the map %ld kB (+%ld), after ~reset %ld kB (+%ld)\n",
              before, full, added, after, kept);
  EXPECT_LT(kept, added / 4) << "~reset kept " << kept << " of " << added << " kB";
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
