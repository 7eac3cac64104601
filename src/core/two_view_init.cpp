// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Two-view initialization (see two_view_init.h). The model selection follows
// ORB-SLAM's Initializer: both models are scored over all correspondences
// with the symmetric chi-square truncated at 5.991 (homography, 2 dof) and
// 3.841 (epipolar distance, 1 dof; scored against 5.991 like the
// homography), RH = SH / (SH + SF); ORB-SLAM's code takes the homography
// above 0.40 (its paper: 0.45). Here a homography-explained motion is
// refused rather than decomposed (the decomposition's pose was 8-16 deg off
// in the translation's direction at the parallax of a slow start): below
// the bound the essential matrix (five points, not degenerate on a plane as
// the eight-point fundamental matrix is) is taken, and the parallax test
// refuses what is a rotation.
#include "fpga_depth_mapper/two_view_init.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

namespace fdm {

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

cv::Matx33d CameraMatrix(const PinholeCamera& c) {
  return cv::Matx33d(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
}

// ORB-SLAM's CheckHomography score: symmetric transfer, chi-square 5.991.
double HomographyScore(const cv::Matx33d& h, const std::vector<cv::Point2f>& a,
                       const std::vector<cv::Point2f>& b, double inv_sigma2) {
  const double th = 5.991;
  const cv::Matx33d hinv = h.inv();
  double score = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const cv::Vec3d pa(a[i].x, a[i].y, 1), pb(b[i].x, b[i].y, 1);
    const cv::Vec3d ab = h * pa, ba = hinv * pb;
    if (!(std::fabs(ab[2]) > 1e-12) || !(std::fabs(ba[2]) > 1e-12)) continue;
    const double e1 = (std::pow(ab[0] / ab[2] - pb[0], 2) + std::pow(ab[1] / ab[2] - pb[1], 2)) *
                      inv_sigma2;
    const double e2 = (std::pow(ba[0] / ba[2] - pa[0], 2) + std::pow(ba[1] / ba[2] - pa[1], 2)) *
                      inv_sigma2;
    if (e1 < th) score += th - e1;
    if (e2 < th) score += th - e2;
  }
  return score;
}

// ORB-SLAM's CheckFundamental score: epipolar distances both ways,
// chi-square 3.841, scored against 5.991.
double FundamentalScore(const cv::Matx33d& f, const std::vector<cv::Point2f>& a,
                        const std::vector<cv::Point2f>& b, double inv_sigma2) {
  const double th = 3.841, th_score = 5.991;
  double score = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    const cv::Vec3d pa(a[i].x, a[i].y, 1), pb(b[i].x, b[i].y, 1);
    const cv::Vec3d lb = f * pa, la = f.t() * pb;
    const double nb = lb[0] * lb[0] + lb[1] * lb[1], na = la[0] * la[0] + la[1] * la[1];
    if (!(nb > 0) || !(na > 0)) continue;
    const double e1 = std::pow(lb.dot(pb), 2) / nb * inv_sigma2;
    const double e2 = std::pow(la.dot(pa), 2) / na * inv_sigma2;
    if (e1 < th) score += th_score - e1;
    if (e2 < th) score += th_score - e2;
  }
  return score;
}

}  // namespace

const char* ToString(TwoViewStatus status) {
  switch (status) {
    case TwoViewStatus::kOk: return "ok";
    case TwoViewStatus::kNotStarted: return "not_started";
    case TwoViewStatus::kTooFewFeatures: return "too_few_features";
    case TwoViewStatus::kLostFeatures: return "lost_features";
    case TwoViewStatus::kNeedMoreMotion: return "need_more_motion";
    case TwoViewStatus::kHomography: return "homography";
    case TwoViewStatus::kTooLittleParallax: return "too_little_parallax";
    case TwoViewStatus::kTooFewInliers: return "too_few_inliers";
    case TwoViewStatus::kTooManyFrames: return "too_many_frames";
  }
  return "?";
}

bool IsTerminal(TwoViewStatus status) {
  return status == TwoViewStatus::kNotStarted || status == TwoViewStatus::kTooFewFeatures ||
         status == TwoViewStatus::kLostFeatures || status == TwoViewStatus::kTooManyFrames;
}

