// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The map-update backend interface: one keyframe map update as the
// accelerator defines it (hw/kernel/map_update_top.h). Implemented by the
// emulation (core) and by the FPGA backend and device model (driver).
#ifndef FPGA_DEPTH_MAPPER_MAP_UPDATE_BACKEND_H_
#define FPGA_DEPTH_MAPPER_MAP_UPDATE_BACKEND_H_

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>

#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

/// Inputs of one update. All arrays are params.width * params.height long.
struct MapUpdateRequest {
  const ParamBlock* params = nullptr;
  const MapPoint* map_in = nullptr;
  const uint8_t* keyframe_image = nullptr;
  const uint8_t* frame_image = nullptr;
};

struct MapUpdateResult {
  UpdateStats stats{};
  double wall_ms = 0;           ///< host wall time of the update
  double modelled_hw_ms = 0;    ///< cycle model of the accelerator at its clock, 0 if none
  bool fell_back = false;       ///< the hardware failed and the emulation redid the update
  std::string backend;          ///< who produced the map ("emulation/dataflow", "fpga", ...)
  std::string note;             ///< what went wrong, if fell_back
};

/// Thrown for invalid requests (sizes, null pointers, bad parameter block).
/// The output map is untouched when it is thrown.
class MapUpdateError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Throws MapUpdateError naming the problem if the request is not valid:
/// null pointers, wrong magic/version, size outside [kMin, kMax], non-finite
/// or zero intrinsics, non-finite pose.
void ValidateRequest(const MapUpdateRequest& request);

class MapUpdateBackend {
 public:
  virtual ~MapUpdateBackend() = default;
  virtual std::string Name() const = 0;
  /// Runs one update writing params.width*params.height points to map_out
  /// (which must not alias map_in). Throws MapUpdateError on invalid input
  /// with map_out untouched; never leaves map_out half written on failure.
  virtual MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) = 0;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_MAP_UPDATE_BACKEND_H_
