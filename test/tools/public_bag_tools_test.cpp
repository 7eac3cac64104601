// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Tools for the public datasets' bags (issue 22): camera_info_yaml writes a
// calibration file the node's ~camera_info_url reads, and refuses outputs
// that would destroy data; evaluate_trajectory refuses a degenerate
// (static) estimate or ground truth instead of printing nan with exit 0.
#include <fstream>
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

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
