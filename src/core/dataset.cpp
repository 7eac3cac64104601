// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// TUM-layout dataset I/O (DESIGN.md section 8). Every error is a DatasetError
// whose message starts with "file:line: " (list and camera files) or "file: "
// (images), followed by what is wrong and the offending value.
#include "fpga_depth_mapper/dataset.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <system_error>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fpga_depth_mapper/atomic_file.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& file, int line, const std::string& what) {
  throw DatasetError(file + ":" + std::to_string(line) + ": " + what);
}

[[noreturn]] void FailFile(const std::string& file, const std::string& what) {
  throw DatasetError(file + ": " + what);
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

/// A data line of a text file: its 1-based number and whitespace-split tokens.
struct DataLine {
  int number = 0;
  std::vector<std::string> tokens;
};

/// Reads the non-blank, non-comment lines of `file`.
std::vector<DataLine> ReadDataLines(const std::string& file) {
  std::ifstream in(file);
  if (!in) FailFile(file, "cannot open file");
  std::vector<DataLine> lines;
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    std::istringstream s(text);
    DataLine line;
    line.number = number;
    std::string token;
    while (s >> token) line.tokens.push_back(token);
    if (line.tokens.empty() || line.tokens[0][0] == '#') continue;
    lines.push_back(std::move(line));
  }
  if (in.bad()) FailFile(file, "read error");
  return lines;
}

/// Parses a whole token as a double (accepts "nan"/"inf" so that they can be
/// reported as non-finite rather than as malformed).
double ParseDouble(const std::string& file, int line, const std::string& token, const char* what) {
  const char* begin = token.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0') {
    Fail(file, line, std::string(what) + " is not a number: " + Quote(token));
  }
  return v;
}

double ParseFinite(const std::string& file, int line, const std::string& token, const char* what) {
  const double v = ParseDouble(file, line, token, what);
  if (!std::isfinite(v)) Fail(file, line, std::string(what) + " is not finite: " + Quote(token));
  return v;
}

int ParseInt(const std::string& file, int line, const std::string& token, const char* what) {
  int v = 0;
  const char* end = token.data() + token.size();
  auto [ptr, ec] = std::from_chars(token.data(), end, v);
  if (ec != std::errc() || ptr != end) {
    Fail(file, line, std::string(what) + " is not an integer: " + Quote(token));
  }
  return v;
}

void ExpectTokens(const std::string& file, const DataLine& line, size_t n, const char* format) {
  if (line.tokens.size() != n) {
    Fail(file, line.number,
         "expected " + std::to_string(n) + " fields (" + format + "), found " +
             std::to_string(line.tokens.size()));
  }
}

void CheckIncreasing(const std::string& file, int line, double previous, double t, bool first) {
  if (!first && !(t > previous)) {
    Fail(file, line,
         "timestamps must be strictly increasing: " + FormatExact(t) + " after " +
             FormatExact(previous));
  }
}

struct NumberedPath {
  TimedPath entry;
  int line = 0;
};

std::vector<NumberedPath> ReadNumberedPathList(const std::string& file) {
  std::vector<NumberedPath> list;
  for (const DataLine& line : ReadDataLines(file)) {
    ExpectTokens(file, line, 2, "timestamp path");
    NumberedPath p;
    p.line = line.number;
    p.entry.timestamp = ParseFinite(file, line.number, line.tokens[0], "timestamp");
    p.entry.path = line.tokens[1];
    CheckIncreasing(file, line.number, list.empty() ? 0.0 : list.back().entry.timestamp,
                    p.entry.timestamp, list.empty());
    list.push_back(std::move(p));
  }
  return list;
}

void WriteHeader(std::ostream& out, const std::string& header_comment) {
  std::istringstream s(header_comment);
  std::string line;
  while (std::getline(s, line)) out << "# " << line << "\n";
}

// Writes the text atomically (temporary file + rename); a DatasetError on failure.
void CommitOrFail(const std::ostringstream& out, const std::string& file) {
  try {
    WriteFileAtomically(file, out.str());
  } catch (const FileWriteError& e) {
    throw DatasetError(e.what());
  }
}

