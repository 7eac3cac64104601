// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Helpers of the driver tests: random but plausible update inputs, a temp
// directory for fake sysfs trees.
#ifndef FPGA_DEPTH_MAPPER_TEST_DRIVER_DRIVER_TEST_UTIL_H_
#define FPGA_DEPTH_MAPPER_TEST_DRIVER_DRIVER_TEST_UTIL_H_

#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "fpga_depth_mapper/map_update_backend.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"

namespace fdm {
namespace testing_util {

/// Inputs of one update that own their memory.
struct UpdateInputs {
  ParamBlock params;
  std::vector<MapPoint> map;
  std::vector<uint8_t> keyframe;
  std::vector<uint8_t> frame;

  MapUpdateRequest Request() const {
    MapUpdateRequest r;
    r.params = &params;
    r.map_in = map.data();
    r.keyframe_image = keyframe.data();
    r.frame_image = frame.data();
    return r;
  }
  size_t pixels() const { return map.size(); }
};

/// Smoothed random texture (fine texture and edges), deterministic for a seed.
inline std::vector<uint8_t> TextureImage(int w, int h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f);
  std::vector<float> raw(size_t(w) * h);
  for (float& v : raw) v = u(rng);
  std::vector<uint8_t> img(raw.size());
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float s = 0;
      int n = 0;
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int xx = x + dx, yy = y + dy;
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          s += raw[size_t(yy) * w + xx];
          ++n;
        }
      }
      const float edge = ((x / 7 + y / 5) % 2) ? 60.0f : 0.0f;
      const float v = s / n * 0.7f + edge;
      img[size_t(y) * w + x] = static_cast<uint8_t>(v > 255.0f ? 255.0f : v);
    }
  }
  return img;
}

/// Random update: textured keyframe, the frame shifted by ~1-2 px, a small
/// sideways translation, and a map with a mix of empty points and hypotheses.
inline UpdateInputs RandomInputs(int w, int h, uint32_t seed) {
  UpdateInputs in;
  std::mt19937 rng(seed);
  in.params = DefaultParamBlock();
  in.params.width = static_cast<uint32_t>(w);
  in.params.height = static_cast<uint32_t>(h);
  in.params.fx = in.params.fy = 0.9f * w;
  in.params.cx = 0.5f * w - 0.5f;
  in.params.cy = 0.5f * h - 0.5f;
  std::uniform_real_distribution<float> t(-0.03f, 0.03f);
  in.params.t[0] = 0.05f + t(rng);
  in.params.t[1] = t(rng);
  in.params.t[2] = t(rng);
  in.params.num_frames_tracked_on_keyframe = float(seed % 5);
  in.keyframe = TextureImage(w, h, seed * 3u + 1u);
  in.frame.resize(in.keyframe.size());
  const int shift = 1 + int(seed % 2);
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      const int sx = x + shift < w ? x + shift : w - 1;
      in.frame[size_t(y) * w + x] = in.keyframe[size_t(y) * w + sx];
    }
  }
  in.map.resize(size_t(w) * h);
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (MapPoint& p : in.map) {
    if (u01(rng) < 0.5f) {
      p = MakeHypothesis(0.3f + 1.5f * u01(rng), 0.005f + 0.05f * u01(rng),
                         5.0f + 20.0f * u01(rng));
    } else {
      p = EmptyMapPoint();
    }
  }
  return in;
}

inline bool SameBytes(const std::vector<MapPoint>& a, const std::vector<MapPoint>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(MapPoint)) == 0;
}

/// A temp directory removed (recursively) at destruction.
class TempDir {
 public:
  TempDir() {
    char tmpl[] = "/tmp/fdm_driver_test_XXXXXX";
    const char* d = ::mkdtemp(tmpl);
    path_ = d ? d : "";
  }
  ~TempDir() {
    if (!path_.empty()) {
      const std::string cmd = "rm -rf '" + path_ + "'";
      if (std::system(cmd.c_str()) != 0) {
      }
    }
  }
  const std::string& path() const { return path_; }
  std::string Mkdir(const std::string& rel) const {
    std::string at = path_;
    size_t start = 0;
    while (start <= rel.size()) {
      const size_t slash = rel.find('/', start);
      const std::string part =
          rel.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
      if (!part.empty()) {
        at += "/" + part;
        ::mkdir(at.c_str(), 0755);
      }
      if (slash == std::string::npos) break;
      start = slash + 1;
    }
    return at;
  }
  std::string Write(const std::string& rel, const std::string& content) const {
    const size_t slash = rel.rfind('/');
    if (slash != std::string::npos) Mkdir(rel.substr(0, slash));
    const std::string p = path_ + "/" + rel;
    std::ofstream f(p, std::ios::binary | std::ios::trunc);
    f << content;
    return p;
  }
  /// A regular file of `bytes` zero bytes (stands in for a /dev node to mmap).
  std::string Sized(const std::string& rel, size_t bytes) const {
    const std::string p = Write(rel, "");
    if (::truncate(p.c_str(), static_cast<off_t>(bytes)) != 0) return "";
    return p;
  }
  std::string Read(const std::string& rel) const {
    std::ifstream f(path_ + "/" + rel, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  }

 private:
  std::string path_;
};

}  // namespace testing_util
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_DRIVER_DRIVER_TEST_UTIL_H_
