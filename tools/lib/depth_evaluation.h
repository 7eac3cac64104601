// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Depth evaluation: compares estimated depth maps with ground truth.
//
// Accuracy measure (per pixel valid in both maps): the absolute relative depth
// error |d_est - d_gt| / d_gt. A depth is valid when it is finite and > 0
// (NaN, inf, 0 and negative values are "unknown"). Density is the number of
// valid estimated pixels over all pixels of the map, whether or not the
// ground truth is known there.
//
// Result folders are the output of `offline_mapper` (DESIGN.md section 8):
//   camera.txt, keyframes.txt ("timestamp depth/<ts>.png tx ty tz qx qy qz qw"),
//   depth/<ts>.png (16-bit, 5000 per metre, 0 = unknown).
// The ground truth is the dataset's depth.txt (TUM layout), associated to each
// keyframe by nearest timestamp within a tolerance. For a distorted dataset
// (camera.txt with non-zero k1..k3, p1, p2) the ground-truth depth PNGs are
// assumed to live in the UNDISTORTED image of the same fx fy cx cy (the image
// in which the mapper's output lives); they are compared pixel by pixel
// without any resampling. The result camera must equal the dataset's
// undistorted camera (size and intrinsics), otherwise evaluation fails.
#ifndef FPGA_DEPTH_MAPPER_TOOLS_LIB_DEPTH_EVALUATION_H_
#define FPGA_DEPTH_MAPPER_TOOLS_LIB_DEPTH_EVALUATION_H_

#include <cstdint>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/pose.h"

namespace fdm {

/// Thrown for unusable inputs (missing or malformed files, size mismatches);
/// the message names the file (and line) and the offending values.
class EvaluationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Error statistics of one depth map or of several pooled together.
struct DepthErrorStats {
  int64_t total_pixels = 0;      ///< all pixels of the map(s)
  int64_t estimated_pixels = 0;  ///< pixels with a valid estimate
  int64_t gt_pixels = 0;         ///< pixels with valid ground truth
  int64_t points = 0;            ///< pixels valid in both (the compared ones)
  double density = 0;            ///< estimated_pixels / total_pixels
  /// Over the compared pixels (0 when points == 0):
  /// The error figures are NaN when points == 0 (nothing to score).
  double median_rel_error = 0;
  double mean_rel_error = 0;
  double within5 = 0;   ///< fraction with relative error <= 0.05
  double within10 = 0;  ///< fraction with relative error <= 0.10
};

/// True for a usable depth value: finite and positive.
inline bool IsValidDepth(float d) { return d > 0.0f && d < std::numeric_limits<float>::infinity(); }

/// Per-pixel relative errors: CV_32FC1, |est - gt| / gt where both are valid,
/// NaN elsewhere. Throws EvaluationError unless both are CV_32FC1 of one size.
cv::Mat RelativeErrorMap(const cv::Mat& est_m, const cv::Mat& gt_m);

/// Collects relative errors of several maps and reports pooled statistics
/// (the median is exact: every error is kept).
class DepthErrorAccumulator {
 public:
  /// Adds one pair of maps (CV_32FC1 metres, same size; throws EvaluationError).
  void Add(const cv::Mat& est_m, const cv::Mat& gt_m);
  /// Adds another accumulator's samples.
  void Merge(const DepthErrorAccumulator& other);
  DepthErrorStats Stats() const;

