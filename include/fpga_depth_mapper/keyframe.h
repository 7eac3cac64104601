// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A keyframe: image, pose and its per-pixel map (the DMA format).
#ifndef FPGA_DEPTH_MAPPER_KEYFRAME_H_
#define FPGA_DEPTH_MAPPER_KEYFRAME_H_

#include <cmath>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/pose.h"
#include "hw/kernel/map_point.h"

namespace fdm {

/// A point that is published (counted in density, written to depth maps and
/// point clouds): valid, with a smoothed value (variance > 0) and a positive,
/// finite smoothed inverse depth. Inline: it is called per pixel (the
/// tracker's reference, point usage, the published images).
inline bool IsPublishedPoint(const MapPoint& p) {
  return p.valid() && p.idepth_var_smoothed > 0.0f && p.idepth_smoothed > 0.0f &&
         std::isfinite(p.idepth_smoothed) && std::isfinite(p.idepth_var_smoothed);
}

/// The published images of a keyframe (CV_32FC1, NaN where unknown) and
/// the number of published points.
struct KeyframeImages {
  cv::Mat depth;     ///< metres (Keyframe::DepthMeters)
  cv::Mat idepth;    ///< smoothed inverse depth (Keyframe::InverseDepth)
  cv::Mat variance;  ///< its variance (Keyframe::InverseDepthVariance)
  int valid = 0;     ///< Keyframe::CountValid
};

struct Keyframe {
  int id = -1;
  double timestamp = 0;
  cv::Mat image;                      ///< CV_8UC1, width x height, continuous
  Pose camera_to_world = Pose::Identity();
  std::vector<MapPoint> map;          ///< width*height, raster order
  int num_frames_tracked = 0;         ///< frames seen while this was the keyframe
  int num_mapped = 0;                 ///< map updates run on it
  double mean_idepth = 0;             ///< mean smoothed inverse depth of valid points (0 if none)
  bool finalized = false;

  int width() const { return image.cols; }
  int height() const { return image.rows; }
  /// Number of points that are valid with a smoothed value (what is published).
  int CountValid() const;
  /// Depth in metres (CV_32FC1, NaN where unknown) from the smoothed inverse
  /// depth of valid points with positive smoothed inverse depth.
  cv::Mat DepthMeters() const;
  /// Smoothed inverse depth and variance (CV_32FC1, NaN where unknown).
  cv::Mat InverseDepth() const;
  cv::Mat InverseDepthVariance() const;
  /// The four above in one pass over the map (the node publishes them all
  /// every frame; each alone reads the whole 24-byte-per-pixel map).
  KeyframeImages PublishedImages() const;
  /// The same into `out`, reusing its buffers when they have the size and
  /// type already and are not shared (the node's per-frame outputs).
  void PublishedImages(KeyframeImages* out) const;
  /// Mean smoothed inverse depth of the published points (0 if none); their
  /// number (CountValid) into *published if given, from the same pass.
  double ComputeMeanIdepth(int* published = nullptr) const;
};

/// The keyframe in the frame of `world_from_map`: pose carried over, every
/// inverse depth divided by the scale and every variance by its square.
Keyframe TransformKeyframe(const Keyframe& keyframe, const Sim3& world_from_map);

/// Every depth of `map` times `scale` (> 0): inverse depths divided by it,
/// variances by its square (the smoothed ones where they are set).
void ScaleMapDepth(float scale, std::vector<MapPoint>* map);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_KEYFRAME_H_
