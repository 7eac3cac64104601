// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/pose.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fdm {

Pose PoseFromTranslationQuaternion(double tx, double ty, double tz, double qx, double qy,
                                   double qz, double qw, double unit_tolerance) {
  const double v[7] = {tx, ty, tz, qx, qy, qz, qw};
  for (double x : v) {
    if (!std::isfinite(x)) {
      throw std::invalid_argument("pose has a non-finite value");
    }
  }
  const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
  if (std::abs(norm - 1.0) > unit_tolerance) {
    std::ostringstream s;
    s << "quaternion is not unit (norm " << norm << ", tolerance " << unit_tolerance << ")";
    throw std::invalid_argument(s.str());
  }
  Eigen::Quaterniond q(qw, qx, qy, qz);
  q.normalize();
  Pose pose = Pose::Identity();
  pose.linear() = q.toRotationMatrix();
  pose.translation() = Eigen::Vector3d(tx, ty, tz);
  return pose;
}

bool IsValidPose(const Pose& pose, std::string* why) {
  if (!pose.matrix().allFinite()) {
    if (why) *why = "pose has a non-finite value";
    return false;
  }
  const Eigen::Matrix3d r = pose.linear();
  const double err = (r * r.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (err > 1e-4 || r.determinant() < 0) {
    if (why) *why = "pose rotation is not orthonormal";
    return false;
  }
  return true;
}

Pose Orthonormalized(const Pose& pose) {
  Pose p = Pose::Identity();
  p.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
  p.translation() = pose.translation();
  return p;
}

}  // namespace fdm
