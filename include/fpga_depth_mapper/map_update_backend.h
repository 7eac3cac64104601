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

#include "hw/kernel/kernel_config.h"
#include "hw/kernel/map_point.h"
#include "hw/kernel/param_block.h"
#include "hw/kernel/update_stats.h"

namespace fdm {

class ThreadPool;

struct ScanWorkload;  // scan_workload.h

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
  /// With the cycle simulation deferred (EmulationBackend::
  /// set_defer_hardware_model, BackendOptions::defer_hardware_model): the
  /// update's per-point workload, for the caller to run ModelledHardwareMs
  /// on a thread of its choice (modelled_hw_ms is then 0). Null otherwise.
  std::shared_ptr<const ScanWorkload> workload;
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

/// Which image sizes a backend serves. The accelerator's design point
/// (kMaxWidth x kMaxHeight in hw/kernel/kernel_config.h: the on-chip frame
/// cache and row buffers) binds the fpga and device-model backends and the
/// emulation modes that run the hardware's structure with its fixed buffers
/// (dataflow, concurrent). The parallel emulation takes any size up to
/// kMaxSoftwareWidth x kMaxSoftwareHeight: the range of the kernel's Q11.20
/// fixed-point scan positions (hw/kernel/scan_point_generator.h), 1920x1080
/// and 2048x1536 included.
enum class ImageSizeLimit { kDesignPoint, kSoftware };
constexpr int kMaxSoftwareWidth = 2048;
constexpr int kMaxSoftwareHeight = 2048;

/// The smallest image any backend maps (the kernel's 7-pixel borders leave
/// nothing below), and so the smallest maximum size a core is built for.
constexpr int kMinImageWidth = kMinWidth;
constexpr int kMinImageHeight = kMinHeight;

/// Empty if a width x height image fits `limit`; otherwise a message that
/// names the limit and the ways out (the parallel emulation, downscaling).
std::string ImageSizeProblem(int width, int height, ImageSizeLimit limit);

/// Throws MapUpdateError naming the problem if the request is not valid:
/// null pointers, wrong magic/version, size outside [kMin, limit's max],
/// non-finite or zero intrinsics, non-finite pose.
void ValidateRequest(const MapUpdateRequest& request,
                     ImageSizeLimit limit = ImageSizeLimit::kDesignPoint);

class MapUpdateBackend {
 public:
  virtual ~MapUpdateBackend() = default;
  virtual std::string Name() const = 0;
  /// The image sizes this backend serves (callers check once, at start or on
  /// the first camera_info, with ImageSizeProblem).
  virtual ImageSizeLimit size_limit() const { return ImageSizeLimit::kDesignPoint; }
  /// Runs one update writing params.width*params.height points to map_out
  /// (which must not alias map_in). Throws MapUpdateError on invalid input
  /// with map_out untouched; never leaves map_out half written on failure.
  virtual MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) = 0;
  /// The worker threads Update runs on, for a caller whose own parallel work
  /// alternates with the updates (DepthMapper's tracker and keyframe filters
  /// share them instead of keeping a second pool of the same size); null if
  /// the backend has none. ThreadPool::Run serializes its users.
  virtual std::shared_ptr<ThreadPool> thread_pool() const { return nullptr; }
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_MAP_UPDATE_BACKEND_H_
