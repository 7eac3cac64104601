// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The core's identification end to end through the tools (the driver's
// own tests are test/driver/core_identification_test.cpp): offline_mapper
// names the core of its device model and refuses one built for another
// datapath (as a board's bitstream would be refused); fpga_selftest prints
// the core and, without --datapath, skips the vectors of a datapath the core
// lacks, with --datapath refuses it. Runs the tools built next to this test.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tools/tool_test_util.h"

namespace fdm {
namespace {

using testing_util::RunTool;
using testing_util::TempDir;
using testing_util::ToolBuilt;
using testing_util::ToolRun;

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

std::string Manifest() { return std::string(FDM_SOURCE_DIR) + "/test/golden/manifest.txt"; }

TEST(CoreIdTools, OfflineMapperNamesTheCoreAndRefusesAnotherDatapath) {
  if (!ToolBuilt("render_dataset") || !ToolBuilt("offline_mapper")) {
    GTEST_SKIP() << "tools not built next to the test";
  }
  const TempDir dir("core_id_tools");
  const std::string dataset = dir / "dataset";
  ToolRun r = RunTool("render_dataset", {"--scene", "desk", "--frames", "3", "--width", "64",
                                         "--height", "48", "--out", dataset});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> common = {"--dataset", dataset, "--threads", "1",
                                           "--backend", "device-model", "--no-preview"};
  std::vector<std::string> args = common;
  args.insert(args.end(), {"--out", dir / "fixed_on_fixed", "--datapath", "fixed",
                           "--device-model-datapath", "fixed"});
  r = RunTool("offline_mapper", args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r.output, "core: fixed datapath, max ")) << r.output;

  args = common;
  args.insert(args.end(), {"--out", dir / "fixed_on_float", "--datapath", "fixed",
                           "--device-model-datapath", "float"});
  r = RunTool("offline_mapper", args);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "built with the float datapath, but the fixed datapath was asked for"))
      << r.output;

  args = {"--dataset", dataset, "--out", dir / "not_a_model", "--device-model-datapath", "float"};
  r = RunTool("offline_mapper", args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_TRUE(Has(r.output, "--device-model-datapath needs --backend device-model")) << r.output;
}

TEST(CoreIdTools, FpgaSelftestPrintsTheCoreAndSkipsOrRefusesAnotherDatapath) {
  if (!ToolBuilt("fpga_selftest")) GTEST_SKIP() << "fpga_selftest not built";
  const std::vector<std::string> common = {"--manifest", Manifest(), "--mode", "parallel",
                                           "--cases", "create_64x48,create_64x48_fixed"};
  std::vector<std::string> args = common;
  ToolRun r = RunTool("fpga_selftest", args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r.output, "core: float and fixed datapaths, max ")) << r.output;
  EXPECT_TRUE(Has(r.output, "ALL PASS: 2/2 vectors\n")) << r.output;

  args.insert(args.end(), {"--device-model-datapath", "float"});
  r = RunTool("fpga_selftest", args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(Has(r.output, "core: float datapath, max ")) << r.output;
  EXPECT_TRUE(Has(r.output, "SKIP create_64x48_fixed  the core computes the float datapath only"))
      << r.output;
  EXPECT_TRUE(Has(r.output, "ALL PASS: 1/1 vectors (1 of another datapath skipped)")) << r.output;

  args.insert(args.end(), {"--datapath", "fixed"});
  r = RunTool("fpga_selftest", args);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "built with the float datapath, but the fixed datapath was asked for"))
      << r.output;
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
