// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/map_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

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
  bool ok = false;
  try {
    ok = cv::imwrite(file, image);
  } catch (const cv::Exception& e) {
    Fail(file, std::string("cannot write image: ") + e.what());
  }
  if (!ok) Fail(file, "cannot write image");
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
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) Fail(file, "cannot open for writing");
  out.write(reinterpret_cast<const char*>(map.data()),
            static_cast<std::streamsize>(map.size() * sizeof(MapPoint)));
  if (!out) Fail(file, "write failed");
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

int64_t WriteMapPly(const std::string& file,
                    const std::vector<std::shared_ptr<const Keyframe>>& keyframes,
                    const PinholeCamera& camera) {
  if (!HostIsLittleEndian()) Fail(file, "PLY is written little-endian; big-endian hosts unsupported");
  std::vector<float> data;
  for (const auto& kf : keyframes) {
    CheckMap(*kf);
    if (kf->width() != camera.width || kf->height() != camera.height) {
      Fail(file, "keyframe " + std::to_string(kf->id) + " size differs from the camera");
    }
    const Eigen::Matrix3d r = kf->camera_to_world.linear();
    const Eigen::Vector3d t = kf->camera_to_world.translation();
    for (int y = 0; y < kf->height(); ++y) {
      const MapPoint* row = kf->map.data() + static_cast<size_t>(y) * kf->width();
      const uint8_t* img = kf->image.ptr<uint8_t>(y);
      for (int x = 0; x < kf->width(); ++x) {
        if (!IsPublishedPoint(row[x])) continue;
        const double depth = 1.0 / row[x].idepth_smoothed;
        const Eigen::Vector3d pc((x - camera.cx) / camera.fx * depth,
                                 (y - camera.cy) / camera.fy * depth, depth);
        const Eigen::Vector3d pw = r * pc + t;
        data.push_back(static_cast<float>(pw.x()));
        data.push_back(static_cast<float>(pw.y()));
        data.push_back(static_cast<float>(pw.z()));
        data.push_back(static_cast<float>(img[x]));
        data.push_back(row[x].idepth_var_smoothed);
      }
    }
  }
  const int64_t count = static_cast<int64_t>(data.size() / 5);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out) Fail(file, "cannot open for writing");
  out << "ply\nformat binary_little_endian 1.0\n"
      << "comment fpga_depth_mapper: published points of " << keyframes.size()
      << " keyframes, world frame (m); variance of the smoothed inverse depth (1/m^2)\n"
      << "element vertex " << count << "\n"
      << "property float x\nproperty float y\nproperty float z\n"
      << "property float intensity\nproperty float variance\nend_header\n";
  out.write(reinterpret_cast<const char*>(data.data()),
            static_cast<std::streamsize>(data.size() * sizeof(float)));
  if (!out) Fail(file, "write failed");
  return count;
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

MapOutputWriter::MapOutputWriter(const std::string& folder, const PinholeCamera& camera,
                                 const OutputOptions& options)
    : folder_(folder), camera_(camera.Undistorted()), options_(options) {
  camera_.Validate();
  std::error_code ec;
  for (const char* sub : {"", "depth", "preview", "raw"}) {
    if (std::string(sub) == "preview" && !options_.previews) continue;
    if (std::string(sub) == "raw" && !options_.dump_raw) continue;
    fs::create_directories(fs::path(folder_) / sub, ec);
    if (ec) Fail((fs::path(folder_) / sub).string(), "cannot create folder: " + ec.message());
  }
  WriteCameraFile((fs::path(folder_) / "camera.txt").string(), camera_);
  const std::string stats = (fs::path(folder_) / "stats.csv").string();
  stats_.open(stats, std::ios::trunc);
  if (!stats_) Fail(stats, "cannot open for writing");
  stats_ << StatsCsvHeader() << "\n";
  stats_.flush();
}

void MapOutputWriter::AddStats(const StatsRow& row) {
  stats_ << FormatStatsRow(row) << "\n";
  stats_.flush();
  if (!stats_) Fail((fs::path(folder_) / "stats.csv").string(), "write failed");
}

int64_t MapOutputWriter::WriteKeyframes(
    const std::vector<std::shared_ptr<const Keyframe>>& keyframes) {
  const fs::path root(folder_);
  const std::string list_file = (root / "keyframes.txt").string();
  std::ofstream list(list_file, std::ios::trunc);
  if (!list) Fail(list_file, "cannot open for writing");
  list << "# fpga_depth_mapper keyframes (final state): timestamp depth_png tx ty tz qx qy qz qw"
          " (camera-to-world)\n";
  for (const auto& kf : keyframes) {
    CheckMap(*kf);
    const std::string rel = KeyframeDepthPath(*kf);
    WriteDepthPng((root / rel).string(), KeyframeDepthForPng(*kf));
    if (options_.previews) {
      WriteImage((root / "preview" / (FormatTimestamp(kf->timestamp) + ".png")).string(),
                 RenderDepthPreview(*kf));
    }
    if (options_.dump_raw) {
      WriteRawMap((root / "raw" / (FormatTimestamp(kf->timestamp) + ".map")).string(), kf->map);
    }
    const Eigen::Quaterniond q(kf->camera_to_world.linear());
    const Eigen::Vector3d t = kf->camera_to_world.translation();
    list << FormatTimestamp(kf->timestamp) << " " << rel << " " << FormatExact(t.x()) << " "
         << FormatExact(t.y()) << " " << FormatExact(t.z()) << " " << FormatExact(q.x()) << " "
         << FormatExact(q.y()) << " " << FormatExact(q.z()) << " " << FormatExact(q.w()) << "\n";
  }
  list.flush();
  if (!list) Fail(list_file, "write failed");
  return WriteMapPly((root / "map.ply").string(), keyframes, camera_);
}

}  // namespace fdm
