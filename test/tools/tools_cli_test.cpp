// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Every shipped command-line tool answers --help with its usage and exit
// code 0, and rejects an unknown flag with exit code 2 and a message (the
// README's promise). The tools are built next to this test binary.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

namespace {

std::string SelfDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  std::string path(buf);
  return path.substr(0, path.rfind('/'));
}

struct ToolRun {
  int exit_code = -1;
  std::string output;
};

ToolRun RunTool(const std::string& command) {
  const std::string out_file = ::testing::TempDir() + "/tools_cli_out.txt";
  const int status = std::system((command + " > " + out_file + " 2>&1").c_str());
  ToolRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream f(out_file);
  std::stringstream s;
  s << f.rdbuf();
  r.output = s.str();
  return r;
}

class ToolCli : public ::testing::TestWithParam<const char*> {};

TEST_P(ToolCli, HelpExitsZeroAndUnknownFlagExitsTwo) {
  const std::string exe = SelfDir() + "/" + GetParam();
  if (access(exe.c_str(), X_OK) != 0) {
    GTEST_SKIP() << exe << " is not built next to the test";
  }
  const ToolRun help = RunTool(exe + " --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  EXPECT_NE(help.output.find("usage"), std::string::npos) << help.output;

  const ToolRun bad = RunTool(exe + " --no-such-flag-xyz");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
  EXPECT_FALSE(bad.output.empty());
}

INSTANTIATE_TEST_SUITE_P(AllTools, ToolCli,
                         ::testing::Values("render_dataset", "offline_mapper", "evaluate_depth",
                                           "keyframe_consistency", "euroc_to_tum", "tum_to_bag",
                                           "bag_to_tum", "benchmark_map_update", "fpga_selftest",
                                           "estimate_resources", "design_space"));

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
