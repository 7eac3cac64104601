// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/depth_evaluation.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "fpga_depth_mapper/dataset.h"
#include "tool_test_util.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;
const float kNaN = std::numeric_limits<float>::quiet_NaN();

using testing_util::ErrorOf;
using testing_util::TempDir;

// ---- EvaluateDepth on hand-made maps ----

TEST(EvaluateDepth, HalfDenseTwoPercentError) {
  cv::Mat gt(20, 30, CV_32FC1), est(20, 30, CV_32FC1, cv::Scalar(kNaN));
  for (int y = 0; y < gt.rows; ++y) {
    for (int x = 0; x < gt.cols; ++x) {
      gt.at<float>(y, x) = 0.5f + 0.1f * x + 0.03f * y;
      if (x < gt.cols / 2) est.at<float>(y, x) = gt.at<float>(y, x) * 1.02f;
    }
  }
  const DepthErrorStats s = EvaluateDepth(est, gt);
  EXPECT_EQ(s.total_pixels, 600);
  EXPECT_EQ(s.estimated_pixels, 300);
  EXPECT_EQ(s.gt_pixels, 600);
  EXPECT_EQ(s.points, 300);
  EXPECT_DOUBLE_EQ(s.density, 0.5);
  EXPECT_NEAR(s.median_rel_error, 0.02, 1e-6);
  EXPECT_NEAR(s.mean_rel_error, 0.02, 1e-6);
  EXPECT_DOUBLE_EQ(s.within5, 1.0);
  EXPECT_DOUBLE_EQ(s.within10, 1.0);
}

TEST(EvaluateDepth, MixedErrorsAndInvalidPixels) {
  // Eight compared pixels with known errors (under- and over-estimates),
  // then: estimate without GT, GT without estimate, estimate 0, estimate inf.
  const double errors[8] = {0.0, 0.01, 0.03, 0.04, 0.06, 0.08, 0.12, 0.50};
  cv::Mat gt(1, 12, CV_32FC1, cv::Scalar(2.0f)), est(1, 12, CV_32FC1);
  for (int i = 0; i < 8; ++i) {
    est.at<float>(0, i) = static_cast<float>(2.0 * (1.0 + (i % 2 ? errors[i] : -errors[i])));
  }
  est.at<float>(0, 8) = 3.0f;
  gt.at<float>(0, 8) = kNaN;
  est.at<float>(0, 9) = kNaN;
  est.at<float>(0, 10) = 0.0f;
  est.at<float>(0, 11) = std::numeric_limits<float>::infinity();
  const DepthErrorStats s = EvaluateDepth(est, gt);
  EXPECT_EQ(s.total_pixels, 12);
  EXPECT_EQ(s.estimated_pixels, 9);
  EXPECT_EQ(s.gt_pixels, 11);
  EXPECT_EQ(s.points, 8);
  EXPECT_DOUBLE_EQ(s.density, 0.75);
  EXPECT_NEAR(s.median_rel_error, 0.05, 1e-6);  // (0.04 + 0.06) / 2
  EXPECT_NEAR(s.mean_rel_error, 0.84 / 8, 1e-6);
  EXPECT_DOUBLE_EQ(s.within5, 0.5);
  EXPECT_DOUBLE_EQ(s.within10, 0.75);

  const cv::Mat err = RelativeErrorMap(est, gt);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(err.at<float>(0, i), errors[i], 1e-6) << i;
  for (int i = 8; i < 12; ++i) EXPECT_TRUE(std::isnan(err.at<float>(0, i))) << i;
}

TEST(EvaluateDepth, OddCountMedianAndNothingCompared) {
  cv::Mat gt(1, 3, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat est = (cv::Mat_<float>(1, 3) << 1.3f, 1.01f, 0.9f);
  EXPECT_NEAR(EvaluateDepth(est, gt).median_rel_error, 0.1, 1e-6);

  const cv::Mat none(4, 4, CV_32FC1, cv::Scalar(kNaN));
  const DepthErrorStats s = EvaluateDepth(none, cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0f)));
  EXPECT_EQ(s.gt_pixels, 16);
  EXPECT_EQ(s.points, 0);
  EXPECT_EQ(s.density, 0.0);
  // Nothing scored: the errors are unknown, not 0.
  EXPECT_TRUE(std::isnan(s.median_rel_error));
  EXPECT_TRUE(std::isnan(s.mean_rel_error));
  EXPECT_TRUE(std::isnan(s.within10));
}

