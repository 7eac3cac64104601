// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Direct SE3 tracking of a frame against a keyframe's semi-dense inverse
// depth, after LSD-SLAM's SE3Tracker (no ROS, no globals):
//
//   * TrackingReference: the keyframe's published points (smoothed inverse
//     depth d and variance), on an image pyramid (2x2 means of the image;
//     inverse depth merged per 2x2 block as the inverse-variance weighted
//     mean, variance = count / sum of inverse variances, as LSD-SLAM's
//     buildIDepthAndIDepthVar), each with its 3D point in keyframe
//     coordinates and its keyframe intensity.
//   * residual r = I_frame(warp(p)) - I_keyframe(p) for every point that
//     lands inside the frame (u, v in (1, size - 2)), bilinear intensity and
//     central-difference gradient;
//   * calcWeightsAndResidual: the depth variance is propagated through the
//     warp, dr/dd = g . (t z' - t_z p') / (z'^2 d) with g = (fx Ix, fy Iy),
//     w_p = 1 / (cameraPixelNoise2 + var_weight * var(d) * (dr/dd)^2),
//     Huber weight on sqrt(w_p) |r| at huber_d / 2; the error is
//     sum(w_h w_p r^2) / n;
//   * Levenberg-Marquardt on se(3), left increments T <- exp(xi) T, A's
//     diagonal scaled by (1 + lambda); levels max_level-1 .. min_level
//     coarse to fine (LSD-SLAM: 4 .. 1, i.e. the finest level used is half
//     resolution), per level at most max_iterations[level] iterations, stop
//     on error ratio > convergence_eps, on a step below step_size_min, or on
//     too few points in view (diverged);
//   * quality as LSD-SLAM's trackingWasGood: good points (r^2 below
//     MAX_DIFF_CONSTANT + MAX_DIFF_GRAD_MULT |grad|^2) over all pixels of the
//     finest level > min_good_per_all and good / (good + bad) >
//     min_good_per_good;
//   * pointUsage: sum over points in view of min(1, z_keyframe / z_frame)
//     over all reference points (keyframe selection's usage term).
//
// Not in this tracker: LSD-SLAM's affine lighting estimation (off by
// default in LSD-SLAM as well) and LSD-SLAM's hand-written SSE/NEON
// variants (the normal equations here are built four points at a time in
// float, as LSD-SLAM's SSE path, with the compiler's vector extension).
//
// Determinism: the reference points are cut into fixed blocks of 2048 (in
// raster order); the error and usage are summed per block in double, the
// normal equations per block in four float lanes (lane k: the block's
// points k, k + 4, ...) whose sums are added in lane order in double; the
// blocks' sums are added in block order, whichever thread computed a block.
// The same input gives the same pose bit for bit at any thread count. The
// keyframe's reference and the frame's pyramid are built in row bands (each
// band writes its own rows), also on the pool.
#ifndef FPGA_DEPTH_MAPPER_TRACKER_H_
#define FPGA_DEPTH_MAPPER_TRACKER_H_

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/keyframe.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

class ThreadPool;

constexpr int kTrackerMaxLevels = 6;

struct TrackerOptions {
  /// Levels used: max_level - 1 down to min_level (SE3TRACKING_MAX_LEVEL 5,
  /// SE3TRACKING_MIN_LEVEL 1). Level l is the image downsampled by 2^l.
  int min_level = 1;
  int max_level = 5;
  /// Per level (index = level), LSD-SLAM's DenseDepthTrackerSettings.
  std::array<int, kTrackerMaxLevels> max_iterations = {5, 20, 50, 100, 100, 100};
  std::array<double, kTrackerMaxLevels> lambda_initial = {0, 0, 0, 0, 0, 0};
  std::array<double, kTrackerMaxLevels> convergence_eps = {0.999, 0.999, 0.999,
                                                           0.999, 0.999, 0.999};
  std::array<double, kTrackerMaxLevels> step_size_min = {1e-8, 1e-8, 1e-8, 1e-8, 1e-8, 1e-8};
  double lambda_success_fac = 0.5;  ///< lambdaSuccessFac
  double lambda_fail_fac = 2.0;     ///< lambdaFailFac
  double huber_d = 3.0;             ///< huber_d
  double var_weight = 1.0;          ///< var_weight
  double camera_pixel_noise2 = 4.0 * 4.0;       ///< cameraPixelNoise2
  double max_diff_constant = 40.0 * 40.0;       ///< MAX_DIFF_CONSTANT (good-point test)
  double max_diff_grad_mult = 0.5 * 0.5;        ///< MAX_DIFF_GRAD_MULT
  double min_good_per_all = 0.04;               ///< MIN_GOODPERALL_PIXEL
  double min_good_per_all_absmin = 0.01;        ///< MIN_GOODPERALL_PIXEL_ABSMIN (diverged below)
  double min_good_per_good = 0.5;               ///< MIN_GOODPERGOOD_PIXEL
  /// Threads (the caller's included) that warp the points and build the
  /// normal equations, 1..256; the result is the same at any count.
  int threads = 1;
  /// Throws std::invalid_argument naming the first bad option.
  void Validate() const;
};

