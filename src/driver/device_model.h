// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The software device model: a stand-in for the accelerator in the fabric
// with the same register semantics (register_map.h), the same interrupt
// path (a UIO-semantics file descriptor the driver poll()s, reads and
// re-arms exactly as /dev/uioN) and DMA memory addressed by physical
// addresses (SimulatedDmaBuffer, a u-dma-buf with a non-coherent cache
// model). On ap_start it runs the accelerator source (map_update_top, or the
// parallel emulation for speed) on its own thread, as the fabric runs beside
// the CPU.
//
// Register semantics (Vitis HLS ap_ctrl_hs):
//   AP_CTRL  ap_start set by writing 1, cleared by the handshake at the end
//            of a run (kept if auto_restart); ap_done and ap_ready set at the
//            end of a run, cleared when AP_CTRL is read; ap_idle low while
//            running; auto_restart restarts the core after each run
//   GIE/IER  interrupt line = GIE && ISR != 0; an ISR bit is set at the end
//            of a run only if its IER bit is set
//   ISR      toggle-on-write (Vitis HLS) or clear-on-read (writes ignored),
//            selectable, as both are seen in different HLS versions
//   irq      level-sensitive: delivered when the line is high and the UIO
//            interrupt is armed; disarmed on delivery until the next write(1)
//
// Fault injection (per run, or persistent): never finishes, finishes without
// writing, writes garbage, wrong status (interrupt without ap_done), slow,
// interrupt lost, extra interrupt (count jumps by two), subtle error (a
// plausible result one ulp off, for the cross-check).
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_MODEL_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_MODEL_H_

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fpga_depth_mapper/map_update_backend.h"
#include "hw/kernel/datapath.h"
#include "src/driver/device_io.h"
#include "src/driver/register_map.h"

namespace fdm {

/// A u-dma-buf stand-in: a CPU view and a "DDR" view of the same bytes.
/// Non-coherent (default): SyncForDevice copies CPU -> DDR (cache clean),
/// SyncForCpu copies DDR -> CPU (invalidate), so a missing or misdirected
/// sync gives the device stale inputs or the CPU stale outputs, as on a
/// board. Coherent: one view.
class SimulatedDmaBuffer : public DmaMemory {
 public:
  SimulatedDmaBuffer(size_t size, uint64_t phys_addr, bool coherent);
  SimulatedDmaBuffer(const SimulatedDmaBuffer&) = delete;
  SimulatedDmaBuffer& operator=(const SimulatedDmaBuffer&) = delete;

  std::string Describe() const override;
  uint8_t* data() override { return cpu_; }
  size_t size() const override { return size_; }
  uint64_t phys_addr() const override { return phys_addr_; }
  bool coherent() const override { return coherent_; }
  void SyncForDevice(size_t offset, size_t size, DmaDirection dir) override;
  void SyncForCpu(size_t offset, size_t size, DmaDirection dir) override;

  /// Device-side (m_axi) access by physical address; false if the range is
  /// outside the buffer (a bus error on the board).
  bool DeviceRead(uint64_t phys, void* dst, size_t len);
  bool DeviceRangeValid(uint64_t phys, size_t len) const;
  bool DeviceWrite(uint64_t phys, const void* src, size_t len);

  uint64_t syncs_for_device() const;
  uint64_t syncs_for_cpu() const;

 private:
  bool Range(uint64_t phys, size_t len, size_t* offset) const;
  void CheckRange(size_t offset, size_t size) const;

