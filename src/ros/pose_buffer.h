// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The recent poses of the `pose` topic, looked up by the nearest stamp
// within a tolerance (mapping_node with ~pose_source topic).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_POSE_BUFFER_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_POSE_BUFFER_H_

#include <cstddef>
#include <deque>
#include <utility>

#include "fpga_depth_mapper/pose.h"

namespace fdm {

class PoseBuffer {
 public:
  /// capacity >= 1: poses kept, the oldest are dropped.
  explicit PoseBuffer(size_t capacity);

  /// Inserts in stamp order (s). A stamp already present is replaced.
  void Insert(double stamp, const Pose& camera_to_world);
  /// The pose whose stamp is nearest to `stamp` if it is within
  /// `tolerance` s (ties: the earlier one); false otherwise.
  bool Nearest(double stamp, double tolerance, Pose* pose, double* found_stamp = nullptr) const;
  /// True if a pose newer than stamp + tolerance exists: waiting for more
  /// poses cannot help a lookup at `stamp`.
  bool HasPoseAfter(double stamp) const;
  /// Drops poses newer than `stamp` (after time jumped back).
  void DropAfter(double stamp);
  void Clear() { poses_.clear(); }
  size_t size() const { return poses_.size(); }

 private:
  size_t capacity_;
  std::deque<std::pair<double, Pose>> poses_;  // sorted by stamp
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_POSE_BUFFER_H_
