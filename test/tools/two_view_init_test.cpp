// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// TwoViewInitializer on rendered sequences (320x240): the relative pose of
// the first frame and the one where it succeeds against the exact poses; a
// pure rotation (the camera turning about its centre) and too little motion
// are refused with their status; the result is the same on a second run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fpga_depth_mapper/two_view_init.h"
#include "lib/renderer.h"

namespace fdm {
namespace {

struct Frames {
  PinholeCamera camera;
  std::vector<cv::Mat> images;
  std::vector<Pose> poses;
};

// `frames` of a scene at 30 fps; rotate_only keeps the camera at its first
// position (the scene's orientations, no translation).
Frames Render(const std::string& scene, int frames, bool rotate_only = false, int width = 320,
             int height = 240, double fps = 30) {
  Frames f;
  const render::SceneSetup setup = render::BuildScene(scene, 1, frames / fps);
  f.camera = render::DefaultCamera(width, height);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, f.camera, ro);
  const Eigen::Vector3d c0 = setup.trajectory.At(0).translation();
  for (int i = 0; i < frames; ++i) {
    if (rotate_only) {
      Pose p = setup.trajectory.At(0);
      // Turn about the vertical by 0.6 deg per frame, in place.
      p.linear() = Eigen::AngleAxisd(0.6 * M_PI / 180 * i, Eigen::Vector3d::UnitZ()) * p.linear();
      p.translation() = c0;
      f.images.push_back(renderer.RenderRadiance(p, i));
      f.images.back().convertTo(f.images.back(), CV_8UC1);
      f.poses.push_back(p);
    } else {
      const render::RenderedFrame rf = renderer.Render(setup.trajectory, i, i / fps);
      f.images.push_back(rf.image);
      f.poses.push_back(rf.camera_to_world);
    }
  }
  return f;
}

struct InitRun {
  TwoViewResult result;
  int index = -1;  // frame where it succeeded or gave up
  std::vector<TwoViewStatus> statuses;
};

InitRun Initialize(const Frames& f, const TwoViewOptions& options = {}) {
  TwoViewInitializer init(f.camera, options);
  InitRun run;
  EXPECT_EQ(init.Start(f.images[0]), TwoViewStatus::kNeedMoreMotion);
  for (size_t i = 1; i < f.images.size(); ++i) {
    run.result = init.Add(f.images[i]);
    run.statuses.push_back(run.result.status);
    run.index = static_cast<int>(i);
    if (run.result.ok() || IsTerminal(run.result.status)) break;
  }
  return run;
}

void Errors(const Frames& f, const InitRun& run, double* rot_deg, double* dir_deg) {
  const Pose exact = f.poses[run.index].inverse() * f.poses[0];  // second_from_first
  const Pose& est = run.result.second_from_first;
  *rot_deg = Eigen::AngleAxisd(est.linear().transpose() * exact.linear()).angle() * 180 / M_PI;
  const double c = est.translation().normalized().dot(exact.translation().normalized());
  *dir_deg = std::acos(std::max(-1.0, std::min(1.0, c))) * 180 / M_PI;
}

TEST(TwoViewInit, RecoversTheRelativePoseOfRenderedScenes) {
  // At the default model selection (ORB-SLAM's code's RH bound 0.40) and at
  // its paper's 0.45, which starts the room from a narrower baseline.
  for (const double max_rh : {TwoViewOptions().max_homography_ratio, 0.45}) {
    TwoViewOptions options;
    options.max_homography_ratio = max_rh;
    for (const char* scene : {"room", "desk", "corridor"}) {
      const Frames f = Render(scene, 30);
      const InitRun run = Initialize(f, options);
      ASSERT_TRUE(run.result.ok()) << scene << ": " << ToString(run.result.status);
      double rot = 0, dir = 0;
      Errors(f, run, &rot, &dir);
      std::printf("TWO_VIEW %s 320x240, RH <= %.2f: frame %d, %d tracked, %d inliers, flow %.1f px, "
                  "parallax %.2f deg, RH %.3f: rotation error %.4f deg, translation direction "
                  "error %.3f deg\n",
                  scene, max_rh, run.index, run.result.tracked, run.result.inliers,
                  run.result.median_flow_px, run.result.median_parallax_deg,
                  run.result.homography_ratio, rot, dir);
      // Measured at 0.40: rotation 0.078 / 0.100 / 0.016 deg, direction
      // 0.69 / 0.16 / 0.22 deg (room / desk / corridor; the room at frame
      // 26, 6.4 deg of parallax). At 0.45 the room starts at frame 12 (RH
      // 0.443, 3.95 deg): rotation 0.68 deg, direction 0.43 deg, the price
      // of the narrower baseline (docs/pose_modes.md, track).
      EXPECT_LT(rot, max_rh > 0.42 ? 1.0 : 0.2) << scene;
      EXPECT_LT(dir, 2.0) << scene;
      if (max_rh > 0.42 && std::string(scene) == "room") EXPECT_LT(run.index, 20);
      EXPECT_NEAR(run.result.second_from_first.translation().norm(), 1.0, 1e-9);
      EXPECT_GT(run.result.mean_idepth, 0);
    }
  }
}

// A slow handheld camera: the room's path at 130 fps, about 3 mm per frame
// at 1.5-5 m, 640x480. Its first views keep RH at 0.44-0.47 long after they
// have parallax: the default bound 0.40 waits (frame 42 in the mapper),
// 0.45 (`--two-view-max-homography-ratio 0.45`) starts at frame 27.
TEST(TwoViewInit, ASlowCameraStartsSoonerWithTheLooserModelSelection) {
  const Frames f = Render("room", 31, false, 640, 480, 130);
  TwoViewOptions loose;
  loose.max_homography_ratio = 0.45;
  const InitRun run = Initialize(f, loose);
  std::printf("TWO_VIEW slow room 640x480, RH <= 0.45: %s at frame %d, flow %.1f px, parallax "
              "%.2f deg, RH %.3f\n",
              ToString(run.result.status), run.index, run.result.median_flow_px,
              run.result.median_parallax_deg, run.result.homography_ratio);
  ASSERT_TRUE(run.result.ok()) << ToString(run.result.status) << " at frame " << run.index;
  EXPECT_LE(run.index, 30);
  double rot = 0, dir = 0;
  Errors(f, run, &rot, &dir);
  EXPECT_LT(rot, 1.0);
  EXPECT_LT(dir, 10.0);
  const InitRun strict = Initialize(f);
  EXPECT_FALSE(strict.result.ok()) << "the default started at frame " << strict.index;
}

TEST(TwoViewInit, RefusesAPureRotation) {
  const Frames f = Render("room", 25, /*rotate_only=*/true);
  TwoViewOptions options;
  options.max_frames = 24;
  const InitRun run = Initialize(f, options);
  EXPECT_FALSE(run.result.ok());
  // The flow keeps growing as the camera turns, so the reference is kept
  // (no restart past max_frames); every try is refused.
  EXPECT_FALSE(IsTerminal(run.result.status)) << ToString(run.result.status);
  // It did try the geometry (the flow is large) and refused it as such.
  int refused = 0;
  for (TwoViewStatus s : run.statuses) {
    refused += s == TwoViewStatus::kHomography || s == TwoViewStatus::kTooLittleParallax;
  }
  EXPECT_GT(refused, 0);
}

// max_frames restarts only a reference whose flow has stopped growing: a
// camera that stands still starts over, a slow one keeps its reference and
// gets its parallax later.
TEST(TwoViewInit, RestartsOnlyWhenTheFlowStopsGrowing) {
  const Frames moving = Render("room", 25);
  TwoViewOptions options;
  options.pixel_sigma = 0.5;  // pixels of 640x480 (see above)
  options.max_frames = 4;  // far below the ~11 frames this motion needs
  const InitRun slow = Initialize(moving, options);
  std::string trail;
  for (TwoViewStatus st : slow.statuses) trail += std::string(ToString(st)) + " ";
  EXPECT_TRUE(slow.result.ok()) << trail << "at frame " << slow.index;
  EXPECT_GT(slow.index, options.max_frames);
  Frames still = moving;
  for (cv::Mat& image : still.images) image = moving.images[0];
  options.max_frames = 12;
  const InitRun standing = Initialize(still, options);
  EXPECT_EQ(standing.result.status, TwoViewStatus::kTooManyFrames);
  EXPECT_EQ(standing.index, options.max_frames);
}

TEST(TwoViewInit, TooLittleMotionIsNotAccepted) {
  const Frames f = Render("room", 4);
  TwoViewOptions options;
  options.min_median_flow = 0;  // try the geometry on every frame
  options.min_frames = 1;
  TwoViewInitializer init(f.camera, options);
  ASSERT_EQ(init.Start(f.images[0]), TwoViewStatus::kNeedMoreMotion);
  // One frame of motion (about 1.3 cm at 1.5-5 m): below one degree.
  const TwoViewResult r = init.Add(f.images[1]);
  EXPECT_FALSE(r.ok());
  EXPECT_FALSE(IsTerminal(r.status));
  EXPECT_TRUE(r.status == TwoViewStatus::kTooLittleParallax ||
              r.status == TwoViewStatus::kHomography)
      << ToString(r.status);
  // With the default flow gate it waits.
  TwoViewInitializer gated(f.camera);
  ASSERT_EQ(gated.Start(f.images[0]), TwoViewStatus::kNeedMoreMotion);
  EXPECT_EQ(gated.Add(f.images[1]).status, TwoViewStatus::kNeedMoreMotion);
}

TEST(TwoViewInit, BlankImagesAndBadInput) {
  const PinholeCamera camera = render::DefaultCamera(320, 240);
  TwoViewInitializer init(camera);
  const cv::Mat blank(240, 320, CV_8UC1, cv::Scalar(90));
  EXPECT_EQ(init.Start(blank), TwoViewStatus::kTooFewFeatures);
  EXPECT_EQ(init.Add(blank).status, TwoViewStatus::kNotStarted);
  EXPECT_THROW(init.Start(cv::Mat(10, 10, CV_8UC1)), std::invalid_argument);
  TwoViewOptions bad;
  bad.klt_window = 4;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  bad = TwoViewOptions();
  bad.max_frames = 0;
  EXPECT_THROW(TwoViewInitializer(camera, bad), std::invalid_argument);
  // The flow gate is in focal lengths: a gate in pixels (the old unit) is
  // refused with the unit named, rather than never starting.
  bad = TwoViewOptions();
  bad.min_median_flow = 15;
  try {
    bad.Validate();
    ADD_FAILURE() << "min_median_flow = 15 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("focal lengths"), std::string::npos) << e.what();
  }
  bad.min_median_flow = 0.5;
  EXPECT_NO_THROW(bad.Validate());
}

TEST(TwoViewInit, Deterministic) {
  const Frames f = Render("desk", 20);
  const InitRun a = Initialize(f), b = Initialize(f);
  ASSERT_EQ(a.index, b.index);
  EXPECT_EQ(a.result.status, b.result.status);
  EXPECT_EQ(a.result.inliers, b.result.inliers);
  EXPECT_EQ(a.result.second_from_first.matrix(), b.result.second_from_first.matrix());
}

TEST(TwoViewInit, GeometryOnExactCorrespondencesIsExact) {
  // The geometry step alone: ground-truth depth of the first frame
  // projected into the eighth frame of the desk.
  const render::SceneSetup setup = render::BuildScene("desk", 1, 1.0);
  const PinholeCamera cam = render::DefaultCamera(320, 240);
  render::RenderOptions ro;
  ro.threads = 2;
  const render::Renderer renderer(setup.scene, cam, ro);
  const Pose p0 = setup.trajectory.At(0), p8 = setup.trajectory.At(8 / 30.0);
  const cv::Mat depth = renderer.RenderDepth(p0);
  const Pose rel = p8.inverse() * p0;
  std::vector<cv::Point2f> a, b;
  double max_disparity = 0;  // from the point at infinity (rotation only) to the point
  for (int y = 5; y < 235; y += 9) {
    for (int x = 5; x < 315; x += 9) {
      const float d = depth.at<float>(y, x);
      if (!std::isfinite(d)) continue;
      const Eigen::Vector3d q = rel * Eigen::Vector3d((x - cam.cx) / cam.fx * d,
                                                      (y - cam.cy) / cam.fy * d, d);
      const double u = cam.fx * q.x() / q.z() + cam.cx, v = cam.fy * q.y() / q.z() + cam.cy;
      if (q.z() <= 0 || u < 0 || v < 0 || u > 319 || v > 239) continue;
      a.emplace_back(x, y);
      b.emplace_back(static_cast<float>(u), static_cast<float>(v));
      const Eigen::Vector3d r =
          rel.linear() * Eigen::Vector3d((x - cam.cx) / cam.fx, (y - cam.cy) / cam.fy, 1);
      max_disparity = std::max(max_disparity, std::hypot(cam.fx * r.x() / r.z() + cam.cx - u,
                                                         cam.fy * r.y() / r.z() + cam.cy - v));
    }
  }
  const TwoViewResult r = EstimateTwoView(a, b, cam, TwoViewOptions());
  ASSERT_TRUE(r.ok()) << ToString(r.status);
  const Pose& est = r.second_from_first;
  const double rot = Eigen::AngleAxisd(est.linear().transpose() * rel.linear()).angle();
  const double dir = std::acos(std::min(
      1.0, est.translation().normalized().dot(rel.translation().normalized())));
  EXPECT_LT(rot, 1e-4);
  EXPECT_LT(dir, 1e-3);
  // The mean inverse depth in units of the baseline.
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sum += 1.0 / depth.at<float>(static_cast<int>(a[i].y), static_cast<int>(a[i].x));
  }
  EXPECT_NEAR(r.mean_idepth, sum / a.size() * rel.translation().norm(), 0.02 * r.mean_idepth);
  // The search length the mapper's first update needs.
  EXPECT_GT(max_disparity, 5.0);
  EXPECT_NEAR(r.max_disparity_px, max_disparity, 0.01 * max_disparity);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
