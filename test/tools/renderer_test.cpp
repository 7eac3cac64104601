// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Tests of the synthetic dataset renderer (tools/lib/renderer.h).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "fpga_depth_mapper/dataset.h"
#include "lib/renderer.h"
#include "tools/tool_test_util.h"

namespace fdm {
namespace render {
namespace {

/// A fresh folder /tmp/fdm_renderer_<tag>_XXXXXX, removed when the test ends.
class TempDir : public testing_util::TempDir {
 public:
  explicit TempDir(const std::string& tag) : testing_util::TempDir("renderer_" + tag) {}
  operator std::string() const { return path(); }
};

std::string ReadBytes(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  EXPECT_TRUE(in.good()) << file;
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const size_t n = a.total() * a.elemSize();
  return std::memcmp(a.data, b.data, n) == 0;  // NaN patterns compare bitwise too
}

double Bilinear(const cv::Mat& img, double u, double v) {
  const int x0 = static_cast<int>(std::floor(u)), y0 = static_cast<int>(std::floor(v));
  const double ax = u - x0, ay = v - y0;
  auto at = [&](int x, int y) { return static_cast<double>(img.at<uint8_t>(y, x)); };
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) +
         ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
}

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

struct WarpResult {
  double median_abs_error = 0;
  size_t used = 0;
};

/// Warps image A into B with B's ground-truth depth and both poses
/// (camera-to-world), on B's textured (gradient > 5), unoccluded pixels.
/// `world_to_camera_convention` deliberately misreads the poses.
WarpResult Warp(const cv::Mat& img_a, const cv::Mat& depth_a, const Pose& a_to_world,
                const cv::Mat& img_b, const cv::Mat& depth_b, const Pose& b_to_world,
                const PinholeCamera& cam, bool world_to_camera_convention = false) {
  const Pose b_to_a = world_to_camera_convention ? a_to_world * b_to_world.inverse()
                                                 : a_to_world.inverse() * b_to_world;
  std::vector<double> errors;
  for (int y = 2; y < cam.height - 2; ++y) {
    for (int x = 2; x < cam.width - 2; ++x) {
      const double d = depth_b.at<float>(y, x);
      if (!std::isfinite(d) || d <= 0) continue;
      const double gx = 0.5 * (img_b.at<uint8_t>(y, x + 1) - img_b.at<uint8_t>(y, x - 1));
      const double gy = 0.5 * (img_b.at<uint8_t>(y + 1, x) - img_b.at<uint8_t>(y - 1, x));
      if (gx * gx + gy * gy <= 25) continue;
      const Eigen::Vector3d pb(d * (x - cam.cx) / cam.fx, d * (y - cam.cy) / cam.fy, d);
      const Eigen::Vector3d pa = b_to_a * pb;
      if (pa.z() <= 0) continue;
      const double u = cam.fx * pa.x() / pa.z() + cam.cx, v = cam.fy * pa.y() / pa.z() + cam.cy;
      if (!(u >= 1 && v >= 1 && u < cam.width - 2 && v < cam.height - 2)) continue;
      // Unoccluded: all four neighbours of A see the same surface.
      bool visible = true;
      for (int k = 0; k < 4 && visible; ++k) {
        const double da =
            depth_a.at<float>(static_cast<int>(v) + k / 2, static_cast<int>(u) + k % 2);
        visible = std::isfinite(da) && std::abs(da - pa.z()) < 0.02 * pa.z();
      }
      if (!visible) continue;
      errors.push_back(std::abs(Bilinear(img_a, u, v) - img_b.at<uint8_t>(y, x)));
    }
  }
  WarpResult r;
  r.used = errors.size();
  r.median_abs_error = Median(errors);
  return r;
}

TEST(RendererCamera, DefaultIntrinsicsScaleWithWidthAndAreCentred) {
  const PinholeCamera c = DefaultCamera(640, 480);
  EXPECT_DOUBLE_EQ(c.fx, 525.0);
  EXPECT_DOUBLE_EQ(c.fy, 525.0);
  EXPECT_DOUBLE_EQ(c.cx, 319.5);
  EXPECT_DOUBLE_EQ(c.cy, 239.5);
  const PinholeCamera s = DefaultCamera(160, 120);
  EXPECT_DOUBLE_EQ(s.fx, 131.25);
  EXPECT_DOUBLE_EQ(s.cx, 79.5);
  EXPECT_DOUBLE_EQ(s.cy, 59.5);
  EXPECT_FALSE(s.HasDistortion());
  EXPECT_THROW(DefaultCamera(0, 10), std::invalid_argument);
}

TEST(RendererGroundTruth, FrontoParallelPlaneHasExactlyItsDistance) {
  Scene scene;
  const int tex = scene.AddTexture(TextureParams());
  const double d = 1.5;
  Rectangle wall;  // the plane z = d of the world, far larger than the view
  wall.origin = Eigen::Vector3d(-20, -20, d);
  wall.u_size = wall.v_size = 40;
  scene.AddRectangle("wall", wall, tex);
  const PinholeCamera cam = DefaultCamera(160, 120);
  RenderOptions opt;
  const Renderer renderer(scene, cam, opt);
  cv::Mat depth = renderer.RenderDepth(Pose::Identity());
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      ASSERT_EQ(depth.at<float>(y, x), static_cast<float>(d)) << "pixel " << x << "," << y;
    }
  }
  // The same plane seen from a rotated, translated camera at distance 2.25 m
  // along its normal: the z-depth is still the same at every pixel.
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(0.3, -0.2, d - 2.25);
  depth = renderer.RenderDepth(pose);
  for (int y = 0; y < cam.height; ++y) {
    for (int x = 0; x < cam.width; ++x) {
      ASSERT_NEAR(depth.at<float>(y, x), 2.25, 1e-6) << "pixel " << x << "," << y;
    }
  }
  // Nothing behind the camera: an all-miss view gives NaN everywhere.
  pose.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  depth = renderer.RenderDepth(pose);
  EXPECT_EQ(cv::countNonZero(depth == depth), 0);  // NaN != NaN
}

