// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/pose.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/SVD>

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

Pose Sim3::Apply(const Pose& camera_to_world) const {
  Pose p = Pose::Identity();
  p.linear() = rigid.linear() * camera_to_world.linear();
  p.translation() = Apply(Eigen::Vector3d(camera_to_world.translation()));
  return Orthonormalized(p);
}

Sim3 Sim3::Inverse() const {
  Sim3 inv;
  inv.scale = 1.0 / scale;
  inv.rigid.linear() = rigid.linear().transpose();
  inv.rigid.translation() = -(rigid.linear().transpose() * rigid.translation()) / scale;
  return inv;
}

Sim3 AlignPoints(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to) {
  if (from.size() != to.size() || from.size() < 3) {
    throw std::invalid_argument("AlignPoints: need two lists of the same length >= 3, got " +
                                std::to_string(from.size()) + " and " + std::to_string(to.size()));
  }
  Eigen::Matrix3Xd a(3, from.size()), b(3, to.size());
  for (size_t i = 0; i < from.size(); ++i) {
    a.col(static_cast<Eigen::Index>(i)) = from[i];
    b.col(static_cast<Eigen::Index>(i)) = to[i];
  }
  const Eigen::Matrix4d t = Eigen::umeyama(a, b, true);
  Sim3 s;
  const Eigen::Matrix3d sr = t.topLeftCorner<3, 3>();
  s.scale = std::cbrt(sr.determinant());
  if (!(s.scale > 0) || !std::isfinite(s.scale)) {
    throw std::invalid_argument("AlignPoints: degenerate point sets (all points equal?)");
  }
  s.rigid.linear() = Eigen::Quaterniond(Eigen::Matrix3d(sr / s.scale)).normalized().toRotationMatrix();
  s.rigid.translation() = t.topRightCorner<3, 1>();
  return s;
}

Sim3 AlignPoses(const std::vector<Pose>& from, const std::vector<Pose>& to) {
  if (from.size() != to.size() || from.size() < 2) {
    throw std::invalid_argument("AlignPoses: need two lists of the same length >= 2, got " +
                                std::to_string(from.size()) + " and " + std::to_string(to.size()));
  }
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean_from = Eigen::Vector3d::Zero(), mean_to = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < from.size(); ++i) {
    m += to[i].linear() * from[i].linear().transpose();
    mean_from += from[i].translation();
    mean_to += to[i].translation();
  }
  const double n = static_cast<double>(from.size());
  mean_from /= n;
  mean_to /= n;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0) d(2, 2) = -1;
  const Eigen::Matrix3d r = svd.matrixU() * d * svd.matrixV().transpose();
  double num = 0, den = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    const Eigen::Vector3d a = r * (from[i].translation() - mean_from);
    num += a.dot(to[i].translation() - mean_to);
    den += a.squaredNorm();
  }
  if (!(den > 0) || !(num > 0)) {
    throw std::invalid_argument("AlignPoses: the camera centres do not move (or move against)");
  }
  Sim3 s;
  s.scale = num / den;
  s.rigid.linear() = r;
  s.rigid.translation() = mean_to - s.scale * (r * mean_from);
  return s;
}

}  // namespace fdm
