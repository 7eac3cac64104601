// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Waiting for the accelerator's interrupt on a UIO-semantics file
// descriptor (DeviceIo::InterruptFd): re-arm with write(1), wait with
// poll(timeout), read the 4-byte total interrupt count. A count that jumps
// by more than one since the last read means interrupts were delivered
// that nobody waited for (missed).
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_INTERRUPT_CHANNEL_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_INTERRUPT_CHANNEL_H_

#include <cstdint>
#include <string>

namespace fdm {

struct InterruptEvent {
  bool fired = false;   ///< an interrupt arrived before the timeout
  uint32_t count = 0;   ///< total interrupt count reported by the device
  uint32_t missed = 0;  ///< interrupts between the previous read and this one
};

class InterruptChannel {
 public:
  /// `fd` is not owned; `what` names the device in errors.
  InterruptChannel(int fd, std::string what);
  InterruptChannel(const InterruptChannel&) = delete;
  InterruptChannel& operator=(const InterruptChannel&) = delete;

  /// Re-enables the interrupt (write of the int32 1).
  void Arm();
  /// Waits up to timeout_ms (poll) for an interrupt and reads its count.
  InterruptEvent Wait(int timeout_ms);
  /// Consumes interrupts already pending (without waiting); returns how many
  /// reads found one (stale events from an earlier run).
  int DrainStale();
  /// Sets the reference count (the device's count now) before the first read.
  void SetReference(uint32_t count) {
    last_count_ = count;
    have_count_ = true;
  }
  /// Last count read from the device.
  uint32_t last_count() const { return last_count_; }
  /// Interrupts received (reads that returned a count) and missed (count jumps).
  uint64_t received() const { return received_; }
  uint64_t missed() const { return missed_; }

 private:
  InterruptEvent ReadCount();

  int fd_;
  std::string what_;
  bool have_count_ = false;
  uint32_t last_count_ = 0;
  uint64_t received_ = 0;
  uint64_t missed_ = 0;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_INTERRUPT_CHANNEL_H_
