// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/keyframe_selection.h"

#include <algorithm>
#include <cstdint>

namespace fdm {

double KeyframeScore(const Eigen::Vector3d& frame_in_keyframe, double mean_idepth, double usage,
                     const KeyframeSelectionOptions& options) {
  const Eigen::Vector3d dist = frame_in_keyframe * mean_idepth;
  const double w_d = options.dist_weight, w_u = options.usage_weight;
  return dist.dot(dist) * w_d * w_d + (1.0 - usage) * (1.0 - usage) * w_u * w_u;
}

double KeyframeScoreThreshold(int num_keyframes, const KeyframeSelectionOptions& options) {
  const double phase = static_cast<double>(std::max(1, options.initialization_phase_count));
  double min_val = std::min(0.2 + num_keyframes * 0.8 / phase, 1.0);
  if (num_keyframes < options.initialization_phase_count) min_val *= 0.7;
  return min_val;
}

double PointUsage(const Keyframe& keyframe, const PinholeCamera& camera,
                  const Pose& frame_from_keyframe) {
  const Eigen::Matrix3d r = frame_from_keyframe.linear();
  const Eigen::Vector3d t = frame_from_keyframe.translation();
  const int w = keyframe.width(), h = keyframe.height();
  const double fxi = 1.0 / camera.fx, fyi = 1.0 / camera.fy;
  int64_t total = 0, seen = 0;
  for (int y = 0; y < h; ++y) {
    const MapPoint* row = keyframe.map.data() + static_cast<size_t>(y) * w;
    const double ry = (y - camera.cy) * fyi;
    for (int x = 0; x < w; ++x) {
      if (!IsPublishedPoint(row[x])) continue;
      ++total;
      const Eigen::Vector3d ray((x - camera.cx) * fxi, ry, 1.0);
      const Eigen::Vector3d p = r * (ray / row[x].idepth_smoothed) + t;
      if (!(p.z() > 0)) continue;
      const double u = camera.fx * p.x() / p.z() + camera.cx;
      const double v = camera.fy * p.y() / p.z() + camera.cy;
      if (u >= 0 && v >= 0 && u <= w - 1 && v <= h - 1) ++seen;
    }
  }
  return total > 0 ? static_cast<double>(seen) / static_cast<double>(total) : 1.0;
}

KeyframeDecision DecideKeyframe(const Keyframe& keyframe, const PinholeCamera& camera,
                                const Pose& frame_camera_to_world, int num_keyframes,
                                const KeyframeSelectionOptions& options) {
  KeyframeDecision d;
  const Pose keyframe_from_frame = keyframe.camera_to_world.inverse() * frame_camera_to_world;
  d.usage = PointUsage(keyframe, camera, keyframe_from_frame.inverse());
  d.score = KeyframeScore(keyframe_from_frame.translation(), keyframe.mean_idepth, d.usage, options);
  d.threshold = KeyframeScoreThreshold(num_keyframes, options);
  d.new_keyframe = keyframe.num_mapped >= options.min_updates && d.score > d.threshold;
  return d;
}

}  // namespace fdm