  size_t size_;
  uint64_t phys_addr_;
  bool coherent_;
  std::vector<uint8_t> cpu_storage_;
  std::vector<uint8_t> ddr_storage_;
  uint8_t* cpu_;
  uint8_t* ddr_;
  mutable std::mutex mu_;
  uint64_t syncs_for_device_ = 0;
  uint64_t syncs_for_cpu_ = 0;
};

enum class ModelFault {
  kNone,
  kNeverFinish,     ///< stays busy until reset
  kNoWrite,         ///< signals done without writing map or stats
  kGarbage,         ///< writes random bytes to map_out and stats, then done
  kWrongStatus,     ///< raises the interrupt but AP_CTRL never shows done
  kSlow,            ///< finishes correctly after an extra delay (slow_ms)
  kLoseInterrupt,   ///< finishes correctly, the interrupt is never delivered
  kExtraInterrupt,  ///< finishes correctly, the interrupt count jumps by two
  kSubtleError,     ///< one valid point's inverse depth off by one ulp: only a cross-check sees it
};
const char* ToString(ModelFault f);
/// The fault named by ToString (not "none"); throws std::invalid_argument.
ModelFault ParseModelFault(const std::string& name);

enum class IsrClearMode { kToggleOnWrite, kClearOnRead };

struct DeviceModelOptions {
  size_t dma_bytes = 0;                 ///< 0: enough for kMaxWidth x kMaxHeight
  uint64_t dma_phys_addr = 0x38000000;  ///< "physical" base of the DMA buffer
  bool dma_coherent = false;
  IsrClearMode isr_mode = IsrClearMode::kToggleOnWrite;
  /// What computes a run: null = map_update_top itself (what is
  /// synthesized); else this backend (e.g. the parallel EmulationBackend,
  /// byte-identical and faster on many cores).
  std::shared_ptr<MapUpdateBackend> engine;
  double slow_ms = 300.0;  ///< extra latency of ModelFault::kSlow
  /// The build the model stands in for, as its identification words say
  /// (hw/kernel/core_id.h). Unset: both datapaths, each update computed
  /// with the parameter block's (as the emulation and C-simulation do).
  /// Set: that datapath only, whatever the parameter block says (as a
  /// synthesized core, which ignores kOptionFixedDatapath).
  std::optional<Datapath> built_datapath;
  /// Maximum image size of the build (FDM_MAX_WIDTH / FDM_MAX_HEIGHT);
  /// 0: kMaxWidth / kMaxHeight. Larger parameter blocks hang the core (a
  /// bad parameter block); the model never computes beyond kMax*.
  int built_max_width = 0;
  int built_max_height = 0;
  /// false: the identification words are written as 0 (a bitstream built
  /// before they existed).
  bool identification = true;
};

struct ModelCounters {
  uint64_t runs_started = 0;
  uint64_t runs_completed = 0;  ///< ap_done raised
  uint64_t runs_aborted = 0;    ///< cut short by a reset
  uint64_t interrupts = 0;      ///< interrupt events delivered to the fd
  uint64_t resets = 0;
  uint64_t bus_errors = 0;  ///< pointer arguments outside the DMA buffer
  uint64_t bad_params = 0;  ///< parameter block the core cannot run
  uint64_t starts_while_busy = 0;
};

class DeviceModel : public DeviceIo {
 public:
  explicit DeviceModel(const DeviceModelOptions& options = DeviceModelOptions());
  ~DeviceModel() override;
  DeviceModel(const DeviceModel&) = delete;
  DeviceModel& operator=(const DeviceModel&) = delete;

  std::shared_ptr<SimulatedDmaBuffer> dma() const { return dma_; }

  /// The next `runs` runs get fault `f` (runs < 0: every run until cleared).
  void InjectFault(ModelFault f, int runs = 1);
  void ClearFaults();
  void set_isr_mode(IsrClearMode mode);
  ModelCounters counters() const;
  /// Waits until no run is executing on the model's thread (also aborted
  /// ones still computing). For tests.
  bool WaitQuiescent(double timeout_ms);

  std::string Describe() const override { return "device model"; }
  size_t WindowSize() const override { return 0x10000; }
  uint32_t Read32(uint32_t offset) override;
  void Write32(uint32_t offset, uint32_t value) override;
  int InterruptFd() const override { return driver_fd_; }
  bool ResetCore() override;
  bool CurrentInterruptCount(uint32_t* count) override;

 private:
  struct Job {
    uint64_t generation = 0;
    uint64_t args[regs::kNumArgs] = {};
    ModelFault fault = ModelFault::kNone;
  };

  void LaunchLocked();
  void CompleteLocked(bool set_done);
  void UpdateIrqLocked();
  void DrainArmsLocked();
  void WorkerLoop();
  void IrqLoop();
  void RunJob(const Job& job);
  bool WaitAbortedFor(uint64_t generation, double ms);

  DeviceModelOptions options_;
  std::shared_ptr<SimulatedDmaBuffer> dma_;

  mutable std::mutex mu_;
  std::condition_variable cv_;
  // Registers.
  bool ap_start_ = false;
  bool ap_done_ = false;
  bool ap_idle_ = true;
  bool ap_ready_ = false;
  bool auto_restart_ = false;
  uint32_t gie_ = 0;
  uint32_t ier_ = 0;
  uint32_t isr_ = 0;
  uint32_t arg_words_[regs::kNumArgs * 3] = {};
  // Interrupt (UIO side).
  bool armed_ = true;
  bool suppress_irq_ = false;
  bool extra_irq_ = false;
  uint32_t event_count_ = 0;
  // Runs.
  std::deque<ModelFault> faults_;
  ModelFault persistent_fault_ = ModelFault::kNone;
  uint64_t generation_ = 0;
  bool job_pending_ = false;
  bool job_running_ = false;
  Job pending_;
  bool shutdown_ = false;
  ModelCounters counters_;

  int driver_fd_ = -1;  ///< handed to the driver (UIO semantics)
  int model_fd_ = -1;   ///< the "kernel" end
  int stop_fd_ = -1;    ///< eventfd waking the irq thread at shutdown
  std::thread worker_;
  std::thread irq_thread_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_MODEL_H_
