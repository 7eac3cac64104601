// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The ap_ctrl_hs protocol of the HLS s_axilite block on a DeviceIo
// (register offsets from register_map.h):
//   SetPointer() x6  write lo / hi words of each m_axi base address
//   Start()          check idle, clear stale interrupts, re-arm, enable the
//                    ap_done interrupt (IER, GIE), write ap_start
//   WaitDone()       the interrupt (UIO read with poll timeout) or polling of
//                    AP_CTRL; ap_done is clear-on-read, so every read of
//                    AP_CTRL latches it
//   Acknowledge()    clear the ISR (works for toggle-on-write and
//                    clear-on-read ISRs) and re-arm the interrupt
//   Reset()          interrupts off, auto_restart off, ISR clear, PL reset if
//                    the device has one, then wait for idle
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_ACCELERATOR_CONTROL_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_ACCELERATOR_CONTROL_H_

#include <cstdint>
#include <string>

#include "src/driver/device_io.h"
#include "src/driver/interrupt_channel.h"
#include "src/driver/register_map.h"

namespace fdm {

enum class WaitMode { kInterrupt, kPolling };

/// AP_CTRL decoded.
struct ControlStatus {
  uint32_t raw = 0;
  bool start = false;
  bool done = false;  ///< done seen on this read or latched by an earlier one
  bool idle = false;
  bool ready = false;
  bool auto_restart = false;
};

enum class WaitOutcome { kDone, kTimeout, kBadStatus };

struct WaitResult {
  WaitOutcome outcome = WaitOutcome::kTimeout;
  bool by_interrupt = false;      ///< the interrupt woke us
  bool missed_interrupt = false;  ///< done without its interrupt (or a count jump)
  uint32_t isr = 0;               ///< ISR when the wait ended
  ControlStatus status;           ///< AP_CTRL when the wait ended
  double waited_ms = 0;
  std::string detail;  ///< what was wrong (kTimeout / kBadStatus)
};

struct ControlCounters {
  uint64_t starts = 0;
  uint64_t done = 0;
  uint64_t timeouts = 0;
  uint64_t bad_status = 0;
  uint64_t interrupts = 0;         ///< interrupts received while waiting
  uint64_t missed_interrupts = 0;  ///< done seen without an interrupt, plus count jumps
  uint64_t stale_interrupts = 0;   ///< pending interrupts drained before a start
  uint64_t resets = 0;
  uint64_t pl_resets = 0;  ///< resets through the device's reset line
};

class AcceleratorControl {
 public:
  /// `io` must outlive this object.
  explicit AcceleratorControl(DeviceIo* io);
  AcceleratorControl(const AcceleratorControl&) = delete;
  AcceleratorControl& operator=(const AcceleratorControl&) = delete;

  /// Reads AP_CTRL (clears ap_done / ap_ready in the core) and latches done.
  ControlStatus ReadStatus();
  uint32_t ReadIsr();
  /// Writes the 64-bit address of one pointer argument (lo then hi word).
  void SetPointer(regs::Arg arg, uint64_t address);
  uint64_t ReadPointer(regs::Arg arg);
  /// Starts one run. Throws DeviceStatusError if the core is not idle.
  void Start(WaitMode mode);
  /// Waits until ap_done or the timeout. In interrupt mode the wait is cut in
  /// slices: between slices AP_CTRL is checked, so a lost interrupt costs at
  /// most one slice (and is counted). An interrupt with AP_CTRL not done is
  /// kBadStatus.
  WaitResult WaitDone(double timeout_ms);
  /// Clears the ISR and re-arms the interrupt after a run.
  void Acknowledge();
  /// Brings the core back to idle. Returns false if it is still not idle.
  bool Reset(double idle_timeout_ms = 20.0);

  const ControlCounters& counters() const { return counters_; }
  InterruptChannel& interrupt() { return irq_; }
  /// The mode Reset() assumes before the first Start() (polling: the
  /// interrupt fd is never touched, for a UIO node without an interrupt).
  void set_wait_mode(WaitMode mode) { mode_ = mode; }
  /// Slice of an interrupt wait between AP_CTRL checks.
  void set_lost_interrupt_check_ms(int ms) { slice_ms_ = ms; }

 private:
  void ClearIsr();

  DeviceIo* io_;
  InterruptChannel irq_;
  WaitMode mode_ = WaitMode::kInterrupt;
  bool running_ = false;
  bool done_latched_ = false;
  int slice_ms_ = 20;
  ControlCounters counters_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_ACCELERATOR_CONTROL_H_
