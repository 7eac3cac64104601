// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Image sizes: the accelerator's design point (kMaxWidth x kMaxHeight) binds
// the backends that run the hardware's fixed buffers, the parallel emulation
// takes any size; the refusal names the limit and the ways out; downscaling
// gives images and intrinsics that match.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "golden/golden_cases.h"
#include "hw/kernel/kernel_config.h"

namespace fdm {
namespace {

TEST(ImageSize, ProblemNamesTheLimitAndTheWayOut) {
  EXPECT_EQ(ImageSizeProblem(640, 480, ImageSizeLimit::kDesignPoint), "");
  EXPECT_EQ(ImageSizeProblem(kMaxWidth, kMaxHeight, ImageSizeLimit::kDesignPoint), "");
  EXPECT_EQ(ImageSizeProblem(1280, 720, ImageSizeLimit::kSoftware), "");
  const std::string m = ImageSizeProblem(1280, 960, ImageSizeLimit::kDesignPoint);
  EXPECT_NE(m.find("1280x960"), std::string::npos) << m;
  EXPECT_NE(m.find("752x480"), std::string::npos) << m;
  EXPECT_NE(m.find("--downscale 2"), std::string::npos) << m;
  EXPECT_NE(m.find("parallel"), std::string::npos) << m;
  EXPECT_NE(ImageSizeProblem(1280, 1440, ImageSizeLimit::kDesignPoint).find("--downscale 3"),
            std::string::npos);
  EXPECT_NE(ImageSizeProblem(10, 480, ImageSizeLimit::kSoftware), "");
  EXPECT_NE(ImageSizeProblem(2049, 480, ImageSizeLimit::kSoftware), "");
  EXPECT_EQ(ImageSizeProblem(1920, 1080, ImageSizeLimit::kSoftware), "");
}

TEST(ImageSize, BackendsDeclareTheirLimit) {
  EXPECT_EQ(EmulationBackend(EmulationMode::kParallel, 1).size_limit(), ImageSizeLimit::kSoftware);
  EXPECT_EQ(EmulationBackend(EmulationMode::kDataflow).size_limit(), ImageSizeLimit::kDesignPoint);
  EXPECT_EQ(EmulationBackend(EmulationMode::kConcurrent).size_limit(),
            ImageSizeLimit::kDesignPoint);
}

// A 1280x720 update of a textured plane from an empty map: the parallel
// emulation maps it (byte-identical at every thread count, depths right);
// the hardware-structured modes refuse it with the design point's message.
TEST(ImageSize, ParallelEmulationMapsBeyondTheDesignPoint) {
  // 2 cm at 2 m: a disparity of ~12 pixels, inside the 30-pixel search crop.
  golden::CaseSpec spec{"create_1280x720", 1280, 720, 11, 2.0f, {0.02f, 0.002f, 0.0f}, 0.0f,
                        golden::MapKind::kEmpty, 0.0f};
  const golden::Inputs in = golden::Generate(spec);
  ASSERT_GT(in.params.width, static_cast<uint32_t>(kMaxWidth));
  MapUpdateRequest request;
  request.params = &in.params;
  request.map_in = in.map.data();
  request.keyframe_image = in.keyframe.data();
  request.frame_image = in.frame.data();
  const size_t n = in.map.size();

  std::vector<MapPoint> reference(n);
  {
    EmulationBackend one(EmulationMode::kParallel, 1);
    one.Update(request, reference.data());
  }
  for (int threads : {2, 5}) {
    EmulationBackend backend(EmulationMode::kParallel, threads);
    std::vector<MapPoint> out(n);
    backend.Update(request, out.data());
    ASSERT_EQ(std::memcmp(out.data(), reference.data(), n * sizeof(MapPoint)), 0)
        << "parallel x" << threads << " differs from x1 at 1280x720";
  }
  std::vector<float> rel;
  for (const MapPoint& p : reference) {
    if (p.valid()) rel.push_back(std::fabs(p.idepth * spec.depth - 1.0f));
  }
  ASSERT_GT(rel.size(), n / 5) << "too few hypotheses created at 1280x720";
  std::nth_element(rel.begin(), rel.begin() + rel.size() / 2, rel.end());
  EXPECT_LT(rel[rel.size() / 2], 0.02f) << "median inverse-depth error on the plane";

  for (EmulationMode mode : {EmulationMode::kDataflow, EmulationMode::kConcurrent}) {
    EmulationBackend hw_shaped(mode);
    std::vector<MapPoint> out(n, EmptyMapPoint());
    try {
      hw_shaped.Update(request, out.data());
      FAIL() << ToString(mode) << " accepted 1280x720";
    } catch (const MapUpdateError& e) {
      EXPECT_NE(std::string(e.what()).find("design point"), std::string::npos) << e.what();
    }
  }
}

TEST(Downscale, BlockMeanAndCrop) {
  cv::Mat img(5, 7, CV_8UC1);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) img.at<uint8_t>(y, x) = static_cast<uint8_t>(10 * y + x);
  }
  const cv::Mat half = DownscaleImage(img, 2);
  ASSERT_EQ(half.cols, 3);
  ASSERT_EQ(half.rows, 2);
  // block (0,0): 0 1 10 11 -> 5.5 -> 6 (ties up); block (2,1): 24 25 34 35 -> 29.5 -> 30
  EXPECT_EQ(half.at<uint8_t>(0, 0), 6);
  EXPECT_EQ(half.at<uint8_t>(1, 2), 30);
  EXPECT_EQ(DownscaleImage(img, 1).data, img.data);
  EXPECT_THROW(DownscaleImage(img, 0), std::invalid_argument);
  EXPECT_THROW(DownscaleImage(img, 6), std::invalid_argument);
  EXPECT_THROW(DownscaleImage(cv::Mat(4, 4, CV_16UC1), 2), std::invalid_argument);
}

// The downscaled camera projects a 3-D point to where the block that holds
// the full-resolution projection lands.
TEST(Downscale, IntrinsicsMatchTheImage) {
  PinholeCamera c;
  c.fx = 900;
  c.fy = 880;
  c.cx = 639.5;
  c.cy = 479.5;
  c.width = 1280;
  c.height = 960;
  const PinholeCamera d = c.Downscaled(2);
  EXPECT_EQ(d.width, 640);
  EXPECT_EQ(d.height, 480);
  EXPECT_DOUBLE_EQ(d.fx, 450);
  EXPECT_DOUBLE_EQ(d.cx, 319.5);
  for (double X : {-0.7, 0.0, 0.3}) {
    for (double Y : {-0.4, 0.2}) {
      const double u = c.fx * X + c.cx;  // at depth 1
      const double v = c.fy * Y + c.cy;
      // Full-resolution pixel u covers [u - 0.5, u + 0.5]; block k covers
      // full pixels 2k, 2k+1, whose centre is 2k + 0.5.
      EXPECT_NEAR(d.fx * X + d.cx, (u - 0.5) / 2.0, 1e-9);
      EXPECT_NEAR(d.fy * Y + d.cy, (v - 0.5) / 2.0, 1e-9);
    }
  }
  EXPECT_THROW(c.Downscaled(0), std::invalid_argument);
  EXPECT_THROW(c.Downscaled(2000), std::invalid_argument);
  EXPECT_DOUBLE_EQ(c.Downscaled(1).cx, c.cx);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
