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
//   .fpga_depth_mapper_output  marker: the folder is this tool's output
// Every file is written atomically (temporary name + rename): an interrupted
// or failed run leaves only complete files. Keyframes are written as they
// are finalized.
// Published points are IsPublishedPoint(); depths beyond kTumMaxDepth
// (13.1 m, the PNG's range) are written as unknown in the PNGs (not in the PLY).
#ifndef FPGA_DEPTH_MAPPER_MAP_IO_H_
#define FPGA_DEPTH_MAPPER_MAP_IO_H_

#include <cstdint>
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

/// Appends the published points of `keyframe` in the world frame to
/// `vertices` as PLY vertices (float x y z intensity variance, 5 floats per
/// point). Throws MapIoError if the keyframe does not fit the camera.
void AppendPlyVertices(const Keyframe& keyframe, const PinholeCamera& camera,
                       std::vector<float>* vertices);
constexpr size_t kPlyFloatsPerVertex = 5;

/// Writes PLY vertices (AppendPlyVertices) of `keyframe_count` keyframes as a
/// binary little-endian PLY, atomically; returns the number of vertices.
/// `extra_vertex_file`, if not empty, is a file of further vertices in the
/// same raw format (e.g. keyframes evicted to disk): its first
/// `extra_vertex_bytes` bytes from `extra_vertex_offset` on are written first.
int64_t WritePlyVertices(const std::string& file, const std::vector<const std::vector<float>*>& parts,
                         size_t keyframe_count, const std::string& extra_vertex_file = "",
                         uint64_t extra_vertex_bytes = 0, uint64_t extra_vertex_offset = 0);

/// Writes the published points of all keyframes (world frame) as a binary
/// little-endian PLY, atomically; returns the number of vertices.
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

/// The marker file that makes a folder a previous output of the tool.
constexpr const char* kOutputMarkerFile = ".fpga_depth_mapper_output";

/// The output folder may not be used (it is the input dataset, holds it, or
/// holds files that are not a previous output): a bad argument.
class OutputFolderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct OutputOptions {
  bool dump_raw = false;  ///< raw/<ts>.map
  bool previews = true;   ///< preview/<ts>.png
  /// Replace a previous output of the tool (a folder with the marker file):
  /// everything in it is removed first.
  bool force = false;
  /// The input dataset folder: never written into (nor may the output
  /// folder contain it).
  std::string input_dataset;
};

/// Checks that `folder` may receive a new output and prepares it: it must
/// not be, contain or lie inside `options.input_dataset`; it must be absent,
/// empty, or a previous output (marker file) and `options.force` set, in
/// which case it is cleared completely. Creates it and writes the marker.
/// Throws OutputFolderError (refused) or MapIoError (file system).
void PrepareOutputFolder(const std::string& folder, const OutputOptions& options);

/// Writes the output folder. The constructor prepares the folder
/// (PrepareOutputFolder) and writes camera.txt; AddStats adds a row;
/// AddKeyframe writes one keyframe in its final state (depth PNG, preview,
/// raw map) and rewrites keyframes.txt and stats.csv; Finish writes map.ply
/// and the final stats.csv. Every file is written atomically.
class MapOutputWriter {
 public:
  /// camera: the (undistorted) camera of the keyframes. Throws
  /// OutputFolderError or MapIoError.
  MapOutputWriter(const std::string& folder, const PinholeCamera& camera,
                  const OutputOptions& options = {});
  void AddStats(const StatsRow& row);
  /// A finalized keyframe (each once, oldest first).
  void AddKeyframe(const Keyframe& keyframe);
  /// Writes stats.csv and map.ply of the keyframes added; returns the PLY's
  /// vertex count.
  int64_t Finish();
  /// AddKeyframe for each, then Finish.
  int64_t WriteKeyframes(const std::vector<std::shared_ptr<const Keyframe>>& keyframes);
  const std::string& folder() const { return folder_; }
  size_t keyframes_written() const { return keyframe_lines_.size(); }

 private:
  void WriteStats() const;
  std::string folder_;
  PinholeCamera camera_;
  OutputOptions options_;
  std::vector<std::string> stats_rows_;
  std::vector<std::string> keyframe_lines_;
  std::vector<std::vector<float>> vertices_;  // PLY vertices per keyframe
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_MAP_IO_H_
