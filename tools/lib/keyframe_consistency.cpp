// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/keyframe_consistency.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "fpga_depth_mapper/dataset.h"
#include "lib/depth_evaluation.h"

namespace fdm {

namespace {

bool Known(float d) { return std::isfinite(d) && d > 0; }

ConsistencyStats StatsOf(std::vector<float> e, int64_t reprojected) {
  ConsistencyStats s;
  s.reprojected = reprojected;
  s.overlap = static_cast<int64_t>(e.size());
  if (e.empty()) return s;
  double sum = 0;
  int64_t within = 0;
  for (float v : e) {
    sum += v;
    within += v <= 0.05f ? 1 : 0;
  }
  s.mean_rel_disagreement = sum / e.size();
  s.within5 = static_cast<double>(within) / e.size();
  const size_t mid = e.size() / 2;
  std::nth_element(e.begin(), e.begin() + mid, e.end());
  double median = e[mid];
  if (e.size() % 2 == 0) {
    median = 0.5 * (median + *std::max_element(e.begin(), e.begin() + mid));
  }
  s.median_rel_disagreement = median;
  return s;
}

}  // namespace

ConsistencyStats ConsistencyAccumulator::Add(const cv::Mat& depth_a, const Pose& a_to_world,
                                             const cv::Mat& depth_b, const Pose& b_to_world,
                                             const PinholeCamera& camera) {
  if (depth_a.type() != CV_32FC1 || depth_b.type() != CV_32FC1 ||
      depth_a.size() != depth_b.size() || depth_a.cols != camera.width ||
      depth_a.rows != camera.height) {
    std::ostringstream s;
    s << "keyframe consistency: depth maps must be CV_32FC1 of the camera size "
      << camera.width << "x" << camera.height << ", got " << depth_a.cols << "x" << depth_a.rows
      << " and " << depth_b.cols << "x" << depth_b.rows;
    throw std::invalid_argument(s.str());
  }
  const Pose b_from_a = b_to_world.inverse() * a_to_world;
  const Eigen::Matrix3d r = b_from_a.linear();
  const Eigen::Vector3d t = b_from_a.translation();
  std::vector<float> pair;
  int64_t reprojected = 0;
  for (int y = 0; y < depth_a.rows; ++y) {
    const float* da = depth_a.ptr<float>(y);
    for (int x = 0; x < depth_a.cols; ++x) {
      if (!Known(da[x])) continue;
      const Eigen::Vector3d pa((x - camera.cx) / camera.fx * da[x],
                               (y - camera.cy) / camera.fy * da[x], da[x]);
      const Eigen::Vector3d pb = r * pa + t;
      if (!(pb.z() > 0)) continue;
      const double u = camera.fx * pb.x() / pb.z() + camera.cx;
      const double v = camera.fy * pb.y() / pb.z() + camera.cy;
      const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
      if (iu < 0 || iv < 0 || iu >= depth_b.cols || iv >= depth_b.rows) continue;
      ++reprojected;
      const float db = depth_b.at<float>(iv, iu);
      if (!Known(db)) continue;
      pair.push_back(static_cast<float>(std::abs(pb.z() - db) / db));
    }
  }
  errors_.insert(errors_.end(), pair.begin(), pair.end());
  reprojected_ += reprojected;
  return StatsOf(std::move(pair), reprojected);
}

ConsistencyStats ConsistencyAccumulator::Stats() const { return StatsOf(errors_, reprojected_); }

FolderConsistency EvaluateFolderConsistency(const std::string& result_dir,
                                            const std::string& dataset_dir, double tolerance) {
  namespace fs = std::filesystem;
  const PinholeCamera camera = ReadCameraFile((fs::path(result_dir) / "camera.txt").string());
  std::vector<KeyframeEntry> keyframes =
      ReadKeyframeList((fs::path(result_dir) / "keyframes.txt").string());
  if (!dataset_dir.empty()) {
    const std::vector<TimedPose> gt =
        ReadTrajectory((fs::path(dataset_dir) / "groundtruth.txt").string());
    for (KeyframeEntry& k : keyframes) {
      auto it = std::lower_bound(gt.begin(), gt.end(), k.timestamp,
                                 [](const TimedPose& p, double t) { return p.timestamp < t; });
      const TimedPose* best = nullptr;
      for (auto c : {it, it == gt.begin() ? it : it - 1}) {
        if (c == gt.end()) continue;
        if (!best || std::abs(c->timestamp - k.timestamp) < std::abs(best->timestamp - k.timestamp))
          best = &*c;
      }
      if (!best || std::abs(best->timestamp - k.timestamp) > tolerance) {
        throw std::runtime_error(dataset_dir + "/groundtruth.txt: no pose within " +
                                 std::to_string(tolerance) + " s of keyframe " +
                                 FormatTimestamp(k.timestamp));
      }
      k.camera_to_world = best->camera_to_world;
    }
  }
  FolderConsistency out;
  ConsistencyAccumulator all;
  std::vector<double> medians;
  cv::Mat previous;
  for (size_t i = 0; i < keyframes.size(); ++i) {
    const cv::Mat depth = ReadDepthPng((fs::path(result_dir) / keyframes[i].depth_path).string());
    if (i > 0) {
      KeyframePairConsistency p;
      p.timestamp_a = keyframes[i - 1].timestamp;
      p.timestamp_b = keyframes[i].timestamp;
      p.stats = all.Add(previous, keyframes[i - 1].camera_to_world, depth,
                        keyframes[i].camera_to_world, camera);
      if (p.stats.overlap > 0) medians.push_back(p.stats.median_rel_disagreement);
      out.pairs.push_back(p);
    }
    previous = depth;
  }
  out.pooled = all.Stats();
  if (!medians.empty()) {
    out.worst_pair_median = *std::max_element(medians.begin(), medians.end());
    std::sort(medians.begin(), medians.end());
    out.median_of_pair_medians = medians[medians.size() / 2];
  }
  return out;
}

std::string FormatConsistencyLine(const FolderConsistency& c) {
  char line[512];
  std::snprintf(line, sizeof(line),
                "CONSISTENCY pairs=%zu overlap=%lld median_rel=%.5f mean_rel=%.5f within5=%.4f "
                "median_of_pair_medians=%.5f worst_pair_median=%.5f",
                c.pairs.size(), static_cast<long long>(c.pooled.overlap),
                c.pooled.median_rel_disagreement, c.pooled.mean_rel_disagreement,
                c.pooled.within5, c.median_of_pair_medians, c.worst_pair_median);
  return line;
}

}  // namespace fdm