void WriteImageOrFail(const std::string& file, const cv::Mat& image, const std::vector<int>& params,
                      const char* what) {
  try {
    WriteImageAtomically(file, image, params);
  } catch (const FileWriteError& e) {
    throw DatasetError(std::string(e.what()) + " (" + what + ")");
  }
}

std::string JoinPath(const std::string& folder, const std::string& path) {
  const fs::path p(path);
  if (p.is_absolute()) return p.string();
  return (fs::path(folder) / p).lexically_normal().string();
}

/// Index of the entry of `stamps` (sorted) nearest to `t`.
template <typename T, typename Stamp>
size_t Nearest(const std::vector<T>& v, double t, Stamp stamp) {
  auto it =
      std::lower_bound(v.begin(), v.end(), t, [&](const T& a, double x) { return stamp(a) < x; });
  if (it == v.end()) return v.size() - 1;
  const size_t i = static_cast<size_t>(it - v.begin());
  if (i > 0 && std::abs(stamp(v[i - 1]) - t) <= std::abs(stamp(v[i]) - t)) return i - 1;
  return i;
}

void MakeDirectories(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) FailFile(dir, "cannot create directory: " + ec.message());
}

cv::Mat ToGrey8(const cv::Mat& image, const std::string& file) {
  cv::Mat src = image;
  if (src.depth() == CV_16U) {
    src.convertTo(src, CV_8U, 1.0 / 256.0);
  } else if (src.depth() != CV_8U) {
    FailFile(file, "unsupported image depth (OpenCV depth " + std::to_string(src.depth()) +
                       "), expected 8 or 16 bit");
  }
  cv::Mat grey;
  switch (src.channels()) {
    case 1:
      grey = src;
      break;
    case 3:
      cv::cvtColor(src, grey, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(src, grey, cv::COLOR_BGRA2GRAY);
      break;
    default:
      FailFile(file, "unsupported number of channels: " + std::to_string(src.channels()));
  }
  return grey;
}

void CheckSize(const cv::Mat& image, const PinholeCamera& camera, const std::string& file,
               const char* what) {
  if (image.cols != camera.width || image.rows != camera.height) {
    FailFile(file, std::string(what) + " is " + std::to_string(image.cols) + "x" +
                       std::to_string(image.rows) + " but camera.txt says " +
                       std::to_string(camera.width) + "x" + std::to_string(camera.height));
  }
}

}  // namespace

std::string FormatTimestamp(double t) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6f", t);
  return buf;
}

std::string FormatExact(double v) {
  char buf[64];
  auto [ptr, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  if (ec != std::errc()) return std::to_string(v);
  return std::string(buf, ptr);
}

// ---- camera.txt ----

PinholeCamera ReadCameraFile(const std::string& file) {
  const std::vector<DataLine> lines = ReadDataLines(file);
  if (lines.empty()) FailFile(file, "empty camera file, expected 'fx fy cx cy width height'");
  PinholeCamera c;
  const DataLine& l0 = lines[0];
  ExpectTokens(file, l0, 6, "fx fy cx cy width height");
  c.fx = ParseFinite(file, l0.number, l0.tokens[0], "fx");
  c.fy = ParseFinite(file, l0.number, l0.tokens[1], "fy");
  c.cx = ParseFinite(file, l0.number, l0.tokens[2], "cx");
  c.cy = ParseFinite(file, l0.number, l0.tokens[3], "cy");
  c.width = ParseInt(file, l0.number, l0.tokens[4], "width");
  c.height = ParseInt(file, l0.number, l0.tokens[5], "height");
  if (lines.size() >= 2) {
    const DataLine& l1 = lines[1];
    if (l1.tokens.size() != 4 && l1.tokens.size() != 5) {
      Fail(file, l1.number,
           "expected 4 or 5 distortion coefficients (k1 k2 p1 p2 [k3]), found " +
               std::to_string(l1.tokens.size()));
    }
    c.distortion.k1 = ParseFinite(file, l1.number, l1.tokens[0], "k1");
    c.distortion.k2 = ParseFinite(file, l1.number, l1.tokens[1], "k2");
    c.distortion.p1 = ParseFinite(file, l1.number, l1.tokens[2], "p1");
    c.distortion.p2 = ParseFinite(file, l1.number, l1.tokens[3], "p2");
    if (l1.tokens.size() == 5) c.distortion.k3 = ParseFinite(file, l1.number, l1.tokens[4], "k3");
  }
  if (lines.size() > 2) Fail(file, lines[2].number, "unexpected third data line");
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    Fail(file, l0.number, e.what());  // coefficients were checked above
  }
  return c;
}