TEST(EvaluateDepth, PooledMedianIsOverAllPoints) {
  cv::Mat gt_a(1, 3, CV_32FC1, cv::Scalar(1.0f)), est_a(1, 3, CV_32FC1, cv::Scalar(1.01f));
  cv::Mat gt_b(1, 2, CV_32FC1, cv::Scalar(1.0f));
  cv::Mat est_b = (cv::Mat_<float>(1, 2) << 1.2f, kNaN);
  DepthErrorAccumulator a, b;
  a.Add(est_a, gt_a);
  b.Add(est_b, gt_b);
  a.Merge(b);
  const DepthErrorStats s = a.Stats();
  EXPECT_EQ(s.points, 4);
  EXPECT_EQ(s.total_pixels, 5);
  EXPECT_DOUBLE_EQ(s.density, 0.8);
  EXPECT_NEAR(s.median_rel_error, 0.01, 1e-6);  // not the mean of the medians (0.105)
  EXPECT_NEAR(s.mean_rel_error, (3 * 0.01 + 0.2) / 4, 1e-6);
  EXPECT_DOUBLE_EQ(s.within5, 0.75);
}

TEST(EvaluateDepth, RejectsSizeAndTypeMismatch) {
  const cv::Mat a(10, 10, CV_32FC1, cv::Scalar(1.0f)), b(10, 11, CV_32FC1, cv::Scalar(1.0f));
  const std::string msg = ErrorOf([&] { EvaluateDepth(a, b); });
  EXPECT_NE(msg.find("10x10"), std::string::npos) << msg;
  EXPECT_NE(msg.find("11x10"), std::string::npos) << msg;
  EXPECT_THROW(EvaluateDepth(a, cv::Mat(10, 10, CV_16UC1)), EvaluationError);
}

// ---- result folders ----

constexpr int kW = 40, kH = 30;

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = c.fy = 35.0;
  c.cx = 19.5;
  c.cy = 14.5;
  c.width = kW;
  c.height = kH;
  return c;
}

/// GT depth of frame i on the 1/5000 m grid (exactly representable in the PNG).
cv::Mat GtDepth(int i) {
  cv::Mat d(kH, kW, CV_32FC1);
  for (int y = 0; y < kH; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int units = 5000 + 200 * x + 50 * y + 1000 * i;  // 1 .. 3.5 m
      d.at<float>(y, x) = static_cast<float>(units / kTumDepthScale);
    }
  }
  d.at<float>(0, 0) = kNaN;  // one unknown GT pixel
  return d;
}

double Stamp(int i) { return 100.0 + 0.1 * i; }

/// Dataset of 4 frames with GT depth, written by the real TumWriter.
void WriteDataset(const std::string& dir) {
  TumWriter w(dir, TestCamera(), "depth evaluation test");
  for (int i = 0; i < 4; ++i) {
    cv::Mat img(kH, kW, CV_8UC1);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x)
        img.at<uchar>(y, x) = static_cast<uchar>((x * 7 + y * 3 + i) % 256);
    }
    Pose p = Pose::Identity();
    p.translation() << 0.1 * i, 0, 0;
    w.AddFrame(Stamp(i), img, p, GtDepth(i));
  }
  w.Close();
}

/// Estimate: GT * 1.02 on the left half, unknown on the right half.
cv::Mat Estimate(int i) {
  cv::Mat est = GtDepth(i), out(kH, kW, CV_32FC1, cv::Scalar(kNaN));
  est(cv::Rect(0, 0, kW / 2, kH)).copyTo(out(cv::Rect(0, 0, kW / 2, kH)));
  out *= 1.02;
  return out;
}

/// offline_mapper-style result folder with keyframes at the given frames
/// (plus one keyframe at a time without ground truth if `extra`).
void WriteResult(const std::string& dir, const std::vector<int>& frames, bool extra) {
  fs::create_directories(dir + "/depth");
  WriteCameraFile(dir + "/camera.txt", TestCamera());
  std::ofstream kf(dir + "/keyframes.txt");
  kf << "# timestamp depth tx ty tz qx qy qz qw\n";
  for (int i : frames) {
    const std::string ts = FormatTimestamp(Stamp(i));
    WriteDepthPng(dir + "/depth/" + ts + ".png", Estimate(i));
    kf << ts << " depth/" << ts << ".png " << 0.1 * i << " 0 0 0 0 0 1\n";
  }
  if (extra) {
    const std::string ts = FormatTimestamp(500.0);
    WriteDepthPng(dir + "/depth/" + ts + ".png", Estimate(0));
    kf << ts << " depth/" << ts << ".png 0 0 0 0 0 0 1\n";
  }
}

