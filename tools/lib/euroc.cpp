// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/euroc.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>

namespace fdm {
namespace euroc {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& file, int line, const std::string& what) {
  throw DatasetError(file + ":" + std::to_string(line) + ": " + what);
}

[[noreturn]] void FailFile(const std::string& file, const std::string& what) {
  throw DatasetError(file + ": " + what);
}

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

double ParseDouble(const std::string& file, int line, const std::string& text,
                   const std::string& what) {
  const std::string t = Trim(text);
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || *end != '\0') Fail(file, line, what + " is not a number: '" + t + "'");
  if (!std::isfinite(v)) Fail(file, line, what + " is not finite: '" + t + "'");
  return v;
}

int64_t ParseInt64(const std::string& file, int line, const std::string& text,
                   const std::string& what) {
  const std::string t = Trim(text);
  int64_t v = 0;
  auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || ec != std::errc() || ptr != t.data() + t.size()) {
    Fail(file, line, what + " is not an integer: '" + t + "'");
  }
  return v;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  std::istringstream s(line);
  while (std::getline(s, field, ',')) fields.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') fields.push_back("");
  return fields;
}

/// Calls `row(line_number, fields)` for every non-blank, non-'#' line.
template <typename Row>
void ForEachCsvRow(const std::string& file, Row row) {
  std::ifstream in(file);
  if (!in) FailFile(file, "cannot open file");
  std::string text;
  int number = 0;
  while (std::getline(in, text)) {
    ++number;
    const std::string t = Trim(text);
    if (t.empty() || t[0] == '#') continue;
    row(number, SplitCsv(t));
  }
  if (in.bad()) FailFile(file, "read error");
}

/// A value of sensor.yaml and the line (1-based) it starts on.
struct YamlValue {
  YAML::Node node;
  int line = 0;
};

int LineOf(const YAML::Node& node) { return node.Mark().line + 1; }

/// Flattens the mappings of `node` into `values` with dotted keys
/// ("T_BS.data"); sequences and scalars are leaves.
void Flatten(const std::string& file, const YAML::Node& node, const std::string& prefix, int depth,
             std::map<std::string, YamlValue>* values) {
  constexpr int kMaxDepth = 4;
  for (const auto& entry : node) {
    const YAML::Node& key = entry.first;
    const YAML::Node& value = entry.second;
    if (!key.IsScalar() || key.Scalar().empty()) {
      Fail(file, LineOf(key), "expected 'key: value' with a plain key");
    }
    const std::string full = prefix.empty() ? key.Scalar() : prefix + "." + key.Scalar();
    if (values->count(full) != 0) Fail(file, LineOf(key), "duplicate key '" + full + "'");
    if (value.IsNull()) {
      Fail(file, LineOf(key), "'" + full + "' has no value (expected 'key: value')");
    }
    (*values)[full] = {value, LineOf(key)};
    if (value.IsMap()) {
      if (depth + 1 >= kMaxDepth) Fail(file, LineOf(key), "'" + full + "' is nested too deeply");
      Flatten(file, value, full, depth + 1, values);
    }
  }
}

/// sensor.yaml parsed with yaml-cpp: a mapping, keys flattened. EuRoC's
/// files may start with OpenCV's "%YAML:1.0", which is not a YAML
/// directive; it is dropped (its line kept, so that line numbers hold).
std::map<std::string, YamlValue> ParseYamlFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) FailFile(file, "cannot open file");
  std::stringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) FailFile(file, "read error");
  std::string text = buffer.str();
  constexpr size_t kMaxBytes = 1 << 20;
  if (text.size() > kMaxBytes) FailFile(file, "larger than 1 MiB: not a sensor.yaml");
  if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), "#");
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Fail(file, e.mark.line + 1, "not valid YAML: " + e.msg);
  }
  std::map<std::string, YamlValue> values;
  if (root.IsNull()) return values;  // empty: every key is missing
  if (!root.IsMap()) Fail(file, LineOf(root), "expected a mapping of 'key: value' lines");
  Flatten(file, root, "", 0, &values);
  return values;
}

