// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The pose modes (MappingOptions::pose_mode) end to end on small rendered
// sequences (320x240; the README gives the 640x480 figures):
//   given  on mocap-like noisy poses (sigma 0.3 deg, 3 mm per axis and frame)
//   refine on the same noisy poses: far better depth than given
//   track  on images alone: ATE after Sim3 against the exact poses, and the
//          keyframe depth after the same scale
// and the bad-input cases: a blank frame is a lost track, counted and kept
// out of the map; the same input gives the same trajectory at 1 and 4
// emulation and tracker threads.
#include <gtest/gtest.h>

#include <algorithm>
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
#include "lib/trajectory_evaluation.h"

namespace fdm {
namespace {

struct Sequence {
  PinholeCamera camera;
  std::vector<double> stamps;
  std::vector<cv::Mat> images, depths;
  std::vector<Pose> exact, noisy;
};

// The room at 30 fps with mocap-like noise on the given poses.
Sequence RenderRoom(int width, int height, int frames) {
  Sequence s;
  const double fps = 30;
  const render::SceneSetup setup = render::BuildScene("room", 1, frames / fps);
  s.camera = render::DefaultCamera(width, height);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, s.camera, ro);
  render::PoseNoise noise;
  noise.jitter_rotation_deg = 0.3;
  noise.jitter_translation_m = 0.003;
  render::PoseNoiseGenerator gen(noise, 1);
  for (int i = 0; i < frames; ++i) {
    const double t = 1 + i / fps;
    const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, t - 1);
    s.stamps.push_back(t);
    s.images.push_back(rf.image);
    s.depths.push_back(rf.depth);
    s.exact.push_back(rf.camera_to_world);
    s.noisy.push_back(gen.Apply(rf.camera_to_world, 1 / fps));
  }
  return s;
}

const Sequence& Room() {
  static const Sequence* seq = new Sequence(RenderRoom(320, 240, 60));
  return *seq;
}

struct MappingRun {
  std::vector<FrameResult> results;
  std::vector<std::shared_ptr<const Keyframe>> keyframes;  // in the frame of the given poses
  std::vector<TimedPose> trajectory;                       // likewise
};

// init: refine's (empty: its default start) or track's (empty here means
// LSD-SLAM's random start, which these track tests use).
MappingRun MapSequence(const Sequence& seq, PoseMode mode, bool noisy, int threads = 2,
                int blank_frame = -1, InitMode init = InitMode::kEmpty, double pixel_sigma = 0.5) {
  MappingOptions options;
  options.pose_mode = mode;
  if (mode == PoseMode::kTrack) options.init_mode = init == InitMode::kEmpty ? InitMode::kRandom : init;
  if (mode == PoseMode::kRefine) options.init_mode = init;
  // The model selection's sigma in pixels of 640x480 (the default's size):
  // at 320x240 a pixel spans twice the angle.
  options.two_view.pixel_sigma = pixel_sigma;
  options.tracker.threads = threads;
  DepthMapper mapper(seq.camera, options,
                     std::make_shared<EmulationBackend>(EmulationMode::kParallel, threads));
  MappingRun run;
  for (size_t i = 0; i < seq.images.size(); ++i) {
    Frame f;
    f.timestamp = seq.stamps[i];
    f.image = static_cast<int>(i) == blank_frame
                  ? cv::Mat(seq.camera.height, seq.camera.width, CV_8UC1, cv::Scalar(100))
                  : seq.images[i];
    f.camera_to_world = mode == PoseMode::kTrack ? Pose::Identity()
                                                 : (noisy ? seq.noisy[i] : seq.exact[i]);
    const FrameResult r = mapper.ProcessFrame(f);
    if (mode == PoseMode::kTrack && r.pose_outcome == PoseOutcome::kTwoView) {
      // the first view is the first keyframe now
      const auto first = mapper.all_keyframes().front();
      run.trajectory.push_back({first->timestamp, first->camera_to_world});
    }
    if (r.mapped || r.new_keyframe) run.trajectory.push_back({f.timestamp, r.camera_to_world});
    run.results.push_back(r);
  }
  mapper.Finish();
  run.keyframes = mapper.all_keyframes();
  return run;
}

DepthErrorStats Pooled(const Sequence& seq, const MappingRun& run, double depth_scale = 1) {
  std::map<double, cv::Mat> gt;
  for (size_t i = 0; i < seq.stamps.size(); ++i) gt[seq.stamps[i]] = seq.depths[i];
  DepthErrorAccumulator acc;
  for (const auto& kf : run.keyframes) acc.Add(cv::Mat(kf->DepthMeters() * depth_scale), gt.at(kf->timestamp));
  return acc.Stats();
}

