// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Creates a map-update backend by name (implemented in src/driver, no ROS):
//   emulation     the accelerator source on the CPU (EmulationBackend)
//   device-model  the FPGA backend driving the software device model
//   fpga          the FPGA backend on a real board (UIO + u-dma-buf)
//   auto          fpga if the UIO device is present, else emulation
#ifndef FPGA_DEPTH_MAPPER_BACKEND_FACTORY_H_
#define FPGA_DEPTH_MAPPER_BACKEND_FACTORY_H_

#include <memory>
#include <optional>
#include <string>

#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "hw/kernel/datapath.h"

namespace fdm {

struct BackendOptions {
  std::string backend = "emulation";  ///< auto | fpga | emulation | device-model
  EmulationMode mode = EmulationMode::kParallel;  ///< emulation (and fallback) mode
  int threads = 0;                    ///< emulation threads, 0 = all cores
  std::string uio_name = "fdm_map_update";   ///< /sys/class/uio/uioN/name of the accelerator
  std::string udmabuf_name = "udmabuf0";     ///< u-dma-buf device holding all buffers
  double timeout_ms = 500.0;          ///< per-update wait before the fallback
  int max_failures = 3;               ///< consecutive failures before staying on the emulation
  bool cross_check = false;           ///< compare every hardware result with the emulation
  /// Fill MapUpdateResult::modelled_hw_ms from the cycle simulation (off:
  /// 0). It costs ~0.6x the parallel update's CPU, single-threaded
  /// (BENCHMARKS.md), on the calling thread unless deferred.
  bool model_hardware = true;
  /// With model_hardware: hand the workload out (MapUpdateResult::workload)
  /// instead of simulating it in Update, for a caller that simulates it on
  /// another thread (the node). Outputs are the same either way.
  bool defer_hardware_model = false;
  /// The datapath of the caller's updates (the parameter block's): the fpga
  /// and device-model backends read the core's identification at open and
  /// refuse a core that does not compute it, or was built for another
  /// maximum image size, or has no identification (CoreMismatchError, a
  /// DriverError: "auto" then runs on the emulation and says why). Unset:
  /// any core; an update of a datapath the core lacks runs on the emulation.
  std::optional<Datapath> datapath;
  /// device-model only: the build the model stands in for (unset: both
  /// datapaths, as the emulation; 0: this build's maximum size), to see a
  /// mismatch without a board.
  std::optional<Datapath> model_datapath;
  int model_max_width = 0;
  int model_max_height = 0;
  /// device-model only (soak and fault tests): inject this fault (a
  /// ModelFault name, e.g. "garbage") into every model_fault_every-th update.
  std::string model_fault;
  int model_fault_every = 0;          ///< 0 = never
};

/// Throws std::invalid_argument for an unknown backend name, and
/// std::runtime_error (with the device path and the fix) when "fpga" is
/// asked for and the device cannot be opened or its core does not fit
/// (same for "device-model"). "auto" never throws for a missing or
/// mismatched device: it returns the emulation and says why in *note. For
/// the fpga and device-model backends *note ends with the core's
/// identification ("core: float datapath, max 752x480, ...").
std::shared_ptr<MapUpdateBackend> CreateBackend(const BackendOptions& options,
                                                std::string* note = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_BACKEND_FACTORY_H_