void WriteCameraFile(const std::string& file, const PinholeCamera& camera) {
  try {
    camera.Validate();
  } catch (const std::invalid_argument& e) {
    FailFile(file, e.what());
  }
  std::ostringstream out;
  out << FormatExact(camera.fx) << " " << FormatExact(camera.fy) << " " << FormatExact(camera.cx)
      << " " << FormatExact(camera.cy) << " " << camera.width << " " << camera.height << "\n";
  const Distortion& d = camera.distortion;
  out << FormatExact(d.k1) << " " << FormatExact(d.k2) << " " << FormatExact(d.p1) << " "
      << FormatExact(d.p2) << " " << FormatExact(d.k3) << "\n";
  CommitOrFail(out, file);
}

// ---- rgb.txt / depth.txt ----

std::vector<TimedPath> ReadTimedPathList(const std::string& file) {
  std::vector<TimedPath> list;
  for (NumberedPath& p : ReadNumberedPathList(file)) list.push_back(std::move(p.entry));
  return list;
}

void WriteTimedPathList(const std::string& file, const std::vector<TimedPath>& list,
                        const std::string& header_comment) {
  std::ostringstream out;
  WriteHeader(out, header_comment);
  out << "# timestamp filename\n";
  for (const TimedPath& p : list) {
    if (p.path.empty() || p.path.find_first_of(" \t\n") != std::string::npos) {
      FailFile(file, "path must be non-empty and contain no white space: " + Quote(p.path));
    }
    out << FormatTimestamp(p.timestamp) << " " << p.path << "\n";
  }
  CommitOrFail(out, file);
}

// ---- groundtruth.txt ----

std::vector<TimedPose> ReadTrajectory(const std::string& file) {
  std::vector<TimedPose> poses;
  for (const DataLine& line : ReadDataLines(file)) {
    ExpectTokens(file, line, 8, "timestamp tx ty tz qx qy qz qw");
    static const char* kNames[8] = {"timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"};
    double v[8];
    for (int i = 0; i < 8; ++i) v[i] = ParseFinite(file, line.number, line.tokens[i], kNames[i]);
    TimedPose p;
    p.timestamp = v[0];
    try {
      p.camera_to_world = PoseFromTranslationQuaternion(v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
    } catch (const std::invalid_argument& e) {
      Fail(file, line.number, e.what());
    }
    CheckIncreasing(file, line.number, poses.empty() ? 0.0 : poses.back().timestamp, v[0],
                    poses.empty());
    poses.push_back(p);
  }
  return poses;
}

void WriteTrajectory(const std::string& file, const std::vector<TimedPose>& poses,
                     const std::string& header_comment) {
  std::ostringstream out;
  WriteHeader(out, header_comment);
  out << "# timestamp tx ty tz qx qy qz qw\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const TimedPose& p = poses[i];
    std::string why;
    if (!IsValidPose(p.camera_to_world, &why)) {
      FailFile(file,
               "pose " + std::to_string(i) + " at " + FormatTimestamp(p.timestamp) + ": " + why);
    }
    Eigen::Quaterniond q(p.camera_to_world.linear());
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    const Eigen::Vector3d t = p.camera_to_world.translation();
    out << FormatTimestamp(p.timestamp) << " " << FormatExact(t.x()) << " " << FormatExact(t.y())
        << " " << FormatExact(t.z()) << " " << FormatExact(q.x()) << " " << FormatExact(q.y())
        << " " << FormatExact(q.z()) << " " << FormatExact(q.w()) << "\n";
  }
  CommitOrFail(out, file);
}

