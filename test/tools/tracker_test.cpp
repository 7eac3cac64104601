// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// SE3Tracker on rendered frames (tools/lib/renderer.h): a keyframe with its
// ground-truth inverse depth on the semi-dense pixels, a second frame
// rendered at a known motion; the tracker must recover the motion.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <memory>

#include <gtest/gtest.h>

#include "fpga_depth_mapper/tracking_model.h"
#include "fpga_depth_mapper/depth_propagation.h"
#include "fpga_depth_mapper/thread_pool.h"
#include "fpga_depth_mapper/tracker.h"
#include "lib/renderer.h"

namespace fdm {
namespace {

cv::Mat Quantize(const cv::Mat& radiance) {
  cv::Mat out(radiance.rows, radiance.cols, CV_8UC1);
  for (int y = 0; y < radiance.rows; ++y) {
    for (int x = 0; x < radiance.cols; ++x) {
      out.at<uint8_t>(y, x) = static_cast<uint8_t>(
          std::min(255.0, std::max(0.0, std::round(static_cast<double>(radiance.at<float>(y, x))))));
    }
  }
  return out;
}

Pose Motion(double tx, double ty, double tz, double rx_deg, double ry_deg, double rz_deg) {
  const double k = M_PI / 180;
  Pose p = Pose::Identity();
  p.linear() = (Eigen::AngleAxisd(rz_deg * k, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(ry_deg * k, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rx_deg * k, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(tx, ty, tz);
  return p;
}

double RotationErrorRad(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}
double TranslationError(const Pose& a, const Pose& b) {
  return (a.translation() - b.translation()).norm();
}

// One rendered scene (desk, 640x480): the keyframe (GT inverse depth, variance 1e-4 (1/m)^2
// on pixels with LSD-SLAM's gradient threshold) and a renderer for frames.
class TrackerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    setup_ = new render::SceneSetup(render::BuildScene("desk", 1, 4));
    camera_ = render::DefaultCamera(640, 480);
    render::RenderOptions ro;
    ro.supersample = 2;
    renderer_ = new render::Renderer(setup_->scene, camera_, ro);
    keyframe_pose_ = setup_->trajectory.At(0.5);
    keyframe_ = new Keyframe();
    keyframe_->image = Quantize(renderer_->RenderRadiance(keyframe_pose_, 0));
    keyframe_->camera_to_world = keyframe_pose_;
    const cv::Mat depth = renderer_->RenderDepth(keyframe_pose_);
    const std::vector<float> grad = MaxGradients(keyframe_->image);
    keyframe_->map.assign(static_cast<size_t>(camera_.width) * camera_.height, EmptyMapPoint());
    for (int y = 0; y < camera_.height; ++y) {
      for (int x = 0; x < camera_.width; ++x) {
        const size_t i = static_cast<size_t>(y) * camera_.width + x;
        const float d = depth.at<float>(y, x);
        if (!(std::isfinite(d) && d > 0) || grad[i] <= 5) continue;
        MapPoint& m = keyframe_->map[i];
        m = MakeHypothesis(1.0f / d, 1e-4f, 20.0f);
        m.idepth_smoothed = 1.0f / d;
        m.idepth_var_smoothed = 1e-4f;
      }
    }
    reference_ = new TrackingReference(*keyframe_, camera_, TrackerOptions().max_level);
  }
  static void TearDownTestSuite() {
    delete reference_;
    delete keyframe_;
    delete renderer_;
    delete setup_;
  }
  // The frame at keyframe_from_frame = motion; returns frame_from_keyframe.
  static cv::Mat FrameAt(const Pose& keyframe_from_frame, int index) {
    // The keyframe's jitter pattern (index 0) for every frame: the renderer's
    // supersampling jitter is then not a noise between frames.
    (void)index;
    return Quantize(renderer_->RenderRadiance(keyframe_pose_ * keyframe_from_frame, 0));
  }

  static render::SceneSetup* setup_;
  static PinholeCamera camera_;
  static render::Renderer* renderer_;
  static Pose keyframe_pose_;
  static Keyframe* keyframe_;
  static TrackingReference* reference_;
};
render::SceneSetup* TrackerTest::setup_ = nullptr;
PinholeCamera TrackerTest::camera_;
render::Renderer* TrackerTest::renderer_ = nullptr;
Pose TrackerTest::keyframe_pose_ = Pose::Identity();
Keyframe* TrackerTest::keyframe_ = nullptr;
TrackingReference* TrackerTest::reference_ = nullptr;

TEST_F(TrackerTest, ReferenceHasSemiDensePointsOnEveryLevel) {
  for (int l = 0; l < reference_->levels(); ++l) {
    const auto& lv = reference_->level(l);
    EXPECT_GT(lv.points.size(), static_cast<size_t>(lv.width * lv.height / 4)) << "level " << l;
  }
}

// buildIDepthAndIDepthVar written out plainly (the reference's first
// implementation: a full-resolution inverse depth and variance image, then
// the 2x2 merges level by level): the points of level `level`.
struct PlainLevel {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity, idepth_var;
};
PlainLevel PlainReferenceLevel(const Keyframe& kf, const PinholeCamera& camera, int level) {
  int w = kf.width(), h = kf.height();
  std::vector<float> d(static_cast<size_t>(w) * h, -1), v(d.size(), -1);
  for (size_t i = 0; i < d.size(); ++i) {
    if (IsPublishedPoint(kf.map[i])) {
      d[i] = kf.map[i].idepth_smoothed;
      v[i] = kf.map[i].idepth_var_smoothed;
    }
  }
  cv::Mat img;
  kf.image.convertTo(img, CV_32FC1);
  for (int l = 1; l <= level; ++l) {
    const int nw = w / 2, nh = h / 2;
    std::vector<float> nd(static_cast<size_t>(nw) * nh, -1), nv(nd.size(), -1);
    cv::Mat nimg(nh, nw, CV_32FC1);
    for (int y = 0; y < nh; ++y) {
      for (int x = 0; x < nw; ++x) {
        nimg.at<float>(y, x) = 0.25f * (img.at<float>(2 * y, 2 * x) + img.at<float>(2 * y, 2 * x + 1) +
                                        img.at<float>(2 * y + 1, 2 * x) +
                                        img.at<float>(2 * y + 1, 2 * x + 1));
        double ivar_sum = 0, idepth_sum = 0;
        int count = 0;
        for (int k = 0; k < 4; ++k) {
          const size_t s = static_cast<size_t>(2 * y + k / 2) * w + (2 * x + k % 2);
          if (v[s] > 0) {
            ivar_sum += 1.0 / v[s];
            idepth_sum += (1.0 / v[s]) * d[s];
            ++count;
          }
        }
        if (count > 0) {
          nd[static_cast<size_t>(y) * nw + x] = static_cast<float>(idepth_sum / ivar_sum);
          nv[static_cast<size_t>(y) * nw + x] = static_cast<float>(count / ivar_sum);
        }
      }
    }
    d.swap(nd);
    v.swap(nv);
    img = nimg;
    w = nw;
    h = nh;
  }
  double fx, fy, cx, cy;
  LevelIntrinsics(camera, level, &fx, &fy, &cx, &cy);
  PlainLevel out;
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!(v[i] > 0 && d[i] > 0 && std::isfinite(d[i]))) continue;
      const float z = 1.0f / d[i];
      out.points.emplace_back(static_cast<float>((x - cx) / fx) * z,
                              static_cast<float>((y - cy) / fy) * z, z);
      out.intensity.push_back(img.at<float>(y, x));
      out.idepth_var.push_back(v[i]);
    }
  }
  return out;
}

