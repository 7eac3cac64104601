// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "camera_info_file.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <camera_calibration_parsers/parse.h>
#include <ros/package.h>
#include <yaml-cpp/yaml.h>

namespace fdm {
namespace {

std::runtime_error Bad(const std::string& file, const std::string& what) {
  return std::runtime_error("calibration file " + file + ": " + what);
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::vector<double> Numbers(const std::string& file, const YAML::Node& node, const char* key,
                            size_t min_count, size_t max_count) {
  const YAML::Node value = node[key];
  if (!value || !value.IsSequence() || value.size() < min_count || value.size() > max_count) {
    std::ostringstream s;
    s << "\"" << key << "\" must be a list of " << min_count;
    if (max_count != min_count) s << " to " << max_count;
    s << " numbers";
    throw Bad(file, s.str());
  }
  std::vector<double> out;
  for (const YAML::Node& v : value) {
    double d = 0;
    try {
      d = v.as<double>();
    } catch (const YAML::Exception&) {
      throw Bad(file, std::string("\"") + key + "\" holds a value that is not a number");
    }
    if (!std::isfinite(d)) throw Bad(file, std::string("\"") + key + "\" holds a non-finite value");
    out.push_back(d);
  }
  return out;
}

// A EuRoC cam0/sensor.yaml (as in the MAV datasets' mav0 folders).
sensor_msgs::CameraInfo FromEurocSensor(const std::string& file, const YAML::Node& root) {
  if (root["camera_model"] && root["camera_model"].as<std::string>() != "pinhole") {
    throw Bad(file, "camera_model \"" + root["camera_model"].as<std::string>() +
                        "\": only pinhole is supported");
  }
  if (root["distortion_model"] &&
      root["distortion_model"].as<std::string>() != "radial-tangential") {
    throw Bad(file, "distortion_model \"" + root["distortion_model"].as<std::string>() +
                        "\": only radial-tangential (plumb_bob) is supported");
  }
  const std::vector<double> k = Numbers(file, root, "intrinsics", 4, 4);
  const std::vector<double> size = Numbers(file, root, "resolution", 2, 2);
  std::vector<double> d(5, 0.0);
  if (root["distortion_coefficients"]) {
    const std::vector<double> given = Numbers(file, root, "distortion_coefficients", 4, 5);
    for (size_t i = 0; i < given.size(); ++i) d[i] = given[i];
  }
  sensor_msgs::CameraInfo info;
  if (size[0] < 1 || size[1] < 1 || size[0] > 65535 || size[1] > 65535 ||
      size[0] != std::floor(size[0]) || size[1] != std::floor(size[1])) {
    throw Bad(file, "\"resolution\" must be two positive integers (width, height)");
  }
  info.width = static_cast<uint32_t>(size[0]);
  info.height = static_cast<uint32_t>(size[1]);
  info.distortion_model = "plumb_bob";
  info.D = d;
  info.K = {k[0], 0, k[2], 0, k[1], k[3], 0, 0, 1};
  return info;
}

}  // namespace

std::string StripLeadingSlash(const std::string& frame_id, bool* stripped) {
  const bool slash = !frame_id.empty() && frame_id[0] == '/';
  if (stripped) *stripped = slash;
  return slash ? frame_id.substr(1) : frame_id;
}

std::string TfFailureCause(const std::string& error) {
  const auto has = [&error](const char* text) { return error.find(text) != std::string::npos; };
  if (has("cannot start with a '/'")) {
    return "a frame id with a leading slash (tf2 refuses it in a lookup)";
  }
  if (has("xtrapolation into the future")) {
    return "extrapolation into the future: no transform stamped at or after the image yet "
           "(the pose source lags, or the image stamp is ahead of it)";
  }
  if (has("xtrapolation into the past")) {
    return "extrapolation into the past: the image is older than the buffered transforms";
  }
  if (has("xtrapolation")) return "extrapolation: no transforms around the image stamp";
  if (has("not part of the same tree") || has("Could not find a connection")) {
    return "the frames are not connected in the tf tree";
  }
  if (has("does not exist")) {
    return "frame unknown: no transform names it (check ~world_frame and the image's frame_id)";
  }
  if (error.empty()) return "no transform arrived in time";
  return "unavailable";
}

std::string ResolveCameraInfoUrl(const std::string& url) {
  if (url.empty()) throw std::invalid_argument("camera_info_url: empty");
  const std::string file_scheme = "file://", package_scheme = "package://";
  if (url.rfind(file_scheme, 0) == 0) {
    const std::string path = url.substr(file_scheme.size());
    if (path.empty()) throw std::invalid_argument("camera_info_url \"" + url + "\": no path");
    return path;
  }
  if (url.rfind(package_scheme, 0) == 0) {
    const std::string rest = url.substr(package_scheme.size());
    const size_t slash = rest.find('/');
    if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
      throw std::invalid_argument("camera_info_url \"" + url +
                                  "\": expected package://PACKAGE/PATH");
    }
    const std::string package = rest.substr(0, slash);
    const std::string root = ros::package::getPath(package);
    if (root.empty()) {
      throw std::invalid_argument("camera_info_url \"" + url + "\": package \"" + package +
                                  "\" not found (ROS_PACKAGE_PATH)");
    }
    return root + rest.substr(slash);
  }
  if (url.find("://") != std::string::npos) {
    throw std::invalid_argument("camera_info_url \"" + url +
                                "\": expected file:///PATH, package://PACKAGE/PATH or a path");
  }
  return url;
}

sensor_msgs::CameraInfo ReadCameraInfoFile(const std::string& url) {
  const std::string file = ResolveCameraInfoUrl(url);
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Bad(file, "cannot be opened");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  if (in.bad()) throw Bad(file, "cannot be read");

  sensor_msgs::CameraInfo info;
  bool parsed = false;
  if (!EndsWith(file, ".ini")) {
    // OpenCV's first line "%YAML:1.0" is no YAML directive yaml-cpp takes.
    if (text.rfind("%YAML:", 0) == 0) text.replace(0, text.find('\n'), "#");
    YAML::Node root;
    try {
      root = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw Bad(file, "not valid YAML (line " + std::to_string(e.mark.line + 1) + "): " + e.msg);
    }
    if (root.IsMap() && root["intrinsics"] && root["resolution"]) {
      try {
        info = FromEurocSensor(file, root);
      } catch (const YAML::Exception& e) {
        throw Bad(file, e.what());
      }
      parsed = true;
    } else if (!root.IsMap() || !root["camera_matrix"]) {
      throw Bad(file,
                "neither a camera_calibration_parsers YAML (camera_matrix, image_width, ...) nor "
                "a EuRoC sensor.yaml (intrinsics, resolution, distortion_coefficients)");
    }
  }
  if (!parsed) {
    std::string camera_name;
    // camera_calibration_parsers tells YAML from INI by the extension.
    if (!camera_calibration_parsers::readCalibration(file, camera_name, info)) {
      throw Bad(file, "camera_calibration_parsers could not read it (see its error above)");
    }
  }
  if (info.width == 0 || info.height == 0) throw Bad(file, "image size 0");
  for (double v : info.K) {
    if (!std::isfinite(v)) throw Bad(file, "non-finite camera matrix");
  }
  for (double v : info.D) {
    if (!std::isfinite(v)) throw Bad(file, "non-finite distortion");
  }
  if (!(info.K[0] > 0) || !(info.K[4] > 0) || info.K[8] != 1) {
    throw Bad(file, "camera matrix must have fx > 0, fy > 0 and K[8] = 1");
  }
  if (info.distortion_model.empty()) info.distortion_model = "plumb_bob";
  // R = I; P from K (the rectified camera keeps the intrinsics).
  bool r_zero = true;
  for (double v : info.R) r_zero = r_zero && v == 0;
  if (r_zero) info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  bool p_zero = true;
  for (double v : info.P) p_zero = p_zero && v == 0;
  if (p_zero) {
    info.P = {info.K[0], 0, info.K[2], 0, 0, info.K[4], info.K[5], 0, 0, 0, 1, 0};
  }
  return info;
}

}  // namespace fdm