TEST(EvaluateResultFolder, KnownErrorPerKeyframeAndPooled) {
  TempDir tmp;
  WriteDataset(tmp / "dataset");
  WriteResult(tmp / "result", {0, 2}, /*extra=*/true);
  EvaluationOptions options;
  options.panel_dir = tmp / "panels";
  size_t progress_calls = 0;
  options.progress = [&](size_t, size_t total) {
    ++progress_calls;
    EXPECT_EQ(total, 3u);
  };
  const ResultEvaluation e = EvaluateResultFolder(tmp / "result", tmp / "dataset", options);
  EXPECT_EQ(progress_calls, 3u);
  ASSERT_EQ(e.keyframes.size(), 2u);
  ASSERT_EQ(e.skipped.size(), 1u);
  EXPECT_NE(e.skipped[0].find("500.000000"), std::string::npos) << e.skipped[0];
  const int n = kW * kH;
  for (size_t k = 0; k < 2; ++k) {
    const KeyframeEvaluation& ke = e.keyframes[k];
    EXPECT_DOUBLE_EQ(ke.timestamp, Stamp(static_cast<int>(2 * k)));
    EXPECT_DOUBLE_EQ(ke.gt_timestamp, ke.timestamp);
    // Left half minus the unknown GT pixel at (0,0), which has no estimate either.
    EXPECT_EQ(ke.stats.points, n / 2 - 1);
    EXPECT_EQ(ke.stats.estimated_pixels, n / 2 - 1);
    EXPECT_EQ(ke.stats.gt_pixels, n - 1);
    EXPECT_NEAR(ke.stats.density, (n / 2 - 1.0) / n, 1e-12);
    // The estimate is quantised to 1/5000 m: 0.02 +- 0.1 mm / 1 m.
    EXPECT_NEAR(ke.stats.median_rel_error, 0.02, 1e-4);
    EXPECT_NEAR(ke.stats.mean_rel_error, 0.02, 1e-4);
    EXPECT_DOUBLE_EQ(ke.stats.within5, 1.0);
    ASSERT_FALSE(ke.panel_file.empty());
    const cv::Mat panel = cv::imread(ke.panel_file);
    ASSERT_FALSE(panel.empty()) << ke.panel_file;
    EXPECT_GE(panel.cols, 2 * kW);
    EXPECT_GE(panel.rows, 2 * kH);
  }
  EXPECT_EQ(e.overall.points, 2 * (n / 2 - 1));
  EXPECT_EQ(e.overall.total_pixels, 2 * n);
  EXPECT_NEAR(e.overall.median_rel_error, 0.02, 1e-4);
  EXPECT_TRUE(e.notes.empty());
  ASSERT_FALSE(e.overview_file.empty());
  EXPECT_FALSE(cv::imread(e.overview_file).empty());

  // Max depth: GT beyond 2 m is unknown, so fewer points are compared.
  EvaluationOptions capped;
  capped.max_depth = 2.0;
  const ResultEvaluation c = EvaluateResultFolder(tmp / "result", tmp / "dataset", capped);
  ASSERT_EQ(c.keyframes.size(), 2u);
  EXPECT_LT(c.overall.points, e.overall.points);
  EXPECT_GT(c.overall.points, 0);
  EXPECT_EQ(c.overall.estimated_pixels, e.overall.estimated_pixels);
  EXPECT_TRUE(c.overview_file.empty());  // no panel folder, no pictures
}

TEST(EvaluateResultFolder, SummaryLineAndCsv) {
  TempDir tmp;
  WriteDataset(tmp / "dataset");
  WriteResult(tmp / "result", {1, 3}, false);
  const ResultEvaluation e = EvaluateResultFolder(tmp / "result", tmp / "dataset");
  const std::string line = FormatSummaryLine(e);
  const std::regex format(
      "EVAL keyframes=(\\d+) density=([0-9.]+) median_rel_err=([0-9.]+) "
      "mean_rel_err=([0-9.]+) within5=([0-9.]+) within10=([0-9.]+) points=(\\d+)");
  std::smatch m;
  ASSERT_TRUE(std::regex_match(line, m, format)) << line;
  EXPECT_EQ(m[1], "2");
  EXPECT_NEAR(std::stod(m[2]), e.overall.density, 1e-4);
  EXPECT_NEAR(std::stod(m[3]), 0.02, 1e-4);
  EXPECT_NEAR(std::stod(m[4]), 0.02, 1e-4);
  EXPECT_EQ(m[5], "1.0000");
  EXPECT_EQ(m[6], "1.0000");
  EXPECT_EQ(std::stoll(m[7]), e.overall.points);

  const std::string table = FormatTable(e);
  EXPECT_NE(table.find(FormatTimestamp(Stamp(1))), std::string::npos) << table;
  EXPECT_NE(table.find("overall"), std::string::npos) << table;

  WriteEvaluationCsv(tmp / "eval.csv", e);
  std::ifstream csv(tmp / "eval.csv");
  std::vector<std::string> rows;
  for (std::string r; std::getline(csv, r);) rows.push_back(r);
  ASSERT_EQ(rows.size(), 4u);  // header, 2 keyframes, overall
  EXPECT_EQ(rows[0].rfind("keyframe,gt_timestamp,density,", 0), 0u) << rows[0];
  EXPECT_EQ(rows[3].rfind("overall,", 0), 0u) << rows[3];
}

