// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The software emulation of the accelerator: the hw/kernel source compiled
// for the CPU, in three execution modes with byte-identical output
// (DESIGN.md section 5):
//   kDataflow    the units connected by hls::stream FIFOs, run one after the
//                other with unbounded FIFOs (C-simulation)
//   kConcurrent  the same dataflow region with every process on its own
//                thread and every FIFO bounded at its declared depth,
//                blocking as in RTL; a deadlock throws MapUpdateError naming
//                the blocked processes and FIFOs (the nearest thing to cosim)
//   kParallel    the same per-point unit functions over the image on a
//                persistent pool of N threads (rows taken dynamically)
// Every mode computes with subnormals flushed to zero, as the Xilinx
// floating-point cores do (hw/kernel/fp_environment.h).
#ifndef FPGA_DEPTH_MAPPER_EMULATION_BACKEND_H_
#define FPGA_DEPTH_MAPPER_EMULATION_BACKEND_H_

#include <memory>
#include <string>

#include "fpga_depth_mapper/map_update_backend.h"

namespace fdm {

enum class EmulationMode { kDataflow, kConcurrent, kParallel };

/// "dataflow" / "concurrent" / "parallel"; throws std::invalid_argument otherwise.
EmulationMode ParseEmulationMode(const std::string& name);
std::string ToString(EmulationMode mode);

class EmulationBackend : public MapUpdateBackend {
 public:
  /// threads <= 0 means all hardware threads (parallel mode only).
  explicit EmulationBackend(EmulationMode mode, int threads = 0);
  ~EmulationBackend() override;
  std::string Name() const override;
  /// kSoftware in parallel mode; kDesignPoint in dataflow and concurrent.
  ImageSizeLimit size_limit() const override;
  MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) override;
  /// The parallel mode's pool (null in dataflow and concurrent).
  std::shared_ptr<ThreadPool> thread_pool() const override;
  /// Whether Update fills MapUpdateResult::modelled_hw_ms from the cycle
  /// simulation (default on). The simulation runs after the timed update
  /// (outside MapUpdateResult::wall_ms), on the calling thread, and costs
  /// more than half as much CPU as the update itself (BENCHMARKS.md: ~0.6x the
  /// parallel update's CPU on a room sequence); a caller that models
  /// the hardware itself (the device model's engine) or does not need the
  /// figure switches it off (0 then). Off, the parallel mode also skips the
  /// per-point workload counters that feed the simulation.
  void set_model_hardware(bool on);
  /// With the model on: record the workload but do not simulate it; Update
  /// hands it out in MapUpdateResult::workload (modelled_hw_ms stays 0) so
  /// that the caller runs ModelledHardwareMs off its real-time path (the
  /// node: HardwareModelWorker). Same workload, same figure as inline.
  /// Handed-out workloads are recycled once released. Default off.
  void set_defer_hardware_model(bool on);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_EMULATION_BACKEND_H_
