// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The map-update backend that runs the accelerator (on the board through
// UioDevice + DmaBuffer, here through the DeviceModel) with the emulation as
// the safety net.
//
// At open it runs one identification update (kMinWidth x kMinHeight, an
// empty map) and reads the core's identification words from its stats
// block (core_identification.h): a core that does not compute the asked
// datapath, was built for another maximum image size, or has no
// identification (a bitstream built before it) is refused with
// CoreMismatchError naming both; a core that fails the identification
// update (timeout, bad status, bad output) is not used (hardware_disabled).
// Every update then:
//
//   1. stage inputs in DMA memory (dma_layout.h) and sync them for the
//      device; poison the stats block; hand the output map to the device
//   2. write the six pointer arguments, start, wait for ap_done (interrupt
//      with timeout, or polling)
//   3. sync the outputs for the CPU, sanity-check them (output_check.h),
//      optionally cross-check against the emulation, copy out
//
// The map is double-buffered: the core reads one map buffer and writes the
// other, so neither the caller's keyframe nor the DMA copy of it is touched
// by a failing core. When the caller passes the previous result back as the
// next input (the usual keyframe loop), the written buffer becomes the next
// input without a copy.
//
// On timeout, bad status, failed sanity check, cross-check mismatch or a
// driver error: reset the core, redo the update in the emulation (map_out
// gets exactly the emulation's result), count it and report it in
// MapUpdateResult::fell_back / note. After max_failures consecutive
// failures, or if the core cannot be reset, the hardware is not used again
// and every result says so.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_FPGA_BACKEND_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_FPGA_BACKEND_H_

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "src/driver/accelerator_control.h"
#include "src/driver/core_identification.h"
#include "src/driver/device_io.h"
#include "src/driver/dma_layout.h"

namespace fdm {

struct FpgaBackendOptions {
  std::string name = "fpga";  ///< MapUpdateResult::backend of hardware results
  double timeout_ms = 500.0;  ///< per-update wait before the fallback
  int max_failures = 3;       ///< consecutive failures before staying on the emulation (0 = never)
  bool cross_check = false;   ///< compare every hardware result with the emulation
  WaitMode wait_mode = WaitMode::kInterrupt;
  EmulationMode fallback_mode = EmulationMode::kParallel;
  int fallback_threads = 0;
  bool model_hardware = true;  ///< modelled_hw_ms from the cycle simulation (off: 0)
  /// With model_hardware: the workload in MapUpdateResult::workload instead
  /// of the simulation in Update (BackendOptions::defer_hardware_model).
  bool defer_hardware_model = false;
  /// The datapath of the caller's updates: a core that does not compute it
  /// is refused at open. Unset: any core; an update whose datapath the
  /// core does not compute runs on the emulation (said in its note).
  std::optional<Datapath> datapath;
};

struct FpgaCounters {
  uint64_t updates = 0;      ///< Update() calls that passed validation
  uint64_t hardware_ok = 0;  ///< results produced by the accelerator
  uint64_t fallbacks = 0;    ///< results produced by the emulation instead
  uint64_t timeouts = 0;
  uint64_t bad_status = 0;
  uint64_t sanity_failures = 0;
  uint64_t cross_checks = 0;
  uint64_t cross_check_mismatches = 0;
  uint64_t driver_errors = 0;
  uint64_t input_reuses = 0;  ///< updates whose input map needed no copy
  uint64_t unsupported_datapath = 0;  ///< updates run on the emulation: the core lacks their datapath
  uint64_t consecutive_failures = 0;
  bool hardware_disabled = false;
  std::string last_failure;  ///< note of the last failure, "" if none
  ControlCounters control;   ///< protocol counters (interrupts, missed, resets)
};

class FpgaBackend : public MapUpdateBackend {
 public:
  /// Throws DmaAlignmentError if dma's physical address is not aligned,
  /// DriverError if the register window is too small, CoreMismatchError if
  /// the core's identification does not fit (see above). `fallback` defaults to
  /// EmulationBackend(options.fallback_mode, options.fallback_threads).
  FpgaBackend(std::shared_ptr<DeviceIo> io, std::shared_ptr<DmaMemory> dma,
              const FpgaBackendOptions& options = FpgaBackendOptions(),
              std::shared_ptr<MapUpdateBackend> fallback = nullptr);
  ~FpgaBackend() override;

  std::string Name() const override { return options_.name; }
  /// Thread-safe: concurrent calls are serialized (queued), never interleaved.
  MapUpdateResult Update(const MapUpdateRequest& request, MapPoint* map_out) override;

  /// Throws DmaBufferTooSmallError (naming both sizes) if the DMA buffer
  /// cannot hold a width x height update.
  void CheckCapacity(int width, int height) const;
  FpgaCounters counters() const;
  bool hardware_disabled() const;
  const DmaMemory& dma() const { return *dma_; }
  /// The core's identification read at open (present == false if the
  /// identification update failed and the hardware is disabled).
  const CoreIdentification& core() const { return core_; }

 private:
  enum class FailKind { kNone, kTimeout, kBadStatus, kSanity, kMismatch, kDriverError };
  FailKind RunOnHardware(const MapUpdateRequest& request, const DmaLayout& layout,
                         MapPoint* map_out, MapUpdateResult* result, std::string* detail);
  /// The identification update at open: fills core_, throws
  /// CoreMismatchError, or disables the hardware if the core fails it.
  void Identify();
  void Disable(const std::string& reason);

  std::shared_ptr<DeviceIo> io_;
  std::shared_ptr<DmaMemory> dma_;
  FpgaBackendOptions options_;
  std::shared_ptr<MapUpdateBackend> fallback_;
  AcceleratorControl control_;

  std::mutex update_mu_;  ///< one update at a time
  DmaLayout layout_;
  int input_slot_ = 0;
  bool slot_valid_[2] = {false, false};  ///< CPU view == device view == a map we staged or read
  std::string disabled_reason_;
  CoreIdentification core_;
  bool identified_ = false;  ///< core_ known: every update's stats must repeat it

  mutable std::mutex counters_mu_;
  FpgaCounters counters_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_FPGA_BACKEND_H_