TEST_F(TrackerTest, ReferenceEqualsThePlainPyramidAtAnyThreadCount) {
  // Varied variances and points that are not published (no smoothed value,
  // invalid), so that the merges weigh and skip.
  Keyframe kf = *keyframe_;
  for (size_t i = 0; i < kf.map.size(); ++i) {
    MapPoint& m = kf.map[i];
    if (!m.valid()) continue;
    if (i % 7 == 0) m.idepth_var_smoothed = 0;          // valid, not published
    if (i % 11 == 0) m = EmptyMapPoint();               // invalid
    if (m.valid()) m.idepth_var_smoothed *= 1.0f + static_cast<float>(i % 13);
  }
  ThreadPool two(2), three(3);
  for (int first : {0, 1}) {
    const TrackingReference serial(kf, camera_, 5, first);
    const TrackingReference on_two(kf, camera_, 5, first, &two);
    const TrackingReference on_three(kf, camera_, 5, first, &three);
    for (int l = first; l < 5; ++l) {
      const PlainLevel plain = PlainReferenceLevel(kf, camera_, l);
      for (const TrackingReference* r : {&serial, &on_two, &on_three}) {
        const auto& lv = r->level(l);
        ASSERT_EQ(lv.points.size(), plain.points.size()) << "level " << l << " first " << first;
        ASSERT_GT(lv.points.size(), 0u);
        EXPECT_EQ(0, std::memcmp(lv.points.data(), plain.points.data(),
                                 plain.points.size() * sizeof(Eigen::Vector3f)))
            << "level " << l;
        EXPECT_EQ(lv.intensity, plain.intensity) << "level " << l;
        EXPECT_EQ(lv.idepth_var, plain.idepth_var) << "level " << l;
      }
    }
    if (first == 1) EXPECT_TRUE(serial.level(0).points.empty());
  }
}

