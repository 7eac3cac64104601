// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/cycle_model.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fdm {

CycleEstimate ModelUpdate(const CycleModelConfig& c, int width, int height,
                          const std::vector<uint32_t>& scanned_per_row, double mean_steps) {
  if (!(c.clock_mhz > 0) || c.slow_cycles_per_point <= 0 || c.skip_cycles_per_point < 0 ||
      c.init_cycles_per_scan < 0 || c.pipeline_fill_rows < 0 || !(c.read_bytes_per_s > 0) ||
      !(c.write_bytes_per_s > 0)) {
    throw std::invalid_argument(std::string(__FILE__) + ":" + std::to_string(__LINE__) +
                                ": invalid CycleModelConfig (clock " + std::to_string(c.clock_mhz) +
                                " MHz, N " + std::to_string(c.slow_cycles_per_point) + ")");
  }
  if (width <= 0 || height <= 0 || scanned_per_row.size() != static_cast<size_t>(height) ||
      !(mean_steps >= 0)) {
    throw std::invalid_argument(std::string(__FILE__) + ":" + std::to_string(__LINE__) +
                                ": ModelUpdate: " + std::to_string(scanned_per_row.size()) +
                                " row counts for height " + std::to_string(height) +
                                ", mean steps " + std::to_string(mean_steps));
  }
  CycleEstimate e;
  const double slow_row = static_cast<double>(width) * c.slow_cycles_per_point;
  for (int y = 0; y < height; ++y) {
    const double scanned = scanned_per_row[y];
    const double fast_row = scanned * (mean_steps + c.init_cycles_per_scan) +
                            (width - scanned) * c.skip_cycles_per_point;
    e.compute_cycles += std::max(slow_row, fast_row);
  }
  e.compute_cycles += static_cast<double>(c.pipeline_fill_rows) * slow_row;
  const double hz = c.clock_mhz * 1e6;
  e.compute_ms = e.compute_cycles / hz * 1e3;
  const double pixels = static_cast<double>(width) * height;
  e.cache_load_ms = pixels / c.read_bytes_per_s * 1e3;
  e.map_read_ms = pixels * (sizeof(MapPoint) + 1) / c.read_bytes_per_s * 1e3;
  e.map_write_ms = pixels * sizeof(MapPoint) / c.write_bytes_per_s * 1e3;
  e.total_ms = e.cache_load_ms + std::max({e.compute_ms, e.map_read_ms, e.map_write_ms});
  return e;
}

CycleEstimate ModelUpdate(const CycleModelConfig& config, const ParamBlock& params,
                          const MapPoint* map_out, const UpdateStats& stats) {
  const int width = static_cast<int>(params.width);
  const int height = static_cast<int>(params.height);
  std::vector<uint32_t> scanned(static_cast<size_t>(std::max(height, 0)), 0);
  for (int y = 0; y < height; ++y) {
    const MapPoint* row = map_out + static_cast<size_t>(y) * width;
    uint32_t n = 0;
    for (int x = 0; x < width; ++x) n += (row[x].flags & kPointFlagScanned) ? 1u : 0u;
    scanned[y] = n;
  }
  const double mean_steps =
      stats.points_scanned > 0 ? static_cast<double>(stats.scan_steps) / stats.points_scanned : 0.0;
  return ModelUpdate(config, width, height, scanned, mean_steps);
}

double ModelledTrackingMs(const TrackingResult& result, int width, int height,
                          const CycleModelConfig& config) {
  const double cycles = static_cast<double>(result.point_passes) +
                        static_cast<double>(width) * static_cast<double>(height);
  return cycles / (config.clock_mhz * 1e3);
}

}  // namespace fdm
