// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/output_check.h"

#include <cmath>
#include <sstream>

namespace fdm {

std::string CheckUpdateOutput(const UpdateStats& stats, const MapPoint* map, size_t pixels) {
  std::ostringstream s;
  if (stats.magic != kUpdateStatsMagic) {
    s << "stats magic 0x" << std::hex << stats.magic << " (expected 0x" << kUpdateStatsMagic
      << "): the core did not write its statistics";
    return s.str();
  }
  if (stats.points_in != pixels) {
    s << "stats.points_in " << stats.points_in << " != " << pixels << " pixels";
    return s.str();
  }
  constexpr uint8_t kKnownFlags = kPointFlagValid | kPointFlagFilledHole | kPointFlagSmoothed |
                                  kPointFlagRegRemoved | kPointFlagScanned;
  size_t valid = 0;
  for (size_t i = 0; i < pixels; ++i) {
    const MapPoint& p = map[i];
    if ((p.flags & ~kKnownFlags) != 0 || p.outcome >= static_cast<uint8_t>(PointOutcome::kCount)) {
      s << "point " << i << ": unknown flags 0x" << std::hex << int(p.flags) << std::dec
        << " or outcome " << int(p.outcome);
      return s.str();
    }
    if (!p.valid()) continue;
    ++valid;
    if (!std::isfinite(p.idepth) || !std::isfinite(p.idepth_var) || !(p.idepth_var > 0.0f) ||
        !std::isfinite(p.idepth_smoothed) || !std::isfinite(p.idepth_var_smoothed) ||
        !std::isfinite(p.validity_counter)) {
      s << "valid point " << i << " holds non-finite or non-positive-variance values (idepth "
        << p.idepth << ", var " << p.idepth_var << ")";
      return s.str();
    }
  }
  if (stats.valid_points != valid) {
    s << "stats.valid_points " << stats.valid_points << " but the map holds " << valid
      << " valid points";
    return s.str();
  }
  return std::string();
}

}  // namespace fdm