std::vector<TimedPose> Exact(const Sequence& seq) {
  std::vector<TimedPose> v;
  for (size_t i = 0; i < seq.stamps.size(); ++i) v.push_back({seq.stamps[i], seq.exact[i]});
  return v;
}

int Count(const MappingRun& run, PoseOutcome outcome) {
  int n = 0;
  for (const auto& r : run.results) n += r.pose_outcome == outcome ? 1 : 0;
  return n;
}

TEST(PoseModes, RefineOnNoisyPosesBeatsGivenByFar) {
  const Sequence& seq = Room();
  const DepthErrorStats exact = Pooled(seq, MapSequence(seq, PoseMode::kGiven, false));
  const DepthErrorStats given = Pooled(seq, MapSequence(seq, PoseMode::kGiven, true));
  const MappingRun refine_run = MapSequence(seq, PoseMode::kRefine, true);
  const DepthErrorStats refine = Pooled(seq, refine_run);
  const TrajectoryEvaluation ate = EvaluateTrajectory(refine_run.trajectory, Exact(seq), 1e-3, false);
  std::printf("POSE_MODES room 320x240 noise 0.3deg/3mm: exact-given density=%.4f median=%.5f "
              "within10=%.4f | noisy-given density=%.4f median=%.5f within10=%.4f | refine "
              "density=%.4f median=%.5f within10=%.4f tracked=%d fell_back=%d given=%d "
              "two_view=%d ate_se3=%.5f m\n",
              exact.density, exact.median_rel_error, exact.within10,
              given.density, given.median_rel_error, given.within10, refine.density,
              refine.median_rel_error, refine.within10, Count(refine_run, PoseOutcome::kTracked),
              Count(refine_run, PoseOutcome::kRefineFellBack), Count(refine_run, PoseOutcome::kGiven),
              Count(refine_run, PoseOutcome::kTwoView), ate.ate_rmse);
  EXPECT_GT(given.median_rel_error, 0.10);  // the noise really hurts given poses
  // Measured: 3.2 % median, 98.6 % within 10 % (noisy given: 23.6 %, 29.8 %;
  // the 640x480 figures are in docs/pose_modes.md). The ATE (4.2 cm) is
  // that of the frames before the two-view re-map, tracked against the
  // first keyframe's depth from the jittered given poses.
  EXPECT_LT(refine.median_rel_error, 0.05);
  EXPECT_GT(refine.within10, 0.95);
  EXPECT_GT(refine.density, exact.density - 0.10);
  EXPECT_LT(ate.ate_rmse, 0.06);  // m, against the exact poses
  EXPECT_GE(Count(refine_run, PoseOutcome::kTracked), 40);
}

// Refine starts at once in the given poses' frame: every frame has a pose
// and is mapped (none initializing), the first keyframe sits at the first
// given pose, the two-view relative pose re-maps the first keyframe once.
TEST(PoseModes, RefineStartsAtOnceInTheGivenFrame) {
  const Sequence& seq = Room();
  const MappingRun run = MapSequence(seq, PoseMode::kRefine, true);
  EXPECT_EQ(Count(run, PoseOutcome::kInitializing), 0);
  EXPECT_EQ(Count(run, PoseOutcome::kLost), 0);
  EXPECT_EQ(Count(run, PoseOutcome::kTwoView), 1);
  ASSERT_EQ(run.results.front().pose_outcome, PoseOutcome::kFirst);
  EXPECT_TRUE(run.results.front().new_keyframe);
  EXPECT_EQ(run.trajectory.size(), seq.stamps.size());  // every frame mapped or a keyframe
  ASSERT_FALSE(run.keyframes.empty());
  EXPECT_LT((run.keyframes.front()->camera_to_world.matrix() - seq.noisy[0].matrix())
                .cwiseAbs()
                .maxCoeff(),
            1e-12);
  // Without the two-view re-map the first keyframe's depth comes from the
  // jittered given poses alone, and tracking against it locks the error in.
  MappingOptions o;
  o.pose_mode = PoseMode::kRefine;
  o.refine_two_view_start = false;
  o.two_view.pixel_sigma = 0.5;
  o.tracker.threads = 2;
  DepthMapper plain(seq.camera, o, std::make_shared<EmulationBackend>(EmulationMode::kParallel, 2));
  MappingRun without;
  for (size_t i = 0; i < seq.images.size(); ++i) {
    Frame f;
    f.timestamp = seq.stamps[i];
    f.image = seq.images[i];
    f.camera_to_world = seq.noisy[i];
    without.results.push_back(plain.ProcessFrame(f));
  }
  plain.Finish();
  without.keyframes = plain.all_keyframes();
  const DepthErrorStats with_start = Pooled(seq, run), no_start = Pooled(seq, without);
  std::printf("POSE_MODES room 320x240 refine, noise 0.3deg/3mm: with the two-view re-map "
              "median=%.5f within10=%.4f | without median=%.5f within10=%.4f\n",
              with_start.median_rel_error, with_start.within10, no_start.median_rel_error,
              no_start.within10);
  EXPECT_EQ(Count(without, PoseOutcome::kTwoView), 0);
  EXPECT_LT(with_start.median_rel_error, no_start.median_rel_error);
}

