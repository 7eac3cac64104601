// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/uio_device.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "src/driver/driver_error.h"
#include "src/driver/sysfs.h"

namespace fdm {
namespace {

bool ParseUioNode(const std::string& node, int* index) {
  if (node.size() < 4 || node.compare(0, 3, "uio") != 0) return false;
  char* end = nullptr;
  const long v = std::strtol(node.c_str() + 3, &end, 10);
  if (*end != '\0' || v < 0) return false;
  *index = static_cast<int>(v);
  return true;
}

}  // namespace

std::vector<UioInfo> ListUioDevices(const UioPaths& paths) {
  std::vector<UioInfo> out;
  for (const std::string& node : sysfs::ListDir(paths.sysfs_root)) {
    UioInfo info;
    if (!ParseUioNode(node, &info.index)) continue;
    info.node = node;
    info.sysfs_dir = paths.sysfs_root + "/" + node;
    const std::string name_file = info.sysfs_dir + "/name";
    if (!sysfs::Exists(name_file)) continue;
    info.name = sysfs::ReadString(name_file);
    info.dev_path = paths.dev_root + "/" + node;
    const std::string map0 = info.sysfs_dir + "/maps/map0";
    if (sysfs::Exists(map0 + "/size")) info.map_size = sysfs::ReadHex(map0 + "/size");
    if (sysfs::Exists(map0 + "/addr")) info.map_addr = sysfs::ReadHex(map0 + "/addr");
    out.push_back(info);
  }
  std::sort(out.begin(), out.end(),
            [](const UioInfo& a, const UioInfo& b) { return a.index < b.index; });
  return out;
}

UioInfo FindUioDevice(const std::string& name, const UioPaths& paths) {
  const std::vector<UioInfo> all = ListUioDevices(paths);
  for (const UioInfo& u : all) {
    if (u.name == name) return u;
  }
  std::ostringstream s;
  if (all.empty()) {
    s << "no UIO device named '" << name << "': there are no UIO devices under " << paths.sysfs_root
      << " (load the bitstream and the device-tree overlay hw/dts/fpga-depth-mapper.dtso, "
         "and uio_pdrv_genirq with of_id=generic-uio)";
  } else {
    s << "no UIO device named '" << name << "' under " << paths.sysfs_root << "; found:";
    for (const UioInfo& u : all) s << " " << u.node << " '" << u.name << "'";
    s << " (set the device name parameter to one of these, or fix the overlay's node name)";
  }
  throw DeviceNotFoundError(s.str(), paths.sysfs_root + "/*/name", ENODEV);
}

std::unique_ptr<UioDevice> UioDevice::Open(const std::string& name, const UioPaths& paths,
                                           size_t min_window) {
  std::unique_ptr<UioDevice> dev(new UioDevice(FindUioDevice(name, paths), min_window));
  const std::string reset_name = name + kUioResetSuffix;
  for (const UioInfo& u : ListUioDevices(paths)) {
    if (u.name == reset_name) {
      dev->reset_.reset(new UioDevice(u, kAxiGpioTri + 4));
      break;
    }
  }
  return dev;
}

UioDevice::UioDevice(UioInfo info, size_t min_window) : info_(std::move(info)) {
  if (info_.map_size == 0) {
    throw DriverError("UIO device '" + info_.name + "' (" + info_.node +
                          ") has no register map: " + info_.sysfs_dir +
                          "/maps/map0/size is missing (the overlay's node needs a 'reg' entry)",
                      info_.sysfs_dir + "/maps/map0/size");
  }
  if (info_.map_size < min_window) {
    std::ostringstream s;
    s << "UIO device '" << info_.name << "' (" << info_.node << ") maps " << info_.map_size
      << " bytes but the accelerator's register window needs " << min_window << " bytes";
    throw DriverError(s.str(), info_.sysfs_dir + "/maps/map0/size");
  }
  fd_ = ::open(info_.dev_path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd_ < 0) ThrowOpenError("UIO device '" + info_.name + "'", info_.dev_path, errno);
  // One driver per core: a second process (or backend) would interleave
  // register writes and steal interrupts.
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    throw DriverError("UIO device '" + info_.name + "' at " + info_.dev_path +
                          " is in use by another driver instance (another node, offline_mapper "
                          "or fpga_selftest?)",
                      info_.dev_path, err);
  }
  void* p = ::mmap(nullptr, info_.map_size, PROT_READ | PROT_WRITE, MAP_SHARED, fd_, 0);
  if (p == MAP_FAILED) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    std::ostringstream s;
    s << "cannot mmap " << info_.map_size << " bytes of the register window of UIO device '"
      << info_.name << "'";
    throw DriverError(s.str(), info_.dev_path, err);
  }
  regs_ = static_cast<volatile uint32_t*>(p);
  map_size_ = info_.map_size;
}

UioDevice::~UioDevice() {
  if (regs_ != nullptr) ::munmap(const_cast<uint32_t*>(regs_), map_size_);
  if (fd_ >= 0) ::close(fd_);
}

uint64_t UioDevice::SysfsEventCount() const {
  return sysfs::ReadNumber(info_.sysfs_dir + "/event");
}

bool UioDevice::CurrentInterruptCount(uint32_t* count) {
  const std::string event = info_.sysfs_dir + "/event";
  if (!sysfs::Exists(event)) return false;
  *count = static_cast<uint32_t>(sysfs::ReadNumber(event));
  return true;
}

std::string UioDevice::Describe() const {
  return info_.node + " ('" + info_.name + "', " + info_.dev_path + ")";
}

void UioDevice::CheckOffset(uint32_t offset) const {
  if (offset % 4 != 0 || offset + 4 > map_size_) {
    std::ostringstream s;
    s << "register offset 0x" << std::hex << offset << " outside the 0x" << map_size_
      << "-byte window of " << Describe() << " (or not 4-aligned)";
    throw DriverError(s.str(), info_.dev_path);
  }
}

uint32_t UioDevice::Read32(uint32_t offset) {
  CheckOffset(offset);
  return regs_[offset / 4];
}

void UioDevice::Write32(uint32_t offset, uint32_t value) {
  CheckOffset(offset);
  regs_[offset / 4] = value;
}

bool UioDevice::ResetCore() {
  if (reset_ == nullptr) return false;
  reset_->Write32(kAxiGpioTri, 0u);   // channel 1 all outputs
  reset_->Write32(kAxiGpioData, 0u);  // ap_rst_n low
  std::this_thread::sleep_for(std::chrono::microseconds(10));
  reset_->Write32(kAxiGpioData, 1u);  // release
  return true;
}

}  // namespace fdm