void TwoViewOptions::Validate() const {
  auto bad = [](const std::string& name, double v, const std::string& need) {
    std::ostringstream s;
    s << "TwoViewOptions." << name << " = " << v << ": must be " << need;
    throw std::invalid_argument(s.str());
  };
  auto pos = [&](const std::string& name, double v) {
    if (!(std::isfinite(v) && v > 0)) bad(name, v, "finite and > 0");
  };
  auto nonneg = [&](const std::string& name, double v) {
    if (!(std::isfinite(v) && v >= 0)) bad(name, v, "finite and >= 0");
  };
  if (max_features < 8) bad("max_features", max_features, ">= 8");
  if (!(feature_quality > 0 && feature_quality < 1)) bad("feature_quality", feature_quality, "in (0, 1)");
  nonneg("min_feature_distance", min_feature_distance);
  if (min_features < 8 || min_features > max_features) {
    bad("min_features", min_features, "in [8, max_features]");
  }
  if (klt_window < 3 || klt_window % 2 == 0) bad("klt_window", klt_window, "odd and >= 3");
  if (klt_levels < 0 || klt_levels > 8) bad("klt_levels", klt_levels, "in [0, 8]");
  pos("max_forward_backward_px", max_forward_backward_px);
  if (min_tracked < 8) bad("min_tracked", min_tracked, ">= 8");
  if (min_frames < 1) bad("min_frames", min_frames, ">= 1");
  if (max_frames < min_frames) bad("max_frames", max_frames, ">= min_frames");
  if (growth_window < 1) bad("growth_window", growth_window, ">= 1");
  if (!(flow_growth >= 1 && std::isfinite(flow_growth))) bad("flow_growth", flow_growth, ">= 1");
  if (!(std::isfinite(min_median_flow) && min_median_flow >= 0 && min_median_flow <= 0.5)) {
    // In focal lengths since the gate stopped being in pixels: a value in
    // pixels (15, 25) would wait for a flow of many image widths, forever.
    bad("min_median_flow", min_median_flow,
        "in [0, 0.5] focal lengths (median corner flow / fx; 0.03 = 16 px at fx 525), not pixels");
  }
  pos("ransac_threshold_px", ransac_threshold_px);
  if (!(ransac_confidence > 0 && ransac_confidence < 1)) {
    bad("ransac_confidence", ransac_confidence, "in (0, 1)");
  }
  pos("pixel_sigma", pixel_sigma);
  if (!(max_homography_ratio > 0 && max_homography_ratio <= 1)) {
    bad("max_homography_ratio", max_homography_ratio, "in (0, 1]");
  }
  nonneg("min_parallax_deg", min_parallax_deg);
  if (!(min_inlier_share >= 0 && min_inlier_share <= 1)) {
    bad("min_inlier_share", min_inlier_share, "in [0, 1]");
  }
  if (min_inliers < 8) bad("min_inliers", min_inliers, ">= 8");
}