// ---- depth PNG ----

cv::Mat ReadDepthPng(const std::string& file) {
  const cv::Mat raw = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) FailFile(file, "cannot read depth image");
  if (raw.type() != CV_16UC1) {
    FailFile(file, "depth image must be 16-bit single channel, got OpenCV type " +
                       std::to_string(raw.type()) + " with " + std::to_string(raw.channels()) +
                       " channel(s)");
  }
  cv::Mat depth(raw.size(), CV_32FC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < raw.rows; ++y) {
    const uint16_t* in = raw.ptr<uint16_t>(y);
    float* out = depth.ptr<float>(y);
    for (int x = 0; x < raw.cols; ++x) {
      out[x] = in[x] == 0 ? nan : static_cast<float>(in[x] / kTumDepthScale);
    }
  }
  return depth;
}

void WriteDepthPng(const std::string& file, const cv::Mat& depth_m) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) {
    FailFile(file, "depth to write must be a non-empty CV_32FC1 image (metres), got type " +
                       std::to_string(depth_m.type()));
  }
  cv::Mat raw(depth_m.size(), CV_16UC1);
  size_t too_far = 0, negative = 0;
  double worst_far = 0, worst_negative = 0;
  for (int y = 0; y < depth_m.rows; ++y) {
    const float* in = depth_m.ptr<float>(y);
    uint16_t* out = raw.ptr<uint16_t>(y);
    for (int x = 0; x < depth_m.cols; ++x) {
      const double d = in[x];
      if (std::isnan(d) || d == 0 || d == std::numeric_limits<double>::infinity()) {
        out[x] = 0;
      } else if (d < 0) {
        ++negative;
        worst_negative = std::min(worst_negative, d);
        out[x] = 0;
      } else {
        const double units = std::round(d * kTumDepthScale);
        if (units > 65535.0) {
          ++too_far;
          worst_far = std::max(worst_far, d);
          out[x] = 0;
        } else {
          out[x] = static_cast<uint16_t>(std::max(1.0, units));
        }
      }
    }
  }
  if (negative > 0) {
    FailFile(file, std::to_string(negative) + " negative depth value(s), e.g. " +
                       FormatExact(worst_negative) + " m");
  }
  if (too_far > 0) {
    FailFile(file, std::to_string(too_far) + " depth value(s) beyond the 16-bit range of " +
                       FormatExact(kTumMaxDepth) + " m (largest " + FormatExact(worst_far) +
                       " m); set them to NaN to store them as unknown");
  }
  std::vector<int> params = {cv::IMWRITE_PNG_COMPRESSION, 3};
  WriteImageOrFail(file, raw, params, "depth image");
}

// ---- TumDataset ----