/// A scalar's text, a sequence as "[a, b, c]", a mapping as "{...}".
std::string Text(const YAML::Node& node) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) {
    std::string out = "[";
    for (size_t i = 0; i < node.size(); ++i) out += (i ? ", " : "") + Text(node[i]);
    return out + "]";
  }
  return "{...}";
}

/// A flow or block sequence of numbers; `line` is the line of the key.
std::vector<double> ParseSequence(const std::string& file, int line, const std::string& key,
                                  const YAML::Node& value) {
  if (!value.IsSequence()) {
    Fail(file, line, key + " must be a [ ... ] sequence, got '" + Text(value) + "'");
  }
  std::vector<double> out;
  for (const YAML::Node& element : value) {
    if (!element.IsScalar()) {
      Fail(file, LineOf(element),
           key + " must be a sequence of numbers, got '" + Text(element) + "'");
    }
    out.push_back(ParseDouble(file, LineOf(element), element.Scalar(), key));
  }
  return out;
}

}  // namespace

std::map<std::string, std::string> ReadSimpleYaml(const std::string& file) {
  std::map<std::string, std::string> out;
  for (const auto& [key, value] : ParseYamlFile(file)) out[key] = Text(value.node);
  return out;
}

CameraSensor ReadCameraSensor(const std::string& file) {
  const auto values = ParseYamlFile(file);
  auto line_of = [&](const std::string& key) {
    auto it = values.find(key);
    return it == values.end() ? 0 : it->second.line;
  };
  auto get = [&](const std::string& key) {
    auto it = values.find(key);
    if (it == values.end()) FailFile(file, "missing key '" + key + "'");
    return it->second.node;
  };
  auto text = [&](const std::string& key) { return Text(get(key)); };
  auto seq = [&](const std::string& key, size_t n_min, size_t n_max) {
    const int line = line_of(key);
    std::vector<double> v = ParseSequence(file, line, key, get(key));
    if (v.size() < n_min || v.size() > n_max) {
      Fail(file, line,
           key + " has " + std::to_string(v.size()) + " values, expected " +
               (n_min == n_max ? std::to_string(n_min)
                               : std::to_string(n_min) + " to " + std::to_string(n_max)));
    }
    return v;
  };

  CameraSensor s;
  const std::vector<double> t = seq("T_BS.data", 16, 16);
  if (values.count("T_BS.rows") && text("T_BS.rows") != "4") {
    Fail(file, line_of("T_BS.rows"), "T_BS.rows must be 4");
  }
  if (values.count("T_BS.cols") && text("T_BS.cols") != "4") {
    Fail(file, line_of("T_BS.cols"), "T_BS.cols must be 4");
  }
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) m(r, c) = t[4 * r + c];
  }
  const int t_line = line_of("T_BS.data");
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    Fail(file, t_line, "T_BS last row must be 0 0 0 1");
  }
  Pose p = Pose::Identity();
  p.matrix() = m;
  std::string why;
  if (!IsValidPose(p, &why)) Fail(file, t_line, "T_BS: " + why);
  // Re-orthonormalise the rotation given to ~1e-10 in the file.
  p.linear() = Eigen::Quaterniond(p.linear()).normalized().toRotationMatrix();
  s.camera_to_body = p;

  const std::vector<double> k = seq("intrinsics", 4, 4);
  const std::vector<double> res = seq("resolution", 2, 2);
  s.camera.fx = k[0];
  s.camera.fy = k[1];
  s.camera.cx = k[2];
  s.camera.cy = k[3];
  if (res[0] != std::floor(res[0]) || res[1] != std::floor(res[1])) {
    Fail(file, line_of("resolution"), "resolution must be integers");
  }
  s.camera.width = static_cast<int>(res[0]);
  s.camera.height = static_cast<int>(res[1]);
  const std::string model =
      values.count("distortion_model") ? text("distortion_model") : "radial-tangential";
  if (model != "radial-tangential" && model != "radtan" && model != "plumb_bob") {
    Fail(file, line_of("distortion_model"),
         "unsupported distortion_model '" + model + "' (only radial-tangential)");
  }
  const std::vector<double> d = seq("distortion_coefficients", 4, 5);
  s.camera.distortion = Distortion{d[0], d[1], d[2], d[3], d.size() == 5 ? d[4] : 0.0};
  if (values.count("rate_hz")) {
    s.rate_hz = ParseDouble(file, line_of("rate_hz"), text("rate_hz"), "rate_hz");
  }
  try {
    s.camera.Validate();
  } catch (const std::invalid_argument& e) {
    Fail(file, line_of("intrinsics"), e.what());
  }
  return s;
}