TwoViewResult EstimateTwoView(const std::vector<cv::Point2f>& first,
                              const std::vector<cv::Point2f>& second,
                              const PinholeCamera& camera, const TwoViewOptions& options) {
  TwoViewResult r;
  r.tracked = static_cast<int>(std::min(first.size(), second.size()));
  if (first.size() != second.size() || r.tracked < options.min_inliers) {
    r.status = TwoViewStatus::kTooFewInliers;
    return r;
  }
  std::vector<double> flow;
  flow.reserve(first.size());
  for (size_t i = 0; i < first.size(); ++i) flow.push_back(cv::norm(second[i] - first[i]));
  r.median_flow_px = Median(flow);

  const cv::Matx33d k = CameraMatrix(camera);
  cv::Mat mask;
  cv::Mat e = cv::findEssentialMat(first, second, k, cv::USAC_ACCURATE, options.ransac_confidence,
                                   options.ransac_threshold_px, mask);
  if (e.rows < 3 || e.cols != 3) {
    r.status = TwoViewStatus::kTooFewInliers;
    return r;
  }
  e = e.rowRange(0, 3).clone();
  const cv::Matx33d ess(e);
  const cv::Matx33d kinv = k.inv();
  const cv::Matx33d f = kinv.t() * ess * kinv;
  const cv::Mat hm = cv::findHomography(first, second, cv::RANSAC,
                                        std::sqrt(5.991) * options.pixel_sigma);
  const double inv_sigma2 = 1.0 / (options.pixel_sigma * options.pixel_sigma);
  const double sf = FundamentalScore(f, first, second, inv_sigma2);
  const double sh = hm.empty() ? 0.0 : HomographyScore(cv::Matx33d(hm), first, second, inv_sigma2);
  r.homography_ratio = sh + sf > 0 ? sh / (sh + sf) : 1.0;
  if (r.homography_ratio > options.max_homography_ratio) {
    r.status = TwoViewStatus::kHomography;
    return r;
  }

  cv::Mat rot, t, points4;
  // Triangulated points farther than this (in baselines) count as behind.
  const double far = 1000.0;
  r.inliers = cv::recoverPose(e, first, second, k, rot, t, far, mask, points4);
  if (r.inliers < options.min_inliers ||
      r.inliers < options.min_inlier_share * static_cast<double>(r.tracked)) {
    r.status = TwoViewStatus::kTooFewInliers;
    return r;
  }
  const cv::Matx33d rm(rot);
  const cv::Vec3d tv(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  const cv::Vec3d c2 = -(rm.t() * tv);  // second camera's centre in the first
  std::vector<double> parallax;
  double sum_idepth = 0, max_disparity = 0;
  const cv::Matx33d k_rot_kinv = k * rm * kinv;  // a first-view pixel at infinity, in the second
  int n = 0;
  points4.convertTo(points4, CV_64F);
  for (int i = 0; i < points4.cols; ++i) {
    if (!mask.at<uint8_t>(i)) continue;
    const double w = points4.at<double>(3, i);
    if (!(std::fabs(w) > 1e-12)) continue;
    const cv::Vec3d x(points4.at<double>(0, i) / w, points4.at<double>(1, i) / w,
                      points4.at<double>(2, i) / w);
    if (!(x[2] > 0)) continue;
    const cv::Vec3d ray2 = x - c2;
    const double c = x.dot(ray2) / (cv::norm(x) * cv::norm(ray2));
    parallax.push_back(std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / M_PI);
    sum_idepth += 1.0 / x[2];
    const cv::Point2f& pa = first[static_cast<size_t>(i)];
    const cv::Vec3d inf = k_rot_kinv * cv::Vec3d(pa.x, pa.y, 1);
    if (inf[2] > 1e-12) {
      const cv::Point2f& pb = second[static_cast<size_t>(i)];
      max_disparity =
          std::max(max_disparity, std::hypot(inf[0] / inf[2] - pb.x, inf[1] / inf[2] - pb.y));
    }
    ++n;
  }
  r.median_parallax_deg = Median(parallax);
  if (n < options.min_inliers) {
    r.status = TwoViewStatus::kTooFewInliers;
    return r;
  }
  if (r.median_parallax_deg < options.min_parallax_deg) {
    r.status = TwoViewStatus::kTooLittleParallax;
    return r;
  }
  r.mean_idepth = sum_idepth / n;
  r.max_disparity_px = max_disparity;
  Pose pose = Pose::Identity();
  Eigen::Matrix3d re;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) re(i, j) = rm(i, j);
  }
  pose.linear() = re;
  pose.translation() = Eigen::Vector3d(tv[0], tv[1], tv[2]).normalized();
  r.second_from_first = Orthonormalized(pose);
  r.status = TwoViewStatus::kOk;
  return r;
}

TwoViewInitializer::TwoViewInitializer(const PinholeCamera& camera, const TwoViewOptions& options)
    : camera_(camera), options_(options) {
  camera_.Validate();
  options_.Validate();
}

void TwoViewInitializer::CheckImage(const cv::Mat& image) const {
  if (image.empty() || image.type() != CV_8UC1 || image.cols != camera_.width ||
      image.rows != camera_.height) {
    std::ostringstream s;
    s << "TwoViewInitializer: the image must be CV_8UC1 " << camera_.width << "x"
      << camera_.height << ", got " << image.cols << "x" << image.rows << " type "
      << image.type();
    throw std::invalid_argument(s.str());
  }
}

