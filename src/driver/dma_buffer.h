// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// A u-dma-buf buffer (https://github.com/ikwzm/udmabuf, README "sysfs"):
// /dev/<name> mapped cached (no O_SYNC) and, unless the buffer is
// dma_coherent, the cache handed between CPU and device with
// /sys/class/u-dma-buf/<name>/sync_for_device and sync_for_cpu. Each sync
// writes one value that carries its own range and direction, as the README
// documents: "0x%08X%08X" of (sync_offset, (sync_size & ~0xF) |
// (sync_direction << 2) | 1) — so syncs of different ranges never race on
// the shared sync_offset / sync_size files. Non-copyable RAII handle
// (unmaps and closes on destruction), like XRT's xrt::bo.
#ifndef FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_BUFFER_H_
#define FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_BUFFER_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "src/driver/device_io.h"

namespace fdm {

struct UdmabufPaths {
  std::string sysfs_root = "/sys/class/u-dma-buf";
  std::string dev_root = "/dev";
};

/// Physical alignment the accelerator's buffers need (m_axi bursts must not
/// cross 4 KiB boundaries; the driver places every buffer on a page).
constexpr uint64_t kDmaAlignment = 4096;

/// The value written to sync_for_cpu / sync_for_device for a range (README
/// format). The size is rounded up to a multiple of 16; offset and size
/// must fit 32 bits.
std::string EncodeUdmabufSync(uint64_t offset, uint64_t size, DmaDirection dir);

/// Names of the u-dma-buf devices under paths.sysfs_root.
std::vector<std::string> ListUdmabufDevices(const UdmabufPaths& paths = UdmabufPaths());

class DmaBuffer : public DmaMemory {
 public:
  /// Opens /dev/<name>, reads phys_addr, size, sync_mode and dma_coherent
  /// and maps the whole buffer. Throws DeviceNotFoundError (listing the
  /// buffers found), DevicePermissionError (naming the udev rule),
  /// DmaAlignmentError (phys_addr not kDmaAlignment-aligned) or DriverError.
  static std::unique_ptr<DmaBuffer> Open(const std::string& name,
                                         const UdmabufPaths& paths = UdmabufPaths());
  ~DmaBuffer() override;
  DmaBuffer(const DmaBuffer&) = delete;
  DmaBuffer& operator=(const DmaBuffer&) = delete;

  const std::string& name() const { return name_; }
  int sync_mode() const { return sync_mode_; }
  /// Number of sync writes done (sync_for_cpu + sync_for_device).
  uint64_t sync_writes() const { return sync_writes_; }

  std::string Describe() const override;
  uint8_t* data() override { return data_; }
  size_t size() const override { return size_; }
  uint64_t phys_addr() const override { return phys_addr_; }
  bool coherent() const override { return coherent_; }
  void SyncForDevice(size_t offset, size_t size, DmaDirection dir) override;
  void SyncForCpu(size_t offset, size_t size, DmaDirection dir) override;

 private:
  DmaBuffer() = default;
  void Sync(const char* attribute, size_t offset, size_t size, DmaDirection dir);

  std::string name_;
  std::string dev_path_;
  std::string sysfs_dir_;
  int fd_ = -1;
  uint8_t* data_ = nullptr;
  size_t size_ = 0;
  uint64_t phys_addr_ = 0;
  int sync_mode_ = -1;
  bool coherent_ = false;
  uint64_t sync_writes_ = 0;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_DRIVER_DMA_BUFFER_H_
