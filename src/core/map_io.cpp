// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/map_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fpga_depth_mapper/atomic_file.h"
#include "fpga_depth_mapper/dataset.h"

namespace fdm {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void Fail(const std::string& file, const std::string& what) {
  throw MapIoError(file + ": " + what);
}

void CheckMap(const Keyframe& kf) {
  if (kf.map.size() != static_cast<size_t>(kf.width()) * kf.height() || kf.image.empty()) {
    std::ostringstream s;
    s << "keyframe " << kf.id << " at " << FormatTimestamp(kf.timestamp) << ": "
      << kf.map.size() << " map points for a " << kf.width() << "x" << kf.height() << " image";
    throw MapIoError(s.str());
  }
}

bool HostIsLittleEndian() {
  const uint16_t one = 1;
  uint8_t b;
  std::memcpy(&b, &one, 1);
  return b == 1;
}

void WriteImage(const std::string& file, const cv::Mat& image) {
  try {
    WriteImageAtomically(file, image);
  } catch (const FileWriteError& e) {
    throw MapIoError(e.what());
  }
}

void WriteText(const std::string& file, const std::string& text) {
  try {
    WriteFileAtomically(file, text);
  } catch (const FileWriteError& e) {
    throw MapIoError(e.what());
  }
}

bool IsWithin(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

}  // namespace

std::string StatsCsvHeader() {
  return "frame_timestamp,keyframe_timestamp,update_ms,modelled_hw_ms,points_scanned,"
         "valid_points,keyframe_id,scan_steps,keyframe_score,point_usage,backend,fell_back,"
         "tracking_ms,tracking_residual,tracking_usage,pose_outcome";
}

std::string FormatStatsRow(const StatsRow& r) {
  std::ostringstream s;
  s << FormatTimestamp(r.frame_timestamp) << "," << FormatTimestamp(r.keyframe_timestamp) << ",";
  s.setf(std::ios::fixed);
  s.precision(3);
  s << r.update_ms << "," << r.modelled_hw_ms << "," << r.points_scanned << ","
    << r.valid_points << "," << r.keyframe_id << "," << r.scan_steps << ",";
  s.precision(5);
  s << r.keyframe_score << "," << r.point_usage << "," << r.backend << ","
    << (r.fell_back ? 1 : 0) << ",";
  s.precision(3);
  s << r.tracking_ms << ",";
  s.precision(5);
  s << r.tracking_residual << "," << r.tracking_usage << "," << r.pose_outcome;
  return s.str();
}

std::string KeyframeDepthPath(const Keyframe& keyframe) {
  return "depth/" + FormatTimestamp(keyframe.timestamp) + ".png";
}

cv::Mat KeyframeDepthForPng(const Keyframe& keyframe) {
  CheckMap(keyframe);
  cv::Mat depth = keyframe.DepthMeters();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float max_depth = static_cast<float>(kTumMaxDepth);
  for (int y = 0; y < depth.rows; ++y) {
    float* row = depth.ptr<float>(y);
    for (int x = 0; x < depth.cols; ++x) {
      if (!(row[x] <= max_depth)) row[x] = nan;  // beyond the PNG's range (or NaN)
    }
  }
  return depth;
}

cv::Mat RenderDepthPreview(const Keyframe& keyframe, double max_idepth) {
  CheckMap(keyframe);
  const cv::Mat idepth = keyframe.InverseDepth();
  if (!(max_idepth > 0)) {
    std::vector<float> values;
    for (int y = 0; y < idepth.rows; ++y) {
      const float* row = idepth.ptr<float>(y);
      for (int x = 0; x < idepth.cols; ++x) {
        if (std::isfinite(row[x])) values.push_back(row[x]);
      }
    }
    max_idepth = 1.0;
    if (!values.empty()) {
      const size_t k = std::min(values.size() - 1, values.size() * 98 / 100);
      std::nth_element(values.begin(), values.begin() + k, values.end());
      max_idepth = std::max(1e-6, static_cast<double>(values[k]));
    }
  }
  cv::Mat scaled(idepth.size(), CV_8UC1);
  for (int y = 0; y < idepth.rows; ++y) {
    const float* in = idepth.ptr<float>(y);
    uint8_t* out = scaled.ptr<uint8_t>(y);
    for (int x = 0; x < idepth.cols; ++x) {
      const double v = std::isfinite(in[x]) ? std::clamp(in[x] / max_idepth, 0.0, 1.0) : 0.0;
      out[x] = static_cast<uint8_t>(std::lround(v * 255.0));
    }
  }
  cv::Mat colour;
  cv::applyColorMap(scaled, colour, cv::COLORMAP_JET);
  cv::Mat grey;
  cv::cvtColor(keyframe.image, grey, cv::COLOR_GRAY2BGR);
  for (int y = 0; y < idepth.rows; ++y) {
    const float* in = idepth.ptr<float>(y);
    cv::Vec3b* c = colour.ptr<cv::Vec3b>(y);
    const cv::Vec3b* g = grey.ptr<cv::Vec3b>(y);
    for (int x = 0; x < idepth.cols; ++x) {
      if (!std::isfinite(in[x])) c[x] = g[x] / 2;  // dimmed image where unknown
    }
  }
  return colour;
}

void WriteRawMap(const std::string& file, const std::vector<MapPoint>& map) {
  static_assert(sizeof(MapPoint) == 24, "DMA format");
  if (!HostIsLittleEndian()) Fail(file, "raw maps are little-endian; big-endian hosts unsupported");
  try {
    AtomicFile out(file);
    out.Write(map.data(), map.size() * sizeof(MapPoint));
    out.Commit();
  } catch (const FileWriteError& e) {
    throw MapIoError(e.what());
  }
}

std::vector<MapPoint> ReadRawMap(const std::string& file, size_t points) {
  std::ifstream in(file, std::ios::binary | std::ios::ate);
  if (!in) Fail(file, "cannot open");
  const auto bytes = static_cast<size_t>(in.tellg());
  if (bytes != points * sizeof(MapPoint)) {
    Fail(file, "holds " + std::to_string(bytes) + " bytes, expected " +
                   std::to_string(points * sizeof(MapPoint)) + " (" + std::to_string(points) +
                   " points of 24 bytes)");
  }
  std::vector<MapPoint> map(points);
  in.seekg(0);
  in.read(reinterpret_cast<char*>(map.data()), static_cast<std::streamsize>(bytes));
  if (!in) Fail(file, "read failed");
  return map;
}

void AppendPlyVertices(const Keyframe& kf, const PinholeCamera& camera,
                       std::vector<float>* data) {
  CheckMap(kf);
  if (kf.width() != camera.width || kf.height() != camera.height) {
    throw MapIoError("keyframe " + std::to_string(kf.id) + " is " + std::to_string(kf.width()) +
                     "x" + std::to_string(kf.height()) + ", the camera " +
                     std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
  const Eigen::Matrix3d r = kf.camera_to_world.linear();
  const Eigen::Vector3d t = kf.camera_to_world.translation();
  for (int y = 0; y < kf.height(); ++y) {
    const MapPoint* row = kf.map.data() + static_cast<size_t>(y) * kf.width();
    const uint8_t* img = kf.image.ptr<uint8_t>(y);
    for (int x = 0; x < kf.width(); ++x) {
      if (!IsPublishedPoint(row[x])) continue;
      const double depth = 1.0 / row[x].idepth_smoothed;
      const Eigen::Vector3d pc((x - camera.cx) / camera.fx * depth,
                               (y - camera.cy) / camera.fy * depth, depth);
      const Eigen::Vector3d pw = r * pc + t;
      data->push_back(static_cast<float>(pw.x()));
      data->push_back(static_cast<float>(pw.y()));
      data->push_back(static_cast<float>(pw.z()));
      data->push_back(static_cast<float>(img[x]));
      data->push_back(row[x].idepth_var_smoothed);
    }
  }
}

int64_t WritePlyVertices(const std::string& file, const std::vector<const std::vector<float>*>& parts,
                         size_t keyframe_count, const std::string& extra_vertex_file,
                         uint64_t extra_vertex_bytes, uint64_t extra_vertex_offset) {
  if (!HostIsLittleEndian()) Fail(file, "PLY is written little-endian; big-endian hosts unsupported");
  constexpr size_t kVertexBytes = kPlyFloatsPerVertex * sizeof(float);
  int64_t count = 0;
  for (const std::vector<float>* p : parts) count += static_cast<int64_t>(p->size() / kPlyFloatsPerVertex);
  std::ifstream extra;
  uint64_t extra_bytes = 0;
  if (!extra_vertex_file.empty() && extra_vertex_bytes > 0) {
    std::error_code ec;
    const uint64_t size = fs::file_size(extra_vertex_file, ec);
    if (ec) Fail(extra_vertex_file, "cannot read its size: " + ec.message());
    if (size < extra_vertex_offset + extra_vertex_bytes) {
      Fail(extra_vertex_file, "holds " + std::to_string(size) + " bytes, expected at least " +
                                  std::to_string(extra_vertex_offset + extra_vertex_bytes));
    }
    extra_bytes = extra_vertex_bytes;
    if (extra_bytes % kVertexBytes != 0) {
      Fail(extra_vertex_file, "holds " + std::to_string(extra_bytes) +
                                  " bytes, not a whole number of 20-byte vertices");
    }
    if (extra_bytes > 0) {
      extra.open(extra_vertex_file, std::ios::binary);
      if (!extra) Fail(extra_vertex_file, "cannot open");
      extra.seekg(static_cast<std::streamoff>(extra_vertex_offset));
      if (!extra) Fail(extra_vertex_file, "cannot seek to this run's vertices");
    }
    count += static_cast<int64_t>(extra_bytes / kVertexBytes);
  }
  try {
    AtomicFile out(file);
    std::ostringstream header;
    header << "ply\nformat binary_little_endian 1.0\n"
           << "comment fpga_depth_mapper: published points of " << keyframe_count
           << " keyframes, world frame (m); variance of the smoothed inverse depth (1/m^2)\n"
           << "element vertex " << count << "\n"
           << "property float x\nproperty float y\nproperty float z\n"
           << "property float intensity\nproperty float variance\nend_header\n";
    out.Write(header.str());
    std::vector<char> buffer(1 << 20);
    uint64_t left = extra_bytes;
    while (left > 0) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(left, buffer.size()));
      extra.read(buffer.data(), static_cast<std::streamsize>(n));
      if (!extra) Fail(extra_vertex_file, "read failed");
      out.Write(buffer.data(), n);
      left -= n;
    }
    for (const std::vector<float>* p : parts) out.Write(p->data(), p->size() * sizeof(float));
    out.Commit();
  } catch (const FileWriteError& e) {
    throw MapIoError(e.what());
  }
  return count;
}

int64_t WriteMapPly(const std::string& file,
                    const std::vector<std::shared_ptr<const Keyframe>>& keyframes,
                    const PinholeCamera& camera) {
  std::vector<float> data;
  for (const auto& kf : keyframes) {
    try {
      AppendPlyVertices(*kf, camera, &data);
    } catch (const MapIoError& e) {
      Fail(file, e.what());
    }
  }
  return WritePlyVertices(file, {&data}, keyframes.size());
}

PlyHeader ReadPlyHeader(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) Fail(file, "cannot open");
  PlyHeader h;
  std::string line;
  if (!std::getline(in, line) || line != "ply") Fail(file, "not a PLY file (no 'ply' line)");
  bool in_vertex = false, ended = false;
  while (std::getline(in, line)) {
    if (line == "end_header") {
      ended = true;
      break;
    }
    std::istringstream s(line);
    std::string key;
    s >> key;
    if (key == "format") {
      std::string a, b;
      s >> a >> b;
      h.format = a + " " + b;
    } else if (key == "element") {
      std::string name;
      int64_t n = -1;
      s >> name >> n;
      in_vertex = name == "vertex";
      if (in_vertex) {
        if (n < 0) Fail(file, "bad vertex count in '" + line + "'");
        h.vertex_count = n;
      }
    } else if (key == "property" && in_vertex) {
      std::string type, name;
      s >> type >> name;
      h.properties.push_back(type + " " + name);
    }
  }
  if (!ended) Fail(file, "no end_header");
  h.data_offset = static_cast<size_t>(in.tellg());
  return h;
}

