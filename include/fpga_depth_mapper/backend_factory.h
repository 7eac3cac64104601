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
#include <string>

#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/map_update_backend.h"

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
  /// 0). It costs ~2.8x the parallel update's instructions, single-threaded
  /// (BENCHMARKS.md "Profile"), on the calling thread unless deferred.
  bool model_hardware = true;
  /// With model_hardware: hand the workload out (MapUpdateResult::workload)
  /// instead of simulating it in Update, for a caller that simulates it on
  /// another thread (the node). Outputs are the same either way.
  bool defer_hardware_model = false;
  /// device-model only (soak and fault tests): inject this fault (a
  /// ModelFault name, e.g. "garbage") into every model_fault_every-th update.
  std::string model_fault;
  int model_fault_every = 0;          ///< 0 = never
};

/// Throws std::invalid_argument for an unknown backend name, and
/// std::runtime_error (with the device path and the fix) when "fpga" is
/// asked for and the device cannot be opened. "auto" never throws for a
/// missing device: it returns the emulation and says why in *note.
std::shared_ptr<MapUpdateBackend> CreateBackend(const BackendOptions& options,
                                                std::string* note = nullptr);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_BACKEND_FACTORY_H_