TwoViewStatus TwoViewInitializer::Start(const cv::Mat& image) {
  CheckImage(image);
  started_ = false;
  frames_ = 0;
  flow_history_.clear();
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(image, corners, options_.max_features, options_.feature_quality,
                          options_.min_feature_distance);
  if (static_cast<int>(corners.size()) < options_.min_features) {
    return TwoViewStatus::kTooFewFeatures;
  }
  cv::buildOpticalFlowPyramid(image, previous_pyramid_,
                              cv::Size(options_.klt_window, options_.klt_window),
                              options_.klt_levels);
  first_pyramid_ = previous_pyramid_;
  first_ = corners;
  current_ = std::move(corners);
  started_ = true;
  return TwoViewStatus::kNeedMoreMotion;
}

TwoViewResult TwoViewInitializer::Add(const cv::Mat& image) {
  CheckImage(image);
  TwoViewResult r;
  if (!started_) return r;  // kNotStarted
  r.frames = ++frames_;
  const cv::Size win(options_.klt_window, options_.klt_window);
  std::vector<cv::Mat> pyramid;
  cv::buildOpticalFlowPyramid(image, pyramid, win, options_.klt_levels);
  const cv::TermCriteria term(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, 30, 0.01);
  std::vector<cv::Point2f> next, back;
  std::vector<uint8_t> ok_forward, ok_backward;
  std::vector<float> err;
  cv::calcOpticalFlowPyrLK(previous_pyramid_, pyramid, current_, next, ok_forward, err, win,
                           options_.klt_levels, term);
  cv::calcOpticalFlowPyrLK(pyramid, previous_pyramid_, next, back, ok_backward, err, win,
                           options_.klt_levels, term);
  const double fb2 = options_.max_forward_backward_px * options_.max_forward_backward_px;
  std::vector<cv::Point2f> first, current;
  for (size_t i = 0; i < next.size(); ++i) {
    const cv::Point2f d = back[i] - current_[i];
    const bool inside = next[i].x >= 0 && next[i].y >= 0 && next[i].x <= camera_.width - 1 &&
                        next[i].y <= camera_.height - 1;
    if (ok_forward[i] && ok_backward[i] && inside && d.dot(d) <= fb2) {
      first.push_back(first_[i]);
      current.push_back(next[i]);
    }
  }
  first_.swap(first);
  current_.swap(current);
  previous_pyramid_.swap(pyramid);
  r.tracked = static_cast<int>(current_.size());
  if (r.tracked < options_.min_tracked) {
    r.status = TwoViewStatus::kLostFeatures;
    started_ = false;
    return r;
  }
  std::vector<double> flow;
  flow.reserve(current_.size());
  for (size_t i = 0; i < current_.size(); ++i) flow.push_back(cv::norm(current_[i] - first_[i]));
  r.median_flow_px = Median(flow);
  const double min_flow_px = options_.min_median_flow * camera_.fx;
  if (r.frames >= options_.min_frames && r.median_flow_px >= min_flow_px) {
    // The chained frame-to-frame tracks drift; the geometry takes them
    // aligned once more directly from the first frame, starting at the
    // chained positions (those that fail keep theirs out).
    std::vector<cv::Point2f> direct = current_;
    std::vector<uint8_t> ok_direct;
    cv::calcOpticalFlowPyrLK(first_pyramid_, previous_pyramid_, first_, direct, ok_direct, err,
                             win, options_.klt_levels, term, cv::OPTFLOW_USE_INITIAL_FLOW);
    std::vector<cv::Point2f> a, b;
    for (size_t i = 0; i < direct.size(); ++i) {
      const cv::Point2f d = direct[i] - current_[i];
      if (ok_direct[i] && d.dot(d) <= 1.0) {
        a.push_back(first_[i]);
        b.push_back(direct[i]);
      }
    }
    const int frames = r.frames;
    r = EstimateTwoView(a, b, camera_, options_);
    r.frames = frames;
    if (r.ok()) return r;
  } else {
    r.status = TwoViewStatus::kNeedMoreMotion;
  }
  flow_history_.push_back(r.median_flow_px);
  if (r.frames >= options_.max_frames) {
    // Over the last growth_window frames (all of them while fewer).
    const size_t n = flow_history_.size();
    const size_t w = std::min(static_cast<size_t>(options_.growth_window), n - 1);
    const bool growing =
        w > 0 && flow_history_[n - 1] > options_.flow_growth * flow_history_[n - 1 - w];
    if (!growing) {
      r.status = TwoViewStatus::kTooManyFrames;
      started_ = false;
    }
  }
  return r;
}

}  // namespace fdm