TEST(PoseModes, TwoViewStartAbove640x480) {
  // 1280x720: the two-view re-map of refine's first keyframe comes at a
  // baseline whose disparities reach past LSD-SLAM's 30 px epipolar crop (at
  // 640x480 only the near points do). The first update searched 30 px from
  // infinity and put the whole first keyframe at wrong depths (35 % median
  // error); it must search as far as the two-view geometry says.
  const Sequence seq = RenderRoom(1280, 720, 8);
  const MappingRun run = MapSequence(seq, PoseMode::kRefine, false, 2, -1, InitMode::kEmpty, 1.0);
  int start = -1;
  for (size_t i = 0; i < run.results.size(); ++i) {
    if (run.results[i].pose_outcome == PoseOutcome::kTwoView) start = static_cast<int>(i);
  }
  ASSERT_GE(start, 0) << "no two-view start in 8 frames";
  const TwoViewResult& tv = run.results[start].two_view;
  ASSERT_FALSE(run.keyframes.empty());
  DepthErrorAccumulator acc;
  acc.Add(cv::Mat(run.keyframes.front()->DepthMeters()), seq.depths[0]);
  const DepthErrorStats first = acc.Stats();
  std::printf("POSE_MODES room 1280x720 refine, exact poses: two-view re-map at frame %d (flow "
              "%.1f px, largest disparity %.1f px), first keyframe after %d updates: median=%.5f "
              "within10=%.4f density=%.4f\n",
              start, tv.median_flow_px, tv.max_disparity_px, run.keyframes.front()->num_mapped,
              first.median_rel_error, first.within10, first.density);
  EXPECT_GT(tv.max_disparity_px, 30.0);  // the case this is about
  EXPECT_LT(first.median_rel_error, 0.03);
  EXPECT_GT(first.within10, 0.9);
  EXPECT_GT(first.density, 0.5);
}

TEST(PoseModes, TrackFromImagesAloneAfterSim3) {
  const Sequence& seq = Room();
  const MappingRun run = MapSequence(seq, PoseMode::kTrack, false);
  const TrajectoryEvaluation ate = EvaluateTrajectory(run.trajectory, Exact(seq), 1e-3, true);
  const DepthErrorStats depth = Pooled(seq, run, ate.alignment.scale);
  std::printf("POSE_MODES track room 320x240: %s | depth after scale density=%.4f median=%.5f "
              "within10=%.4f lost=%d keyframes=%zu\n",
              FormatTrajectoryEvaluation(ate).c_str(), depth.density, depth.median_rel_error,
              depth.within10, Count(run, PoseOutcome::kLost), run.keyframes.size());
  EXPECT_EQ(Count(run, PoseOutcome::kLost), 0);
  EXPECT_EQ(ate.matched, static_cast<int>(seq.stamps.size()));
  // Measured: ATE 1.7 % of the path, depth after the Sim3 scale 6.6 % median.
  EXPECT_LT(ate.ate_share_of_path, 0.03);
  EXPECT_LT(depth.median_rel_error, 0.10);
  EXPECT_GT(depth.density, 0.5);
}

TEST(PoseModes, BlankFrameIsALostTrackKeptOutOfTheMap) {
  const Sequence& seq = Room();
  const int blank = 30;
  const MappingRun run = MapSequence(seq, PoseMode::kTrack, false, 2, blank);
  const FrameResult& r = run.results[blank];
  EXPECT_TRUE(r.tracking_ran);
  EXPECT_FALSE(r.tracking.ok()) << r.tracking.Summary();
  EXPECT_EQ(r.pose_outcome, PoseOutcome::kLost);
  EXPECT_FALSE(r.mapped);
  EXPECT_FALSE(r.new_keyframe);
  EXPECT_EQ(Count(run, PoseOutcome::kLost), 1);
  // Tracking picks up again after the blank frame.
  for (size_t i = blank + 1; i < run.results.size(); ++i) {
    EXPECT_EQ(run.results[i].pose_outcome, PoseOutcome::kTracked) << "frame " << i;
  }
}