TEST_F(TrackerTest, RecoversKnownMotions) {
  // Frame-to-frame motions of a hand-held camera at 30 fps and more.
  const Pose motions[] = {
      Motion(0.01, 0, 0, 0, 0, 0),          Motion(0, 0.01, 0.01, 0, 0, 0),
      Motion(0, 0, 0, 0.5, 0, 0),           Motion(0, 0, 0, 0, 0.5, 0.3),
      Motion(0.02, -0.01, 0.015, 0.4, -0.6, 0.5), Motion(-0.03, 0.02, -0.02, -1.0, 0.8, -0.5),
  };
  // The finest level of LSD-SLAM's defaults is level 1 (half resolution),
  // its convergence test 0.999; level 0 and 0.99999 give the 1e-4 accuracy
  // that the rendered images allow (the minimum of the error lies ~4e-5
  // from the truth: anti-aliasing and 8-bit quantisation).
  TrackerOptions options;
  options.min_level = 0;
  options.convergence_eps.fill(0.99999);
  SE3Tracker tracker(camera_, options);
  int index = 1;
  for (const Pose& m : motions) {
    const cv::Mat frame = FrameAt(m, index++);
    const Pose truth = m.inverse();
    const TrackingResult r = tracker.Track(*reference_, frame, Pose::Identity());
    ASSERT_TRUE(r.ok()) << r.Summary();
    EXPECT_LT(RotationErrorRad(r.frame_from_keyframe, truth), 1e-4) << r.Summary();
    EXPECT_LT(TranslationError(r.frame_from_keyframe, truth), 1e-4) << r.Summary();
    EXPECT_GT(r.point_usage, 0.8);
    EXPECT_GT(r.good_points, r.bad_points);
  }
}

TEST_F(TrackerTest, DefaultLevelsRecoverMotionToAFewTenThousandths) {
  SE3Tracker tracker(camera_);
  const Pose m = Motion(0.02, -0.01, 0.015, 0.4, -0.6, 0.5);
  const TrackingResult r = tracker.Track(*reference_, FrameAt(m, 7), Pose::Identity());
  ASSERT_TRUE(r.ok()) << r.Summary();
  std::cout << "640x480, default levels: " << r.Summary() << ", " << r.ms << " ms, "
            << r.point_passes << " point passes, modelled on the fabric at 100 MHz: "
            << ModelledTrackingMs(r, camera_.width, camera_.height) << " ms\n";
  EXPECT_GT(r.point_passes, 2 * r.reference_points);  // every level streams its points
  EXPECT_LT(RotationErrorRad(r.frame_from_keyframe, m.inverse()), 5e-4) << r.Summary();
  EXPECT_LT(TranslationError(r.frame_from_keyframe, m.inverse()), 5e-4) << r.Summary();
  EXPECT_EQ(r.stop[0], StopReason::kNone);  // level 0 not run by default
  EXPECT_NE(r.stop[1], StopReason::kNone);
}

