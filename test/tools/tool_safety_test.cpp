// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The tools never destroy data and never leave a partial file.
// offline_mapper and never leaves a partial file:
// it refuses to write into its input dataset or over a folder that is not
// its own earlier output, --force clears an earlier output completely, an
// unreadable frame is skipped (or fatal with --fail-on-bad-frame), SIGTERM
// and SIGINT write what was finished and exit 143 / 130, and a write failure
// (a file size limit standing in for a full disk) leaves no truncated file
// under a final name. tum_to_bag checks --compression before touching the
// output and writes the bag under a temporary name, so a failure leaves no
// valid-looking partial bag. Runs the tools built next to this test on a
// small rendered sequence.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "fpga_depth_mapper/atomic_file.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/map_io.h"
#include "tools/tool_test_util.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;
using testing_util::ReadFile;
using testing_util::RunLimits;
using testing_util::RunTool;
using testing_util::ToolBuilt;
using testing_util::ToolRun;

class OfflineMapperSafety : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = new std::string((fs::temp_directory_path() /
                             ("fdm_offline_safety_" + std::to_string(::getpid()))).string());
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    if (!ToolBuilt("render_dataset") || !ToolBuilt("offline_mapper")) return;
    const ToolRun r = RunTool("render_dataset", {"--scene", "room", "--frames", "40", "--width",
                                                 "160", "--height", "120", "--out", Dataset()});
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  static void TearDownTestSuite() {
    fs::remove_all(*root_);
    delete root_;
  }
  void SetUp() override {
    if (!ToolBuilt("render_dataset") || !ToolBuilt("offline_mapper")) {
      GTEST_SKIP() << "tools not built next to the test";
    }
  }
  static std::string Dataset() { return *root_ + "/dataset"; }
  static std::string Path(const std::string& name) { return *root_ + "/" + name; }
  static ToolRun Map(const std::string& dataset, const std::string& out,
                     std::vector<std::string> extra = {}, const RunLimits& limits = {}) {
    std::vector<std::string> args = {"--dataset", dataset, "--out", out, "--threads", "1",
                                     "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return RunTool("offline_mapper", args, limits);
  }
  static std::string* root_;
};
std::string* OfflineMapperSafety::root_ = nullptr;

std::vector<std::string> Listing(const std::string& folder) {
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(folder)) {
    files.push_back(fs::relative(e.path(), folder).string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Every file is complete: no temporary left, PNGs decode, the PLY holds as
// many bytes as its header says.
void ExpectOnlyCompleteFiles(const std::string& out) {
  for (const auto& e : fs::recursive_directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_FALSE(IsAtomicTemporaryName(name)) << e.path();
    if (e.path().extension() == ".png") {
      EXPECT_FALSE(cv::imread(e.path().string(), cv::IMREAD_UNCHANGED).empty()) << e.path();
    }
    if (name == "map.ply") {
      const PlyHeader h = ReadPlyHeader(e.path().string());
      EXPECT_EQ(fs::file_size(e.path()), h.data_offset + h.vertex_count * 20) << e.path();
    }
  }
}

TEST_F(OfflineMapperSafety, RefusesToWriteIntoTheInputDataset) {
  const std::string before_camera = ReadFile(Dataset() + "/camera.txt");
  const std::vector<std::string> before = Listing(Dataset());
  const ToolRun r = Map(Dataset(), Dataset());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("input dataset"), std::string::npos) << r.output;
  EXPECT_EQ(Listing(Dataset()), before);
  EXPECT_EQ(ReadFile(Dataset() + "/camera.txt"), before_camera);

  // A folder that contains the dataset (--force would remove it) is refused too.
  const ToolRun parent = Map(Dataset(), *root_, {"--force"});
  EXPECT_EQ(parent.exit_code, 2) << parent.output;
  EXPECT_EQ(Listing(Dataset()), before);
}

TEST_F(OfflineMapperSafety, RefusesAFolderThatIsNotItsOwnOutputEvenWithForce) {
  const std::string out = Path("foreign");
  fs::create_directories(out);
  WriteFileAtomically(out + "/notes.txt", "mine\n");
  for (const bool force : {false, true}) {
    const ToolRun r = Map(Dataset(), out, force ? std::vector<std::string>{"--force"}
                                                : std::vector<std::string>{});
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find("not an earlier output"), std::string::npos) << r.output;
    EXPECT_EQ(Listing(out), std::vector<std::string>{"notes.txt"});
  }
}