 private:
  int64_t total_ = 0, estimated_ = 0, gt_ = 0;
  std::vector<float> errors_;
};

/// Statistics of one estimate against its ground truth (CV_32FC1 metres,
/// same size). Throws EvaluationError on a type or size mismatch.
DepthErrorStats EvaluateDepth(const cv::Mat& est_m, const cv::Mat& gt_m);

// ---- result folders ------------------------------------------------------

/// One line of keyframes.txt.
struct KeyframeEntry {
  double timestamp = 0;
  std::string depth_path;  ///< as written (relative to the result folder)
  Pose camera_to_world = Pose::Identity();
};

/// Reads OUT/keyframes.txt ("timestamp depth/<ts>.png tx ty tz qx qy qz qw",
/// '#' comments and blank lines allowed). Throws EvaluationError naming the
/// file and line on a missing file, a malformed line or a bad pose.
std::vector<KeyframeEntry> ReadKeyframeList(const std::string& file);

struct EvaluationOptions {
  /// Max |GT depth stamp - keyframe stamp| (s) for the association.
  double association_tolerance = 0.02;
  /// If > 0: ground truth beyond this depth (m) counts as unknown, and the
  /// depth colour scale of the panels ends here.
  double max_depth = 0;
  /// Folder for the per-keyframe panels and the overview plot; empty = none.
  std::string panel_dir;
  /// Upper end of the error colour scale (errors above it are saturated).
  double error_scale_max = 0.10;
  /// The estimated depth is multiplied by this before it is compared (the
  /// scale of a Sim3 alignment for maps of arbitrary scale, --poses track).
  double depth_scale = 1.0;
  /// Called after each keyframe (index, count) for progress output.
  std::function<void(size_t, size_t)> progress;
};

struct KeyframeEvaluation {
  double timestamp = 0;
  double gt_timestamp = 0;  ///< stamp of the associated ground-truth depth
  std::string depth_file;   ///< absolute path of the estimate
  std::string gt_file;      ///< absolute path of the ground truth
  std::string panel_file;   ///< written panel PNG, empty if none
  DepthErrorStats stats;
};

struct ResultEvaluation {
  std::vector<KeyframeEvaluation> keyframes;  ///< evaluated keyframes, in order
  std::vector<std::string> skipped;           ///< one reason per skipped keyframe
  std::vector<std::string> notes;             ///< other remarks (e.g. images not found)
  DepthErrorStats overall;                    ///< pooled over all evaluated keyframes
  std::string overview_file;                  ///< written overview PNG, empty if none
};

/// Evaluates an offline_mapper output folder against a TUM dataset folder.
/// Keyframes without ground truth within the tolerance are skipped (reason in
/// `skipped`). Throws EvaluationError (or DatasetError from the dataset
/// readers) on unusable inputs: missing files, camera mismatch, a depth map
/// whose size differs from the camera's.
ResultEvaluation EvaluateResultFolder(const std::string& result_dir, const std::string& dataset_dir,
                                      const EvaluationOptions& options = {});

/// "EVAL keyframes=N density=... median_rel_err=... mean_rel_err=...
/// within5=... within10=... points=N" (one line, no newline).
std::string FormatSummaryLine(const ResultEvaluation& evaluation);
/// Human-readable table: one row per keyframe, then the pooled row.
std::string FormatTable(const ResultEvaluation& evaluation);
/// Writes a CSV with one row per keyframe and a last row "overall".
void WriteEvaluationCsv(const std::string& file, const ResultEvaluation& evaluation);

// ---- pictures ------------------------------------------------------------

/// Colours depth (CV_32FC1 m) with the turbo map over [min_m, max_m]
/// (clamped); invalid pixels are black. Returns CV_8UC3 BGR.
cv::Mat ColorizeDepth(const cv::Mat& depth_m, double min_m, double max_m);
/// Colours relative errors (CV_32FC1, NaN = not compared) over [0, max_err]
/// (saturated above); where `est_valid` (CV_8UC1) is set but the error is NaN
/// (estimate without ground truth) dark grey, elsewhere black.
cv::Mat ColorizeError(const cv::Mat& rel_err, const cv::Mat& est_valid, double max_err);

/// The panel of one keyframe: image | GT depth / estimate | error map, with
/// one shared depth legend (metres) and the error legend (percent).
cv::Mat RenderKeyframePanel(const cv::Mat& image, const cv::Mat& gt_m, const cv::Mat& est_m,
                            const std::string& title, double max_depth, double max_err);

/// Per-keyframe density and median relative error over time.
cv::Mat RenderOverviewPlot(const ResultEvaluation& evaluation);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_LIB_DEPTH_EVALUATION_H_