enum class TrackingStatus {
  kGood,          ///< converged with enough good points (LSD-SLAM trackingWasGood)
  kPoorQuality,   ///< ran to the end, but too few good points (!trackingWasGood)
  kDiverged,      ///< too few points in view at some level (LSD-SLAM diverged)
  kNoReference,   ///< the keyframe has too few points with depth to track against
  kDegenerate,    ///< the normal equations were singular or not finite (no texture)
};
const char* ToString(TrackingStatus status);

/// Why the iterations of a level ended.
enum class StopReason {
  kNone,           ///< level not run
  kConverged,      ///< error ratio above convergence_eps
  kStepTooSmall,   ///< rejected step below step_size_min
  kMaxIterations,  ///< max_iterations reached
  kFailed,         ///< the level ended in a failure status
};
const char* ToString(StopReason reason);

struct TrackingResult {
  TrackingStatus status = TrackingStatus::kNoReference;
  bool ok() const { return status == TrackingStatus::kGood; }
  /// X_frame = frame_from_keyframe * X_keyframe; the initial estimate when
  /// the track failed before any step.
  Pose frame_from_keyframe = Pose::Identity();
  double residual = 0;      ///< final weighted error (calcWeightsAndResidual) at the finest level
  /// With a PosePrior: its term delta^T diag(information) delta at the
  /// final pose (not part of `residual`); 0 without one.
  double prior_cost = 0;
  /// LSD-SLAM pointUsage at the final pose; it and the good and bad points
  /// are counted on the finest level only (0 if the track ended before it)
  double point_usage = 0;
  int good_points = 0;      ///< at the finest level and final pose
  int bad_points = 0;
  int reference_points = 0; ///< reference points at the finest level
  std::array<int, kTrackerMaxLevels> iterations{};  ///< per level
  std::array<StopReason, kTrackerMaxLevels> stop{};  ///< per level
  StopReason final_stop = StopReason::kNone;        ///< of the finest level that ran
  double ms = 0;            ///< wall time of Track
  /// Points streamed: reference points per residual evaluation plus points
  /// in view per normal-equation build (ModelledTrackingMs).
  int64_t point_passes = 0;
  std::string Summary() const;
};

/// The keyframe side of tracking, built once per keyframe state.
class TrackingReference {
 public:
  /// camera: the undistorted camera of the keyframe image. Uses the
  /// published points (IsPublishedPoint) with their smoothed inverse depth
  /// and variance. Levels below first_level get no points (they are not
  /// tracked on: TrackerOptions::min_level). pool: the 2x2 merges of the
  /// inverse depth in row bands on its threads (not reentrant: no other Run
  /// on it meanwhile); the same reference at any thread count.
  TrackingReference(const Keyframe& keyframe, const PinholeCamera& camera, int levels,
                    int first_level = 0, ThreadPool* pool = nullptr);
  /// Points at a level: position in keyframe coordinates, its inverse depth
  /// (1 / z), intensity, variance of the inverse depth.
  struct Level {
    int width = 0, height = 0;
    double fx = 0, fy = 0, cx = 0, cy = 0;
    std::vector<Eigen::Vector3f> points;
    std::vector<float> idepth, intensity, idepth_var;
  };
  const Level& level(int l) const { return levels_[l]; }
  int levels() const { return static_cast<int>(levels_.size()); }

 private:
  std::vector<Level> levels_;
};

