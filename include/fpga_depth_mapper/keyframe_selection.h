// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Keyframe selection after LSD-SLAM (SlamSystem::trackFrame with
// TrackableKeyFrameSearch::getRefFrameScore):
//   dist  = translation of the frame in keyframe coordinates * keyframe mean inverse depth
//   score = |dist|^2 * KFDistWeight^2 + (1 - usage)^2 * KFUsageWeight^2
//   minVal = min(0.2 + N * 0.8 / INITIALIZATION_PHASE_COUNT, 1), times 0.7 while
//            N < INITIALIZATION_PHASE_COUNT (N = keyframes so far)
//   new keyframe if score > minVal and the keyframe had min_updates map updates.
// usage is LSD-SLAM's tracker point usage; without a tracker it is the share of
// the keyframe's published points that land inside the new frame with
// positive depth (PointUsage below).
//
// Poses are metric and keyframes are NOT rescaled to mean inverse depth 1:
// multiplying the translation by the mean inverse depth makes the score
// scale-free, so LSD-SLAM's weights apply unchanged.
#ifndef FPGA_DEPTH_MAPPER_KEYFRAME_SELECTION_H_
#define FPGA_DEPTH_MAPPER_KEYFRAME_SELECTION_H_

#include <Eigen/Core>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/keyframe.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

class ThreadPool;

struct KeyframeSelectionOptions {
  double dist_weight = 4.0;            ///< KFDistWeight
  double usage_weight = 3.0;           ///< KFUsageWeight
  int initialization_phase_count = 5;  ///< INITIALIZATION_PHASE_COUNT
  int min_updates = 5;                 ///< MIN_NUM_MAPPED
};

/// LSD-SLAM's closeness score of a frame at `frame_in_keyframe` (translation
/// of the frame's camera centre in keyframe coordinates, metres).
double KeyframeScore(const Eigen::Vector3d& frame_in_keyframe, double mean_idepth, double usage,
                     const KeyframeSelectionOptions& options);

/// The score a frame must exceed when `num_keyframes` keyframes exist.
double KeyframeScoreThreshold(int num_keyframes, const KeyframeSelectionOptions& options);

/// Share of the keyframe's published points (IsPublishedPoint) that project
/// with positive depth into the image of `camera` at the pose
/// `frame_from_keyframe` (X_frame = T * X_keyframe). 1 if it has no point.
/// With a pool the rows are projected on its threads in fixed blocks (integer
/// counts: the same result at any thread count).
double PointUsage(const Keyframe& keyframe, const PinholeCamera& camera,
                  const Pose& frame_from_keyframe, ThreadPool* pool = nullptr);

struct KeyframeDecision {
  double usage = 1;        ///< PointUsage of the frame
  double score = 0;        ///< KeyframeScore
  double threshold = 0;    ///< KeyframeScoreThreshold
  bool new_keyframe = false;
};

/// The full rule for a frame at `frame_camera_to_world` against `keyframe`
/// (its mean_idepth, num_mapped and pose are used); PointUsage on `pool`.
KeyframeDecision DecideKeyframe(const Keyframe& keyframe, const PinholeCamera& camera,
                                const Pose& frame_camera_to_world, int num_keyframes,
                                const KeyframeSelectionOptions& options,
                                ThreadPool* pool = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_KEYFRAME_SELECTION_H_
