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

unsigned long long Hex(const std::string& s) { return std::strtoull(s.c_str(), nullptr, 16); }

// hw/vivado's block design puts the blocks where the overlay says they are,
// routes the interrupt to the SPI the overlay names and gives every m_axi
// bundle of the kernel an HP port.
TEST(HwCollateral, VivadoBlockDesignMatchesTheOverlay) {
  const std::string tcl = ReadRepoFile("hw/vivado/zc706_block_design.tcl");
  const std::string dts = ReadRepoFile("hw/dts/fpga-depth-mapper.dtso");
  const BackendOptions o;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(tcl, m, std::regex("set ctrl_base (0x[0-9a-fA-F]+)")));
  const unsigned long long ctrl = Hex(m[1].str());
  ASSERT_TRUE(std::regex_search(tcl, m, std::regex("set gpio_base (0x[0-9a-fA-F]+)")));
  const unsigned long long gpio = Hex(m[1].str());
  ASSERT_TRUE(std::regex_search(tcl, m, std::regex("set range_64k 64K")));
  // The overlay's nodes: name@unit-address { ... reg = <base size>; }.
  auto node = [&](const std::string& name, unsigned long long* base, unsigned long long* size) {
    std::smatch n;
    ASSERT_TRUE(std::regex_search(
        dts, n, std::regex(name + "@([0-9a-fA-F]+) \\{[^}]*reg = <(0x[0-9a-fA-F]+) (0x[0-9a-fA-F]+)>")))
        << name;
    EXPECT_EQ(Hex(n[1].str()), Hex(n[2].str())) << name << ": unit address and reg";
    *base = Hex(n[2].str());
    *size = Hex(n[3].str());
  };
  unsigned long long dts_ctrl = 0, dts_ctrl_size = 0, dts_gpio = 0, dts_gpio_size = 0;
  node(o.uio_name, &dts_ctrl, &dts_ctrl_size);
  node(o.uio_name + kUioResetSuffix, &dts_gpio, &dts_gpio_size);
  EXPECT_EQ(ctrl, dts_ctrl);
  EXPECT_EQ(gpio, dts_gpio);
  EXPECT_EQ(dts_ctrl_size, 0x10000u);
  EXPECT_EQ(dts_gpio_size, 0x10000u);
  // The assignments use those variables, for the control block and the GPIO.
  EXPECT_NE(tcl.find("-offset $ctrl_base -range $range_64k"), std::string::npos);
  EXPECT_NE(tcl.find("-offset $gpio_base -range $range_64k"), std::string::npos);
  EXPECT_NE(tcl.find("map_update_top_0/s_axi_control/Reg"), std::string::npos);
  EXPECT_NE(tcl.find("fdm_reset_gpio/S_AXI/Reg"), std::string::npos);
  // Interrupt: IRQ_F2P[0] is GIC SPI 29; the overlay's <0 29 4> is SPI 29, level high.
  EXPECT_NE(tcl.find("irq_concat/In0"), std::string::npos);
  EXPECT_NE(tcl.find("[get_bd_pins ps7/IRQ_F2P]"), std::string::npos);
  EXPECT_NE(dts.find("interrupts = <0 29 4>"), std::string::npos);
  // Every m_axi bundle of the kernel has an HP port.
  const std::string top = ReadRepoFile("hw/kernel/map_update_top.cpp");
  const std::regex bundle_re("m_axi port = \\w+ offset = slave bundle = (\\w+)");
  int bundles = 0;
  for (auto it = std::sregex_iterator(top.begin(), top.end(), bundle_re);
       it != std::sregex_iterator(); ++it) {
    const std::string b = (*it)[1].str();
    EXPECT_TRUE(std::regex_search(tcl, std::regex("hp_of_bundle \\{[^}]*" + b + " S_AXI_HP[0-3]")))
        << "bundle " << b << " has no HP port";
    ++bundles;
  }
  EXPECT_GE(bundles, 4);
  // The GPIO reset takes the core's SmartConnects with it (the same net as
  // ap_rst_n), not only the core.
  EXPECT_NE(tcl.find("[get_bd_pins fdm_reset_and/Res] [get_bd_pins map_update_top_0/ap_rst_n]"),
            std::string::npos);
  EXPECT_NE(tcl.find("[get_bd_pins fdm_reset_and/Res] [get_bd_pins sc_$bundle/aresetn]"),
            std::string::npos);
  EXPECT_EQ(tcl.find("interconnect_aresetn] [get_bd_pins sc_"), std::string::npos);
  EXPECT_NE(tcl.find("NOT RUN HERE"), std::string::npos);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
