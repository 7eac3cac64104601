// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// UIO and u-dma-buf discovery, parsing, register mmap, cache-sync writes and
// error messages against a fake sysfs tree in a temp directory (regular
// files stand in for the /dev nodes). Also the interrupt channel's count
// bookkeeping on a socket pair.
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <functional>

#include "driver_test_util.h"
#include "src/driver/dma_buffer.h"
#include "src/driver/driver_error.h"
#include "src/driver/interrupt_channel.h"
#include "src/driver/register_map.h"
#include "src/driver/uio_device.h"

namespace fdm {
namespace {

using testing_util::TempDir;

void AddUio(const TempDir& t, int index, const std::string& name, const std::string& size_text,
            size_t dev_bytes) {
  const std::string node = "uio" + std::to_string(index);
  t.Write("sys/class/uio/" + node + "/name", name + "\n");
  t.Write("sys/class/uio/" + node + "/event", "0\n");
  if (!size_text.empty()) {
    t.Write("sys/class/uio/" + node + "/maps/map0/size", size_text + "\n");
    t.Write("sys/class/uio/" + node + "/maps/map0/addr", "0x43c00000\n");
  }
  if (dev_bytes > 0) t.Sized("dev/" + node, dev_bytes);
}

UioPaths FakeUio(const TempDir& t) {
  UioPaths p;
  p.sysfs_root = t.path() + "/sys/class/uio";
  p.dev_root = t.path() + "/dev";
  return p;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(no exception)";
}

TEST(UioDiscovery, FindsDeviceByNameAndParsesMap) {
  TempDir t;
  AddUio(t, 0, "axi-gpio", "0x1000", 0x1000);
  AddUio(t, 1, "fdm_map_update", "0x10000", 0x10000);
  AddUio(t, 10, "other", "0x1000", 0);
  const auto all = ListUioDevices(FakeUio(t));
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].node, "uio0");
  EXPECT_EQ(all[1].node, "uio1");
  EXPECT_EQ(all[2].node, "uio10");  // numeric, not lexical, order
  const UioInfo u = FindUioDevice("fdm_map_update", FakeUio(t));
  EXPECT_EQ(u.index, 1);
  EXPECT_EQ(u.map_size, 0x10000u);
  EXPECT_EQ(u.map_addr, 0x43c00000u);
  EXPECT_EQ(u.dev_path, t.path() + "/dev/uio1");
}

TEST(UioDiscovery, WrongNameListsTheNamesFound) {
  TempDir t;
  AddUio(t, 0, "axi-gpio", "0x1000", 0);
  AddUio(t, 3, "fdm_map_updat", "0x10000", 0);
  try {
    FindUioDevice("fdm_map_update", FakeUio(t));
    FAIL() << "no exception";
  } catch (const DeviceNotFoundError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no UIO device named 'fdm_map_update'"), std::string::npos) << m;
    EXPECT_NE(m.find("uio0 'axi-gpio'"), std::string::npos) << m;
    EXPECT_NE(m.find("uio3 'fdm_map_updat'"), std::string::npos) << m;
  }
}

TEST(UioDiscovery, NoUioAtAllSaysSo) {
  TempDir t;
  const std::string m = ErrorOf([&] { FindUioDevice("fdm_map_update", FakeUio(t)); });
  EXPECT_NE(m.find("there are no UIO devices under " + t.path() + "/sys/class/uio"),
            std::string::npos)
      << m;
  EXPECT_NE(m.find("generic-uio"), std::string::npos) << m;
}

