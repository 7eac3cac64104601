// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/keyframe_selection.h"

#include <algorithm>
#include <atomic>
#include <cfenv>
#include <cstdint>
#include <vector>

#include "fpga_depth_mapper/thread_pool.h"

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

namespace {

// Rows per block of PointUsage's projection: blocks are fixed (not by thread
// count) and their counts integers, so the sum is the same at any threads.
constexpr int kUsageBlockRows = 16;

struct UsageCounts {
  int64_t total = 0, seen = 0;
};

// ray_x[x] = (x - cx) / fx as every row computes it (the same doubles).
UsageCounts PointUsageRows(const Keyframe& keyframe, const PinholeCamera& camera,
                           const Eigen::Matrix3d& r, const Eigen::Vector3d& t,
                           const double* ray_x, int y_begin, int y_end) {
  const int w = keyframe.width(), h = keyframe.height();
  const double fyi = 1.0 / camera.fy;
  const double fx = camera.fx, fy = camera.fy, cx = camera.cx, cy = camera.cy;
  const double u_max = w - 1, v_max = h - 1;
  const Eigen::Matrix3d rot = r;  // locals: kept in registers across the loop
  const Eigen::Vector3d trans = t;
  int64_t total = 0, seen = 0;
  for (int y = y_begin; y < y_end; ++y) {
    const MapPoint* row = keyframe.map.data() + static_cast<size_t>(y) * w;
    const double ry = (y - cy) * fyi;
    for (int x = 0; x < w; ++x) {
      if (!IsPublishedPoint(row[x])) continue;
      ++total;
      const Eigen::Vector3d ray(ray_x[x], ry, 1.0);
      const Eigen::Vector3d p = rot * (ray / row[x].idepth_smoothed) + trans;
      if (!(p.z() > 0)) continue;
      const double u = fx * p.x() / p.z() + cx;
      const double v = fy * p.y() / p.z() + cy;
      if (u >= 0 && v >= 0 && u <= u_max && v <= v_max) ++seen;
    }
  }
  UsageCounts c;
  c.total = total;
  c.seen = seen;
  return c;
}

}  // namespace

double PointUsage(const Keyframe& keyframe, const PinholeCamera& camera,
                  const Pose& frame_from_keyframe, ThreadPool* pool) {
  const Eigen::Matrix3d r = frame_from_keyframe.linear();
  const Eigen::Vector3d t = frame_from_keyframe.translation();
  const int w = keyframe.width(), h = keyframe.height();
  const double fxi = 1.0 / camera.fx;
  std::vector<double> ray_x(static_cast<size_t>(w));
  for (int x = 0; x < w; ++x) ray_x[static_cast<size_t>(x)] = (x - camera.cx) * fxi;
  const int blocks = (h + kUsageBlockRows - 1) / kUsageBlockRows;
  UsageCounts sum;
  if (pool == nullptr || pool->size() == 1 || blocks <= 1) {
    sum = PointUsageRows(keyframe, camera, r, t, ray_x.data(), 0, h);
  } else {
    // Blocks taken from a counter, each block's counts in its own slot, the
    // slots summed in block order; each worker in the caller's floating-point
    // environment (the pool's threads keep the one they were created with).
    std::vector<UsageCounts> counts(static_cast<size_t>(blocks));
    std::atomic<int> next{0};
    std::fenv_t env;
    std::fegetenv(&env);
    pool->Run([&](int worker) {
      std::fenv_t saved;
      if (worker != 0) {
        std::fegetenv(&saved);
        std::fesetenv(&env);
      }
      for (int b = next.fetch_add(1, std::memory_order_relaxed); b < blocks;
           b = next.fetch_add(1, std::memory_order_relaxed)) {
        counts[static_cast<size_t>(b)] =
            PointUsageRows(keyframe, camera, r, t, ray_x.data(), b * kUsageBlockRows,
                           std::min(h, (b + 1) * kUsageBlockRows));
      }
      if (worker != 0) std::fesetenv(&saved);
    });
    for (const UsageCounts& c : counts) {
      sum.total += c.total;
      sum.seen += c.seen;
    }
  }
  return sum.total > 0 ? static_cast<double>(sum.seen) / static_cast<double>(sum.total) : 1.0;
}

KeyframeDecision DecideKeyframe(const Keyframe& keyframe, const PinholeCamera& camera,
                                const Pose& frame_camera_to_world, int num_keyframes,
                                const KeyframeSelectionOptions& options, ThreadPool* pool) {
  KeyframeDecision d;
  const Pose keyframe_from_frame = keyframe.camera_to_world.inverse() * frame_camera_to_world;
  d.usage = PointUsage(keyframe, camera, keyframe_from_frame.inverse(), pool);
  d.score = KeyframeScore(keyframe_from_frame.translation(), keyframe.mean_idepth, d.usage, options);
  d.threshold = KeyframeScoreThreshold(num_keyframes, options);
  d.new_keyframe = keyframe.num_mapped >= options.min_updates && d.score > d.threshold;
  return d;
}

}  // namespace fdm