TEST_F(OfflineMapperSafety, ForceReplacesAnEarlierOutputCompletely) {
  const std::string out = Path("rerun");
  ToolRun r = Map(Dataset(), out, {"--frames", "12"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out + "/" + kOutputMarkerFile));
  EXPECT_TRUE(fs::exists(out + "/map.ply"));

  r = Map(Dataset(), out, {"--frames", "12"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--force"), std::string::npos) << r.output;

  WriteFileAtomically(out + "/depth/99999.000000.png", "stale");
  WriteFileAtomically(out + "/leftover.txt", "stale");
  r = Map(Dataset(), out, {"--frames", "12", "--force"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(out + "/depth/99999.000000.png"));
  EXPECT_FALSE(fs::exists(out + "/leftover.txt"));
  EXPECT_TRUE(fs::exists(out + "/" + kOutputMarkerFile));
  ExpectOnlyCompleteFiles(out);
}

TEST_F(OfflineMapperSafety, AnUnreadableFrameIsSkippedWithAWarningOrFatalOnRequest) {
  const std::string dataset = Path("bad_frame_dataset");
  fs::copy(Dataset(), dataset, fs::copy_options::recursive);
  // The 6th image of rgb.txt becomes garbage.
  std::vector<std::string> images;
  for (const auto& e : fs::directory_iterator(dataset + "/rgb")) images.push_back(e.path());
  std::sort(images.begin(), images.end());
  ASSERT_GT(images.size(), 6u);
  fs::remove(images[5]);
  WriteFileAtomically(images[5], "not a png");

  const ToolRun r = Map(dataset, Path("bad_frame_out"), {"--frames", "15"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("skipped"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("skipped_frames=1"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(Path("bad_frame_out") + "/map.ply"));

  const ToolRun fatal =
      Map(dataset, Path("bad_frame_fatal"), {"--frames", "15", "--fail-on-bad-frame"});
  EXPECT_EQ(fatal.exit_code, 1) << fatal.output;
  EXPECT_NE(fatal.output.find(images[5]), std::string::npos) << fatal.output;
}

class OfflineMapperSignal : public OfflineMapperSafety,
                            public ::testing::WithParamInterface<int> {};

TEST_P(OfflineMapperSignal, FinishesTheFrameWritesOutputsAndExits128PlusSignal) {
  const int sig = GetParam();
  const std::string out = Path("signal_" + std::to_string(sig));
  RunLimits limits;
  limits.signal = sig;
  limits.signal_after = "frame 12/";
  // Progress lines (not --quiet) tell the test how far the run is; the
  // dataflow mode on one thread leaves most of the frames to go.
  const ToolRun r = RunTool("offline_mapper", {"--dataset", Dataset(), "--out", out, "--threads",
                                               "1", "--mode", "dataflow", "--no-preview"},
                            limits);
  EXPECT_EQ(r.exit_code, 128 + sig) << r.output;
  EXPECT_NE(r.output.find("interrupted=1"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out + "/keyframes.txt"));
  EXPECT_TRUE(fs::exists(out + "/map.ply"));
  EXPECT_TRUE(fs::exists(out + "/stats.csv"));
  ExpectOnlyCompleteFiles(out);
  const PlyHeader h = ReadPlyHeader(out + "/map.ply");
  EXPECT_GT(h.vertex_count, 0);
}

INSTANTIATE_TEST_SUITE_P(Signals, OfflineMapperSignal, ::testing::Values(SIGINT, SIGTERM));

TEST_F(OfflineMapperSafety, AWriteFailureLeavesNoTruncatedFile) {
  const std::string out = Path("full_disk");
  RunLimits limits;
  limits.file_size_limit = 100000;  // depth PNGs fit, map.ply does not
  const ToolRun r = Map(Dataset(), out, {"--frames", "20"}, limits);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("File too large"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out + "/map.ply"));
  EXPECT_TRUE(fs::exists(out + "/keyframes.txt"));  // written as keyframes were finalized
  ExpectOnlyCompleteFiles(out);
}

TEST_F(OfflineMapperSafety, NoHardwareModelGivesTheSameMapsAndNoModelledTime) {
  const std::string with = Path("model_on"), without = Path("model_off");
  ToolRun r = Map(Dataset(), with, {"--frames", "12", "--no-preview"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = Map(Dataset(), without, {"--frames", "12", "--no-preview", "--no-hardware-model"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* name : {"map.ply", "keyframes.txt", "trajectory.txt"}) {
    EXPECT_EQ(ReadFile(with + "/" + name), ReadFile(without + "/" + name)) << name;
  }
  // stats.csv column 4 is modelled_hw_ms: positive with the model, 0 without.
  auto modelled = [](const std::string& csv) {
    std::vector<double> v;
    std::istringstream lines(csv);
    std::string line;
    std::getline(lines, line);  // header
    while (std::getline(lines, line)) {
      std::istringstream fields(line);
      std::string f;
      for (int i = 0; i < 4; ++i) std::getline(fields, f, ',');
      v.push_back(std::stod(f));
    }
    return v;
  };
  const std::vector<double> on = modelled(ReadFile(with + "/stats.csv"));
  const std::vector<double> off = modelled(ReadFile(without + "/stats.csv"));
  ASSERT_EQ(on.size(), off.size());
  ASSERT_FALSE(on.empty());
  for (size_t i = 0; i < on.size(); ++i) {
    EXPECT_GT(on[i], 0) << "update " << i;
    EXPECT_EQ(off[i], 0) << "update " << i;
  }
}

TEST_F(OfflineMapperSafety, ThreadsAboveTheCoreCountAreABadArgument) {
  const ToolRun r = RunTool("offline_mapper",
                            {"--dataset", Dataset(), "--out", Path("threads"), "--threads", "1000"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("cores"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(Path("threads")));
}

TEST_F(OfflineMapperSafety, EvaluateDepthWithNoValidPointIsAnError) {
  if (!ToolBuilt("evaluate_depth")) GTEST_SKIP() << "evaluate_depth not built";
  const std::string out = Path("no_points");
  ToolRun r = Map(Dataset(), out, {"--frames", "12", "--no-preview"});
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = RunTool("evaluate_depth", {"--result", out, "--dataset", Dataset(), "--no-panels"});
  ASSERT_EQ(r.exit_code, 0) << r.output;  // the real output scores
  // Every estimate unknown: nothing to score.
  for (const auto& e : fs::directory_iterator(out + "/depth")) {
    const cv::Mat d = ReadDepthPng(e.path().string());
    WriteDepthPng(e.path().string(), cv::Mat(d.size(), CV_32FC1, cv::Scalar(NAN)));
  }
  r = RunTool("evaluate_depth", {"--result", out, "--dataset", Dataset(), "--no-panels"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("0 valid points"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("median_rel_err=0.0"), std::string::npos) << r.output;
}

TEST_F(OfflineMapperSafety, FpgaSelftestWithoutABoardIsARuntimeError) {
  if (!ToolBuilt("fpga_selftest")) GTEST_SKIP() << "fpga_selftest not built";
  const ToolRun r = RunTool(
      "fpga_selftest", {"--backend", "fpga", "--uio-name", "fdm_no_such_device_xyz", "--manifest",
                        std::string(FDM_SOURCE_DIR) + "/test/golden/manifest.txt"});
  EXPECT_EQ(r.exit_code, 1) << r.output;  // the README's 0 / 1 / 2
}

TEST_F(OfflineMapperSafety, TumToBagChecksCompressionBeforeTouchingTheOutput) {
  if (!ToolBuilt("tum_to_bag")) GTEST_SKIP() << "tum_to_bag not built";
  const std::string bag = Path("typo.bag");
  WriteFileAtomically(bag, "an earlier bag");
  const ToolRun r =
      RunTool("tum_to_bag", {"--dataset", Dataset(), "--out", bag, "--compression", "zip"});
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("zip"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(bag), "an earlier bag");
}

TEST_F(OfflineMapperSafety, TumToBagLeavesNoPartialBagOnAWriteFailure) {
  if (!ToolBuilt("tum_to_bag")) GTEST_SKIP() << "tum_to_bag not built";
  const std::string folder = Path("bag_full_disk");
  fs::create_directories(folder);
  const std::string bag = folder + "/out.bag";
  WriteFileAtomically(bag, "an earlier bag");
  RunLimits limits;
  limits.file_size_limit = 200000;  // a few frames of 160x120
  const ToolRun r = RunTool("tum_to_bag", {"--dataset", Dataset(), "--out", bag}, limits);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_EQ(r.term_signal, 0) << r.output;
  EXPECT_NE(r.output.find("out.bag"), std::string::npos) << r.output;
  EXPECT_EQ(ReadFile(bag), "an earlier bag");  // the earlier file is untouched
  EXPECT_EQ(Listing(folder), std::vector<std::string>{"out.bag"});  // no temporary left
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