TEST(RendererGroundTruth, SphereAndBoxDepthAtKnownPixels) {
  Scene scene;
  const int tex = scene.AddTexture(TextureParams());
  const PinholeCamera cam = DefaultCamera(160, 120);
  // Sphere centre on the ray of pixel (100, 30), 2.4 m z-depth.
  const double z = 2.4, r = 0.3;
  const Eigen::Vector3d c((100 - cam.cx) / cam.fx * z, (30 - cam.cy) / cam.fy * z, z);
  Sphere sphere;
  sphere.center = c;
  sphere.radius = r;
  scene.AddSphere("ball", sphere, tex);
  // Box whose -z face is the plane z = 3.0 around pixel (20, 90).
  Box box;
  box.box_to_world.translation() =
      Eigen::Vector3d((20 - cam.cx) / cam.fx * 3.2, (90 - cam.cy) / cam.fy * 3.2, 3.2);
  box.half_size = Eigen::Vector3d(0.2, 0.2, 0.2);
  scene.AddBox("box", box, tex);
  const Renderer renderer(scene, cam, RenderOptions());
  const cv::Mat depth = renderer.RenderDepth(Pose::Identity());
  // Along the centre ray the sphere is hit at |c| - r, i.e. z-depth z (1 - r/|c|).
  EXPECT_NEAR(depth.at<float>(30, 100), z * (1 - r / c.norm()), 1e-5);
  EXPECT_NEAR(depth.at<float>(90, 20), 3.0, 1e-5);
  EXPECT_TRUE(std::isnan(depth.at<float>(5, 5)));
  // The generic (unculled) intersection agrees with the culled renderer.
  Hit hit;
  const Eigen::Vector3d dir((100 - cam.cx) / cam.fx, (30 - cam.cy) / cam.fy, 1);
  ASSERT_TRUE(scene.Intersect(Eigen::Vector3d::Zero(), dir, &hit));
  EXPECT_NEAR(hit.t, depth.at<float>(30, 100), 1e-6);
}

TEST(RendererScenes, UnknownSceneAndBadOptionsThrow) {
  EXPECT_THROW(BuildScene("kitchen", 1, 2), std::invalid_argument);
  RenderOptions o;
  o.supersample = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = RenderOptions();
  o.noise_sigma = -1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = RenderOptions();
  o.exposure_drift = 1.5;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  Scene s;
  Rectangle bad;
  bad.u_axis = Eigen::Vector3d(1, 1, 0);  // not unit
  EXPECT_THROW(s.AddRectangle("bad", bad, 0), std::invalid_argument);
}

