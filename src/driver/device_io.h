// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The two small interfaces the driver talks to, implemented both by the
// real board (UioDevice, DmaBuffer) and by the device model (DeviceModel,
// SimulatedDmaBuffer), so every line above them runs the same code here and
// on a Zynq.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_IO_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_IO_H_

#include <cstddef>
#include <cstdint>
#include <string>

namespace fdm {

/// The accelerator's register window and interrupt.
class DeviceIo {
 public:
  virtual ~DeviceIo() = default;
  /// "uio0 (fdm_map_update)" / "device model".
  virtual std::string Describe() const = 0;
  /// Bytes of the mapped register window.
  virtual size_t WindowSize() const = 0;
  /// 32-bit register access at a byte offset (4-aligned, < WindowSize()).
  virtual uint32_t Read32(uint32_t offset) = 0;
  virtual void Write32(uint32_t offset, uint32_t value) = 0;
  /// A file descriptor with UIO semantics: poll() says POLLIN when an
  /// interrupt happened, read() of 4 bytes returns the total interrupt count,
  /// write() of the int32 1 re-enables (re-arms) the interrupt. The
  /// interrupt is disabled after each delivery until re-armed.
  virtual int InterruptFd() const = 0;
  /// The interrupt count so far as the kernel side knows it (UIO: sysfs
  /// .../event), so that a jump is seen already at the first interrupt read.
  /// False if unknown.
  virtual bool CurrentInterruptCount(uint32_t* count) {
    (void)count;
    return false;
  }
  /// Resets the core (PL reset of the accelerator). Returns false if this
  /// device has no way to reset the core beyond the register protocol.
  virtual bool ResetCore() = 0;
};

/// Transfer direction of a cache sync (u-dma-buf's sync_direction).
enum class DmaDirection : int {
  kBidirectional = 0,
  kToDevice = 1,    ///< the device reads the range
  kFromDevice = 2,  ///< the device writes the range
};

/// A physically contiguous DMA buffer mapped into this process.
class DmaMemory {
 public:
  virtual ~DmaMemory() = default;
  virtual std::string Describe() const = 0;
  /// CPU view of the buffer.
  virtual uint8_t* data() = 0;
  virtual size_t size() const = 0;
  /// Bus address of byte 0 as the accelerator sees it.
  virtual uint64_t phys_addr() const = 0;
  /// True if hardware keeps CPU caches coherent (ACP / dma-coherent); the
  /// syncs are then no-ops.
  virtual bool coherent() const = 0;
  /// Hands [offset, offset+size) to the device: the CPU's writes become
  /// visible to it (cache clean for kToDevice / kBidirectional).
  virtual void SyncForDevice(size_t offset, size_t size, DmaDirection dir) = 0;
  /// Hands [offset, offset+size) back to the CPU: the device's writes become
  /// visible to it (cache invalidate for kFromDevice / kBidirectional).
  virtual void SyncForCpu(size_t offset, size_t size, DmaDirection dir) = 0;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_DEVICE_IO_H_
