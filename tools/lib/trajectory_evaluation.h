// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Absolute trajectory error (ATE) of an estimated TUM trajectory against a
// ground-truth one: frames associated by nearest timestamp, the estimate
// aligned to the ground truth by Umeyama's method (Sim3, i.e. with scale, for
// monocular tracking of arbitrary scale; or SE3), then the RMSE of the
// camera-centre differences, also as a share of the ground-truth path length.
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_TRAJECTORY_EVALUATION_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_TRAJECTORY_EVALUATION_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {

struct TrajectoryAlignment {
  double scale = 1;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  /// gt ~ scale * rotation * est + translation
  Eigen::Vector3d Apply(const Eigen::Vector3d& est) const {
    return scale * (rotation * est) + translation;
  }
};

struct TrajectoryEvaluation {
  int matched = 0;              ///< associated poses
  double ate_rmse = 0;          ///< m (ground-truth units)
  double ate_median = 0;        ///< m
  double ate_max = 0;           ///< m
  double path_length = 0;       ///< ground-truth path over the matched poses, m
  double ate_share_of_path = 0; ///< ate_rmse / path_length
  TrajectoryAlignment alignment;
};

/// Umeyama alignment of `est` onto `gt` (same length >= 3);
/// with_scale = Sim3, else SE3. Throws std::invalid_argument.
TrajectoryAlignment AlignTrajectories(const std::vector<Eigen::Vector3d>& est,
                                      const std::vector<Eigen::Vector3d>& gt, bool with_scale);

/// Associates (nearest ground-truth stamp within `tolerance` s), aligns and
/// measures. Throws std::invalid_argument if fewer than 3 poses match.
TrajectoryEvaluation EvaluateTrajectory(const std::vector<TimedPose>& estimate,
                                        const std::vector<TimedPose>& groundtruth,
                                        double tolerance, bool with_scale);

/// "ATE matched=N rmse_m=... median_m=... max_m=... path_m=... rmse_share_of_path=...
/// scale=..." (one line, no newline).
std::string FormatTrajectoryEvaluation(const TrajectoryEvaluation& e);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_TRAJECTORY_EVALUATION_H_
