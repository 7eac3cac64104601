// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/keyframe_consistency.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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

// keyframe b's depth | disagreement of a reprojected into b (0..10 %).
void WritePairPanel(const std::string& file, const cv::Mat& depth_b, const cv::Mat& disagreement,
                    const KeyframePairConsistency& p) {
  double lo = 0, hi = 1;
  std::vector<float> d;
  for (int y = 0; y < depth_b.rows; ++y)
    for (int x = 0; x < depth_b.cols; ++x)
      if (Known(depth_b.at<float>(y, x))) d.push_back(depth_b.at<float>(y, x));
  if (!d.empty()) {
    std::sort(d.begin(), d.end());
    lo = d[d.size() / 50];
    hi = std::max(lo + 1e-3, static_cast<double>(d[d.size() - 1 - d.size() / 50]));
  }
  cv::Mat valid(depth_b.size(), CV_8UC1);
  for (int y = 0; y < depth_b.rows; ++y)
    for (int x = 0; x < depth_b.cols; ++x)
      valid.at<uint8_t>(y, x) = Known(depth_b.at<float>(y, x)) ? 255 : 0;
  cv::Mat panel;
  cv::hconcat(ColorizeDepth(depth_b, lo, hi), ColorizeError(disagreement, valid, 0.10), panel);
  char title[256];
  std::snprintf(title, sizeof(title),
                "%s -> %s  overlap %lld  median %.2f %%  (left: depth %.1f-%.1f m, right: "
                "disagreement 0-10 %%)",
                FormatTimestamp(p.timestamp_a).c_str(), FormatTimestamp(p.timestamp_b).c_str(),
                static_cast<long long>(p.stats.overlap), 100 * p.stats.median_rel_disagreement,
                lo, hi);
  cv::Mat framed;
  cv::copyMakeBorder(panel, framed, 28, 0, 0, 0, cv::BORDER_CONSTANT, cv::Scalar(40, 40, 40));
  cv::putText(framed, title, cv::Point(8, 20), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  if (!cv::imwrite(file, framed)) throw std::runtime_error(file + ": cannot write image");
}

}  // namespace

ConsistencyStats ConsistencyAccumulator::Add(const cv::Mat& depth_a, const Pose& a_to_world,
                                             const cv::Mat& depth_b, const Pose& b_to_world,
                                             const PinholeCamera& camera,
                                             cv::Mat* disagreement_map) {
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
  if (disagreement_map) {
    *disagreement_map = cv::Mat(depth_b.size(), CV_32FC1,
                                cv::Scalar(std::numeric_limits<float>::quiet_NaN()));
  }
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
      const float e = static_cast<float>(std::abs(pb.z() - db) / db);
      pair.push_back(e);
      if (disagreement_map) disagreement_map->at<float>(iv, iu) = e;
    }
  }
  errors_.insert(errors_.end(), pair.begin(), pair.end());
  reprojected_ += reprojected;
  return StatsOf(std::move(pair), reprojected);
}

ConsistencyStats ConsistencyAccumulator::Stats() const { return StatsOf(errors_, reprojected_); }

FolderConsistency EvaluateFolderConsistency(const std::string& result_dir,
                                            const std::string& dataset_dir, double tolerance,
                                            const std::string& panel_dir) {
  namespace fs = std::filesystem;
  if (!panel_dir.empty()) {
    std::error_code ec;
    fs::create_directories(panel_dir, ec);
    if (ec) throw std::runtime_error(panel_dir + ": cannot create folder: " + ec.message());
  }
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
      cv::Mat disagreement;
      p.stats = all.Add(previous, keyframes[i - 1].camera_to_world, depth,
                        keyframes[i].camera_to_world, camera,
                        panel_dir.empty() ? nullptr : &disagreement);
      if (!panel_dir.empty()) {
        p.panel_file = (fs::path(panel_dir) / (FormatTimestamp(p.timestamp_b) + ".png")).string();
        WritePairPanel(p.panel_file, depth, disagreement, p);
      }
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