/// The frame side: image pyramid with gradients.
struct FramePyramid {
  struct Level {
    int width = 0, height = 0;
    cv::Mat image;  ///< CV_32FC1
    /// CV_32FC4 (intensity, gx, gy, 0): gx, gy central differences (0 at the
    /// border), interleaved so that one bilinear sample reads all three;
    /// empty below first_gradient_level
    cv::Mat igg;
  };
  std::vector<Level> levels;
  /// image: CV_8UC1. Throws std::invalid_argument on a wrong type. pool:
  /// the levels in row bands on its threads (the same pyramid at any count).
  FramePyramid(const cv::Mat& image, int levels, int first_gradient_level = 0,
               ThreadPool* pool = nullptr);
};

/// Camera intrinsics of pyramid level `level` (LSD-SLAM: f / 2^l,
/// c = (c + 0.5) / 2^l - 0.5).
void LevelIntrinsics(const PinholeCamera& camera, int level, double* fx, double* fy, double* cx,
                     double* cy);

/// se(3) exponential: xi = (translation part v, rotation part omega).
Pose Se3Exp(const Eigen::Matrix<double, 6, 1>& xi);
/// se(3) logarithm, the inverse of Se3Exp (rotation angle below pi).
Eigen::Matrix<double, 6, 1> Se3Log(const Pose& motion);

/// A Gaussian prior on the tracked pose (refine: the given poses' relative
/// motion). The tracker then minimizes the mean photometric error (the
/// `residual`, calcWeightsAndResidual's sum over n points / n) plus
/// delta^T diag(information) delta, delta = Se3Log(T * mean^-1), T the
/// frame_from_keyframe being estimated: a deviation of one standard
/// deviation on one axis costs as much as a mean weighted residual of 1.
/// (The prior weighs as the mean, not as one more point: the points' errors
/// are far from independent — they share the keyframe's depth errors — and
/// in sum units any prior drowns in thousands of them.) Gauss-Newton adds
/// n diag(information) to A and n diag(information) delta to b.
/// information = (1 / sigma_t^2 per translation axis in m^-2, 1 / sigma_r^2
/// per rotation axis in rad^-2); a 0 leaves that axis free.
struct PosePrior {
  Pose frame_from_keyframe = Pose::Identity();  ///< the mean
  Eigen::Matrix<double, 6, 1> information = Eigen::Matrix<double, 6, 1>::Zero();
  /// information from standard deviations (m, rad); 0 = no prior on those axes.
  static PosePrior FromSigmas(const Pose& mean, double sigma_translation, double sigma_rotation);
};

class SE3Tracker {
 public:
  /// Throws std::invalid_argument on bad options or camera. pool: the
  /// threads to run on instead of a pool of options.threads of its own (the
  /// same result at any count; DepthMapper shares its pool with the map
  /// update this way); null = its own pool if options.threads > 1.
  SE3Tracker(const PinholeCamera& camera, const TrackerOptions& options = {},
             std::shared_ptr<ThreadPool> pool = nullptr);
  /// Aligns `frame_image` (CV_8UC1, camera size) to the reference, starting
  /// at `initial_frame_from_keyframe`. Never throws for image content; a
  /// failed track is a status. Throws std::invalid_argument for a wrong
  /// image size or type or a reference built with too few levels. With
  /// a pool, overlapping calls take turns on it.
  /// prior: a Gaussian prior on the pose (null: none, LSD-SLAM's tracker).
  TrackingResult Track(const TrackingReference& reference, const cv::Mat& frame_image,
                       const Pose& initial_frame_from_keyframe,
                       const PosePrior* prior = nullptr) const;
  TrackingResult Track(const TrackingReference& reference, const FramePyramid& frame,
                       const Pose& initial_frame_from_keyframe,
                       const PosePrior* prior = nullptr) const;
  const TrackerOptions& options() const { return options_; }

 private:
  PinholeCamera camera_;
  TrackerOptions options_;
  std::shared_ptr<ThreadPool> pool_;  ///< given, or its own if options_.threads > 1
  /// The warped points' buffers, kept from one Track to the next (about 2 MB
  /// each at 640x480, which a fresh allocation would fault in per frame); a
  /// Track that finds them in use by another call uses buffers of its own.
  struct Scratch;
  std::shared_ptr<Scratch> scratch_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TRACKER_H_