void PrepareOutputFolder(const std::string& folder, const OutputOptions& options) {
  if (folder.empty()) throw OutputFolderError("empty output folder name");
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(folder), ec);
  if (ec) Fail(folder, "cannot resolve the path: " + ec.message());
  if (!options.input_dataset.empty()) {
    const fs::path in = fs::weakly_canonical(fs::absolute(options.input_dataset), ec);
    if (ec) Fail(options.input_dataset, "cannot resolve the path: " + ec.message());
    if (IsWithin(out, in) || IsWithin(in, out)) {
      throw OutputFolderError("output folder " + folder + " is, or is inside, or contains the " +
                              "input dataset " + options.input_dataset +
                              ": refusing to write there (choose a separate output folder)");
    }
  }
  if (fs::exists(out, ec)) {
    if (!fs::is_directory(out, ec)) {
      throw OutputFolderError("output " + folder + " exists and is not a folder");
    }
    if (!fs::is_empty(out, ec)) {
      if (!fs::exists(out / kOutputMarkerFile, ec)) {
        throw OutputFolderError("output folder " + folder + " is not empty and is not an " +
                                "earlier output of this tool (no " + kOutputMarkerFile +
                                "): refusing to write there, even with --force");
      }
      if (!options.force) {
        throw OutputFolderError("output folder " + folder + " holds an earlier output; pass " +
                                "--force to replace it (its contents are removed first)");
      }
      for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
        fs::remove_all(e.path(), ec);
        if (ec) Fail(e.path().string(), "cannot remove: " + ec.message());
      }
      if (ec) Fail(folder, "cannot clear: " + ec.message());
    }
  }
  fs::create_directories(out, ec);
  if (ec) Fail(folder, "cannot create folder: " + ec.message());
  WriteText((out / kOutputMarkerFile).string(),
            "fpga_depth_mapper offline_mapper output folder; may be replaced by a run with "
            "--force\n");
}