// Emulation and tracker at 1 and at 4 threads (fixed-order reductions in
// both): the same trajectory and maps bit for bit.
TEST(PoseModes, SameTrajectoryAtOneAndFourThreads) {
  Sequence seq = Room();
  seq.images.resize(20);
  const MappingRun a = MapSequence(seq, PoseMode::kTrack, false, 1);
  const MappingRun b = MapSequence(seq, PoseMode::kTrack, false, 4);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  for (size_t i = 0; i < a.trajectory.size(); ++i) {
    EXPECT_EQ(0, std::memcmp(a.trajectory[i].camera_to_world.data(),
                             b.trajectory[i].camera_to_world.data(), sizeof(double) * 16))
        << "frame " << i;
  }
  ASSERT_EQ(a.keyframes.size(), b.keyframes.size());
  for (size_t k = 0; k < a.keyframes.size(); ++k) {
    EXPECT_EQ(0, std::memcmp(a.keyframes[k]->map.data(), b.keyframes[k]->map.data(),
                             a.keyframes[k]->map.size() * sizeof(MapPoint)));
  }
}

// The node's queue drops frames the mapper cannot keep up with: the
// constant-velocity prior must span the real stamp gap (ConstantVelocityPrior),
// not one frame's motion whatever the gap.
TEST(PoseModes, TrackPriorSpansTheGapOfDroppedFrames) {
  const Sequence& all = Room();
  Sequence seq;
  seq.camera = all.camera;
  // Gaps of 1, 3, 1, 2, 4, 1, ... frames (a busy mapper's drops).
  const int gaps[] = {1, 3, 1, 2, 4, 1, 1, 3};
  for (size_t i = 0, g = 0; i < all.images.size(); i += gaps[g++ % 8]) {
    seq.stamps.push_back(all.stamps[i]);
    seq.images.push_back(all.images[i]);
    seq.depths.push_back(all.depths[i]);
    seq.exact.push_back(all.exact[i]);
    seq.noisy.push_back(all.noisy[i]);
  }
  const MappingRun run = MapSequence(seq, PoseMode::kTrack, false);
  const MappingOptions defaults;
  double err_scaled = 0, err_one_frame = 0;
  int compared = 0;
  for (size_t i = 2; i < run.results.size(); ++i) {
    const FrameResult &r = run.results[i], &a = run.results[i - 1], &b = run.results[i - 2];
    const auto used = [](const FrameResult& x) {
      return x.pose_outcome == PoseOutcome::kTracked || x.pose_outcome == PoseOutcome::kFirst;
    };
    EXPECT_NE(r.pose_outcome, PoseOutcome::kLost) << "frame " << i;
    if (!r.tracking_ran || !used(a) || !used(b)) continue;
    // The prior the mapper used is the stamp-scaled one.
    const Pose expected =
        ConstantVelocityPrior(a.camera_to_world, b.camera_to_world, seq.stamps[i - 1] - seq.stamps[i - 2],
                              seq.stamps[i] - seq.stamps[i - 1], defaults.motion_prior_max_scale);
    EXPECT_LT((r.tracking_prior.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12)
        << "frame " << i;
    // And it is closer to where the frame was tracked than one frame's motion.
    const Pose one_frame = a.camera_to_world * (b.camera_to_world.inverse() * a.camera_to_world);
    err_scaled += (r.tracking_prior.translation() - r.camera_to_world.translation()).norm();
    err_one_frame += (one_frame.translation() - r.camera_to_world.translation()).norm();
    ++compared;
  }
  std::printf("POSE_MODES track with dropped frames: %zu of %zu frames, %d priors compared, mean "
              "prior error %.5f (stamp-scaled) vs %.5f (one frame's motion), map units\n",
              seq.stamps.size(), all.stamps.size(), compared, err_scaled / std::max(compared, 1),
              err_one_frame / std::max(compared, 1));
  EXPECT_GE(compared, 10);
  // Measured: 0.0052 against 0.0088 (0.59x); without the stamps, 1x.
  EXPECT_LT(err_scaled, 0.75 * err_one_frame);
}

TEST(PoseModes, OptionsAreValidated) {
  MappingOptions o;
  o.pose_mode = PoseMode::kTrack;
  EXPECT_THROW(o.Validate(), std::invalid_argument);  // init empty has nothing to track against
  o.init_mode = InitMode::kRandom;
  EXPECT_NO_THROW(o.Validate());
  o.refine_max_translation = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  MappingOptions r;
  r.pose_mode = PoseMode::kRefine;
  EXPECT_NO_THROW(r.Validate());  // refine starts from empty at the given poses
  r.init_mode = InitMode::kTwoView;
  EXPECT_THROW(r.Validate(), std::invalid_argument);  // two-view is track's start
  r.init_mode = InitMode::kEmpty;
  r.refine_scale_memory = 1.5;
  EXPECT_THROW(r.Validate(), std::invalid_argument);
  EXPECT_EQ(ParsePoseMode("refine"), PoseMode::kRefine);
  EXPECT_THROW(ParsePoseMode("tracked"), std::invalid_argument);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
