// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Tools for the public datasets' bags (issue 22): camera_info_yaml writes a
// calibration file the node's ~camera_info_url reads, and refuses outputs
// that would destroy data; evaluate_trajectory refuses a degenerate
// (static) estimate or ground truth instead of printing nan with exit 0.
#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <camera_calibration_parsers/parse.h>
#include <gtest/gtest.h>

#include "tool_test_util.h"

namespace fdm {
namespace {

using testing_util::RunTool;
using testing_util::TempDir;
using testing_util::ToolBuilt;

void WriteText(const std::string& file, const std::string& text) { std::ofstream(file) << text; }

TEST(CameraInfoYaml, WritesWhatCameraCalibrationParsersReads) {
  if (!ToolBuilt("camera_info_yaml")) GTEST_SKIP() << "camera_info_yaml not built";
  TempDir dir("camera_info_yaml");
  WriteText(dir / "camera.txt", "458.654 457.296 367.215 248.375 752 480\n"
                                "-0.28340811 0.07395907 0.00019359 1.76187114e-05 0\n");
  const auto r = RunTool("camera_info_yaml", {"--camera", dir / "camera.txt", "--out",
                                              dir / "cam0.yaml", "--camera-name", "cam0"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::string name;
  sensor_msgs::CameraInfo info;
  ASSERT_TRUE(camera_calibration_parsers::readCalibration(dir / "cam0.yaml", name, info));
  EXPECT_EQ(name, "cam0");
  EXPECT_EQ(info.width, 752u);
  EXPECT_DOUBLE_EQ(info.K[0], 458.654);
  EXPECT_DOUBLE_EQ(info.K[5], 248.375);
  ASSERT_EQ(info.D.size(), 5u);
  EXPECT_DOUBLE_EQ(info.D[0], -0.28340811);

  // An existing output: only with --force; never a device or the input.
  const auto again = RunTool("camera_info_yaml", {"--camera", dir / "camera.txt", "--out",
                                                  dir / "cam0.yaml"});
  EXPECT_EQ(again.exit_code, 2) << again.output;
  EXPECT_NE(again.output.find("--force"), std::string::npos) << again.output;
  EXPECT_EQ(RunTool("camera_info_yaml",
                    {"--camera", dir / "camera.txt", "--out", dir / "cam0.yaml", "--force"})
                .exit_code,
            0);
  std::filesystem::create_directory(dir / "folder.yaml");
  const auto folder = RunTool("camera_info_yaml", {"--camera", dir / "camera.txt", "--out",
                                                   dir / "folder.yaml", "--force"});
  EXPECT_EQ(folder.exit_code, 2) << folder.output;
  EXPECT_NE(folder.output.find("not a regular file"), std::string::npos) << folder.output;
  EXPECT_TRUE(std::filesystem::is_directory(dir / "folder.yaml"));
  WriteText(dir / "in.yaml", "x: 1\n");
  const auto self = RunTool("camera_info_yaml",
                            {"--sensor-yaml", dir / "in.yaml", "--out", dir / "in.yaml", "--force"});
  EXPECT_EQ(self.exit_code, 2) << self.output;
  EXPECT_NE(self.output.find("is the input"), std::string::npos) << self.output;
}

TEST(EvaluateTrajectory, AStaticEstimateOrGroundTruthIsAnErrorNotNan) {
  if (!ToolBuilt("evaluate_trajectory")) GTEST_SKIP() << "evaluate_trajectory not built";
  TempDir dir("evaluate_trajectory");
  std::string moving, still;
  for (int i = 0; i < 10; ++i) {
    const double t = 100 + 0.1 * i;
    moving += std::to_string(t) + " " + std::to_string(0.05 * i) + " 0 " +
              std::to_string(0.01 * i * i) + " 0 0 0 1\n";
    still += std::to_string(t) + " 0 0 0 0 0 0 1\n";
  }
  WriteText(dir / "moving.txt", moving);
  WriteText(dir / "still.txt", still);
  const auto ok = RunTool("evaluate_trajectory",
                          {"--estimate", dir / "moving.txt", "--groundtruth", dir / "moving.txt"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  const auto est = RunTool("evaluate_trajectory",
                           {"--estimate", dir / "still.txt", "--groundtruth", dir / "moving.txt"});
  EXPECT_EQ(est.exit_code, 1) << est.output;
  EXPECT_NE(est.output.find("estimate is static"), std::string::npos) << est.output;
  EXPECT_EQ(est.output.find("nan"), std::string::npos) << est.output;
  const auto gt = RunTool("evaluate_trajectory",
                          {"--estimate", dir / "moving.txt", "--groundtruth", dir / "still.txt"});
  EXPECT_EQ(gt.exit_code, 1) << gt.output;
  EXPECT_NE(gt.output.find("ground truth is static"), std::string::npos) << gt.output;
}


TEST(Converters, OutputsThatWouldDestroyDataAreRefused) {
  for (const char* tool : {"tum_to_bag", "add_poses_to_bag", "bag_to_tum", "euroc_to_tum"}) {
    if (!ToolBuilt(tool)) GTEST_SKIP() << tool << " not built";
  }
  TempDir dir("converter_guards");
  // A small TUM-layout dataset (the guards act before it is read).
  std::filesystem::create_directories(dir / "ds/rgb");
  WriteText(dir / "ds/rgb.txt", "# rgb\n1.0 rgb/1.png\n");
  WriteText(dir / "ds/groundtruth.txt", "1.0 0 0 0 0 0 0 1\n");
  WriteText(dir / "ds/camera.txt", "525 525 319.5 239.5 640 480\n");
  const std::string rgb_before = "# rgb\n1.0 rgb/1.png\n";
  const auto read = [](const std::string& f) {
    std::ifstream in(f);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  ::mkfifo((dir / "fifo").c_str(), 0600);

  // tum_to_bag into the dataset (its own rgb.txt), onto a fifo or a folder.
  for (const std::string& out : {dir / "ds/rgb.txt", dir / "ds/new.bag", dir / "fifo", dir.path()}) {
    const auto r = RunTool("tum_to_bag", {"--dataset", dir / "ds", "--out", out});
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
    EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
  }
  EXPECT_EQ(read(dir / "ds/rgb.txt"), rgb_before);
  struct stat st {};
  ASSERT_EQ(::stat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the fifo was replaced";

  // add_poses_to_bag onto a fifo (as /dev/null) or its ground truth.
  WriteText(dir / "in.bag", "not a bag");
  for (const std::string& out : {dir / "fifo", dir / "ds/groundtruth.txt"}) {
    const auto r = RunTool("add_poses_to_bag", {"--bag", dir / "in.bag", "--out", out, "--tum",
                                                dir / "ds/groundtruth.txt"});
    EXPECT_EQ(r.exit_code, 2) << out << ": " << r.output;
  }
  ASSERT_EQ(::stat((dir / "fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
  EXPECT_EQ(read(dir / "ds/groundtruth.txt"), "1.0 0 0 0 0 0 0 1\n");

  // bag_to_tum over an existing dataset, or into the bag's own folder.
  auto r = RunTool("bag_to_tum", {"--bag", dir / "in.bag", "--out", dir / "ds"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("not an earlier output"), std::string::npos) << r.output;
  r = RunTool("bag_to_tum", {"--bag", dir / "in.bag", "--out", dir.path(), "--force"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("holds the input"), std::string::npos) << r.output;
  EXPECT_EQ(read(dir / "ds/rgb.txt"), rgb_before);

  // euroc_to_tum into its own input.
  std::filesystem::create_directories(dir / "euroc/mav0/cam0");
  r = RunTool("euroc_to_tum", {"--euroc", dir / "euroc", "--out", dir / "euroc/mav0/tum"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("input dataset"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir / "euroc/mav0/tum"));
}

TEST(EvaluateDepth, ATrackResultWithoutDepthScaleGetsAHint) {
  // It gave errors of an arbitrary scale with no word about it.
  if (!ToolBuilt("evaluate_depth")) GTEST_SKIP() << "evaluate_depth not built";
  TempDir dir("evaluate_depth_hint");
  std::filesystem::create_directories(dir / "result");
  std::filesystem::create_directories(dir / "ds");
  WriteText(dir / "result/keyframes.txt",
            "# keyframes\n10.0 depth/10.0.png 0 0 0 0 0 0 1\n");
  WriteText(dir / "ds/groundtruth.txt", "10.0 1.5 -0.3 0.8 0 0 0 1\n11.0 1.6 -0.3 0.8 0 0 0 1\n");
  auto r = RunTool("evaluate_depth", {"--result", dir / "result", "--dataset", dir / "ds",
                                      "--no-panels"});
  EXPECT_NE(r.output.find("--depth-scale"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("arbitrary"), std::string::npos) << r.output;
  r = RunTool("evaluate_depth", {"--result", dir / "result", "--dataset", dir / "ds",
                                 "--no-panels", "--depth-scale", "2"});
  EXPECT_EQ(r.output.find("arbitrary"), std::string::npos) << r.output;
}

TEST(ReplayProbe, ABadFlagExitsTwoNamingIt) {
  // It exited 106 (CLI11's code) without naming the flag.
  if (!ToolBuilt("replay_probe")) GTEST_SKIP() << "replay_probe not built";
  const auto r = RunTool("replay_probe", {"--out", "/tmp/unused", "--bogus-flag"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--bogus-flag"), std::string::npos) << r.output;
  const auto missing = RunTool("replay_probe", {});
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
  EXPECT_NE(missing.output.find("--out"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