TEST(RendererScenes, TrajectoriesMoveLikeAHandheldCameraAt30Hz) {
  for (const std::string& name : SceneNames()) {
    const SceneSetup setup = BuildScene(name, 1, 10);
    double trans = 0, rot = 0;
    const int n = 300;
    for (int i = 1; i < n; ++i) {
      const Pose a = setup.trajectory.At((i - 1) / 30.0), b = setup.trajectory.At(i / 30.0);
      std::string why;
      ASSERT_TRUE(IsValidPose(b, &why)) << name << ": " << why;
      trans += (b.translation() - a.translation()).norm();
      rot += Eigen::AngleAxisd((a.linear().transpose() * b.linear()).eval()).angle() * 180 / M_PI;
    }
    trans /= n - 1;
    rot /= n - 1;
    EXPECT_GT(trans, 0.008) << name;
    EXPECT_LT(trans, 0.03) << name;
    EXPECT_GT(rot, 0.2) << name;
    EXPECT_LT(rot, 1.0) << name;
  }
}

TEST(RendererScenes, DepthRangesMatchTheSceneDescriptions) {
  struct Range {
    const char* name;
    double lo, hi;
  };
  // Over the default sequence (60 frames at 30 fps).
  const Range ranges[] = {{"desk", 0.5, 3.0}, {"room", 1.0, 6.0}, {"corridor", 1.0, kTumMaxDepth}};
  const PinholeCamera cam = DefaultCamera(80, 60);
  for (const Range& r : ranges) {
    const SceneSetup setup = BuildScene(r.name, 3, 2);
    const Renderer renderer(setup.scene, cam, RenderOptions());
    double lo = 1e9, hi = 0;
    for (int i = 0; i < 60; i += 3) {
      const cv::Mat d = renderer.RenderDepth(setup.trajectory.At(i / 30.0));
      for (int y = 0; y < d.rows; ++y) {
        for (int x = 0; x < d.cols; ++x) {
          const float v = d.at<float>(y, x);
          ASSERT_TRUE(std::isfinite(v)) << r.name << " frame " << i << ": ray misses the scene";
          lo = std::min<double>(lo, v);
          hi = std::max<double>(hi, v);
        }
      }
    }
    EXPECT_GE(lo, r.lo) << r.name;
    EXPECT_LE(hi, r.hi) << r.name;
    EXPECT_GT(hi - lo, 0.4 * (r.hi - r.lo)) << r.name << ": depth range too narrow";
  }
}

TEST(RendererImages, DeterministicForASeedAndDifferentAcrossSeeds) {
  const PinholeCamera cam = DefaultCamera(160, 120);
  const SceneSetup setup = BuildScene("desk", 7, 2);
  RenderOptions opt;
  opt.seed = 7;
  opt.noise_sigma = 2;
  const RenderedFrame a = Renderer(setup.scene, cam, opt).Render(setup.trajectory, 3, 0.1);
  const RenderedFrame b = Renderer(setup.scene, cam, opt).Render(setup.trajectory, 3, 0.1);
  EXPECT_TRUE(SameMat(a.image, b.image));
  EXPECT_TRUE(SameMat(a.depth, b.depth));
  opt.threads = 3;  // row-parallel rendering gives the same bytes
  const RenderedFrame c = Renderer(setup.scene, cam, opt).Render(setup.trajectory, 3, 0.1);
  EXPECT_TRUE(SameMat(a.image, c.image));
  EXPECT_TRUE(SameMat(a.depth, c.depth));
  const SceneSetup other = BuildScene("desk", 8, 2);
  opt.seed = 8;
  const RenderedFrame d = Renderer(other.scene, cam, opt).Render(other.trajectory, 3, 0.1);
  cv::Mat diff;
  cv::absdiff(a.image, d.image, diff);
  EXPECT_GT(cv::countNonZero(diff > 8), static_cast<int>(0.3 * diff.total()))
      << "another seed must give other textures";
  EXPECT_TRUE(SameMat(a.depth, d.depth)) << "the geometry does not depend on the seed";
}

