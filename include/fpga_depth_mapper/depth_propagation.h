// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Depth propagation into a new keyframe and keyframe finalization, with
// LSD-SLAM's semantics (DepthMap::propagateDepth, createKeyFrame,
// finalizeKeyFrame):
//   WarpDepth        forward warp of every valid point of the old keyframe
//                    into the new one: colour consistency check against the
//                    new image, variance inflation by (idepth_new/idepth_old)^4,
//                    occlusion (the farther of two inconsistent hypotheses
//                    loses) and EKF-style merging of consistent ones
//   PropagateDepth   WarpDepth, then regularize(remove occlusions), fill
//                    holes, regularize (the kernel's filters, hw/kernel/map_filters.h,
//                    so the arithmetic is the accelerator's)
//   FinalizeKeyframeMap  fill holes, regularize (finalizeKeyFrame)
// LSD-SLAM then rescales the new keyframe to mean inverse depth 1. We do NOT:
// poses are metric, and so are the maps.
// All arithmetic is single precision, as LSD-SLAM's.
//
// The filter passes (max gradients, regularize, fill holes) run over row
// bands on a ThreadPool when one is given: every output row of a pass is a
// function of the pass's input alone, and the bands are separated by the
// pool's barrier, so the maps are byte-identical at any thread count. The
// workers compute in the calling thread's floating-point environment.
//
// The warp runs on the pool too, in two passes (WarpDepth): every source
// point's projection, colour check and variance are a function of that point
// alone (pass 1, over source-row bands; each band lists the points that
// land, in source order, grouped by the target-row band they land in); the
// merges into the target (pass 2, over target-row bands) then apply each
// band's points in source order, taking the source bands in order. Two points
// landing on one target pixel are in one target band, so they merge in the
// order LSD-SLAM's serial loop merges them: the same occlusions, the same
// fused values, bit for bit (WarpDepthSerial is that loop, kept as the
// reference the tests compare against).
#ifndef FPGA_DEPTH_MAPPER_DEPTH_PROPAGATION_H_
#define FPGA_DEPTH_MAPPER_DEPTH_PROPAGATION_H_

#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"