TEST(UioDevice, MapsTheRegisterWindowAndWritesRegisters) {
  TempDir t;
  AddUio(t, 2, "fdm_map_update", "0x10000", 0x10000);
  auto dev = UioDevice::Open("fdm_map_update", FakeUio(t), regs::kWindowBytes);
  EXPECT_EQ(dev->WindowSize(), 0x10000u);
  EXPECT_FALSE(dev->has_reset());
  EXPECT_FALSE(dev->ResetCore());
  dev->Write32(regs::ArgLo(regs::Arg::kMapOut), 0x38001000u);
  dev->Write32(regs::ArgHi(regs::Arg::kMapOut), 0x1u);
  EXPECT_EQ(dev->Read32(regs::ArgLo(regs::Arg::kMapOut)), 0x38001000u);
  // The writes went through the shared mapping into the "device file".
  const std::string bytes = t.Read("dev/uio2");
  uint32_t lo, hi;
  std::memcpy(&lo, bytes.data() + regs::ArgLo(regs::Arg::kMapOut), 4);
  std::memcpy(&hi, bytes.data() + regs::ArgHi(regs::Arg::kMapOut), 4);
  EXPECT_EQ(lo, 0x38001000u);
  EXPECT_EQ(hi, 1u);
  EXPECT_EQ(dev->SysfsEventCount(), 0u);
  t.Write("sys/class/uio/uio2/event", "41\n");
  uint32_t count = 0;
  EXPECT_TRUE(dev->CurrentInterruptCount(&count));
  EXPECT_EQ(count, 41u);
  EXPECT_THROW(dev->Read32(0x10000), DriverError);
  EXPECT_THROW(dev->Write32(0x2, 0), DriverError);
  EXPECT_GE(dev->InterruptFd(), 0);
}

TEST(UioDevice, SecondOpenIsRefusedWhileTheFirstLives) {
  TempDir t;
  AddUio(t, 0, "fdm_map_update", "0x10000", 0x10000);
  auto first = UioDevice::Open("fdm_map_update", FakeUio(t));
  const std::string m = ErrorOf([&] { UioDevice::Open("fdm_map_update", FakeUio(t)); });
  EXPECT_NE(m.find("is in use by another driver instance"), std::string::npos) << m;
  first.reset();
  EXPECT_NO_THROW(UioDevice::Open("fdm_map_update", FakeUio(t)));
}

TEST(UioDevice, ResetGpioIsFoundAndPulsed) {
  TempDir t;
  AddUio(t, 0, "fdm_map_update", "0x10000", 0x10000);
  AddUio(t, 1, "fdm_map_update_reset", "0x1000", 0x1000);
  auto dev = UioDevice::Open("fdm_map_update", FakeUio(t));
  ASSERT_TRUE(dev->has_reset());
  EXPECT_TRUE(dev->ResetCore());
  const std::string gpio = t.Read("dev/uio1");
  uint32_t data, tri;
  std::memcpy(&data, gpio.data() + kAxiGpioData, 4);
  std::memcpy(&tri, gpio.data() + kAxiGpioTri, 4);
  EXPECT_EQ(tri, 0u);   // outputs
  EXPECT_EQ(data, 1u);  // reset released after the pulse
}

TEST(UioDevice, ErrorsNameTheProblem) {
  TempDir t;
  AddUio(t, 0, "no_map", "", 0);
  AddUio(t, 1, "tiny", "0x40", 0x40);
  AddUio(t, 2, "no_dev_node", "0x10000", 0);
  std::string m = ErrorOf([&] { UioDevice::Open("no_map", FakeUio(t)); });
  EXPECT_NE(m.find("maps/map0/size is missing"), std::string::npos) << m;
  m = ErrorOf([&] { UioDevice::Open("tiny", FakeUio(t), regs::kWindowBytes); });
  EXPECT_NE(m.find("maps 64 bytes"), std::string::npos) << m;
  EXPECT_NE(m.find("needs 128 bytes"), std::string::npos) << m;
  try {
    UioDevice::Open("no_dev_node", FakeUio(t));
    FAIL();
  } catch (const DeviceNotFoundError& e) {
    EXPECT_EQ(e.path(), t.path() + "/dev/uio2");
    EXPECT_EQ(e.errno_value(), ENOENT);
    EXPECT_NE(std::string(e.what()).find(t.path() + "/dev/uio2"), std::string::npos);
  }
}

TEST(DriverErrors, PermissionDeniedNamesDeviceFileAndUdevRule) {
  try {
    ThrowOpenError("UIO device 'fdm_map_update'", "/dev/uio0", EACCES);
    FAIL();
  } catch (const DevicePermissionError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("/dev/uio0"), std::string::npos) << m;
    EXPECT_NE(m.find("hw/udev/99-fpga-depth-mapper.rules"), std::string::npos) << m;
    EXPECT_NE(m.find("group 'fpga'"), std::string::npos) << m;
    EXPECT_EQ(e.errno_value(), EACCES);
  }
  // The real open() path when not root (root bypasses file modes).
  if (::geteuid() != 0) {
    TempDir t;
    AddUio(t, 0, "fdm_map_update", "0x10000", 0x10000);
    ::chmod((t.path() + "/dev/uio0").c_str(), 0);
    EXPECT_THROW(UioDevice::Open("fdm_map_update", FakeUio(t)), DevicePermissionError);
  }
}