// Convergence basin (desk scene, depths 0.6-2.9 m, 640x480, LSD-SLAM's
// default levels 4..1): from an initial estimate off by 8 cm and 4 degrees
// the tracker converges; the test also shows that it does not from far
// enough away, so that the basin is a real limit.
TEST_F(TrackerTest, ConvergenceBasin) {
  SE3Tracker tracker(camera_);
  const Pose m = Motion(0.01, 0.0, 0.01, 0.3, 0.3, 0.0);
  const cv::Mat frame = FrameAt(m, 9);
  const Pose truth = m.inverse();
  const Pose errors[] = {Motion(0.08, 0, 0, 0, 0, 0), Motion(0, 0.08, 0, 0, 0, 0),
                         Motion(0, 0, 0.08, 0, 0, 0), Motion(0, 0, 0, 4, 0, 0),
                         Motion(0, 0, 0, 0, 4, 0),    Motion(0, 0, 0, 0, 0, 4),
                         Motion(0.05, -0.05, 0, 2, 2, 0)};
  for (const Pose& e : errors) {
    const TrackingResult r = tracker.Track(*reference_, frame, e * truth);
    ASSERT_TRUE(r.ok()) << r.Summary();
    EXPECT_LT(RotationErrorRad(r.frame_from_keyframe, truth), 1e-3) << r.Summary();
    EXPECT_LT(TranslationError(r.frame_from_keyframe, truth), 2e-3) << r.Summary();
  }
  const TrackingResult far = tracker.Track(*reference_, frame, Motion(0, 0, 0, 0, 25, 0) * truth);
  EXPECT_FALSE(far.ok() && RotationErrorRad(far.frame_from_keyframe, truth) < 1e-3)
      << far.Summary();
}

TEST_F(TrackerTest, BlankImageIsAFailureNotAnException) {
  SE3Tracker tracker(camera_);
  const cv::Mat blank(camera_.height, camera_.width, CV_8UC1, cv::Scalar(128));
  TrackingResult r;
  ASSERT_NO_THROW(r = tracker.Track(*reference_, blank, Pose::Identity()));
  EXPECT_FALSE(r.ok()) << r.Summary();
  EXPECT_EQ(r.status, TrackingStatus::kDegenerate) << r.Summary();
}

TEST_F(TrackerTest, EmptyKeyframeIsNoReference) {
  Keyframe empty = *keyframe_;
  empty.map.assign(empty.map.size(), EmptyMapPoint());
  const TrackingReference ref(empty, camera_, 5);
  SE3Tracker tracker(camera_);
  const TrackingResult r = tracker.Track(ref, keyframe_->image, Pose::Identity());
  EXPECT_EQ(r.status, TrackingStatus::kNoReference);
}

TEST_F(TrackerTest, MotionOutOfViewDiverges) {
  SE3Tracker tracker(camera_);
  // 3 m sideways: nothing of the keyframe is in view.
  const TrackingResult r =
      tracker.Track(*reference_, FrameAt(Pose::Identity(), 11), Motion(30, 0, 0, 0, 0, 0));
  EXPECT_EQ(r.status, TrackingStatus::kDiverged) << r.Summary();
}

TEST_F(TrackerTest, SameInputSamePoseBitForBit) {
  SE3Tracker tracker(camera_);
  const cv::Mat frame = FrameAt(Motion(0.01, 0.01, 0, 0.2, 0.1, 0), 12);
  const TrackingResult a = tracker.Track(*reference_, frame, Pose::Identity());
  const TrackingResult b = tracker.Track(*reference_, frame, Pose::Identity());
  EXPECT_EQ(0, std::memcmp(a.frame_from_keyframe.data(), b.frame_from_keyframe.data(),
                           sizeof(double) * 16));
  EXPECT_EQ(a.residual, b.residual);
}

