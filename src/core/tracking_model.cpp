// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/tracking_model.h"

namespace fdm {

double ModelledTrackingMs(const TrackingResult& result, int width, int height, double clock_mhz) {
  const double cycles = static_cast<double>(result.point_passes) +
                        static_cast<double>(width) * static_cast<double>(height);
  return cycles / (clock_mhz * 1e3);
}

}  // namespace fdm