TumDataset::TumDataset(const std::string& folder, const DatasetOptions& options)
    : folder_(folder), options_(options) {
  if (!(options_.association_tolerance >= 0)) {
    FailFile(folder, "association tolerance must be >= 0, got " +
                         FormatExact(options_.association_tolerance));
  }
  if (!fs::is_directory(folder)) FailFile(folder, "dataset folder does not exist");
  const std::string camera_file = JoinPath(folder, "camera.txt");
  const std::string rgb_file = JoinPath(folder, "rgb.txt");
  const std::string gt_file = JoinPath(folder, "groundtruth.txt");
  const std::string depth_file = JoinPath(folder, "depth.txt");

  input_camera_ = ReadCameraFile(camera_file);
  camera_ = input_camera_;
  if (options_.undistort && input_camera_.HasDistortion()) {
    camera_ = input_camera_.Undistorted();
    const cv::Matx33d k(input_camera_.fx, 0, input_camera_.cx, 0, input_camera_.fy,
                        input_camera_.cy, 0, 0, 1);
    const auto d = input_camera_.distortion.AsArray();
    const cv::Mat dist = (cv::Mat_<double>(1, 5) << d[0], d[1], d[2], d[3], d[4]);
    cv::initUndistortRectifyMap(k, dist, cv::Mat(), k,
                                cv::Size(input_camera_.width, input_camera_.height), CV_16SC2,
                                map1_, map2_);
  }

  const std::vector<NumberedPath> images = ReadNumberedPathList(rgb_file);
  if (images.empty()) FailFile(rgb_file, "no images listed");
  has_poses_ = options_.require_poses || fs::exists(gt_file);
  std::vector<TimedPose> poses;
  if (has_poses_) {
    poses = ReadTrajectory(gt_file);
    if (poses.empty()) FailFile(gt_file, "no poses listed");
  }
  std::vector<NumberedPath> depths;
  if (fs::exists(depth_file)) depths = ReadNumberedPathList(depth_file);

  for (const NumberedPath& d : depths) {
    if (!fs::is_regular_file(JoinPath(folder, d.entry.path))) {
      Fail(depth_file, d.line, "depth image does not exist: " + Quote(d.entry.path));
    }
  }
  const double tol = options_.association_tolerance;
  for (const NumberedPath& im : images) {
    const std::string path = JoinPath(folder, im.entry.path);
    if (!fs::is_regular_file(path)) {
      Fail(rgb_file, im.line, "image does not exist: " + Quote(im.entry.path));
    }
    const double t = im.entry.timestamp;
    DatasetFrame f;
    f.timestamp = t;
    f.image_path = path;
    if (has_poses_) {
      const size_t pi = Nearest(poses, t, [](const TimedPose& p) { return p.timestamp; });
      const double dt = std::abs(poses[pi].timestamp - t);
      if (dt > tol) {
        ++frames_without_pose_;
        continue;
      }
      f.camera_to_world = poses[pi].camera_to_world;
      f.pose_time_offset = dt;
    }
    if (!depths.empty()) {
      const size_t di = Nearest(depths, t, [](const NumberedPath& p) { return p.entry.timestamp; });
      if (std::abs(depths[di].entry.timestamp - t) <= tol) {
        f.depth_path = JoinPath(folder, depths[di].entry.path);
        has_depth_ = true;
      }
    }
    frames_.push_back(std::move(f));
  }
  if (frames_.empty()) {
    FailFile(rgb_file, "none of its " + std::to_string(images.size()) +
                           " images has a pose in groundtruth.txt within " + FormatExact(tol) +
                           " s (images " + FormatTimestamp(images.front().entry.timestamp) + ".." +
                           FormatTimestamp(images.back().entry.timestamp) + ", poses " +
                           FormatTimestamp(poses.front().timestamp) + ".." +
                           FormatTimestamp(poses.back().timestamp) + ")");
  }
}

cv::Mat TumDataset::LoadImage(size_t i) const {
  if (i >= frames_.size()) {
    FailFile(folder_, "frame index " + std::to_string(i) + " out of range (size " +
                          std::to_string(frames_.size()) + ")");
  }
  const std::string& file = frames_[i].image_path;
  const cv::Mat raw = cv::imread(file, cv::IMREAD_UNCHANGED);
  if (raw.empty()) FailFile(file, "cannot read image");
  cv::Mat grey = ToGrey8(raw, file);
  CheckSize(grey, input_camera_, file, "image");
  if (map1_.empty()) return grey.clone();
  cv::Mat out;
  cv::remap(grey, out, map1_, map2_, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(0));
  return out;
}