// The blocks' sums are added in block order: 1, 2 and 4 threads give the
// same pose, residual and counts bit for bit.
TEST_F(TrackerTest, SamePoseAtAnyThreadCount) {
  const cv::Mat frame = FrameAt(Motion(0.02, -0.01, 0.01, 0.3, -0.4, 0.2), 13);
  TrackingResult results[3];
  const int threads[3] = {1, 2, 4};
  for (int i = 0; i < 3; ++i) {
    TrackerOptions o;
    o.threads = threads[i];
    SE3Tracker tracker(camera_, o);
    results[i] = tracker.Track(*reference_, frame, Pose::Identity());
    ASSERT_TRUE(results[i].ok()) << results[i].Summary();
  }
  // Wall time of the frame's track at 1 and 2 threads, interleaved so that
  // the machine's load drifts alike for both (printed for BENCHMARKS.md, not
  // asserted).
  {
    TrackerOptions o1, o2;
    o2.threads = 2;
    SE3Tracker t1(camera_, o1), t2(camera_, o2);
    const FramePyramid pyramid(frame, o1.max_level, o1.min_level);
    std::vector<double> ms1, ms2, ratio;
    for (int k = 0; k < 9; ++k) {
      const double a = t1.Track(*reference_, pyramid, Pose::Identity()).ms;
      const double b = t2.Track(*reference_, pyramid, Pose::Identity()).ms;
      ms1.push_back(a);
      ms2.push_back(b);
      ratio.push_back(b / a);
    }
    for (auto* v : {&ms1, &ms2, &ratio}) std::sort(v->begin(), v->end());
    std::cout << "640x480 desk frame, levels 4..1, pyramid built once: median track " << ms1[4]
              << " ms at 1 thread, " << ms2[4] << " ms at 2 threads, median pair ratio "
              << ratio[4] << "\n";
  }
  for (int i = 1; i < 3; ++i) {
    EXPECT_EQ(0, std::memcmp(results[0].frame_from_keyframe.data(),
                             results[i].frame_from_keyframe.data(), sizeof(double) * 16))
        << threads[i] << " threads";
    EXPECT_EQ(results[0].residual, results[i].residual) << threads[i] << " threads";
    EXPECT_EQ(results[0].point_usage, results[i].point_usage) << threads[i] << " threads";
    EXPECT_EQ(results[0].good_points, results[i].good_points) << threads[i] << " threads";
    EXPECT_EQ(results[0].iterations, results[i].iterations) << threads[i] << " threads";
  }
}

TEST(TrackerOptionsTest, ValidateNamesTheBadOption) {
  TrackerOptions o;
  EXPECT_NO_THROW(o.Validate());
  o.max_level = 1;
  o.min_level = 1;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = TrackerOptions();
  o.huber_d = 0;
  try {
    o.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("huber_d"), std::string::npos);
  }
  o = TrackerOptions();
  o.convergence_eps[2] = 1.5;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
  o = TrackerOptions();
  o.threads = 0;
  EXPECT_THROW(o.Validate(), std::invalid_argument);
}

// A prior without information is the tracker alone, bit for bit.
TEST_F(TrackerTest, PriorWithoutInformationIsTheTrackerAlone) {
  SE3Tracker tracker(camera_);
  const Pose m = Motion(0.01, 0.0, 0.01, 0.3, 0.3, 0.0);
  const cv::Mat frame = FrameAt(m, 9);
  const Pose start = Motion(0.02, 0, 0, 0, 1, 0) * m.inverse();
  const PosePrior none = PosePrior::FromSigmas(Motion(0.05, 0, 0, 0, 0, 0), 0, 0);
  const TrackingResult a = tracker.Track(*reference_, frame, start);
  const TrackingResult b = tracker.Track(*reference_, frame, start, &none);
  EXPECT_EQ(a.frame_from_keyframe.matrix(), b.frame_from_keyframe.matrix());
  EXPECT_EQ(a.residual, b.residual);
  EXPECT_EQ(b.prior_cost, 0);
}

