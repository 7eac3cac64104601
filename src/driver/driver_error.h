// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The driver's exception family. Every error names the device or file it
// concerns, carries errno where a system call failed, and says how to fix
// it where the fix is known (udev rule, device tree, buffer size).
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_DRIVER_ERROR_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_DRIVER_ERROR_H_

#include <cstddef>
#include <stdexcept>
#include <string>

namespace fdm {

/// The udev rule shipped with the package that grants the "fpga" group
/// access to the UIO and u-dma-buf devices (named in permission errors).
constexpr const char* kUdevRulePath = "hw/udev/99-fpga-depth-mapper.rules";

/// Base of the family: what failed, on which path, with which errno (0 if
/// no system call failed).
class DriverError : public std::runtime_error {
 public:
  DriverError(const std::string& what, const std::string& path, int errno_value = 0);
  const std::string& path() const { return path_; }
  int errno_value() const { return errno_value_; }

 private:
  std::string path_;
  int errno_value_;
};

/// No device of that name (UIO or u-dma-buf); the message lists the names found.
class DeviceNotFoundError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// open() refused with EACCES/EPERM; the message names the device file and the udev rule.
class DevicePermissionError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// The DMA buffer cannot hold the buffers of the requested image size.
class DmaBufferTooSmallError : public DriverError {
 public:
  DmaBufferTooSmallError(const std::string& what, const std::string& path, size_t needed,
                         size_t available)
      : DriverError(what, path), needed_(needed), available_(available) {}
  size_t needed() const { return needed_; }
  size_t available() const { return available_; }

 private:
  size_t needed_;
  size_t available_;
};

/// A physical address is not aligned as the accelerator's m_axi ports need.
class DmaAlignmentError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// The accelerator did not finish within the timeout.
class DeviceTimeoutError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// The accelerator reported a state the protocol does not allow, or its
/// output failed the sanity check.
class DeviceStatusError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// The core is not the build the driver needs (its identification words,
/// core_identification.h: another datapath or maximum image size, or none).
class CoreMismatchError : public DriverError {
 public:
  using DriverError::DriverError;
};

/// Throws the right DriverError subclass for a failed open() of `path`
/// (errno `err`), naming the device file, the udev rule on EACCES/EPERM,
/// and `what_device` ("UIO device 'fdm_map_update'").
[[noreturn]] void ThrowOpenError(const std::string& what_device, const std::string& path, int err);

/// "<strerror> (errno N)".
std::string ErrnoText(int err);

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_DRIVER_ERROR_H_
