// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "src/driver/dma_buffer.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <sstream>

#include "src/driver/driver_error.h"
#include "src/driver/sysfs.h"

namespace fdm {

std::string EncodeUdmabufSync(uint64_t offset, uint64_t size, DmaDirection dir) {
  const uint64_t rounded = (size + 15u) & ~uint64_t{15u};
  if (offset > 0xFFFFFFFFull || rounded > 0xFFFFFFF0ull) {
    std::ostringstream s;
    s << "u-dma-buf sync range offset " << offset << " size " << size
      << " does not fit the 32-bit sync_for_* encoding";
    throw DriverError(s.str(), "sync_for_*");
  }
  const uint32_t lo = static_cast<uint32_t>(rounded) | (static_cast<uint32_t>(dir) << 2) | 1u;
  char buf[32];
  std::snprintf(buf, sizeof(buf), "0x%08" PRIX32 "%08" PRIX32, static_cast<uint32_t>(offset), lo);
  return buf;
}

std::vector<std::string> ListUdmabufDevices(const UdmabufPaths& paths) {
  return sysfs::ListDir(paths.sysfs_root);
}

std::unique_ptr<DmaBuffer> DmaBuffer::Open(const std::string& name, const UdmabufPaths& paths) {
  std::unique_ptr<DmaBuffer> b(new DmaBuffer());
  b->name_ = name;
  b->sysfs_dir_ = paths.sysfs_root + "/" + name;
  b->dev_path_ = paths.dev_root + "/" + name;
  if (!sysfs::Exists(b->sysfs_dir_ + "/phys_addr")) {
    const std::vector<std::string> found = ListUdmabufDevices(paths);
    std::ostringstream s;
    s << "no u-dma-buf buffer named '" << name << "' (" << b->sysfs_dir_ << "/phys_addr missing)";
    if (found.empty()) {
      s << "; there are no u-dma-buf buffers under " << paths.sysfs_root
        << " (load the u-dma-buf module and the overlay hw/dts/fpga-depth-mapper.dtso)";
    } else {
      s << "; found:";
      for (const std::string& f : found) s << " '" << f << "'";
    }
    throw DeviceNotFoundError(s.str(), b->sysfs_dir_, ENODEV);
  }
  b->phys_addr_ = sysfs::ReadHex(b->sysfs_dir_ + "/phys_addr");
  b->size_ = sysfs::ReadNumber(b->sysfs_dir_ + "/size");
  if (sysfs::Exists(b->sysfs_dir_ + "/sync_mode")) {
    b->sync_mode_ = static_cast<int>(sysfs::ReadNumber(b->sysfs_dir_ + "/sync_mode"));
  }
  if (sysfs::Exists(b->sysfs_dir_ + "/dma_coherent")) {
    b->coherent_ = sysfs::ReadNumber(b->sysfs_dir_ + "/dma_coherent") != 0;
  }
  if (b->phys_addr_ % kDmaAlignment != 0) {
    std::ostringstream s;
    s << "u-dma-buf '" << name << "': physical address 0x" << std::hex << b->phys_addr_
      << " is not aligned to " << std::dec << kDmaAlignment
      << " bytes (the accelerator's m_axi bursts need page-aligned buffers; fix the "
         "reserved-memory region or the u-dma-buf node in the device tree)";
    throw DmaAlignmentError(s.str(), b->sysfs_dir_ + "/phys_addr");
  }
  if (b->size_ == 0) {
    throw DriverError("u-dma-buf '" + name + "' has size 0", b->sysfs_dir_ + "/size");
  }
  b->fd_ = ::open(b->dev_path_.c_str(), O_RDWR | O_CLOEXEC);
  if (b->fd_ < 0) ThrowOpenError("u-dma-buf '" + name + "'", b->dev_path_, errno);
  if (::flock(b->fd_, LOCK_EX | LOCK_NB) != 0) {
    throw DriverError("u-dma-buf '" + name + "' at " + b->dev_path_ +
                          " is in use by another driver instance (another node, offline_mapper "
                          "or fpga_selftest?)",
                      b->dev_path_, errno);
  }
  void* p = ::mmap(nullptr, b->size_, PROT_READ | PROT_WRITE, MAP_SHARED, b->fd_, 0);
  if (p == MAP_FAILED) {
    std::ostringstream s;
    s << "cannot mmap " << b->size_ << " bytes of u-dma-buf '" << name << "'";
    throw DriverError(s.str(), b->dev_path_, errno);
  }
  b->data_ = static_cast<uint8_t*>(p);
  return b;
}

DmaBuffer::~DmaBuffer() {
  if (data_ != nullptr) ::munmap(data_, size_);
  if (fd_ >= 0) ::close(fd_);
}

std::string DmaBuffer::Describe() const {
  std::ostringstream s;
  s << "u-dma-buf '" << name_ << "' (" << dev_path_ << ", " << size_ << " bytes at 0x" << std::hex
    << phys_addr_ << (coherent_ ? ", coherent" : ", non-coherent") << ")";
  return s.str();
}

void DmaBuffer::Sync(const char* attribute, size_t offset, size_t size, DmaDirection dir) {
  if (offset > size_ || size > size_ - offset) {
    std::ostringstream s;
    s << "sync range [" << offset << ", " << offset + size << ") outside the " << size_
      << "-byte u-dma-buf '" << name_ << "'";
    throw DriverError(s.str(), sysfs_dir_);
  }
  if (coherent_ || size == 0) return;
  const std::string path = sysfs_dir_ + "/" + attribute;
  try {
    sysfs::WriteString(path, EncodeUdmabufSync(offset, size, dir));
  } catch (const DriverError& e) {
    if (e.errno_value() == EACCES || e.errno_value() == EPERM) {
      ThrowOpenError("the cache-sync attribute of u-dma-buf '" + name_ + "'", path,
                     e.errno_value());
    }
    throw;
  }
  ++sync_writes_;
}

void DmaBuffer::SyncForDevice(size_t offset, size_t size, DmaDirection dir) {
  Sync("sync_for_device", offset, size, dir);
}

void DmaBuffer::SyncForCpu(size_t offset, size_t size, DmaDirection dir) {
  Sync("sync_for_cpu", offset, size, dir);
}

}  // namespace fdm
