// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/camera.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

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
