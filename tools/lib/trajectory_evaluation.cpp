// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/trajectory_evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Geometry>

namespace fdm {

TrajectoryAlignment AlignTrajectories(const std::vector<Eigen::Vector3d>& est,
                                      const std::vector<Eigen::Vector3d>& gt, bool with_scale) {
  if (est.size() != gt.size() || est.size() < 3) {
    throw std::invalid_argument("AlignTrajectories: need two lists of the same length >= 3, got " +
                                std::to_string(est.size()) + " and " + std::to_string(gt.size()));
  }
  Eigen::Matrix3Xd a(3, est.size()), b(3, gt.size());
  for (size_t i = 0; i < est.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = est[i];
    b.col(static_cast<Eigen::Index>(i)) = gt[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, with_scale);
  TrajectoryAlignment al;
  const Eigen::Matrix3d sr = t.topLeftCorner<3, 3>();
  al.scale = with_scale ? std::cbrt(sr.determinant()) : 1.0;
  al.rotation = sr / al.scale;
  al.translation = t.topRightCorner<3, 1>();
  return al;
}

TrajectoryEvaluation EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                        const std::vector<TimedPose>& groundtruth,
                                        double tolerance, bool with_scale) {
  std::vector<TimedPose> gt = groundtruth;
  std::sort(gt.begin(), gt.end(),
            [](const TimedPose& x, const TimedPose& y) { return x.timestamp < y.timestamp; });
  std::vector<Eigen::Vector3d> est_c, gt_c;
  for (const TimedPose& e : estimate) {
    auto it = std::lower_bound(gt.begin(), gt.end(), e.timestamp,
                               [](const TimedPose& p, double t) { return p.timestamp < t; });
    const TimedPose* best = nullptr;
    if (it != gt.end()) best = &*it;
    if (it != gt.begin() &&
        (!best || std::abs((it - 1)->timestamp - e.timestamp) < std::abs(best->timestamp - e.timestamp))) {
      best = &*(it - 1);
    }
    if (!best || std::abs(best->timestamp - e.timestamp) > tolerance) continue;
    est_c.push_back(e.camera_to_world.translation());
    gt_c.push_back(best->camera_to_world.translation());
  }
  if (est_c.size() < 3) {
    throw std::invalid_argument("EvaluateTrajectory: only " + std::to_string(est_c.size()) +
                                " poses match the ground truth within the tolerance (need 3)");
  }
  // A static trajectory has no alignment (Umeyama divides by its spread)
  // and no path to share the error of: not a result.
  const auto spread = [](const std::vector<Eigen::Vector3d>& points) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : points) mean += p;
    mean /= static_cast<double>(points.size());
    double max = 0;
    for (const Eigen::Vector3d& p : points) max = std::max(max, (p - mean).norm());
    return max;
  };
  constexpr double kStatic = 1e-9;  // m
  if (!(spread(gt_c) > kStatic)) {
    throw std::runtime_error("EvaluateTrajectory: the ground truth is static (its " +
                             std::to_string(gt_c.size()) +
                             " matched positions coincide): no path to measure the error on");
  }
  if (!(spread(est_c) > kStatic)) {
    throw std::runtime_error("EvaluateTrajectory: the estimate is static (its " +
                             std::to_string(est_c.size()) +
                             " matched positions coincide, e.g. a tracker that never moved): it "
                             "cannot be aligned to the ground truth");
  }
  TrajectoryEvaluation r;
  r.matched = static_cast<int>(est_c.size());
  r.alignment = AlignTrajectories(est_c, gt_c, with_scale);
  std::vector<double> err;
  double sum2 = 0;
  for (size_t i = 0; i < est_c.size(); ++i) {
    const double e = (r.alignment.Apply(est_c[i]) - gt_c[i]).norm();
    err.push_back(e);
    sum2 += e * e;
    if (i > 0) r.path_length += (gt_c[i] - gt_c[i - 1]).norm();
  }
  r.ate_rmse = std::sqrt(sum2 / static_cast<double>(err.size()));
  r.ate_max = *std::max_element(err.begin(), err.end());
  std::nth_element(err.begin(), err.begin() + static_cast<std::ptrdiff_t>(err.size() / 2), err.end());
  r.ate_median = err[err.size() / 2];
  r.ate_share_of_path = r.path_length > 0 ? r.ate_rmse / r.path_length : 0;
  if (!std::isfinite(r.ate_rmse) || !std::isfinite(r.alignment.scale) || !(r.path_length > 0)) {
    throw std::runtime_error("EvaluateTrajectory: degenerate alignment (rmse " +
                             std::to_string(r.ate_rmse) + ", scale " +
                             std::to_string(r.alignment.scale) + ", path " +
                             std::to_string(r.path_length) + " m)");
  }
  return r;
}

std::string FormatTrajectoryEvaluation(const TrajectoryEvaluation& e) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "ATE matched=%d rmse_m=%.5f median_m=%.5f max_m=%.5f path_m=%.4f "
                "rmse_share_of_path=%.5f scale=%.6f",
                e.matched, e.ate_rmse, e.ate_median, e.ate_max, e.path_length, e.ate_share_of_path,
                e.alignment.scale);
  return line;
}

}  // namespace fdm