namespace fdm {

class ThreadPool;

/// One source point of the warp that lands in the new keyframe (WarpDepth's
/// pass 1): its target pixel, inverse depth and inflated variance there, and
/// the source's validity counter.
struct WarpedPoint {
  int32_t target;
  float idepth;
  float var;
  float validity;
};

/// Scratch of keyframe creation (max gradients, the second map buffer, the
/// warp's lists): a caller that keeps one across keyframes (DepthMapper)
/// allocates it once per image size. max_grad_image is the image whose max
/// gradients max_grad holds (a copy): keyframe finalization reuses them from
/// the keyframe's propagation when the image is byte-identical. Otherwise the
/// contents between calls are unspecified.
struct KeyframeFilterScratch {
  std::vector<float> max_grad;
  cv::Mat max_grad_image;
  std::vector<MapPoint> map;
  std::vector<WarpedPoint> warped;  ///< per source band, its landing points in source order
  std::vector<int32_t> order;       ///< per source band, their positions grouped by target band
  std::vector<int32_t> band_start;  ///< [source band][target band]: the groups' bounds in order
  std::vector<int32_t> band_fill;
};

struct PropagationOptions {
  float max_diff_constant = 40.0f * 40.0f;  ///< MAX_DIFF_CONSTANT
  float max_diff_grad_mult = 0.5f * 0.5f;   ///< MAX_DIFF_GRAD_MULT
  float diff_fac_prop_merge = 1.0f;         ///< DIFF_FAC_PROP_MERGE
};

/// Counters of one propagation (LSD-SLAM's runningStats.num_prop_*).
struct PropagationStats {
  int attempts = 0;          ///< valid source points
  int out_of_bounds = 0;     ///< landed outside the new image (or non-finite)
  int color_removed = 0;     ///< colour inconsistent or low gradient at the target
  int occluded = 0;          ///< behind an inconsistent hypothesis already there: dropped
  int occluding = 0;         ///< in front of one: replaced it
  int merged = 0;            ///< fused with a consistent hypothesis
  int created = 0;           ///< written to an empty target pixel
  int valid_after_warp = 0;  ///< valid target points after the warp
  int valid_after = 0;       ///< valid target points after the filters
};

/// Max gradient of an 8-bit image (LSD-SLAM's buildMaxGradients, computed
/// by the kernel's ComputeMaxGradients): width*height floats.
std::vector<float> MaxGradients(const cv::Mat& image);
/// The same into *max_grad (resized), on the pool's threads if one is given.
void MaxGradients(const cv::Mat& image, ThreadPool* pool, std::vector<float>* max_grad);

/// The forward warp. source_map / source_image: the old keyframe (CV_8UC1);
/// new_image / new_max_grad: the new keyframe; new_from_old: X_new = T * X_old;
/// params: min_abs_grad_decrease and the validity caps are read.
/// *target is resized to width*height and wiped first (all invalid,
/// blacklist 0), as LSD-SLAM does. pool: the two passes' threads (nullptr:
/// the calling thread); scratch: reused buffers (nullptr: allocated per
/// call). The result does not depend on either.
PropagationStats WarpDepth(const std::vector<MapPoint>& source_map, const cv::Mat& source_image,
                           const cv::Mat& new_image, const std::vector<float>& new_max_grad,
                           const Pose& new_from_old, const PinholeCamera& camera,
                           const ParamBlock& params, const PropagationOptions& options,
                           std::vector<MapPoint>* target, ThreadPool* pool = nullptr,
                           KeyframeFilterScratch* scratch = nullptr);

/// LSD-SLAM's propagateDepth loop as it is: the source points in raster
/// order, each merged into the target at once, on the calling thread. The
/// reference WarpDepth is byte-identical to (tested on maps whose points
/// collide across rows and bands).
PropagationStats WarpDepthSerial(const std::vector<MapPoint>& source_map,
                                 const cv::Mat& source_image, const cv::Mat& new_image,
                                 const std::vector<float>& new_max_grad, const Pose& new_from_old,
                                 const PinholeCamera& camera, const ParamBlock& params,
                                 const PropagationOptions& options, std::vector<MapPoint>* target);

/// WarpDepth, then regularize(true), fill holes, regularize(false) over the
/// new keyframe (params: the filter thresholds; size and intrinsics are set
/// from the images and camera). pool: the filters' threads (nullptr: the
/// calling thread); scratch: reused buffers (nullptr: allocated per call).
/// The result does not depend on either.
PropagationStats PropagateDepth(const std::vector<MapPoint>& source_map,
                                const cv::Mat& source_image, const cv::Mat& new_image,
                                const Pose& new_from_old, const PinholeCamera& camera,
                                const ParamBlock& params, const PropagationOptions& options,
                                std::vector<MapPoint>* target, ThreadPool* pool = nullptr,
                                KeyframeFilterScratch* scratch = nullptr);

/// finalizeKeyFrame: fill holes, then regularize(false), in place; pool and
/// scratch as in PropagateDepth.
void FinalizeKeyframeMap(const cv::Mat& image, const ParamBlock& params, std::vector<MapPoint>* map,
                         ThreadPool* pool = nullptr, KeyframeFilterScratch* scratch = nullptr);
/// The same from `map` into *finalized (resized; `map` is left as it is):
/// no copy of the map first.
void FinalizeKeyframeMap(const cv::Mat& image, const ParamBlock& params,
                         const std::vector<MapPoint>& map, std::vector<MapPoint>* finalized,
                         ThreadPool* pool = nullptr, KeyframeFilterScratch* scratch = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_DEPTH_PROPAGATION_H_
