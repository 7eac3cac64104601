// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Two-view initialization of the first keyframe (no ROS): corners of the
// first frame tracked frame to frame (pyramidal Lucas-Kanade with a
// forward-backward check) until their median flow is large enough, then the
// relative pose of the first and the current frame from the essential
// matrix (five-point RANSAC, cheirality), with ORB-SLAM's model selection:
// a homography that explains the correspondences as well as the essential
// matrix (a pure rotation, a planar scene) is refused, as is a median
// triangulation angle below a minimum. The translation has unit length; the
// caller fixes the scale. A failure is a status, never an exception.
#ifndef FPGA_DEPTH_MAPPER_TWO_VIEW_INIT_H_
#define FPGA_DEPTH_MAPPER_TWO_VIEW_INIT_H_

#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

struct TwoViewOptions {
  // Corners of the first frame (cv::goodFeaturesToTrack).
  int max_features = 1000;
  double feature_quality = 0.01;       ///< relative to the strongest corner
  double min_feature_distance = 8.0;   ///< pixels between corners
  int min_features = 60;               ///< fewer in the first frame: kTooFewFeatures
  // Pyramidal Lucas-Kanade from frame to frame.
  int klt_window = 11;                 ///< pixels (odd; larger windows straddle depth edges)
  int klt_levels = 3;                  ///< pyramid levels above the image
  double max_forward_backward_px = 0.5;///< forward-then-backward round trip error
  /// Fewer left: kLostFeatures, and the caller starts over from the
  /// current frame. ORB-SLAM's MonocularInitialization takes a new reference
  /// below 100 matches: a reference that has lost most of its corners (the
  /// camera turned away) rarely gets enough inliers any more (EuRoC MH_05's
  /// lift-off: with 50, 17 frames of too_few_inliers on 50-60 corners; with
  /// 100 the start comes 28 frames earlier).
  int min_tracked = 100;
  // When to try the two-view geometry.
  int min_frames = 2;                  ///< frames after the first before trying
  /// No success by then and the median flow no longer growing (by
  /// flow_growth over the last growth_window frames): kTooManyFrames. A
  /// reference whose flow still grows is kept: a slow camera gets its
  /// parallax later, never a restart that throws it away.
  int max_frames = 40;
  int growth_window = 10;
  double flow_growth = 1.1;
  /// Median displacement before trying, in focal lengths (pixels / fx,
  /// about radians: the same motion at any image size; 0.03 = 16 px at
  /// 640x480's fx of 525). A floor: what accepts a view is the parallax,
  /// the inliers and the model selection. The view must also stay within the
  /// first update's search (the kernel's scan bound, 80 px at 640x480): a
  /// camera near its subject has largest disparities several times the
  /// median (the real fr3_teddy frames: 137 px at a 25 px floor, the near
  /// points then mapped wrong and the track 12 % of the path off; 76 px and
  /// 0.5 % at 16 px).
  double min_median_flow = 0.03;
  // Geometry.
  // The measurement noise of the flow is per pixel (the tracking's sub-pixel
  // precision), so these two stay in pixels at any image size.
  double ransac_threshold_px = 1.0;    ///< essential matrix inlier distance
  double ransac_confidence = 0.999;
  double pixel_sigma = 1.0;            ///< sigma of the model-selection scores (px)
  /// ORB-SLAM's RH = SH / (SH + SF) above this: refused (its code's 0.40;
  /// its paper says 0.45). A slow camera's first views score 0.44-0.47 on a
  /// room at 1.5-5 m long after they have parallax: 0.45 starts the rendered
  /// room at 3 mm per frame 15 frames earlier (depth 0.30 % against 1.16 %
  /// median error), but from a narrower baseline whose pose is less certain
  /// (the node's 320x240 room: trajectory 6.65 % off against 1.04 %; EuRoC
  /// MH_05 3.05 % against 1.26 %, from frame 10 instead of 50).
  double max_homography_ratio = 0.40;
  /// Median triangulation angle of the inliers (ORB-SLAM: 1 deg). 0.5
  /// starts the slow rendered corridor (3 mm per frame, far walls) at 18
  /// frames instead of 39 at the same accuracy, EuRoC MH_05 at 47 instead of
  /// 50 (ATE 1.34 % against 1.57 %); refine's re-map keeps 1
  /// (MappingOptions::refine_two_view_min_parallax_deg).
  double min_parallax_deg = 0.5;
  double min_inlier_share = 0.6;       ///< cheirality-passing inliers / tracked
  int min_inliers = 40;
  /// Throws std::invalid_argument naming the first bad option.
  void Validate() const;
};

