// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Real cameras and real poses:
//   - refine on the real TUM fr3_teddy frames (motion-capture poses, the
//     sensor's depth as ground truth) beats given and meets its figures;
//   - frames the camera cannot map (dark, saturated, no texture) are
//     skipped and counted, and the rest of the run maps as without them;
//   - a keyframe that gets no points is replaced;
//   - offline_mapper never reports an empty map as success;
//   - track on the real teddy frames: a start whose view the first update
//     can search, a trajectory close to the motion capture's, each keyframe
//     written once.
#include <gtest/gtest.h>

#include <climits>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <memory>
#include <string>
#include <filesystem>
#include <system_error>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "lib/depth_evaluation.h"
#include "lib/keyframe_consistency.h"
#include "lib/trajectory_evaluation.h"
#include "lib/renderer.h"
#include "tools/tool_test_util.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;
using namespace testing_util;  // NOLINT(build/namespaces): the tool runners

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string SharedData(const std::string& name) {
  std::error_code ec;
  const fs::path p =
      fs::weakly_canonical(fs::path(FDM_SOURCE_DIR) / ".." / "shared" / "data" / name, ec);
  return ec ? std::string(FDM_SOURCE_DIR) + "/../shared/data/" + name : p.string();
}

std::string TeddyFolder() { return SharedData("tum_fr3_teddy"); }

struct MapRun {
  std::vector<FrameResult> results;
  std::vector<std::shared_ptr<const Keyframe>> keyframes;
  StartReport report;
};

DepthErrorStats Pooled(const std::vector<std::shared_ptr<const Keyframe>>& keyframes,
                       const std::map<double, cv::Mat>& gt) {
  DepthErrorAccumulator acc;
  for (const auto& kf : keyframes) acc.Add(cv::Mat(kf->DepthMeters()), gt.at(kf->timestamp));
  return acc.Stats();
}