std::vector<ImageEntry> ReadImageList(const std::string& file) {
  std::vector<ImageEntry> list;
  ForEachCsvRow(file, [&](int line, const std::vector<std::string>& f) {
    if (f.size() != 2) {
      Fail(file, line,
           "expected 2 fields (timestamp [ns],filename), found " + std::to_string(f.size()));
    }
    ImageEntry e;
    e.stamp_ns = ParseInt64(file, line, f[0], "timestamp");
    e.filename = f[1];
    e.line = line;
    if (e.filename.empty()) Fail(file, line, "empty filename");
    if (!list.empty() && e.stamp_ns <= list.back().stamp_ns) {
      Fail(file, line,
           "timestamps must be strictly increasing: " + std::to_string(e.stamp_ns) + " after " +
               std::to_string(list.back().stamp_ns));
    }
    list.push_back(e);
  });
  return list;
}

std::vector<BodyState> ReadGroundTruth(const std::string& file) {
  std::vector<BodyState> states;
  ForEachCsvRow(file, [&](int line, const std::vector<std::string>& f) {
    if (f.size() < 8) {
      Fail(file, line,
           "expected at least 8 fields (timestamp, p_RS_R x y z, q_RS w x y z), found " +
               std::to_string(f.size()));
    }
    BodyState s;
    s.stamp_ns = ParseInt64(file, line, f[0], "timestamp");
    static const char* kNames[8] = {"", "p_x", "p_y", "p_z", "q_w", "q_x", "q_y", "q_z"};
    double v[8];
    for (int i = 1; i < 8; ++i) v[i] = ParseDouble(file, line, f[i], kNames[i]);
    try {
      s.body_to_world = PoseFromTranslationQuaternion(v[1], v[2], v[3], v[5], v[6], v[7], v[4]);
    } catch (const std::invalid_argument& e) {
      Fail(file, line, e.what());
    }
    if (!states.empty() && s.stamp_ns <= states.back().stamp_ns) {
      Fail(file, line,
           "timestamps must be strictly increasing: " + std::to_string(s.stamp_ns) + " after " +
               std::to_string(states.back().stamp_ns));
    }
    states.push_back(s);
  });
  return states;
}

bool InterpolateBodyPose(const std::vector<BodyState>& states, int64_t stamp_ns, int64_t max_gap_ns,
                         Pose* body_to_world) {
  if (states.empty() || stamp_ns < states.front().stamp_ns || stamp_ns > states.back().stamp_ns) {
    return false;
  }
  auto it = std::lower_bound(states.begin(), states.end(), stamp_ns,
                             [](const BodyState& s, int64_t t) { return s.stamp_ns < t; });
  if (it->stamp_ns == stamp_ns) {
    *body_to_world = it->body_to_world;
    return true;
  }
  const BodyState& b = *it;
  const BodyState& a = *(it - 1);
  if (b.stamp_ns - a.stamp_ns > max_gap_ns) return false;
  const double alpha =
      static_cast<double>(stamp_ns - a.stamp_ns) / static_cast<double>(b.stamp_ns - a.stamp_ns);
  const Eigen::Quaterniond qa(a.body_to_world.linear()), qb(b.body_to_world.linear());
  Pose p = Pose::Identity();
  p.linear() = qa.slerp(alpha, qb).normalized().toRotationMatrix();
  p.translation() =
      (1 - alpha) * a.body_to_world.translation() + alpha * b.body_to_world.translation();
  *body_to_world = p;
  return true;
}