TEST(RendererDataset, SameJobWritesByteIdenticalFilesInTheTumLayout) {
  DatasetJob job;
  job.scene = "room";
  job.frames = 3;
  job.width = 160;
  job.height = 120;
  job.seed = 5;
  job.render.noise_sigma = 1.5;
  const TempDir det_a("det_a"), det_b("det_b");
  job.out = det_a;
  const DatasetSummary s = RenderDataset(job, nullptr);
  EXPECT_EQ(s.frames, 3);
  const std::string first = job.out;
  job.out = det_b;
  job.preview = job.out + "/preview.png";
  RenderDataset(job, nullptr);
  const TumDataset da(first), db(job.out);
  ASSERT_EQ(da.size(), 3u);
  ASSERT_EQ(db.size(), 3u);
  EXPECT_TRUE(da.has_depth());
  EXPECT_EQ(ReadBytes(first + "/groundtruth.txt"), ReadBytes(job.out + "/groundtruth.txt"));
  EXPECT_EQ(ReadBytes(first + "/camera.txt"), ReadBytes(job.out + "/camera.txt"));
  for (size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(ReadBytes(da.frames()[i].image_path), ReadBytes(db.frames()[i].image_path));
    EXPECT_EQ(ReadBytes(da.frames()[i].depth_path), ReadBytes(db.frames()[i].depth_path));
  }
  EXPECT_FALSE(ReadBytes(job.preview).empty());
  const PinholeCamera cam = da.camera();
  EXPECT_EQ(cam.width, 160);
  EXPECT_DOUBLE_EQ(cam.fx, 131.25);
  EXPECT_DOUBLE_EQ(cam.cx, 79.5);
  EXPECT_FALSE(da.input_camera().HasDistortion());
  // Frame timestamps start at start_time and follow the frame rate.
  EXPECT_NEAR(da.frames()[0].timestamp, job.start_time, 1e-6);
  EXPECT_NEAR(da.frames()[2].timestamp, job.start_time + 2 / 30.0, 1e-6);
}

TEST(RendererDataset, WarpingWithGroundTruthReproducesTheNextFrames) {
  // Through the written files, so this also checks the pose convention of
  // groundtruth.txt (camera-to-world of the optical frame) and depth PNGs.
  for (const char* scene : {"desk", "room", "corridor"}) {
    DatasetJob job;
    job.scene = scene;
    job.frames = 4;
    job.width = 160;
    job.height = 120;
    const TempDir out(std::string("warp_") + scene);
    job.out = out;
    RenderDataset(job, nullptr);
    const TumDataset ds(job.out);
    ASSERT_EQ(ds.size(), 4u);
    const cv::Mat ia = ds.LoadImage(0), da = ds.LoadDepth(0);
    const cv::Mat ib = ds.LoadImage(3), db = ds.LoadDepth(3);
    const Pose pa = ds.frames()[0].camera_to_world, pb = ds.frames()[3].camera_to_world;
    ASSERT_GT((pa.translation() - pb.translation()).norm(), 0.02) << scene << ": no baseline";
    const WarpResult good = Warp(ia, da, pa, ib, db, pb, ds.camera());
    const WarpResult wrong = Warp(ia, da, pa, ib, db, pb, ds.camera(), true);
    const WarpResult still = Warp(ib, db, pb, ib, db, pb, ds.camera());
    const WarpResult none = Warp(ia, da, pb, ib, db, pb, ds.camera());  // motion ignored
    std::printf(
        "%s: warp median |error| %.2f on %zu px; ignoring motion %.2f; wrong convention "
        "%.2f\n",
        scene, good.median_abs_error, good.used, none.median_abs_error, wrong.median_abs_error);
    EXPECT_GT(good.used, static_cast<size_t>(0.3 * 160 * 120)) << scene;
    EXPECT_LT(good.median_abs_error, 3.0) << scene;
    EXPECT_LT(still.median_abs_error, 1e-6) << scene;
    // The test can tell: ignoring the motion or misreading the pose
    // convention gives far larger errors.
    EXPECT_GT(none.median_abs_error, 2.5 * good.median_abs_error) << scene;
    if (wrong.used > 100) {
      EXPECT_GT(wrong.median_abs_error, 2.5 * good.median_abs_error) << scene;
    }
  }
}

double AngleDeg(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd((a.linear().transpose() * b.linear()).eval()).angle() * 180.0 / M_PI;
}

