// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Pinhole camera with optional radial-tangential distortion (camera.txt of
// the TUM layout, DESIGN.md section 8).
#ifndef FPGA_DEPTH_MAPPER_CAMERA_H_
#define FPGA_DEPTH_MAPPER_CAMERA_H_

#include <array>
#include <string>

namespace fdm {

/// Radial-tangential (OpenCV / ROS "plumb_bob") coefficients k1 k2 p1 p2 k3.
struct Distortion {
  double k1 = 0, k2 = 0, p1 = 0, p2 = 0, k3 = 0;
  bool IsZero() const { return k1 == 0 && k2 == 0 && p1 == 0 && p2 == 0 && k3 == 0; }
  std::array<double, 5> AsArray() const { return {k1, k2, p1, p2, k3}; }
};

struct PinholeCamera {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;
  Distortion distortion;

  /// Throws std::invalid_argument naming the bad value when the focal
  /// lengths are not positive and finite, the size is not positive, or the
  /// principal point is not finite.
  void Validate() const;
  bool HasDistortion() const { return !distortion.IsZero(); }
  /// The same intrinsics with zero distortion.
  PinholeCamera Undistorted() const;
  /// The camera of the image downscaled by an integer factor (DownscaleImage
  /// in image_scaling.h: factor x factor pixel blocks averaged, a remainder
  /// at the right or bottom cropped): focal lengths / factor, principal point
  /// (c + 0.5) / factor - 0.5 (pixel centres), size / factor, distortion kept
  /// (it acts on normalized coordinates). factor 1 returns the camera itself;
  /// throws std::invalid_argument for factor < 1 or a size that would vanish.
  PinholeCamera Downscaled(int factor) const;
  std::string ToString() const;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_CAMERA_H_