TEST(EvaluateResultFolder, BadInputNamesTheFile) {
  TempDir tmp;
  WriteDataset(tmp / "dataset");
  WriteResult(tmp / "result", {0}, false);

  // Missing keyframes.txt.
  fs::create_directories(tmp / "empty");
  WriteCameraFile(tmp / "empty/camera.txt", TestCamera());
  std::string msg = ErrorOf([&] { EvaluateResultFolder(tmp / "empty", tmp / "dataset"); });
  EXPECT_NE(msg.find(tmp / "empty/keyframes.txt"), std::string::npos) << msg;

  // Malformed keyframes.txt line names file and line.
  { std::ofstream(tmp / "empty/keyframes.txt") << "# header\n100.0 depth/x.png 0 0 0\n"; }
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "empty", tmp / "dataset"); });
  EXPECT_NE(msg.find("keyframes.txt:2"), std::string::npos) << msg;

  // Non-unit quaternion.
  { std::ofstream(tmp / "empty/keyframes.txt") << "100.0 depth/x.png 0 0 0 0 0 0 2\n"; }
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "empty", tmp / "dataset"); });
  EXPECT_NE(msg.find("keyframes.txt:1"), std::string::npos) << msg;

  // Estimate whose size differs from the camera (and the GT).
  const std::string ts = FormatTimestamp(Stamp(0));
  const std::string est_file = tmp / ("result/depth/" + ts + ".png");
  WriteDepthPng(est_file, cv::Mat(15, 20, CV_32FC1, cv::Scalar(1.0f)));
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "result", tmp / "dataset"); });
  EXPECT_NE(msg.find(est_file), std::string::npos) << msg;
  EXPECT_NE(msg.find("20x15"), std::string::npos) << msg;
  EXPECT_NE(msg.find("40x30"), std::string::npos) << msg;

  // GT of the wrong size.
  WriteDepthPng(est_file, Estimate(0));
  const std::string gt_file = tmp / ("dataset/depth/" + ts + ".png");
  WriteDepthPng(gt_file, cv::Mat(31, 40, CV_32FC1, cv::Scalar(1.0f)));
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "result", tmp / "dataset"); });
  EXPECT_NE(msg.find(gt_file), std::string::npos) << msg;
  EXPECT_NE(msg.find("40x31"), std::string::npos) << msg;
  WriteDepthPng(gt_file, GtDepth(0));

  // Depth map listed but missing.
  fs::remove(est_file);
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "result", tmp / "dataset"); });
  EXPECT_NE(msg.find(est_file), std::string::npos) << msg;
  WriteDepthPng(est_file, Estimate(0));

  // Camera mismatch between the result and the dataset.
  PinholeCamera other = TestCamera();
  other.fx = 50;
  WriteCameraFile(tmp / "result/camera.txt", other);
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "result", tmp / "dataset"); });
  EXPECT_NE(msg.find(tmp / "result/camera.txt"), std::string::npos) << msg;
  WriteCameraFile(tmp / "result/camera.txt", TestCamera());

  // Dataset without ground truth.
  fs::remove(tmp / "dataset/depth.txt");
  msg = ErrorOf([&] { EvaluateResultFolder(tmp / "result", tmp / "dataset"); });
  EXPECT_NE(msg.find(tmp / "dataset/depth.txt"), std::string::npos) << msg;
}

TEST(EvaluateResultFolder, DistortedDatasetComparesInTheUndistortedImage) {
  // The GT depth of a distorted dataset lives in the undistorted image: it is
  // compared pixel by pixel with the (undistorted) result without resampling.
  TempDir tmp;
  WriteDataset(tmp / "dataset");
  PinholeCamera distorted = TestCamera();
  distorted.distortion.k1 = -0.2;
  WriteCameraFile(tmp / "dataset/camera.txt", distorted);
  WriteResult(tmp / "result", {0}, false);
  const ResultEvaluation e = EvaluateResultFolder(tmp / "result", tmp / "dataset");
  ASSERT_EQ(e.keyframes.size(), 1u);
  EXPECT_NEAR(e.keyframes[0].stats.median_rel_error, 0.02, 1e-4);
  EXPECT_EQ(e.keyframes[0].stats.points, kW * kH / 2 - 1);
}

