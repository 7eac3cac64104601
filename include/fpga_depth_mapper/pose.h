// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Rigid camera poses. A Pose maps camera coordinates to world coordinates
// (camera-to-world of the optical frame, TUM groundtruth.txt convention).
#ifndef FPGA_DEPTH_MAPPER_POSE_H_
#define FPGA_DEPTH_MAPPER_POSE_H_

#include <string>
#include <vector>

#include <Eigen/Geometry>

namespace fdm {

using Pose = Eigen::Isometry3d;

/// Builds a pose from a translation and a unit quaternion (qx qy qz qw).
/// Throws std::invalid_argument if any value is not finite or the quaternion
/// norm differs from 1 by more than `unit_tolerance`.
Pose PoseFromTranslationQuaternion(double tx, double ty, double tz, double qx,
                                   double qy, double qz, double qw,
                                   double unit_tolerance = 1e-3);

/// The nearest pose with an exactly orthonormal rotation (through a
/// normalized quaternion): long products of poses drift from orthonormality.
Pose Orthonormalized(const Pose& pose);

/// A similarity transform x' = scale * rotation * x + translation (the
/// alignment of a trajectory of arbitrary scale onto a metric one).
struct Sim3 {
  double scale = 1;
  Pose rigid = Pose::Identity();  ///< rotation and translation
  Eigen::Vector3d Apply(const Eigen::Vector3d& x) const {
    return scale * (rigid.linear() * x) + rigid.translation();
  }
  /// A camera-to-world pose carried into the new frame (its rotation
  /// rotated, its centre mapped).
  Pose Apply(const Pose& camera_to_world) const;
  Sim3 Inverse() const;
  bool IsIdentity() const { return scale == 1 && rigid.matrix() == Pose::Identity().matrix(); }
};

/// Umeyama's least-squares similarity mapping `from` onto `to` (same length
/// >= 3, not all equal). Throws std::invalid_argument otherwise.
Sim3 AlignPoints(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to);

/// The similarity mapping camera poses `from` onto `to` (same length >= 2):
/// rotation = the chordal mean of to_i.R * from_i.R^T (well determined even
/// on a straight path, where camera centres alone leave the rotation about
/// the path free), then scale and translation by least squares on the camera
/// centres. Throws std::invalid_argument if the centres of `from` coincide.
Sim3 AlignPoses(const std::vector<Pose>& from, const std::vector<Pose>& to);

/// True if every entry is finite and the rotation is orthonormal.
bool IsValidPose(const Pose& pose, std::string* why = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_POSE_H_