// The prior holds the pose as firmly as its deviation says: a loose one
// leaves the images' answer, a tight one keeps its mean, in between the
// pose moves monotonically from the one to the other; the images' error
// grows as the prior tightens, and the prior's cost is reported.
TEST_F(TrackerTest, APriorPullsThePoseTowardsItsMean) {
  SE3Tracker tracker(camera_);
  const Pose m = Motion(0.01, 0.0, 0.01, 0.3, 0.3, 0.0);
  const cv::Mat frame = FrameAt(m, 9);
  const Pose truth = m.inverse();
  const Pose mean = Motion(0.02, 0, 0, 0, 0, 0.5) * truth;  // 2 cm and 0.5 deg off
  double last_to_mean = 1e9, last_residual = -1;
  for (const double sigma : {1.0, 0.01, 0.002, 1e-5}) {
    const PosePrior prior = PosePrior::FromSigmas(mean, sigma, sigma);
    const TrackingResult r = tracker.Track(*reference_, frame, truth, &prior);
    const double to_mean = TranslationError(r.frame_from_keyframe, mean);
    const double to_truth = TranslationError(r.frame_from_keyframe, truth);
    std::printf("PRIOR sigma=%g: %.5f m from the truth, %.5f m from the mean, residual %.3f, "
                "prior cost %.4f\n", sigma, to_truth, to_mean, r.residual, r.prior_cost);
    if (sigma == 1.0) {
      EXPECT_LT(to_truth, 2e-3) << r.Summary();
    }
    if (sigma == 1e-5) {
      EXPECT_LT(to_mean, 1e-4) << r.Summary();
      EXPECT_LT(RotationErrorRad(r.frame_from_keyframe, mean), 1e-4) << r.Summary();
    }
    EXPECT_LT(to_mean, last_to_mean) << "sigma " << sigma;
    EXPECT_GT(r.residual, last_residual) << "sigma " << sigma;
    EXPECT_GT(r.prior_cost, 0);
    last_to_mean = to_mean;
    last_residual = r.residual;
  }
}

TEST(PosePriorTest, FromSigmasRefusesNegativeAndNotFinite) {
  EXPECT_THROW(PosePrior::FromSigmas(Pose::Identity(), -1, 0), std::invalid_argument);
  EXPECT_THROW(PosePrior::FromSigmas(Pose::Identity(), 0, std::nan("")), std::invalid_argument);
  EXPECT_THROW(PosePrior::FromSigmas(Pose::Identity(), INFINITY, 0), std::invalid_argument);
  const PosePrior p = PosePrior::FromSigmas(Pose::Identity(), 0.01, 0);
  EXPECT_DOUBLE_EQ(p.information[0], 1e4);
  EXPECT_EQ(p.information[5], 0);
}

TEST(Se3LogTest, InvertsSe3Exp) {
  Eigen::Matrix<double, 6, 1> xi;
  for (const double angle : {0.0, 1e-6, 0.01, 0.5, 2.0}) {
    xi << 0.1, -0.2, 0.3, 0.6 * angle, -0.8 * angle, 0;
    EXPECT_LT((Se3Log(Se3Exp(xi)) - xi).norm(), 1e-9) << "angle " << angle;
  }
}

TEST(Se3ExpTest, SmallAndLargeAngles) {
  Eigen::Matrix<double, 6, 1> xi;
  xi << 0.1, -0.2, 0.3, 0, 0, 0;
  EXPECT_LT((Se3Exp(xi).translation() - xi.head<3>()).norm(), 1e-15);
  xi << 0, 0, 0, 0, 0, M_PI / 2;
  const Pose p = Se3Exp(xi);
  EXPECT_NEAR(p.linear()(1, 0), 1.0, 1e-12);
  EXPECT_TRUE(IsValidPose(p));
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
