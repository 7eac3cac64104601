// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// CreateBackend: names, the device model behind "device-model", the clear
// error of "fpga" without a board, "auto" falling back with a note.
#include <gtest/gtest.h>

#include <stdexcept>

#include "driver_test_util.h"
#include "fpga_depth_mapper/backend_factory.h"
#include "src/driver/fpga_backend.h"
#include "src/driver/sysfs.h"

namespace fdm {
namespace {

using testing_util::RandomInputs;
using testing_util::SameBytes;

bool BoardPresent() { return sysfs::Exists("/sys/class/uio/uio0/name"); }

TEST(BackendFactory, EmulationAndDeviceModelGiveTheSameBytes) {
  BackendOptions o;
  o.backend = "emulation";
  o.mode = EmulationMode::kParallel;
  o.threads = 2;
  std::string note;
  auto emu = CreateBackend(o, &note);
  EXPECT_NE(note.find("emulation"), std::string::npos);
  o.backend = "device-model";
  auto model = CreateBackend(o, &note);
  EXPECT_EQ(model->Name(), "device-model");
  EXPECT_NE(note.find("device model"), std::string::npos) << note;
  ASSERT_NE(dynamic_cast<FpgaBackend*>(model.get()), nullptr);
  o.mode = EmulationMode::kDataflow;
  auto model_top = CreateBackend(o, &note);
  EXPECT_NE(note.find("map_update_top"), std::string::npos) << note;

  const auto in = RandomInputs(64, 48, 12);
  std::vector<MapPoint> a(in.pixels()), b(in.pixels()), c(in.pixels());
  emu->Update(in.Request(), a.data());
  const MapUpdateResult r = model->Update(in.Request(), b.data());
  EXPECT_FALSE(r.fell_back) << r.note;
  EXPECT_EQ(r.backend, "device-model");
  EXPECT_FALSE(model_top->Update(in.Request(), c.data()).fell_back);
  EXPECT_TRUE(SameBytes(a, b));
  EXPECT_TRUE(SameBytes(a, c));
}

TEST(BackendFactory, UnknownNameIsInvalidArgument) {
  BackendOptions o;
  o.backend = "gpu";
  try {
    CreateBackend(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown backend 'gpu'"), std::string::npos);
  }
}

TEST(BackendFactory, FpgaWithoutBoardThrowsNamingTheDevice) {
  if (BoardPresent()) GTEST_SKIP() << "a UIO device exists here; this checks the no-board error";
  BackendOptions o;
  o.backend = "fpga";
  try {
    CreateBackend(o);
    FAIL();
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no UIO device named 'fdm_map_update'"), std::string::npos) << m;
    EXPECT_NE(m.find("/sys/class/uio"), std::string::npos) << m;
  }
}

TEST(BackendFactory, AutoWithoutBoardIsTheEmulationWithANote) {
  if (BoardPresent()) GTEST_SKIP() << "a UIO device exists here";
  BackendOptions o;
  o.backend = "auto";
  std::string note;
  auto b = CreateBackend(o, &note);
  EXPECT_EQ(dynamic_cast<FpgaBackend*>(b.get()), nullptr);
  EXPECT_NE(note.find("FPGA not used"), std::string::npos) << note;
  EXPECT_NE(note.find("running on the emulation"), std::string::npos) << note;
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
