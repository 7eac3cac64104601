// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A UIO device found by name (/sys/class/uio/uioN/name, as PYNQ's uio.py
// does): its register window (map0, mmap of /dev/uioN at offset 0) and its
// interrupt (the /dev/uioN file descriptor: read / write / poll). The sysfs
// and /dev roots are parameters so that tests run against a fake tree.
//
// The core's PL reset: if a second UIO device named "<name>_reset" exists
// (an AXI GPIO whose output 0 drives the accelerator's ap_rst_n), ResetCore()
// pulses it; otherwise the register protocol is all the driver has.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_UIO_DEVICE_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_UIO_DEVICE_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/driver/device_io.h"

namespace fdm {

struct UioPaths {
  std::string sysfs_root = "/sys/class/uio";
  std::string dev_root = "/dev";
};

struct UioInfo {
  std::string node;       ///< "uio0"
  int index = -1;         ///< 0
  std::string name;       ///< contents of .../uio0/name
  std::string sysfs_dir;  ///< .../uio0
  std::string dev_path;   ///< /dev/uio0
  uint64_t map_addr = 0;  ///< maps/map0/addr (0 if absent)
  size_t map_size = 0;    ///< maps/map0/size (0 if absent)
};

/// Every UIO device under paths.sysfs_root, sorted by index.
std::vector<UioInfo> ListUioDevices(const UioPaths& paths = UioPaths());

/// The UIO device called `name`; throws DeviceNotFoundError listing the
/// names found (or saying that there are no UIO devices at all).
UioInfo FindUioDevice(const std::string& name, const UioPaths& paths = UioPaths());

/// Suffix of the optional reset GPIO's UIO name.
constexpr const char* kUioResetSuffix = "_reset";

/// AXI GPIO registers used to pulse the reset (channel 1).
constexpr uint32_t kAxiGpioData = 0x0;
constexpr uint32_t kAxiGpioTri = 0x4;

class UioDevice : public DeviceIo {
 public:
  /// Finds `name`, opens its device file read/write and maps map0. Throws
  /// DeviceNotFoundError, DevicePermissionError (naming the udev rule) or
  /// DriverError. `min_window` is the smallest acceptable map0 size.
  static std::unique_ptr<UioDevice> Open(const std::string& name,
                                         const UioPaths& paths = UioPaths(),
                                         size_t min_window = 0x80);
  ~UioDevice() override;
  UioDevice(const UioDevice&) = delete;
  UioDevice& operator=(const UioDevice&) = delete;

  const UioInfo& info() const { return info_; }
  bool has_reset() const { return reset_ != nullptr; }
  /// Interrupt count as sysfs reports it (.../uioN/event).
  uint64_t SysfsEventCount() const;

  std::string Describe() const override;
  size_t WindowSize() const override { return map_size_; }
  uint32_t Read32(uint32_t offset) override;
  void Write32(uint32_t offset, uint32_t value) override;
  int InterruptFd() const override { return fd_; }
  bool ResetCore() override;
  bool CurrentInterruptCount(uint32_t* count) override;

 private:
  UioDevice(UioInfo info, size_t min_window);
  void CheckOffset(uint32_t offset) const;

  UioInfo info_;
  int fd_ = -1;
  volatile uint32_t* regs_ = nullptr;
  size_t map_size_ = 0;
  std::unique_ptr<UioDevice> reset_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_UIO_DEVICE_H_
