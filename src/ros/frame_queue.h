// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// FrameQueue: the frames waiting for the mapping thread (~queue_size,
// ~queue_max_age), in arrival order. Two bounds, each dropping the oldest
// waiting frames first:
//   - its length (Push): a full queue drops its oldest frame for the new one;
//   - the age of a waiting frame (Pop): a frame that has waited longer than
//     max_age is dropped when a newer one waits behind it (the newest one is
//     always taken), so that a machine that cannot keep up maps the newest
//     frames at a latency of at most max_age plus one frame's processing,
//     whatever the frame rate and the length.
// A few frames of length carry a spike of the mapping thread (a keyframe
// creation and the first updates of the new keyframe) without a drop when
// its mean keeps up with the frame rate. Not thread-safe: the node holds its
// queue mutex around every call. No ROS dependency (unit-tested alone).
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_QUEUE_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_QUEUE_H_

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <utility>

namespace fdm {
namespace ros_node {

template <typename T>
class FrameQueue {
 public:
  /// Appends `item`, received at `now` (s, a monotonic clock), then drops
  /// the oldest waiting frames until at most `capacity` (>= 1) wait.
  /// Returns the number dropped.
  size_t Push(T item, double now, size_t capacity) {
    if (capacity < 1) throw std::invalid_argument("FrameQueue::Push: capacity 0");
    waiting_.emplace_back(now, std::move(item));
    size_t dropped = 0;
    while (waiting_.size() > capacity) {
      waiting_.pop_front();
      ++dropped;
    }
    if (waiting_.size() > peak_) peak_ = waiting_.size();
    return dropped;
  }

  /// Takes the oldest waiting frame into `item` after dropping, oldest
  /// first, every frame that has waited more than `max_age` s at `now` and
  /// has a newer one behind it (max_age <= 0: no age bound). False if none
  /// waits. `dropped` (may be null) receives the number dropped.
  bool Pop(double now, double max_age, T* item, size_t* dropped = nullptr) {
    size_t n = 0;
    if (max_age > 0) {
      while (waiting_.size() > 1 && now - waiting_.front().first > max_age) {
        waiting_.pop_front();
        ++n;
      }
    }
    if (dropped) *dropped = n;
    if (waiting_.empty()) return false;
    *item = std::move(waiting_.front().second);
    waiting_.pop_front();
    return true;
  }

  bool empty() const { return waiting_.empty(); }
  size_t size() const { return waiting_.size(); }
  /// The most frames that ever waited at once.
  size_t peak() const { return peak_; }

 private:
  std::deque<std::pair<double, T>> waiting_;  // (received, frame), oldest first
  size_t peak_ = 0;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_FRAME_QUEUE_H_