// ---------------------------------------------------------------------------
// u-dma-buf

UdmabufPaths FakeUdmabuf(const TempDir& t) {
  UdmabufPaths p;
  p.sysfs_root = t.path() + "/sys/class/u-dma-buf";
  p.dev_root = t.path() + "/dev";
  return p;
}

void AddUdmabuf(const TempDir& t, const std::string& name, const std::string& phys, size_t size,
                bool coherent) {
  const std::string d = "sys/class/u-dma-buf/" + name + "/";
  t.Write(d + "phys_addr", phys + "\n");
  t.Write(d + "size", std::to_string(size) + "\n");
  t.Write(d + "sync_mode", "1\n");
  t.Write(d + "dma_coherent", coherent ? "1\n" : "0\n");
  t.Write(d + "sync_for_cpu", "");
  t.Write(d + "sync_for_device", "");
  t.Sized("dev/" + name, size);
}

TEST(Udmabuf, SyncValueEncodingFollowsTheReadme) {
  // "0x%08X%08X" of (offset, (size & ~0xF) | (direction << 2) | 1).
  EXPECT_EQ(EncodeUdmabufSync(0x1000, 0x100, DmaDirection::kToDevice), "0x0000100000000105");
  EXPECT_EQ(EncodeUdmabufSync(0, 0x10000, DmaDirection::kBidirectional), "0x0000000000010001");
  EXPECT_EQ(EncodeUdmabufSync(0x2000, 0x7, DmaDirection::kFromDevice), "0x0000200000000019");
  EXPECT_THROW(EncodeUdmabufSync(0x100000000ull, 16, DmaDirection::kToDevice), DriverError);
}

TEST(Udmabuf, OpensMapsAndSyncsThroughSysfs) {
  TempDir t;
  AddUdmabuf(t, "udmabuf0", "0x38000000", 1 << 20, false);
  auto b = DmaBuffer::Open("udmabuf0", FakeUdmabuf(t));
  EXPECT_EQ(b->phys_addr(), 0x38000000u);
  EXPECT_EQ(b->size(), 1u << 20);
  EXPECT_EQ(b->sync_mode(), 1);
  EXPECT_FALSE(b->coherent());
  b->data()[4096] = 0x5a;
  EXPECT_EQ(t.Read("dev/udmabuf0")[4096], 0x5a);  // the mapping is the device file
  b->SyncForDevice(0x1000, 0x100, DmaDirection::kToDevice);
  EXPECT_EQ(t.Read("sys/class/u-dma-buf/udmabuf0/sync_for_device"), "0x0000100000000105");
  b->SyncForCpu(0x3000, 0x40, DmaDirection::kFromDevice);
  EXPECT_EQ(t.Read("sys/class/u-dma-buf/udmabuf0/sync_for_cpu"), "0x0000300000000049");
  EXPECT_EQ(b->sync_writes(), 2u);
  EXPECT_THROW(b->SyncForCpu((1 << 20) - 16, 32, DmaDirection::kFromDevice), DriverError);
}

TEST(Udmabuf, SecondOpenIsRefusedWhileTheFirstLives) {
  TempDir t;
  AddUdmabuf(t, "udmabuf0", "0x38000000", 4096, false);
  auto first = DmaBuffer::Open("udmabuf0", FakeUdmabuf(t));
  EXPECT_THROW(DmaBuffer::Open("udmabuf0", FakeUdmabuf(t)), DriverError);
  first.reset();
  EXPECT_NO_THROW(DmaBuffer::Open("udmabuf0", FakeUdmabuf(t)));
}

