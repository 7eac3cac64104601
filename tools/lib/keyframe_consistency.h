// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Consistency of consecutive keyframes (issue 3, real-data target): the
// depth of keyframe k is reprojected into keyframe k+1 with the poses, and
// its z-depth there is compared with k+1's own depth at the nearest pixel:
//   disagreement = |z_k->k+1 - d_k+1| / d_k+1     over the overlap
// (pixels where both have a depth). Works without ground-truth depth, so it
// applies to real sequences (EuRoC).
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_KEYFRAME_CONSISTENCY_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_KEYFRAME_CONSISTENCY_H_

#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

struct ConsistencyStats {
  int64_t overlap = 0;             ///< reprojected points that met a depth in the other keyframe
  int64_t reprojected = 0;         ///< points of the first keyframe landing inside the second
  double median_rel_disagreement = 0;
  double mean_rel_disagreement = 0;
  double within5 = 0;              ///< share with disagreement <= 5 %
};

/// Collects disagreements of several pairs (exact pooled median).
class ConsistencyAccumulator {
 public:
  /// depth_a, depth_b: CV_32FC1 metres (NaN / <= 0 unknown) of keyframes a
  /// and b of `camera` (undistorted pinhole, their size). Returns the pair's
  /// statistics and keeps its samples. Throws std::invalid_argument on a
  /// type or size mismatch.
  /// If disagreement_map is not null it receives the per-pixel disagreement
  /// in b's image (CV_32FC1, NaN where nothing was compared; the last point
  /// wins where several land on one pixel).
  ConsistencyStats Add(const cv::Mat& depth_a, const Pose& a_to_world, const cv::Mat& depth_b,
                       const Pose& b_to_world, const PinholeCamera& camera,
                       cv::Mat* disagreement_map = nullptr);
  ConsistencyStats Stats() const;

 private:
  std::vector<float> errors_;
  int64_t reprojected_ = 0;
};

struct KeyframePairConsistency {
  double timestamp_a = 0, timestamp_b = 0;
  ConsistencyStats stats;
  std::string panel_file;  ///< written picture, empty if none
};

struct FolderConsistency {
  std::vector<KeyframePairConsistency> pairs;  ///< consecutive keyframes
  ConsistencyStats pooled;                     ///< over all pairs
  double median_of_pair_medians = 0;
  double worst_pair_median = 0;
};

/// Checks consecutive keyframes of an offline_mapper output folder
/// (camera.txt, keyframes.txt, depth/*.png). If dataset_dir is not empty the
/// poses are the dataset's (nearest ground-truth pose within `tolerance` s),
/// otherwise those of keyframes.txt. Throws on unusable inputs.
/// If panel_dir is not empty, one PNG per pair is written there
/// (<ts_b>.png: keyframe b's depth | the disagreement map, 0..10 %).
FolderConsistency EvaluateFolderConsistency(const std::string& result_dir,
                                            const std::string& dataset_dir = "",
                                            double tolerance = 0.02,
                                            const std::string& panel_dir = "");

/// "CONSISTENCY pairs=N overlap=N median_rel=... mean_rel=... within5=...
/// median_of_pair_medians=... worst_pair_median=..." (one line).
std::string FormatConsistencyLine(const FolderConsistency& c);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_KEYFRAME_CONSISTENCY_H_