MapOutputWriter::MapOutputWriter(const std::string& folder, const PinholeCamera& camera,
                                 const OutputOptions& options)
    : folder_(folder), camera_(camera.Undistorted()), options_(options) {
  camera_.Validate();
  PrepareOutputFolder(folder_, options_);
  std::error_code ec;
  for (const char* sub : {"depth", "preview", "raw"}) {
    if (std::string(sub) == "preview" && !options_.previews) continue;
    if (std::string(sub) == "raw" && !options_.dump_raw) continue;
    fs::create_directories(fs::path(folder_) / sub, ec);
    if (ec) Fail((fs::path(folder_) / sub).string(), "cannot create folder: " + ec.message());
  }
  WriteCameraFile((fs::path(folder_) / "camera.txt").string(), camera_);
  WriteStats();
}

void MapOutputWriter::AddStats(const StatsRow& row) { stats_rows_.push_back(FormatStatsRow(row)); }

void MapOutputWriter::WriteStats() const {
  std::string text = StatsCsvHeader() + "\n";
  for (const std::string& row : stats_rows_) text += row + "\n";
  WriteText((fs::path(folder_) / "stats.csv").string(), text);
}

void MapOutputWriter::AddKeyframe(const Keyframe& kf) {
  const fs::path root(folder_);
  CheckMap(kf);
  std::vector<float> vertices;
  AppendPlyVertices(kf, camera_, &vertices);
  const std::string rel = KeyframeDepthPath(kf);
  WriteDepthPng((root / rel).string(), KeyframeDepthForPng(kf));
  if (options_.previews) {
    WriteImage((root / "preview" / (FormatTimestamp(kf.timestamp) + ".png")).string(),
               RenderDepthPreview(kf));
  }
  if (options_.dump_raw) {
    WriteRawMap((root / "raw" / (FormatTimestamp(kf.timestamp) + ".map")).string(), kf.map);
  }
  const Eigen::Quaterniond q(kf.camera_to_world.linear());
  const Eigen::Vector3d t = kf.camera_to_world.translation();
  std::ostringstream line;
  line << FormatTimestamp(kf.timestamp) << " " << rel << " " << FormatExact(t.x()) << " "
       << FormatExact(t.y()) << " " << FormatExact(t.z()) << " " << FormatExact(q.x()) << " "
       << FormatExact(q.y()) << " " << FormatExact(q.z()) << " " << FormatExact(q.w());
  keyframe_lines_.push_back(line.str());
  vertices_.push_back(std::move(vertices));
  std::string list =
      "# fpga_depth_mapper keyframes (final state): timestamp depth_png tx ty tz qx qy qz qw"
      " (camera-to-world)\n";
  for (const std::string& l : keyframe_lines_) list += l + "\n";
  WriteText((root / "keyframes.txt").string(), list);
  WriteStats();
}

int64_t MapOutputWriter::Finish() {
  WriteStats();
  std::vector<const std::vector<float>*> parts;
  for (const auto& v : vertices_) parts.push_back(&v);
  return WritePlyVertices((fs::path(folder_) / "map.ply").string(), parts, vertices_.size());
}

int64_t MapOutputWriter::WriteKeyframes(
    const std::vector<std::shared_ptr<const Keyframe>>& keyframes) {
  for (const auto& kf : keyframes) AddKeyframe(*kf);
  return Finish();
}

}  // namespace fdm