// ---- pictures ----

TEST(Pictures, SharedDepthScaleAndErrorColours) {
  const cv::Mat d = (cv::Mat_<float>(1, 4) << 1.0f, 3.0f, 2.0f, kNaN);
  const cv::Mat c = ColorizeDepth(d, 1.0, 3.0);
  EXPECT_EQ(c.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 0));
  EXPECT_NE(c.at<cv::Vec3b>(0, 0), c.at<cv::Vec3b>(0, 1));
  // The same depth gets the same colour in any map coloured with that scale.
  const cv::Mat d2 = (cv::Mat_<float>(1, 1) << 2.0f);
  EXPECT_EQ(ColorizeDepth(d2, 1.0, 3.0).at<cv::Vec3b>(0, 0), c.at<cv::Vec3b>(0, 2));

  const cv::Mat err = (cv::Mat_<float>(1, 4) << 0.1f, 0.5f, kNaN, kNaN);
  const cv::Mat valid = (cv::Mat_<uchar>(1, 4) << 255, 255, 255, 0);
  const cv::Mat ec = ColorizeError(err, valid, 0.1);
  EXPECT_EQ(ec.at<cv::Vec3b>(0, 0), ec.at<cv::Vec3b>(0, 1));  // saturated above 10 %
  EXPECT_NE(ec.at<cv::Vec3b>(0, 2), cv::Vec3b(0, 0, 0));      // estimate without GT: grey
  EXPECT_EQ(ec.at<cv::Vec3b>(0, 3), cv::Vec3b(0, 0, 0));      // nothing: black

  const cv::Mat gt(30, 40, CV_32FC1, cv::Scalar(2.0f));
  const cv::Mat panel = RenderKeyframePanel(cv::Mat(), gt, gt * 1.01, "t", 0, 0.1);
  EXPECT_EQ(panel.type(), CV_8UC3);
  EXPECT_EQ(panel.cols % 2, 0);
}

// ---- the command-line tool ----

std::string ToolPath() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return "";
  buf[n] = '\0';
  return (fs::path(buf).parent_path() / "evaluate_depth").string();
}

int RunTool(const std::string& args, std::string* out) {
  const std::string cmd = ToolPath() + " " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[512];
  while (fgets(buf, sizeof(buf), p)) *out += buf;
  const int status = pclose(p);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(EvaluateDepthTool, ExitCodesAndSummaryLastLine) {
  if (!fs::exists(ToolPath())) GTEST_SKIP() << "evaluate_depth not built next to the test";
  TempDir tmp;
  WriteDataset(tmp / "dataset");
  WriteResult(tmp / "result", {0, 1, 2}, false);
  std::string out;
  ASSERT_EQ(RunTool("--result " + tmp.path() + "/result --dataset " + tmp.path() +
                        "/dataset --csv " + tmp.path() + "/e.csv",
                    &out),
            0)
      << out;
  std::istringstream lines(out);
  std::string last;
  for (std::string l; std::getline(lines, l);) last = l;
  EXPECT_EQ(last.rfind("EVAL keyframes=3 density=", 0), 0u) << out;
  EXPECT_TRUE(fs::exists(tmp / "result/eval/overview.png"));
  EXPECT_TRUE(fs::exists(tmp / ("result/eval/" + FormatTimestamp(Stamp(2)) + ".png")));
  EXPECT_TRUE(fs::exists(tmp / "e.csv"));

  out.clear();
  EXPECT_EQ(RunTool("--result " + tmp.path() + "/result", &out), 2);
  out.clear();
  EXPECT_EQ(RunTool("--result x --dataset y --max-depth abc", &out), 2);
  out.clear();
  EXPECT_EQ(RunTool("--bogus", &out), 2);
  out.clear();
  // No keyframe within the tolerance of any ground truth: exit 1.
  WriteResult(tmp / "late", {}, /*extra=*/true);
  EXPECT_EQ(
      RunTool("--no-panels --result " + tmp.path() + "/late --dataset " + tmp.path() + "/dataset",
              &out),
      1)
      << out;
  out.clear();
  EXPECT_EQ(
      RunTool("--result " + tmp.path() + "/nothing --dataset " + tmp.path() + "/dataset", &out), 1);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