double NanosecondsToSeconds(int64_t stamp_ns) {
  const int64_t s = stamp_ns / 1'000'000'000;
  const int64_t ns = stamp_ns % 1'000'000'000;
  return static_cast<double>(s) + static_cast<double>(ns) * 1e-9;
}

std::string FindMav0(const std::string& dir) {
  if (fs::is_directory(fs::path(dir) / "cam0")) return dir;
  if (fs::is_directory(fs::path(dir) / "mav0" / "cam0")) return (fs::path(dir) / "mav0").string();
  FailFile(dir, "not a EuRoC folder: neither DIR/cam0 nor DIR/mav0/cam0 exists");
}

ConvertReport ConvertEurocToTum(const std::string& euroc_dir, const std::string& out_dir,
                                const ConvertOptions& options) {
  ConvertReport report;
  report.mav0 = FindMav0(euroc_dir);
  const fs::path mav0(report.mav0);
  const std::string images_csv = (mav0 / "cam0" / "data.csv").string();
  const std::string sensor_yaml = (mav0 / "cam0" / "sensor.yaml").string();
  const std::string gt_csv = (mav0 / "state_groundtruth_estimate0" / "data.csv").string();

  report.sensor = ReadCameraSensor(sensor_yaml);
  const std::vector<ImageEntry> images = ReadImageList(images_csv);
  const std::vector<BodyState> states = ReadGroundTruth(gt_csv);
  report.images_listed = images.size();
  if (states.empty()) FailFile(gt_csv, "no ground-truth rows");
  if (options.start >= images.size()) {
    FailFile(images_csv, "--start " + std::to_string(options.start) + " but only " +
                             std::to_string(images.size()) + " images are listed");
  }
  const size_t end = options.max_frames == 0
                         ? images.size()
                         : std::min(images.size(), options.start + options.max_frames);

  // Skip frames without ground truth first so that progress counts are exact.
  struct Job {
    const ImageEntry* entry;
    Pose camera_to_world;
  };
  std::vector<Job> jobs;
  for (size_t i = options.start; i < end; ++i) {
    Pose body_to_world;
    if (!InterpolateBodyPose(states, images[i].stamp_ns, options.max_gap_ns, &body_to_world)) {
      ++report.without_pose;
      continue;
    }
    jobs.push_back({&images[i], body_to_world * report.sensor.camera_to_body});
  }
  if (jobs.empty()) {
    FailFile(gt_csv, "no image of " + images_csv + " in the requested range has ground truth");
  }

  TumWriter writer(out_dir, report.sensor.camera,
                   "EuRoC MAV cam0 converted from " + report.mav0 +
                       "\ncamera-to-world of the cam0 optical frame = T_WB(t) * T_BS, T_WB "
                       "interpolated to the image stamp (linear position, slerp rotation)");
  const PinholeCamera& cam = report.sensor.camera;
  for (const Job& job : jobs) {
    const std::string file = (mav0 / "cam0" / "data" / job.entry->filename).string();
    if (!fs::is_regular_file(file)) {
      Fail(images_csv, job.entry->line, "image does not exist: " + file);
    }
    const cv::Mat image = cv::imread(file, cv::IMREAD_UNCHANGED);
    if (image.empty()) FailFile(file, "cannot read image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3)) {
      FailFile(file, "expected an 8-bit grey or colour image, got OpenCV type " +
                         std::to_string(image.type()));
    }
    if (image.cols != cam.width || image.rows != cam.height) {
      FailFile(file, "image is " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                         " but " + sensor_yaml + " says " + std::to_string(cam.width) + "x" +
                         std::to_string(cam.height));
    }
    writer.AddFrame(NanosecondsToSeconds(job.entry->stamp_ns), image, job.camera_to_world);
    ++report.written;
    if (options.progress) options.progress(report.written, jobs.size());
  }
  writer.Close();
  return report;
}

}  // namespace euroc
}  // namespace fdm