enum class TwoViewStatus {
  kOk,                  ///< a relative pose with enough parallax
  kNotStarted,          ///< Add before a successful Start
  kTooFewFeatures,      ///< the first frame has too few corners (restart on another frame)
  kLostFeatures,        ///< too few corners survived the tracking (restart)
  kNeedMoreMotion,      ///< median flow below the minimum (or too few frames): keep adding
  kHomography,          ///< a homography explains the motion: rotation or planar (keep adding)
  kTooLittleParallax,   ///< median triangulation angle below the minimum (keep adding)
  kTooFewInliers,       ///< the essential matrix or cheirality left too few points (keep adding)
  kTooManyFrames,       ///< max_frames reached without success (restart)
};
const char* ToString(TwoViewStatus status);
/// The initializer cannot succeed from this first frame any more: restart.
bool IsTerminal(TwoViewStatus status);

struct TwoViewResult {
  TwoViewStatus status = TwoViewStatus::kNotStarted;
  bool ok() const { return status == TwoViewStatus::kOk; }
  /// X_second = second_from_first * X_first; |translation| = 1. Valid if ok.
  Pose second_from_first = Pose::Identity();
  int frames = 0;                  ///< frames added since Start
  int tracked = 0;                 ///< corners tracked into this frame
  int inliers = 0;                 ///< essential inliers passing cheirality
  double median_flow_px = 0;
  double homography_ratio = 0;     ///< RH (0 until tried)
  double median_parallax_deg = 0;  ///< of the inliers (0 until tried)
  /// Mean inverse depth of the triangulated inliers in the first camera, in
  /// the unit of the translation (valid if ok).
  double mean_idepth = 0;
  /// The largest disparity of the inliers in the second image (pixels):
  /// the distance from where the first view's ray through the point lands
  /// at infinity (rotation only) to the point. A depth search along the
  /// epipolar line from infinity must reach this far (valid if ok).
  double max_disparity_px = 0;
};

/// The geometry step alone, on correspondences (pixels) of two frames.
TwoViewResult EstimateTwoView(const std::vector<cv::Point2f>& first,
                              const std::vector<cv::Point2f>& second,
                              const PinholeCamera& camera, const TwoViewOptions& options);

/// Deterministic: OpenCV's RANSAC draws from its own fixed-seed generator,
/// and the corner and flow computations are per pixel / per point.
class TwoViewInitializer {
 public:
  /// Throws std::invalid_argument on bad options or camera.
  TwoViewInitializer(const PinholeCamera& camera, const TwoViewOptions& options = {});
  /// Starts over with `image` (CV_8UC1, camera size) as the first frame:
  /// kNeedMoreMotion on success, kTooFewFeatures otherwise. Throws
  /// std::invalid_argument on a wrong image size or type.
  TwoViewStatus Start(const cv::Mat& image);
  /// Tracks the corners into the next frame and tries the geometry.
  TwoViewResult Add(const cv::Mat& image);
  bool started() const { return started_; }
  void Reset() { started_ = false; }
  const TwoViewOptions& options() const { return options_; }

 private:
  void CheckImage(const cv::Mat& image) const;
  PinholeCamera camera_;
  TwoViewOptions options_;
  bool started_ = false;
  int frames_ = 0;
  std::vector<double> flow_history_;  // median flow per frame since Start
  std::vector<cv::Mat> first_pyramid_, previous_pyramid_;
  std::vector<cv::Point2f> first_, current_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TWO_VIEW_INIT_H_
