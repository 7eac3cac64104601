// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Every shipped command-line tool parses its command line the same way
// (tools/cli.h): --help prints the usage and exits 0; an unknown flag, a
// missing or bad value, or a missing required flag exits 2 with a message
// naming the flag (the README's and docs/bad_input.md's promise). The tools
// are built next to this test binary; nothing here reaches a tool's work
// (no input exists), so a parse that let a bad value through would show as
// exit 1 instead of 2.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tools/tool_test_util.h"

namespace {

using fdm::testing_util::RunTool;
using fdm::testing_util::ToolBuilt;
using fdm::testing_util::ToolRun;

struct BadCase {
  std::vector<std::string> args;
  std::string flag;  ///< the message must name it
};

struct ToolCase {
  const char* tool;
  std::vector<std::string> required;  ///< valid values of the required flags
  std::vector<BadCase> bad;           ///< appended to `required`
};

// Paths that cannot exist or be created.
std::string Missing(const std::string& leaf) { return "/proc/fdm_no_such_dir/" + leaf; }

std::vector<ToolCase> Cases() {
  const std::string in = Missing("input"), out = Missing("output");
  return {
      {"render_dataset",
       {"--scene", "room", "--out", out},
       {{{"--frames", "0"}, "--frames"},
        {{"--width", "abc"}, "--width"},
        {{"--supersample", "9"}, "--supersample"},
        {{"--start-time", "0"}, "--start-time"},
        {{"--pose-jitter", "0.3"}, "--pose-jitter"},
        {{"--noise", "nan"}, "--noise"}}},
      {"offline_mapper",
       {"--dataset", in, "--out", out},
       {{{"--threads", "-1"}, "--threads"},
        {{"--threads", "100000"}, "--threads"},
        {{"--mode", "fast"}, "--mode"},
        {{"--backend", "gpu"}, "--backend"},
        {{"--frames", "abc"}, "--frames"},
        {{"--downscale", "65"}, "--downscale"},
        {{"--init", "zero"}, "--init"},
        {{"--poses", "guess"}, "--poses"},
        {{"--device-model-datapath", "double"}, "--device-model-datapath"},
        {{"--refine-max-rotation", "0"}, "--refine-max-rotation"},
        {{"--seed", "-3"}, "--seed"},
        {{"--kf-dist-weight", "inf"}, "--kf-dist-weight"},
        {{"--poses", "track", "--init", "empty"}, "--poses"},
        {{"--init", "two-view"}, "--poses"},
        // The core's domains, at parse time (they were exit 1 after reading).
        {{"--two-view-min-flow", "0.6"}, "--two-view-min-flow"},
        {{"--two-view-max-homography-ratio", "0"}, "--two-view-max-homography-ratio"},
        {{"--two-view-pixel-sigma", "-1"}, "--two-view-pixel-sigma"},
        {{"--two-view-min-parallax", "-1"}, "--two-view-min-parallax"},
        {{"--refine-two-view-min-parallax", "-1"}, "--refine-two-view-min-parallax"},
        {{"--tracking-residual", "1e30"}, "--tracking-residual"}}},
      {"evaluate_depth",
       {"--result", in, "--dataset", in},
       {{{"--max-depth", "abc"}, "--max-depth"},
        {{"--tolerance", "-0.1"}, "--tolerance"},
        {{"--depth-scale", "0"}, "--depth-scale"}}},
      {"camera_info_yaml",
       {"--camera", in, "--out", out + ".yaml"},
       {{{"--camera-name"}, "--camera-name"}, {{"--sensor-yaml", in}, "--sensor-yaml"}}},
      {"evaluate_trajectory",
       {"--estimate", in, "--groundtruth", in},
       {{{"--tolerance", "nan"}, "--tolerance"}}},
      {"keyframe_consistency", {"--result", in}, {{{"--csv"}, "--csv"}}},
      {"euroc_to_tum",
       {"--euroc", in, "--out", out},
       {{{"--start", "-1"}, "--start"}, {{"--max-frames", "1.5"}, "--max-frames"}}},
      {"tum_to_bag",
       {"--dataset", in, "--out", out + ".bag"},
       {{{"--compression", "zip"}, "--compression"},
        {{"--tolerance", "-1"}, "--tolerance"},
        {{"--image-format", "gif"}, "--image-format"},
        {{"--jpeg-quality", "0"}, "--jpeg-quality"}}},
      {"bag_to_tum",
       {"--bag", in + ".bag", "--out", out},
       {{{"--pose-tolerance", "x"}, "--pose-tolerance"}}},
      {"add_poses_to_bag",
       {"--bag", in + ".bag", "--out", out + ".bag", "--tum", in},
       {{{"--max-gap", "-1"}, "--max-gap"},
        {{"--compression", "zip"}, "--compression"},
        {{"--sensor-yaml", in}, "--sensor-yaml"},
        {{"--euroc", in}, "--euroc"}}},
      {"benchmark_map_update",
       {"--dataset", in},
       {{{"--threads-list", "1,0"}, "--threads-list"},
        {{"--frame", "0"}, "--frame"},
        {{"--repeats", "two"}, "--repeats"}}},
      {"fpga_selftest",
       {},
       {{{"--repeat", "0"}, "--repeat"},
        {{"--backend", "gpu"}, "--backend"},
        {{"--mode", "fast"}, "--mode"},
        {{"--timeout-ms", "-5"}, "--timeout-ms"},
        {{"--inject-fault", "bogus"}, "--inject-fault"},
        {{"--inject-fault", "slow", "--backend", "emulation"}, "--inject-fault"},
        {{"--device-model-datapath", "double"}, "--device-model-datapath"},
        {{"--device-model-datapath", "float", "--backend", "emulation"},
         "--device-model-datapath"}}},
      {"estimate_resources",
       {},
       {{{"--max-size", "3y"}, "--max-size"},
        {{"--max-size", "1x1"}, "--max-size"},
        {{"--slow-ii", "0"}, "--slow-ii"},
        {{"--decoupling-depth", "-1"}, "--decoupling-depth"}}},
      {"design_space",
       {"--dataset", "a=" + in, "--out", out},
       {{{"--dataset", "noequals"}, "--dataset"},
        {{"--dataset", "a=" + in}, "--dataset"},  // NAME given twice
        {{"--threads", "0"}, "--threads"},
        {{"--frames", "x"}, "--frames"}}},
  };
}

class ToolCli : public ::testing::TestWithParam<ToolCase> {
 protected:
  void SetUp() override {
    if (!ToolBuilt(GetParam().tool)) GTEST_SKIP() << GetParam().tool << " is not built";
  }
};

TEST_P(ToolCli, HelpPrintsTheUsageAndExitsZero) {
  for (const char* help : {"--help", "-h"}) {
    const ToolRun r = RunTool(GetParam().tool, {help});
    EXPECT_EQ(r.exit_code, 0) << help << ": " << r.output;
    EXPECT_EQ(r.output.rfind(std::string("usage: ") + GetParam().tool, 0), 0u) << r.output;
    // Every flag the test below uses is documented.
    for (const BadCase& b : GetParam().bad) {
      EXPECT_NE(r.output.find(b.flag), std::string::npos) << b.flag << " not in\n" << r.output;
    }
  }
}

TEST_P(ToolCli, AnUnknownFlagExitsTwoNamingIt) {
  std::vector<std::string> args = GetParam().required;
  args.push_back("--no-such-flag-xyz");
  ToolRun r = RunTool(GetParam().tool, args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--no-such-flag-xyz"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("usage: "), std::string::npos) << r.output;
  // Named even when the required flags are missing too.
  r = RunTool(GetParam().tool, {"--no-such-flag-xyz"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--no-such-flag-xyz"), std::string::npos) << r.output;
  // A stray positional argument is unknown as well.
  args = GetParam().required;
  args.push_back("stray");
  r = RunTool(GetParam().tool, args);
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("stray"), std::string::npos) << r.output;
}

TEST_P(ToolCli, ABadValueExitsTwoNamingTheFlag) {
  for (const BadCase& b : GetParam().bad) {
    std::vector<std::string> args = GetParam().required;
    args.insert(args.end(), b.args.begin(), b.args.end());
    const ToolRun r = RunTool(GetParam().tool, args);
    EXPECT_EQ(r.exit_code, 2) << b.args[0] << ": " << r.output;
    EXPECT_NE(r.output.find(b.flag), std::string::npos) << r.output;
  }
}

TEST_P(ToolCli, AMissingRequiredFlagOrValueExitsTwoNamingTheFlag) {
  const std::vector<std::string>& required = GetParam().required;
  for (size_t i = 0; i < required.size(); i += 2) {
    std::vector<std::string> args;
    for (size_t j = 0; j < required.size(); j += 2) {
      if (j != i) args.insert(args.end(), {required[j], required[j + 1]});
    }
    ToolRun r = RunTool(GetParam().tool, args);
    EXPECT_EQ(r.exit_code, 2) << "without " << required[i] << ": " << r.output;
    EXPECT_NE(r.output.find(required[i]), std::string::npos) << r.output;
    // The flag without its value (last on the line).
    args.push_back(required[i]);
    r = RunTool(GetParam().tool, args);
    EXPECT_EQ(r.exit_code, 2) << required[i] << " without a value: " << r.output;
    EXPECT_NE(r.output.find(required[i]), std::string::npos) << r.output;
  }
}

// The parse lets good values through: the tool gets to its work and fails
// there on the missing input (1), or, with no required input, succeeds (0).
TEST_P(ToolCli, GoodValuesReachTheTool) {
  const ToolRun r = RunTool(GetParam().tool, GetParam().required);
  if (GetParam().required.empty()) {
    if (std::string(GetParam().tool) == "fpga_selftest") return;  // runs every vector: slow
    EXPECT_EQ(r.exit_code, 0) << r.output;
  } else {
    EXPECT_EQ(r.exit_code, 1) << r.output;
  }
}

INSTANTIATE_TEST_SUITE_P(AllTools, ToolCli, ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<ToolCase>& info) {
                           return std::string(info.param.tool);
                         });

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