MapRun MapTum(const TumDataset& data, PoseMode mode) {
  MappingOptions o;
  o.pose_mode = mode;
  o.threads = 2;
  o.tracker.threads = 2;
  DepthMapper mapper(data.camera(), o, std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  MapRun run;
  for (size_t i = 0; i < data.size(); ++i) {
    Frame f;
    f.timestamp = data.frames()[i].timestamp;
    f.image = data.LoadImage(i);
    f.camera_to_world = data.frames()[i].camera_to_world;
    run.results.push_back(mapper.ProcessFrame(f));
  }
  mapper.Finish();
  run.keyframes = mapper.all_keyframes();
  run.report = mapper.start_report();
  return run;
}

TEST(RealStart, TeddyRefineBeatsGivenOnRealPoses) {
  const std::string folder = TeddyFolder();
  if (!fs::exists(folder + "/rgb.txt")) {
    GTEST_SKIP() << "real data folder " << folder << " not present; skipping";
  }
  const TumDataset data(folder);
  ASSERT_TRUE(data.has_depth());
  std::map<double, cv::Mat> gt;
  for (size_t i = 0; i < data.size(); ++i) gt[data.frames()[i].timestamp] = data.LoadDepth(i);
  const MapRun given = MapTum(data, PoseMode::kGiven);
  const MapRun refine = MapTum(data, PoseMode::kRefine);
  const DepthErrorStats g = Pooled(given.keyframes, gt), r = Pooled(refine.keyframes, gt);
  int initializing = 0, tracked = 0;
  for (const FrameResult& x : refine.results) {
    initializing += x.pose_outcome == PoseOutcome::kInitializing ? 1 : 0;
    tracked += x.pose_outcome == PoseOutcome::kTracked ? 1 : 0;
  }
  std::printf("REAL_START teddy (129 real frames, mocap poses, sensor depth): given median=%.5f "
              "within10=%.4f density=%.4f | refine median=%.5f within10=%.4f density=%.4f "
              "tracked=%d keyframes=%zu\n",
              g.median_rel_error, g.within10, g.density, r.median_rel_error, r.within10,
              r.density, tracked, refine.keyframes.size());
  EXPECT_EQ(initializing, 0);
  EXPECT_GE(tracked, 110);
  // Measured: given 4.02 % / 74.6 % / 0.2234; refine 2.02 % / 85.8 % / 0.2276
  // (offline_mapper + evaluate_depth on the written maps: 3.92 / 75.8 and 1.99 / 86.8).
  EXPECT_LT(r.median_rel_error, g.median_rel_error);
  EXPECT_LT(r.median_rel_error, 0.022);
  EXPECT_GT(r.within10, 0.845);
  EXPECT_GE(r.density, g.density - 0.005);
}

// A handheld camera near its subject (teddy at about 1 m, the room behind):
// the largest disparities run several times the median. At a flow gate of
// 25 px (0.048 focal lengths; the default is 0.03, 16 px) the two-view view came at 137 px of largest disparity, beyond the
// first update's search (the kernel's scan bound, 80 px): the near points
// were mapped wrong and the trajectory was 12 % of the path off. And one of
// the frames between the two views, mapped after the start, became a
// keyframe that the frame's result did not report: keyframes.txt had one
// keyframe twice and lacked the first.
TEST(RealStart, TeddyTrackStartsWithinTheFirstSearchAndWritesEachKeyframeOnce) {
  const std::string folder = TeddyFolder();
  if (!fs::exists(folder + "/rgb.txt")) {
    GTEST_SKIP() << "real data folder " << folder << " not present; skipping";
  }
  if (!ToolBuilt("offline_mapper")) GTEST_SKIP() << "offline_mapper not built next to the test";
  const TempDir dir("real_start_teddy_track");
  // Each keyframe of the SUMMARY once in keyframes.txt, in time order, with
  // its depth PNG; at the old gate too, where a frame between the two views
  // made a keyframe.
  auto run = [&](const std::string& name, std::vector<std::string> extra) {
    const std::string out = dir / name;
    std::vector<std::string> args = {"--dataset", folder, "--out", out, "--poses", "track",
                                     "--threads", "2", "--no-hardware-model", "--no-preview"};
    args.insert(args.end(), extra.begin(), extra.end());
    const ToolRun r = RunTool("offline_mapper", args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    const size_t at = r.output.find(" keyframes=");
    EXPECT_NE(at, std::string::npos) << r.output;
    const int reported = at == std::string::npos ? -1 : std::atoi(r.output.c_str() + at + 11);
    std::ifstream list(out + "/keyframes.txt");
    std::string line;
    std::vector<double> stamps;
    while (std::getline(list, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      double stamp = 0;
      std::string png;
      fields >> stamp >> png;
      stamps.push_back(stamp);
      EXPECT_TRUE(fs::exists(out + "/" + png)) << name << ": " << line;
    }
    EXPECT_EQ(static_cast<int>(stamps.size()), reported) << name;
    for (size_t k = 1; k < stamps.size(); ++k) {
      EXPECT_GT(stamps[k], stamps[k - 1]) << name << ": keyframe " << k;
    }
    return stamps.size();
  };
  run("gate_25px", {"--two-view-min-flow", "0.048"});
  {
    // The mapper itself: every keyframe after the first is reported by the
    // result of the frame that made it (the node archives the keyframe it
    // replaced on that report).
    const TumDataset data(folder);
    MappingOptions o;
    o.pose_mode = PoseMode::kTrack;
    o.init_mode = InitMode::kTwoView;  // as offline_mapper --poses track
    o.two_view.min_median_flow = 0.048;
    o.threads = 2;
    o.tracker.threads = 2;
    DepthMapper mapper(data.camera(), o, std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
    int reported = 0;
    for (size_t i = 0; i < data.size(); ++i) {
      Frame f;
      f.timestamp = data.frames()[i].timestamp;
      f.image = data.LoadImage(i);
      reported += mapper.ProcessFrame(f).new_keyframe ? 1 : 0;
    }
    mapper.Finish();
    EXPECT_EQ(mapper.all_keyframes().size(), static_cast<size_t>(reported) + 1);
  }
  const size_t keyframes = run("track", {});
  const std::string out = dir / "track";
  const TrajectoryEvaluation ate = EvaluateTrajectory(
      ReadTrajectory(out + "/trajectory.txt"), ReadTrajectory(folder + "/groundtruth.txt"), 0.02, true);
  EvaluationOptions eo;
  eo.depth_scale = ate.alignment.scale;
  const ResultEvaluation depth = EvaluateResultFolder(out, folder, eo);
  std::printf("REAL_START teddy track: %zu keyframes, %s | depth after the scale: median=%.5f "
              "within10=%.4f density=%.4f\n",
              keyframes, FormatTrajectoryEvaluation(ate).c_str(),
              depth.overall.median_rel_error, depth.overall.within10, depth.overall.density);
  // Measured: the start at frame 8 (largest disparity 75.6 px), all 129
  // frames in the trajectory, ATE 0.55 % of the 1.59 m path; depth 2.15 % /
  // 82.5 % / 0.224.
  EXPECT_EQ(ate.matched, 129);  // every frame: the frames between the two views too
  EXPECT_LT(ate.ate_share_of_path, 0.015);
  EXPECT_LT(depth.overall.median_rel_error, 0.035);
  EXPECT_GT(depth.overall.within10, 0.78);
}

// EuRoC MH_05's poses (a laser tracker fused with the IMU) are more precise
// than the tracker: refine corrects them for the worse, unless its Gaussian
// prior on the given relative pose holds them (--refine-prior-translation /
// --refine-prior-rotation); with it, consecutive keyframes agree as well as
// with the given poses. Consistency: keyframe k's depth reprojected into
// k+1 with the ground truth, median relative difference over the overlap.
TEST(RealStart, EurocRefineWithThePriorIsNotWorseThanGiven) {
  const std::string folder = SharedData("euroc_mh05");
  if (!fs::exists(folder + "/rgb.txt")) {
    GTEST_SKIP() << "real data folder " << folder << " not present; skipping";
  }
  if (!ToolBuilt("offline_mapper")) GTEST_SKIP() << "offline_mapper not built next to the test";
  const TempDir dir("real_start_euroc");
  auto consistency = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {"--dataset", folder, "--out", dir / name, "--threads", "2",
                                     "--quiet", "--no-hardware-model", "--no-preview"};
    args.insert(args.end(), extra.begin(), extra.end());
    const ToolRun r = RunTool("offline_mapper", args);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return EvaluateFolderConsistency(dir / name, folder).pooled.median_rel_disagreement;
  };
  const double given = consistency("given", {"--poses", "given"});
  const double refine = consistency("refine", {"--poses", "refine"});
  const double prior = consistency("prior", {"--poses", "refine", "--refine-prior-translation",
                                             "0.005", "--refine-prior-rotation", "0.2"});
  std::printf("REAL_START euroc_mh05 keyframe consistency: given %.5f | refine %.5f | refine "
              "with the prior (5 mm, 0.2 deg) %.5f\n", given, refine, prior);
  // Measured: given 0.01779, refine 0.11122, refine with the prior 0.01746.
  EXPECT_LE(prior, given * 1.02);
  EXPECT_LT(prior, refine * 0.5);
}

// The prior's deviations are refused at parse time outside their domain
// (1 / sigma^2 must be finite), as the core refuses them.
TEST(RealStart, OfflineMapperRefusesAPriorOutsideItsDomain) {
  if (!ToolBuilt("offline_mapper")) GTEST_SKIP() << "offline_mapper not built next to the test";
  const TempDir dir("real_start_prior");
  for (const char* flag : {"--refine-prior-translation", "--refine-prior-rotation"}) {
    for (const char* value : {"1e-200", "-0.001", "nan", "1e4"}) {
      const ToolRun r = RunTool("offline_mapper", {"--dataset", dir / "none", "--out", dir / "out",
                                                   "--poses", "refine", flag, value});
      EXPECT_EQ(r.exit_code, 2) << flag << " " << value << ": " << r.output;
      EXPECT_TRUE(Has(r.output, std::string(flag) + ": expected 0 or a number in [1e-6, 1e3]"))
          << r.output;
    }
  }
  MappingOptions o;
  o.refine_prior_rotation_deg = 1e-200;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o.refine_prior_rotation_deg = 0.2;
  EXPECT_NO_THROW(o.Validate());
}

struct Room {
  PinholeCamera camera;
  std::vector<double> stamps;
  std::vector<cv::Mat> images, depths;
  std::vector<Pose> poses;
};

const Room& RoomSequence() {
  static const Room* room = [] {
    auto* s = new Room;
    const double fps = 30;
    const int frames = 60;
    const render::SceneSetup setup = render::BuildScene("room", 1, frames / fps);
    s->camera = render::DefaultCamera(320, 240);
    render::RenderOptions ro;
    ro.threads = 2;
    const render::Renderer renderer(setup.scene, s->camera, ro);
    for (int i = 0; i < frames; ++i) {
      const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, i / fps);
      s->stamps.push_back(1 + i / fps);
      s->images.push_back(rf.image);
      s->depths.push_back(rf.depth);
      s->poses.push_back(rf.camera_to_world);
    }
    return s;
  }();
  return *room;
}

// Frames i in `replaced` get the image `value` (0 black, 255 saturated,
// 128 uniform grey: no texture).
MapRun MapRoom(const std::map<int, int>& replaced, const MappingOptions& base = {}) {
  const Room& room = RoomSequence();
  MappingOptions o = base;
  DepthMapper mapper(room.camera, o, std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  MapRun run;
  for (size_t i = 0; i < room.images.size(); ++i) {
    Frame f;
    f.timestamp = room.stamps[i];
    const auto it = replaced.find(static_cast<int>(i));
    f.image = it == replaced.end()
                  ? room.images[i]
                  : cv::Mat(room.camera.height, room.camera.width, CV_8UC1, cv::Scalar(it->second));
    f.camera_to_world = room.poses[i];
    run.results.push_back(mapper.ProcessFrame(f));
  }
  mapper.Finish();
  run.keyframes = mapper.all_keyframes();
  run.report = mapper.start_report();
  return run;
}

double Density(const MapRun& run) {
  const Room& room = RoomSequence();
  std::map<double, cv::Mat> gt;
  for (size_t i = 0; i < room.stamps.size(); ++i) gt[room.stamps[i]] = room.depths[i];
  return Pooled(run.keyframes, gt).density;
}

TEST(RealStart, DarkAndSaturatedFramesAreSkippedAndTheRestMapsAsWithoutThem) {
  const MapRun clean = MapRoom({});
  std::map<int, int> bad = {{0, 0}};                    // a black first frame (lens cap)
  for (int i = 20; i < 30; ++i) bad[i] = 0;             // 10 black frames mid-run
  for (int i = 35; i < 45; ++i) bad[i] = 255;           // 10 saturated ones
  const MapRun run = MapRoom(bad);
  EXPECT_EQ(run.report.dark, 11);
  EXPECT_EQ(run.report.saturated, 10);
  for (const auto& [i, value] : bad) {
    const FrameResult& r = run.results[i];
    EXPECT_EQ(r.skipped, value == 0 ? FrameSkip::kDark : FrameSkip::kSaturated) << "frame " << i;
    EXPECT_FALSE(r.mapped || r.new_keyframe) << "frame " << i;
  }
  EXPECT_TRUE(run.results[1].new_keyframe);  // the first usable frame starts the map
  const double d_clean = Density(clean), d_bad = Density(run);
  std::printf("REAL_START room 320x240 given: density clean %.4f, with 11 dark and 10 saturated "
              "frames %.4f (keyframes %zu / %zu)\n",
              d_clean, d_bad, clean.keyframes.size(), run.keyframes.size());
  EXPECT_NEAR(d_bad, d_clean, 0.02);
}

TEST(RealStart, AFrameWithoutTextureNeverBecomesAKeyframe) {
  const MapRun run = MapRoom({{0, 128}, {1, 128}});
  EXPECT_EQ(run.results[0].skipped, FrameSkip::kLowTexture);
  EXPECT_EQ(run.results[1].skipped, FrameSkip::kLowTexture);
  EXPECT_TRUE(run.results[2].new_keyframe);
  EXPECT_EQ(run.report.low_texture, 2);
  EXPECT_GT(Density(run), 0.5);
}

TEST(RealStart, AKeyframeWithoutPointsIsReplaced) {
  MappingOptions o;
  o.min_keyframe_valid_points = INT_MAX;  // no keyframe ever has enough: each is replaced
  o.stale_keyframe_updates = 3;
  const MapRun run = MapRoom({}, o);
  // Frame 0 starts the first keyframe, frames 1-3 update it, frame 4 replaces it.
  EXPECT_FALSE(run.results[3].replaced_stale_keyframe);
  EXPECT_TRUE(run.results[4].replaced_stale_keyframe);
  EXPECT_TRUE(run.results[4].new_keyframe);
  EXPECT_GE(run.report.stale_keyframes, 10);
  // Replaced keyframes are dropped, not kept as empty ones.
  EXPECT_LE(static_cast<int>(run.keyframes.size()), run.report.keyframes - run.report.stale_keyframes);
}

TEST(RealStart, StartReportNamesWhyNothingWasMapped) {
  std::map<int, int> dark;
  for (int i = 0; i < 60; ++i) dark[i] = i % 2 ? 0 : 255;
  const MapRun run = MapRoom(dark);
  EXPECT_TRUE(run.keyframes.empty());
  const std::string why = run.report.Explain();
  EXPECT_NE(why.find("every frame was skipped: 30 dark, 30 saturated"), std::string::npos) << why;
}

// offline_mapper: a run that maps nothing exits 1 naming the cause; the
// same data with usable frames exits 0.
TEST(RealStart, OfflineMapperNeverReportsAnEmptyMapAsSuccess) {
  if (!ToolBuilt("render_dataset") || !ToolBuilt("offline_mapper")) {
    GTEST_SKIP() << "tools not built next to the test";
  }
  const TempDir dir("real_start_tools");
  const std::string dataset = dir / "dataset";
  ToolRun r = RunTool("render_dataset", {"--scene", "room", "--frames", "6", "--width", "160",
                                         "--height", "120", "--out", dataset});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunTool("offline_mapper", {"--dataset", dataset, "--out", dir / "ok", "--no-preview"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  // Every image black (a lens cap).
  for (const auto& entry : fs::directory_iterator(dataset + "/rgb")) {
    cv::imwrite(entry.path().string(), cv::Mat(120, 160, CV_8UC1, cv::Scalar(0)));
  }
  for (const char* mode : {"given", "refine"}) {
    r = RunTool("offline_mapper", {"--dataset", dataset, "--out", dir / (std::string("black_") + mode),
                                   "--poses", mode, "--no-preview"});
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_TRUE(Has(r.output, "the map is empty: every frame was skipped: 6 dark")) << r.output;
  }
  r = RunTool("offline_mapper", {"--dataset", dataset, "--out", dir / "black_track", "--poses",
                                 "track", "--no-preview"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "the map is empty")) << r.output;
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
