// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fdm {

void PinholeCamera::Validate() const {
  auto bad = [this](const std::string& what) {
    throw std::invalid_argument("camera " + ToString() + ": " + what);
  };
  if (!(std::isfinite(fx) && fx > 0)) bad("fx must be positive and finite");
  if (!(std::isfinite(fy) && fy > 0)) bad("fy must be positive and finite");
  if (!std::isfinite(cx) || !std::isfinite(cy)) bad("principal point must be finite");
  if (width <= 0 || height <= 0) bad("width and height must be positive");
  for (double k : distortion.AsArray()) {
    if (!std::isfinite(k)) bad("distortion coefficients must be finite");
  }
}

PinholeCamera PinholeCamera::Undistorted() const {
  PinholeCamera c = *this;
  c.distortion = Distortion{};
  return c;
}

PinholeCamera PinholeCamera::Downscaled(int factor) const {
  if (factor < 1) {
    throw std::invalid_argument("downscale factor " + std::to_string(factor) + " must be >= 1");
  }
  if (width / factor < 1 || height / factor < 1) {
    throw std::invalid_argument("downscale factor " + std::to_string(factor) + " leaves nothing of " +
                                std::to_string(width) + "x" + std::to_string(height));
  }
  if (factor == 1) return *this;
  PinholeCamera c = *this;
  const double f = factor;
  c.fx = fx / f;
  c.fy = fy / f;
  c.cx = (cx + 0.5) / f - 0.5;
  c.cy = (cy + 0.5) / f - 0.5;
  c.width = width / factor;
  c.height = height / factor;
  return c;
}

std::string PinholeCamera::ToString() const {
  std::ostringstream s;
  s << "fx=" << fx << " fy=" << fy << " cx=" << cx << " cy=" << cy << " " << width << "x"
    << height;
  if (HasDistortion()) {
    s << " k1=" << distortion.k1 << " k2=" << distortion.k2 << " p1=" << distortion.p1
      << " p2=" << distortion.p2 << " k3=" << distortion.k3;
  }
  return s.str();
}

}  // namespace fdm
