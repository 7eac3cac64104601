// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The shipped board collateral agrees with the driver's defaults: the
// device-tree overlay names the UIO node and the u-dma-buf the way
// BackendOptions expects, its buffer holds the largest image, and the udev
// rule grants the group access to exactly those devices.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "fpga_depth_mapper/backend_factory.h"
#include "src/driver/dma_layout.h"
#include "src/driver/driver_error.h"
#include "src/driver/uio_device.h"

namespace fdm {
namespace {

std::string ReadRepoFile(const std::string& rel) {
  std::ifstream f(std::string(FDM_SOURCE_DIR) + "/" + rel);
  EXPECT_TRUE(static_cast<bool>(f)) << rel;
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(HwCollateral, OverlayMatchesTheDriverDefaults) {
  const std::string dts = ReadRepoFile("hw/dts/fpga-depth-mapper.dtso");
  const BackendOptions o;
  EXPECT_NE(dts.find(o.uio_name + "@"), std::string::npos) << "UIO node named " << o.uio_name;
  EXPECT_NE(dts.find(o.uio_name + kUioResetSuffix + "@"), std::string::npos);
  EXPECT_NE(dts.find("compatible = \"generic-uio\""), std::string::npos);
  EXPECT_NE(dts.find("interrupts = <"), std::string::npos);
  EXPECT_NE(dts.find("device-name = \"" + o.udmabuf_name + "\""), std::string::npos);
  EXPECT_NE(dts.find("compatible = \"ikwzm,u-dma-buf\""), std::string::npos);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dts, m, std::regex("size = <(0x[0-9a-fA-F]+)>")));
  const unsigned long long size = std::strtoull(m[1].str().c_str(), nullptr, 16);
  EXPECT_GE(size, DmaBytesForMaxImage());
}

TEST(HwCollateral, UdevRuleCoversTheDevicesAndIsTheOneErrorsName) {
  const std::string rule = ReadRepoFile(kUdevRulePath);
  const BackendOptions o;
  EXPECT_NE(rule.find("SUBSYSTEM==\"uio\", ATTR{name}==\"" + o.uio_name + "\""), std::string::npos);
  EXPECT_NE(rule.find(o.uio_name + kUioResetSuffix), std::string::npos);
  EXPECT_NE(rule.find("SUBSYSTEM==\"u-dma-buf\""), std::string::npos);
  EXPECT_NE(rule.find("GROUP=\"fpga\""), std::string::npos);
  EXPECT_NE(rule.find("sync_for_cpu"), std::string::npos);
  EXPECT_NE(rule.find("sync_for_device"), std::string::npos);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
