// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Pairs images with camera_info by stamp (no ROS: stamps are integer
// nanoseconds, the payloads any copyable handles).
//
// An image is paired with the camera_info of its own stamp when one arrives
// (before or after it). When none does, the image is paired with the latest
// camera_info stamped before it, within max_offset; "none does" is known
// once a camera_info stamped after the image arrives after it (camera_info
// comes in stamp order; one that was there before the image, e.g. from a
// stream stamped ahead, proves nothing about the image's own). Once a pair
// was inexact, the stream is taken as mis-stamped: each image pairs at once
// with the latest camera_info stamped before it, without that wait (which
// would delay every frame by the offset), until a camera_info with an
// image's stamp arrives again. So camera_info stamped ahead of or behind the
// images still maps every frame, with the offset reported (Pair::exact false), and
// a message_filters exact-time synchronizer's stall is gone: it kept the
// future camera_infos as its newest tuples and evicted every current image
// until the images passed those stamps.
//
// Images wait at most max_wait (stamp span to the newest image) and at most
// max_images deep; beyond that the oldest is dropped (no camera_info at
// all, or none near its stamp), counted in dropped(). A stamp more than
// max_wait behind the newest one (a looped bag) clears both buffers.
#ifndef FPGA_DEPTH_MAPPER_ROS_STAMP_PAIRING_H_
#define FPGA_DEPTH_MAPPER_ROS_STAMP_PAIRING_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <iterator>
#include <utility>
#include <vector>

namespace fdm {
namespace ros_node {

template <typename ImageT, typename InfoT>
class StampPairing {
 public:
  struct Pair {
    ImageT image;
    InfoT info;
    int64_t image_stamp = 0, info_stamp = 0;  ///< ns
    bool exact = false;                       ///< the camera_info has the image's stamp
  };
  /// max_wait_ns, max_offset_ns: > 0; max_images, max_infos: >= 1.
  StampPairing(size_t max_images, size_t max_infos, int64_t max_wait_ns, int64_t max_offset_ns)
      : max_images_(max_images),
        max_infos_(max_infos),
        max_wait_(max_wait_ns),
        max_offset_(max_offset_ns) {}

  /// The pairs this image completes (none or itself).
  std::vector<Pair> AddImage(int64_t stamp, ImageT image) {
    if (JumpedBack(stamp)) Clear();
    images_.push_back({stamp, std::move(image), false});
    recent_images_.push_back(stamp);
    if (recent_images_.size() > kRecentImages) recent_images_.pop_front();
    // Bounded wait: by depth and by stamp span.
    while (images_.size() > max_images_ ||
           (!images_.empty() && stamp - images_.front().stamp > max_wait_)) {
      images_.pop_front();
      ++dropped_;
    }
    return Resolve();
  }

  /// The pairs this camera_info completes, oldest image first.
  std::vector<Pair> AddInfo(int64_t stamp, InfoT info) {
    if (JumpedBack(stamp)) Clear();
    auto it = infos_.end();
    while (it != infos_.begin() && std::prev(it)->stamp > stamp) --it;
    if (it != infos_.begin() && std::prev(it)->stamp == stamp) {
      std::prev(it)->info = std::move(info);  // the same stamp again: the newer one
    } else {
      infos_.insert(it, {stamp, std::move(info)});
    }
    while (infos_.size() > max_infos_) infos_.pop_front();
    for (Stamped& s : images_) s.later_info |= stamp > s.stamp;
    for (const int64_t t : recent_images_) {
      if (t == stamp) mismatched_ = false;  // the stamps match again
    }
    return Resolve();
  }

  void Clear() {
    images_.clear();
    infos_.clear();
    recent_images_.clear();
    mismatched_ = false;
  }
  uint64_t dropped() const { return dropped_; }
  size_t waiting() const { return images_.size(); }

 private:
  struct Stamped {
    int64_t stamp;
    ImageT image;
    bool later_info;  ///< a camera_info stamped after it arrived after it
  };
  struct StampedInfo {
    int64_t stamp;
    InfoT info;
  };

  // A stamp more than max_wait before the newest one seen (a looped bag):
  // what is kept belongs to the old time line.
  bool JumpedBack(int64_t stamp) const {
    return (!images_.empty() && stamp < images_.back().stamp - max_wait_) ||
           (!infos_.empty() && stamp < infos_.back().stamp - max_wait_);
  }

  std::vector<Pair> Resolve() {
    std::vector<Pair> out;
    if (infos_.empty()) return out;
    for (auto it = images_.begin(); it != images_.end();) {
      const int64_t t = it->stamp;
      // The latest camera_info stamped at or before t.
      const StampedInfo* before = nullptr;
      for (const StampedInfo& s : infos_) {
        if (s.stamp > t) break;
        before = &s;
      }
      const bool exact = before != nullptr && before->stamp == t;
      if (!exact && !it->later_info && !(mismatched_ && before != nullptr)) {
        ++it;  // its own camera_info may still come
        continue;
      }
      if (exact || (before != nullptr && t - before->stamp <= max_offset_)) {
        Pair p;
        p.image = std::move(it->image);
        p.info = before->info;
        p.image_stamp = t;
        p.info_stamp = before->stamp;
        p.exact = exact;
        mismatched_ = !exact;
        out.push_back(std::move(p));
      } else {
        ++dropped_;  // no camera_info near enough before it
      }
      it = images_.erase(it);
    }
    return out;
  }

  static constexpr size_t kRecentImages = 8;
  size_t max_images_, max_infos_;
  int64_t max_wait_, max_offset_;
  std::deque<Stamped> images_;
  std::deque<StampedInfo> infos_;  // ascending stamps
  std::deque<int64_t> recent_images_;  // the last image stamps seen
  bool mismatched_ = false;            // the last pair was not exact
  uint64_t dropped_ = 0;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_ROS_STAMP_PAIRING_H_
