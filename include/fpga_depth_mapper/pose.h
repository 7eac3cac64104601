// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Rigid camera poses. A Pose maps camera coordinates to world coordinates
// (camera-to-world of the optical frame, TUM groundtruth.txt convention).
#ifndef FPGA_DEPTH_MAPPER_POSE_H_
#define FPGA_DEPTH_MAPPER_POSE_H_

#include <string>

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

/// True if every entry is finite and the rotation is orthonormal.
bool IsValidPose(const Pose& pose, std::string* why = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_POSE_H_