TEST(Udmabuf, CoherentBufferNeedsNoSync) {
  TempDir t;
  AddUdmabuf(t, "udmabuf1", "0x3c000000", 65536, true);
  auto b = DmaBuffer::Open("udmabuf1", FakeUdmabuf(t));
  EXPECT_TRUE(b->coherent());
  b->SyncForDevice(0, 4096, DmaDirection::kToDevice);
  b->SyncForCpu(0, 4096, DmaDirection::kFromDevice);
  EXPECT_EQ(b->sync_writes(), 0u);
  EXPECT_EQ(t.Read("sys/class/u-dma-buf/udmabuf1/sync_for_device"), "");
}

TEST(Udmabuf, UnalignedPhysicalAddressIsRejected) {
  TempDir t;
  AddUdmabuf(t, "udmabuf0", "0x38000010", 1 << 20, false);
  try {
    DmaBuffer::Open("udmabuf0", FakeUdmabuf(t));
    FAIL();
  } catch (const DmaAlignmentError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("0x38000010"), std::string::npos) << m;
    EXPECT_NE(m.find("not aligned to 4096 bytes"), std::string::npos) << m;
  }
}

TEST(Udmabuf, MissingBufferListsTheBuffersFound) {
  TempDir t;
  AddUdmabuf(t, "udmabuf4", "0x38000000", 4096, false);
  std::string m = ErrorOf([&] { DmaBuffer::Open("udmabuf0", FakeUdmabuf(t)); });
  EXPECT_NE(m.find("no u-dma-buf buffer named 'udmabuf0'"), std::string::npos) << m;
  EXPECT_NE(m.find("found: 'udmabuf4'"), std::string::npos) << m;
  TempDir empty;
  m = ErrorOf([&] { DmaBuffer::Open("udmabuf0", FakeUdmabuf(empty)); });
  EXPECT_NE(m.find("there are no u-dma-buf buffers"), std::string::npos) << m;
}

TEST(Udmabuf, PhysicalAddressIsHexWithOrWithoutPrefix) {
  TempDir t;
  AddUdmabuf(t, "udmabuf0", "38000000", 4096, false);
  EXPECT_EQ(DmaBuffer::Open("udmabuf0", FakeUdmabuf(t))->phys_addr(), 0x38000000u);
}

TEST(Udmabuf, MalformedAttributeNamesFileAndText) {
  TempDir t;
  AddUdmabuf(t, "udmabuf0", "banana", 4096, false);
  const std::string m = ErrorOf([&] { DmaBuffer::Open("udmabuf0", FakeUdmabuf(t)); });
  EXPECT_NE(m.find("phys_addr holds 'banana', not a number"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------
// Interrupt channel on a socket pair (the "kernel" end written by hand).

TEST(InterruptChannel, ArmWaitCountAndMissedInterrupts) {
  int sv[2];
  ASSERT_EQ(::socketpair(AF_UNIX, SOCK_SEQPACKET, 0, sv), 0);
  InterruptChannel irq(sv[0], "test irq");
  irq.Arm();
  int32_t v = 0;
  ASSERT_EQ(::recv(sv[1], &v, sizeof(v), 0), 4);
  EXPECT_EQ(v, 1);  // re-arm is the int32 1

  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(irq.Wait(30).fired);
  const double ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(ms, 25.0);

  uint32_t count = 7;
  ASSERT_EQ(::send(sv[1], &count, 4, 0), 4);
  InterruptEvent ev = irq.Wait(100);
  EXPECT_TRUE(ev.fired);
  EXPECT_EQ(ev.count, 7u);
  EXPECT_EQ(ev.missed, 0u);  // the first count sets the reference
  count = 10;                // two interrupts nobody waited for
  ASSERT_EQ(::send(sv[1], &count, 4, 0), 4);
  ev = irq.Wait(100);
  EXPECT_EQ(ev.missed, 2u);
  EXPECT_EQ(irq.missed(), 2u);
  count = 11;
  ASSERT_EQ(::send(sv[1], &count, 4, 0), 4);
  count = 12;
  ASSERT_EQ(::send(sv[1], &count, 4, 0), 4);
  EXPECT_EQ(irq.DrainStale(), 2);
  EXPECT_EQ(irq.received(), 4u);
  EXPECT_EQ(irq.last_count(), 12u);
  ::close(sv[1]);
  EXPECT_THROW(irq.Wait(10), DriverError);  // hung up
  ::close(sv[0]);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