TEST(RendererPoseNoise, JitterHasTheStatedSigmaAndLeavesTheImagesExact) {
  DatasetJob job;
  job.scene = "room";
  job.frames = 4;
  job.width = 80;
  job.height = 60;
  job.render.supersample = 1;
  const TempDir exact_dir("noise_exact"), jitter_dir("noise_jitter");
  job.out = exact_dir;
  RenderDataset(job, nullptr);
  const std::string exact = job.out;
  job.pose_noise.jitter_rotation_deg = 0.3;
  job.pose_noise.jitter_translation_m = 0.003;
  job.out = jitter_dir;
  RenderDataset(job, nullptr);
  const TumDataset a(exact), b(job.out);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(ReadBytes(a.frames()[i].image_path), ReadBytes(b.frames()[i].image_path));
  }
  const auto exact_poses = ReadTrajectory(exact + "/groundtruth.txt");
  const auto written_exact = ReadTrajectory(job.out + "/groundtruth_exact.txt");
  const auto noisy = ReadTrajectory(job.out + "/groundtruth.txt");
  ASSERT_EQ(exact_poses.size(), written_exact.size());
  ASSERT_EQ(exact_poses.size(), noisy.size());
  for (size_t i = 0; i < exact_poses.size(); ++i) {
    EXPECT_TRUE(exact_poses[i].camera_to_world.matrix() == written_exact[i].camera_to_world.matrix());
    EXPECT_FALSE(exact_poses[i].camera_to_world.matrix() == noisy[i].camera_to_world.matrix());
  }
  // Many draws: per-axis sigma as stated, independent per frame.
  PoseNoise jitter;
  jitter.jitter_rotation_deg = 0.3;
  jitter.jitter_translation_m = 0.003;
  PoseNoiseGenerator gen(jitter, 7);
  const Pose exact_pose = Pose::Identity();
  double sum_t2 = 0, sum_r2 = 0, sum_corr = 0;
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const Pose p = gen.Apply(exact_pose, 1.0 / 30);
    sum_t2 += p.translation().squaredNorm();
    sum_r2 += std::pow(AngleDeg(exact_pose, p), 2);
    sum_corr += p.translation().dot(previous);
    previous = p.translation();
  }
  EXPECT_NEAR(std::sqrt(sum_t2 / (3 * n)), 0.003, 0.0002);
  EXPECT_NEAR(std::sqrt(sum_r2 / (3 * n)), 0.3, 0.02);
  EXPECT_LT(std::abs(sum_corr / n), 0.1 * 3 * 0.003 * 0.003);  // independent frames
}

TEST(RendererPoseNoise, DriftIsARandomWalk) {
  PoseNoise drift;
  drift.drift_translation_m = 0.01;  // per sqrt(s)
  // Over 100 walks of 25 s the spread grows as sqrt(t): ~5 cm per axis.
  double sum2_1 = 0, sum2_25 = 0;
  for (int w = 0; w < 100; ++w) {
    PoseNoiseGenerator gen(drift, 100 + w);
    Pose p;
    for (int i = 1; i <= 750; ++i) {
      p = gen.Apply(Pose::Identity(), 1.0 / 30);
      if (i == 30) sum2_1 += p.translation().squaredNorm();
    }
    sum2_25 += p.translation().squaredNorm();
  }
  const double s1 = std::sqrt(sum2_1 / 300), s25 = std::sqrt(sum2_25 / 300);
  EXPECT_NEAR(s1, 0.01, 0.002);
  EXPECT_NEAR(s25, 0.05, 0.01);
  PoseNoise bad;
  bad.drift_rotation_deg = -1;
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
}

TEST(RendererImages, WarpHoldsWithNoiseBlurAndGainWithinTheNoise) {
  const PinholeCamera cam = DefaultCamera(160, 120);
  const SceneSetup setup = BuildScene("desk", 2, 2);
  RenderOptions opt;
  opt.seed = 2;
  opt.noise_sigma = 2.0;
  const Renderer renderer(setup.scene, cam, opt);
  const RenderedFrame a = renderer.Render(setup.trajectory, 0, 0.0);
  const RenderedFrame b = renderer.Render(setup.trajectory, 2, 2 / 30.0);
  const WarpResult w =
      Warp(a.image, a.depth, a.camera_to_world, b.image, b.depth, b.camera_to_world, cam);
  std::printf("noise 2: warp median |error| %.2f on %zu px\n", w.median_abs_error, w.used);
  EXPECT_LT(w.median_abs_error, 4.0);

  // Noise statistics: the difference to the noiseless frame has sigma ~ 2.
  RenderOptions clean = opt;
  clean.noise_sigma = 0;
  const RenderedFrame c = Renderer(setup.scene, cam, clean).Render(setup.trajectory, 2, 2 / 30.0);
  cv::Mat diff;
  cv::subtract(b.image, c.image, diff, cv::noArray(), CV_32F);
  cv::Scalar mean, sd;
  cv::meanStdDev(diff, mean, sd);
  EXPECT_NEAR(sd[0], 2.0, 0.25);
  EXPECT_NEAR(mean[0], 0.0, 0.15);
  EXPECT_TRUE(SameMat(b.depth, c.depth)) << "noise must not touch the ground truth";

  // Exposure drift scales intensities by the reported gain.
  RenderOptions drift = clean;
  drift.exposure_drift = 0.3;
  const Renderer drifting(setup.scene, cam, drift);
  const double t = 1.3;
  const RenderedFrame g = drifting.Render(setup.trajectory, 39, t);
  const RenderedFrame g0 = Renderer(setup.scene, cam, clean).Render(setup.trajectory, 39, t);
  EXPECT_GT(std::abs(g.gain - 1.0), 0.01);
  EXPECT_NEAR(cv::mean(g.image)[0] / cv::mean(g0.image)[0], g.gain, 0.02);
  EXPECT_DOUBLE_EQ(g0.gain, 1.0);

  // Motion blur averages sub-frame poses; the ground truth stays sharp.
  RenderOptions blur = clean;
  blur.motion_blur = 5;
  blur.shutter_s = 1.0 / 30;
  const RenderedFrame m = Renderer(setup.scene, cam, blur).Render(setup.trajectory, 2, 2 / 30.0);
  EXPECT_TRUE(SameMat(m.depth, c.depth));
  EXPECT_TRUE(m.camera_to_world.isApprox(c.camera_to_world));
  EXPECT_LT(GradientShare(m.image), GradientShare(c.image)) << "blur must soften gradients";
}

