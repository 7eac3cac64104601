// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A deterministic synthetic scene for the kernel's tests and golden vectors:
// a textured plane z = depth in keyframe coordinates, seen by the keyframe
// camera and by a second camera at the pose (R, t) (X_frame = R X_kf + t).
//
// The texture is two octaves of value noise on an integer hash lattice
// (periods 3 and 7 pixels), bilinearly interpolated, so it is defined at every
// real position, has gradient everywhere and no periodicity. The frame image
// is the texture at the keyframe position where the frame's pixel ray meets
// the plane. Only integer arithmetic and IEEE add/sub/mul/div are used (no
// libm), so the images are bit-identical on every platform; golden vectors
// additionally pin the SHA-256 of the generated inputs.
#ifndef FPGA_DEPTH_MAPPER_TEST_GOLDEN_PLANE_SCENE_H_
#define FPGA_DEPTH_MAPPER_TEST_GOLDEN_PLANE_SCENE_H_

#include <cstdint>
#include <vector>

#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"

namespace fdm {
namespace scene {

inline uint32_t Hash(int32_t x, int32_t y, uint32_t seed) {
  uint32_t h = static_cast<uint32_t>(x) * 0x8da6b343u ^ static_cast<uint32_t>(y) * 0xd8163841u ^
               seed * 0xcb1ab31fu;
  h ^= h >> 13;
  h *= 0x5bd1e995u;
  h ^= h >> 15;
  return h;
}

inline int32_t FloorToInt(float v) {
  const int32_t i = static_cast<int32_t>(v);
  return (static_cast<float>(i) > v) ? i - 1 : i;
}

/// Value noise in [0, 1) with lattice period `period` at (x, y).
inline float ValueNoise(float x, float y, float period, uint32_t seed) {
  const float gx = x / period;
  const float gy = y / period;
  const int32_t ix = FloorToInt(gx);
  const int32_t iy = FloorToInt(gy);
  const float fx = gx - static_cast<float>(ix);
  const float fy = gy - static_cast<float>(iy);
  auto v = [&](int32_t a, int32_t b) {
    return static_cast<float>(Hash(a, b, seed) >> 8) * (1.0f / 16777216.0f);
  };
  const float top = v(ix, iy) * (1.0f - fx) + v(ix + 1, iy) * fx;
  const float bottom = v(ix, iy + 1) * (1.0f - fx) + v(ix + 1, iy + 1) * fx;
  return top * (1.0f - fy) + bottom * fy;
}

/// Texture intensity (0..255 as float) at keyframe position (x, y).
inline float Texture(float x, float y, uint32_t seed) {
  return 20.0f + 150.0f * ValueNoise(x, y, 3.0f, seed) + 80.0f * ValueNoise(x, y, 7.0f, seed + 1);
}

inline uint8_t ToPixel(float v) {
  const float c = v < 0.0f ? 0.0f : (v > 255.0f ? 255.0f : v);
  return static_cast<uint8_t>(c + 0.5f);
}

struct Camera {
  int width, height;
  float fx, fy, cx, cy;
};

/// Keyframe image: the texture at the pixel centres.
inline std::vector<uint8_t> KeyframeImage(const Camera& c, uint32_t seed) {
  std::vector<uint8_t> img(static_cast<size_t>(c.width) * c.height);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      img[static_cast<size_t>(y) * c.width + x] =
          ToPixel(Texture(static_cast<float>(x), static_cast<float>(y), seed));
    }
  }
  return img;
}

/// Frame image of the plane z_kf = depth seen from the pose (r row-major, t).
inline std::vector<uint8_t> FrameImage(const Camera& c, const float r[9], const float t[3],
                                       float depth, uint32_t seed) {
  std::vector<uint8_t> img(static_cast<size_t>(c.width) * c.height);
  // R^T t
  const float rt_t[3] = {r[0] * t[0] + r[3] * t[1] + r[6] * t[2],
                         r[1] * t[0] + r[4] * t[1] + r[7] * t[2],
                         r[2] * t[0] + r[5] * t[1] + r[8] * t[2]};
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const float ray[3] = {(static_cast<float>(u) - c.cx) / c.fx,
                            (static_cast<float>(v) - c.cy) / c.fy, 1.0f};
      // X_kf = R^T (s * ray - t); its z must be depth.
      const float rt_ray_z = r[2] * ray[0] + r[5] * ray[1] + r[8] * ray[2];
      const float s = (depth + rt_t[2]) / rt_ray_z;
      const float xk = (r[0] * ray[0] + r[3] * ray[1] + r[6] * ray[2]) * s - rt_t[0];
      const float yk = (r[1] * ray[0] + r[4] * ray[1] + r[7] * ray[2]) * s - rt_t[1];
      const float uk = c.fx * xk / depth + c.cx;
      const float vk = c.fy * yk / depth + c.cy;
      img[static_cast<size_t>(v) * c.width + u] = ToPixel(Texture(uk, vk, seed));
    }
  }
  return img;
}

/// Parameter block (LSD-SLAM defaults) for the camera and pose.
inline ParamBlock Params(const Camera& c, const float r[9], const float t[3]) {
  ParamBlock p = DefaultParamBlock();
  p.width = static_cast<uint32_t>(c.width);
  p.height = static_cast<uint32_t>(c.height);
  p.fx = c.fx;
  p.fy = c.fy;
  p.cx = c.cx;
  p.cy = c.cy;
  for (int i = 0; i < 9; ++i) p.r[i] = r[i];
  for (int i = 0; i < 3; ++i) p.t[i] = t[i];
  return p;
}

/// A small rotation about the y axis by `a` radians, as a row-major matrix
/// from the first-order terms renormalized (no libm): for |a| << 1.
inline void SmallRotationY(float a, float r[9]) {
  const float c = 1.0f - 0.5f * a * a;
  const float s = a - a * a * a / 6.0f;
  const float m[9] = {c, 0.0f, s, 0.0f, 1.0f, 0.0f, -s, 0.0f, c};
  for (int i = 0; i < 9; ++i) r[i] = m[i];
}

inline void Identity(float r[9]) {
  for (int i = 0; i < 9; ++i) r[i] = (i % 4 == 0) ? 1.0f : 0.0f;
}

inline std::vector<MapPoint> EmptyMap(const Camera& c) {
  return std::vector<MapPoint>(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
}

}  // namespace scene
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_GOLDEN_PLANE_SCENE_H_
