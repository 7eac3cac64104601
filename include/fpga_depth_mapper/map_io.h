// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The offline mapper's output folder (DESIGN.md section 8):
//   camera.txt            pinhole of the depth maps (zero distortion)
//   depth/<ts>.png        16-bit, 5000 per metre, 0 = unknown: every keyframe in its final state
//   keyframes.txt         "timestamp depth/<ts>.png tx ty tz qx qy qz qw" (camera-to-world)
//   stats.csv             one row per map update (header row first)
//   trajectory.txt        TUM trajectory of the poses used (given, refined or tracked)
//   map.ply               binary little-endian PLY of all keyframes' published points,
//                         world frame: float x y z intensity variance
//                         (variance = of the smoothed inverse depth, 1/m^2)
//   raw/<ts>.map          with dump_raw: the final map buffer in the DMA format
//                         (24 bytes per pixel, hw/kernel/map_point.h)
//   preview/<ts>.png      colour previews (inverse depth over the grey image)
// Published points are IsPublishedPoint(); depths beyond kTumMaxDepth
// (13.1 m, the PNG's range) are written as unknown in the PNGs (not in the PLY).
#ifndef FPGA_DEPTH_MAPPER_MAP_IO_H_
#define FPGA_DEPTH_MAPPER_MAP_IO_H_

#include <cstdint>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/keyframe.h"

namespace fdm {

/// I/O failures, naming the file.
class MapIoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One row of stats.csv.
struct StatsRow {
  double frame_timestamp = 0;
  double keyframe_timestamp = 0;
  double update_ms = 0;
  double modelled_hw_ms = 0;
  uint32_t points_scanned = 0;
  uint32_t valid_points = 0;
  // Appended columns.
  int keyframe_id = -1;
  uint32_t scan_steps = 0;
  double keyframe_score = 0;
  double point_usage = 0;
  std::string backend;
  bool fell_back = false;
  // Tracking (pose modes refine / track; 0 and "given" in mode given).
  double tracking_ms = 0;
  double tracking_residual = 0;
  double tracking_usage = 0;
  std::string pose_outcome = "given";  ///< ToString(PoseOutcome)
};
/// The header row of stats.csv (no newline).
std::string StatsCsvHeader();
std::string FormatStatsRow(const StatsRow& row);

/// "depth/<ts>.png" (relative to the output folder).
std::string KeyframeDepthPath(const Keyframe& keyframe);

/// Depth (m) of the published points for the PNG: NaN elsewhere and beyond
/// the PNG's range.
cv::Mat KeyframeDepthForPng(const Keyframe& keyframe);

/// Colour preview (CV_8UC3): inverse depth coloured over [0, max_idepth]
/// (max_idepth <= 0: the keyframe's 98th percentile), the grey image where
/// there is no depth.
cv::Mat RenderDepthPreview(const Keyframe& keyframe, double max_idepth = 0);

/// Writes the map in the DMA format (24 * width * height bytes).
void WriteRawMap(const std::string& file, const std::vector<MapPoint>& map);
/// Reads a raw map; throws MapIoError unless it holds exactly `points` points.
std::vector<MapPoint> ReadRawMap(const std::string& file, size_t points);

/// Writes the published points of all keyframes (world frame) as a binary
/// little-endian PLY; returns the number of vertices.
int64_t WriteMapPly(const std::string& file,
                    const std::vector<std::shared_ptr<const Keyframe>>& keyframes,
                    const PinholeCamera& camera);

struct PlyHeader {
  std::string format;                   ///< e.g. "binary_little_endian 1.0"
  int64_t vertex_count = 0;
  std::vector<std::string> properties;  ///< "float x", ...
  size_t data_offset = 0;               ///< bytes before the first vertex
};
/// Parses a PLY header (for tests and tools); throws MapIoError.
PlyHeader ReadPlyHeader(const std::string& file);

struct OutputOptions {
  bool dump_raw = false;  ///< raw/<ts>.map
  bool previews = true;   ///< preview/<ts>.png
};

/// Writes the output folder: the constructor creates the folders, camera.txt
/// and stats.csv's header; AddStats appends a row (flushed); WriteKeyframes
/// writes depth maps, keyframes.txt, map.ply (and raw maps, previews).
class MapOutputWriter {
 public:
  /// camera: the (undistorted) camera of the keyframes. Throws MapIoError.
  MapOutputWriter(const std::string& folder, const PinholeCamera& camera,
                  const OutputOptions& options = {});
  void AddStats(const StatsRow& row);
  /// Returns the number of PLY vertices.
  int64_t WriteKeyframes(const std::vector<std::shared_ptr<const Keyframe>>& keyframes);
  const std::string& folder() const { return folder_; }

 private:
  std::string folder_;
  PinholeCamera camera_;
  OutputOptions options_;
  std::ofstream stats_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_MAP_IO_H_
