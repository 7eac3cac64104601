// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "pose_buffer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fdm {
namespace {

bool StampLess(const std::pair<double, Pose>& entry, double stamp) { return entry.first < stamp; }

}  // namespace

PoseBuffer::PoseBuffer(size_t capacity) : capacity_(capacity) {
  if (capacity == 0) throw std::invalid_argument("PoseBuffer: capacity 0");
}

void PoseBuffer::Insert(double stamp, const Pose& camera_to_world) {
  auto it = std::lower_bound(poses_.begin(), poses_.end(), stamp, StampLess);
  if (it != poses_.end() && it->first == stamp) {
    it->second = camera_to_world;
    return;
  }
  poses_.insert(it, {stamp, camera_to_world});
  while (poses_.size() > capacity_) poses_.pop_front();
}

bool PoseBuffer::Nearest(double stamp, double tolerance, Pose* pose, double* found_stamp) const {
  if (poses_.empty()) return false;
  auto it = std::lower_bound(poses_.begin(), poses_.end(), stamp, StampLess);
  auto best = poses_.end();
  if (it != poses_.end()) best = it;
  if (it != poses_.begin()) {
    auto before = std::prev(it);
    if (best == poses_.end() || stamp - before->first <= best->first - stamp) best = before;
  }
  if (best == poses_.end() || std::abs(best->first - stamp) > tolerance) return false;
  *pose = best->second;
  if (found_stamp) *found_stamp = best->first;
  return true;
}

bool PoseBuffer::HasPoseAfter(double stamp) const {
  return !poses_.empty() && poses_.back().first > stamp;
}

void PoseBuffer::DropAfter(double stamp) {
  while (!poses_.empty() && poses_.back().first > stamp) poses_.pop_back();
}

}  // namespace fdm