TEST(RendererImages, LargeShareOfPixelsHasUsableGradientAtFullSize) {
  const PinholeCamera cam = DefaultCamera(640, 480);
  for (const std::string& name : SceneNames()) {
    const SceneSetup setup = BuildScene(name, 1, 2);
    RenderOptions opt;
    const RenderedFrame f = Renderer(setup.scene, cam, opt).Render(setup.trajectory, 0, 0.0);
    const double share = GradientShare(f.image);
    std::printf("%s 640x480: gradient share (|g| > 5) %.3f\n", name.c_str(), share);
    EXPECT_GT(share, 0.4) << name;
    // Not saturated: textured, not clipped.
    EXPECT_LT(cv::countNonZero(f.image >= 255) + cv::countNonZero(f.image == 0),
              static_cast<int>(0.01 * f.image.total()))
        << name;
  }
  // A flat grey image has none.
  EXPECT_EQ(GradientShare(cv::Mat(20, 20, CV_8UC1, cv::Scalar(100))), 0.0);
}

std::string SelfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  std::string p(buf, static_cast<size_t>(n));
  return p.substr(0, p.find_last_of('/'));
}

TEST(RenderDatasetCli, BadFlagsExitWithCode2) {
  const std::string exe = SelfDir() + "/render_dataset";
  if (access(exe.c_str(), X_OK) != 0) {
    GTEST_SKIP() << exe << " not built (build the render_dataset target)";
  }
  auto run = [&](const std::string& args) {
    const int status = std::system((exe + " " + args + " > /dev/null 2>&1").c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  const TempDir out_dir("cli");
  const std::string out = out_dir;
  EXPECT_EQ(run("--scene kitchen --out " + out), 2);
  EXPECT_EQ(run("--scene desk"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --frames 0"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --frames ten"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --supersample 9"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --noise -3"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --bogus 1"), 2);
  EXPECT_EQ(run("--scene desk --out " + out + " --width"), 2);
  EXPECT_EQ(run("--scene corridor --out " + out + " --frames 2 --width 64 --height 48"), 0);
  EXPECT_EQ(TumDataset(out).size(), 2u);
  EXPECT_EQ(access((out + "/exposure.txt").c_str(), F_OK), -1) << "no drift, no exposure.txt";
  const TempDir drift_dir("cli_drift");
  const std::string drift = drift_dir;
  EXPECT_EQ(run("--scene desk --out " + drift +
                " --frames 2 --width 64 --height 48 "
                "--exposure-drift 0.2 --noise 1 --motion-blur 2 --supersample 1"),
            0);
  std::istringstream gains(ReadBytes(drift + "/exposure.txt"));
  std::string line;
  int rows = 0;
  while (std::getline(gains, line)) {
    if (line.empty() || line[0] == '#') continue;
    double ts = -1, gain = 0;
    std::istringstream(line) >> ts >> gain;
    EXPECT_GT(gain, 0.79);
    EXPECT_LT(gain, 1.21);
    ++rows;
  }
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace render
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
