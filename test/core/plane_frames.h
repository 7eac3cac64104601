// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A synthetic sequence for the mapper tests: a textured plane at
// kPlaneDepth seen by a camera moving along x (exact images, exact poses).
#ifndef FPGA_DEPTH_MAPPER_TEST_CORE_PLANE_FRAMES_H_
#define FPGA_DEPTH_MAPPER_TEST_CORE_PLANE_FRAMES_H_

#include <cmath>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/depth_mapper.h"

namespace fdm {

constexpr double kPlaneDepth = 2.0;

inline PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = c.fy = 100;
  c.cx = 63.5;
  c.cy = 47.5;
  c.width = 128;
  c.height = 96;
  return c;
}

inline double PlaneTexture(double X, double Y) {
  return 128 + 50 * std::sin(12 * X) * std::cos(10 * Y) + 35 * std::sin(31 * X + 17 * Y) +
         20 * std::cos(23 * Y - 7 * X);
}

// Camera at (x_cam, 0, 0) looking along +z at the plane z = kPlaneDepth,
// 2x2 supersampled.
inline Frame PlaneFrame(const PinholeCamera& c, double timestamp, double x_cam) {
  Frame f;
  f.timestamp = timestamp;
  f.image = cv::Mat(c.height, c.width, CV_8UC1);
  for (int y = 0; y < c.height; ++y) {
    for (int x = 0; x < c.width; ++x) {
      double sum = 0;
      for (double sy : {-0.25, 0.25})
        for (double sx : {-0.25, 0.25})
          sum += PlaneTexture(x_cam + (x + sx - c.cx) / c.fx * kPlaneDepth,
                              (y + sy - c.cy) / c.fy * kPlaneDepth);
      f.image.at<uint8_t>(y, x) = cv::saturate_cast<uint8_t>(std::lround(sum / 4));
    }
  }
  f.camera_to_world = Pose::Identity();
  f.camera_to_world.translation() = Eigen::Vector3d(x_cam, 0, 0);
  return f;
}

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_CORE_PLANE_FRAMES_H_