cv::Mat TumDataset::LoadDepth(size_t i) const {
  if (i >= frames_.size()) {
    FailFile(folder_, "frame index " + std::to_string(i) + " out of range (size " +
                          std::to_string(frames_.size()) + ")");
  }
  const std::string& file = frames_[i].depth_path;
  if (file.empty()) return cv::Mat();
  cv::Mat depth = ReadDepthPng(file);
  CheckSize(depth, input_camera_, file, "depth image");
  if (map1_.empty()) return depth;
  cv::Mat out;
  cv::remap(depth, out, map1_, map2_, cv::INTER_NEAREST, cv::BORDER_CONSTANT,
            cv::Scalar(std::numeric_limits<double>::quiet_NaN()));
  return out;
}

// ---- TumWriter ----

TumWriter::TumWriter(const std::string& folder, const PinholeCamera& camera,
                     const std::string& description)
    : folder_(folder), description_(description), camera_(camera) {
  try {
    camera_.Validate();
  } catch (const std::invalid_argument& e) {
    FailFile(folder, e.what());
  }
  MakeDirectories(JoinPath(folder_, "rgb"));
  MakeDirectories(JoinPath(folder_, "depth"));
}

void TumWriter::AddFrame(double timestamp, const cv::Mat& image, const Pose& camera_to_world,
                         const cv::Mat& depth_m) {
  if (closed_) FailFile(folder_, "AddFrame after Close");
  const std::string ts = FormatTimestamp(timestamp);
  if (!std::isfinite(timestamp) || timestamp < 0) {
    FailFile(folder_, "timestamp must be finite and >= 0, got " + FormatExact(timestamp));
  }
  // Distinct file names need distinct "%.6f" stamps (rounding is monotonic).
  if (!rgb_.empty() &&
      !(timestamp > rgb_.back().timestamp && ts != FormatTimestamp(rgb_.back().timestamp))) {
    FailFile(folder_, "timestamps must increase by at least 1 us: " + ts + " after " +
                          FormatTimestamp(rgb_.back().timestamp));
  }
  std::string why;
  if (!IsValidPose(camera_to_world, &why)) FailFile(folder_, "frame " + ts + ": " + why);
  const std::string rgb_rel = "rgb/" + ts + ".png";
  const std::string rgb_abs = JoinPath(folder_, rgb_rel);
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
    FailFile(rgb_abs,
             "image must be 8-bit grey or BGR, got OpenCV type " + std::to_string(image.type()));
  }
  CheckSize(image, camera_, rgb_abs, "image");
  if (!depth_m.empty())
    CheckSize(depth_m, camera_, JoinPath(folder_, "depth/" + ts + ".png"), "depth image");
  WriteImageOrFail(rgb_abs, image, {cv::IMWRITE_PNG_COMPRESSION, 3}, "image");
  if (!depth_m.empty()) {
    const std::string depth_rel = "depth/" + ts + ".png";
    WriteDepthPng(JoinPath(folder_, depth_rel), depth_m);
    depth_.push_back({timestamp, depth_rel});
  }
  rgb_.push_back({timestamp, rgb_rel});
  TimedPose p;
  p.timestamp = timestamp;
  p.camera_to_world = camera_to_world;
  poses_.push_back(p);
}

void TumWriter::Close() {
  if (closed_) return;
  closed_ = true;
  WriteTimedPathList(JoinPath(folder_, "rgb.txt"), rgb_, description_ + "\nimages");
  WriteTrajectory(JoinPath(folder_, "groundtruth.txt"), poses_,
                  description_ + "\ncamera-to-world of the optical frame");
  if (!depth_.empty()) {
    WriteTimedPathList(JoinPath(folder_, "depth.txt"), depth_,
                       description_ + "\ndepth, 16-bit PNG, " + FormatExact(kTumDepthScale) +
                           " per metre, 0 = unknown");
  }
  WriteCameraFile(JoinPath(folder_, "camera.txt"), camera_);
}

TumWriter::~TumWriter() {
  try {
    Close();
  } catch (const std::exception& e) {
    // A destructor must not throw; the error still must not pass silently.
    std::cerr << "TumWriter: closing " << folder_ << " failed: " << e.what() << std::endl;
  }
}

}  // namespace fdm
