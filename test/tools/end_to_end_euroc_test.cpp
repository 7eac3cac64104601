// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Real data: the 160 EuRoC MH_05 frames of ../shared/data/euroc_mh05
// (752x480, distorted; TumDataset undistorts) run through the keyframe
// pipeline to the end, the output folder is written, and consecutive
// keyframes agree (keyframe k reprojected into k+1 with the GT poses: median
// relative disagreement <= 5 % over the overlap). Skipped when the data
// folder is absent. Plus a synthetic check of the consistency measure.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/emulation_backend.h"
#include "fpga_depth_mapper/map_io.h"
#include "lib/keyframe_consistency.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

PinholeCamera SmallCamera() {
  PinholeCamera c;
  c.fx = c.fy = 100;
  c.cx = 31.5;
  c.cy = 23.5;
  c.width = 64;
  c.height = 48;
  return c;
}

TEST(KeyframeConsistencyTest, PlaneSeenFromTwoPosesAgreesAndADepthErrorShows) {
  const PinholeCamera c = SmallCamera();
  const cv::Mat a(c.height, c.width, CV_32FC1, cv::Scalar(2.0f));
  Pose pa = Pose::Identity(), pb = Pose::Identity();
  pb.translation() = Eigen::Vector3d(0.2, 0, 0);  // 10 px of parallax: partial overlap
  ConsistencyAccumulator acc;
  ConsistencyStats s = acc.Add(a, pa, a, pb, c);
  EXPECT_EQ(s.overlap, (c.width - 10) * c.height);
  EXPECT_NEAR(s.median_rel_disagreement, 0.0, 1e-6);
  EXPECT_NEAR(s.within5, 1.0, 1e-12);
  // b believes the plane is at 2.5 m: |2 - 2.5| / 2.5 = 0.2 (10 px -> 8 px of parallax
  // in b's own frame does not matter: b's depth is constant).
  const cv::Mat b(c.height, c.width, CV_32FC1, cv::Scalar(2.5f));
  cv::Mat map;
  s = acc.Add(a, pa, b, pb, c, &map);
  EXPECT_NEAR(s.median_rel_disagreement, 0.2, 1e-6);
  // The map is in b's image: a's points land at x - 10, so b's last 10
  // columns see nothing of a.
  ASSERT_EQ(map.type(), CV_32FC1);
  EXPECT_NEAR(map.at<float>(20, 5), 0.2f, 1e-6f);
  EXPECT_TRUE(std::isnan(map.at<float>(20, c.width - 3)));
  EXPECT_EQ(s.within5, 0.0);
  // Unknown depth (NaN) is not compared.
  cv::Mat holes = b.clone();
  holes.setTo(std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(acc.Add(a, pa, holes, pb, c).overlap, 0);
  const ConsistencyStats pooled = acc.Stats();
  EXPECT_EQ(pooled.overlap, 2 * (c.width - 10) * c.height);
  EXPECT_THROW(acc.Add(a, pa, cv::Mat(3, 3, CV_32FC1), pb, c), std::invalid_argument);
}

TEST(EurocEndToEndTest, Mh05RunsToTheEndAndConsecutiveKeyframesAgree) {
  // FDM_SOURCE_DIR may be a workspace symlink: resolve it before going up.
  std::error_code ec;
  const fs::path root = fs::canonical(FDM_SOURCE_DIR, ec);
  const std::string data = (root.parent_path() / "shared/data/euroc_mh05").string();
  if (ec || !fs::exists(data + "/rgb.txt")) GTEST_SKIP() << "no EuRoC data at " << data;
  const TumDataset dataset(data);
  ASSERT_EQ(dataset.size(), 160u);
  DepthMapper mapper(dataset.camera(), MappingOptions(),
                     std::make_shared<EmulationBackend>(EmulationMode::kParallel, 0));
  for (size_t i = 0; i < dataset.size(); ++i) {
    Frame f;
    f.timestamp = dataset.frames()[i].timestamp;
    f.image = dataset.LoadImage(i);
    f.camera_to_world = dataset.frames()[i].camera_to_world;
    ASSERT_NO_THROW(mapper.ProcessFrame(f)) << "frame " << i;
  }
  mapper.Finish();
  const auto kfs = mapper.all_keyframes();
  ASSERT_GE(kfs.size(), 3u);
  int64_t valid = 0, pixels = 0;
  for (const auto& kf : kfs) {
    valid += kf->CountValid();
    pixels += static_cast<int64_t>(kf->width()) * kf->height();
  }
  const double density = static_cast<double>(valid) / pixels;

  const std::string out = (fs::temp_directory_path() /
                           ("fdm_euroc_e2e_" + std::to_string(::getpid()))).string();
  OutputOptions oo;
  oo.previews = false;
  MapOutputWriter writer(out, dataset.camera(), oo);
  EXPECT_GT(writer.WriteKeyframes(kfs), 0);
  const FolderConsistency c = EvaluateFolderConsistency(out, data);
  std::printf("EUROC keyframes=%zu density_pooled=%.4f density_last=%.4f %s\n", kfs.size(),
              density, static_cast<double>(kfs.back()->CountValid()) / pixels * kfs.size(),
              FormatConsistencyLine(c).c_str());
  EXPECT_EQ(c.pairs.size(), kfs.size() - 1);
  EXPECT_GT(c.pooled.overlap, 100000);
  EXPECT_LE(c.pooled.median_rel_disagreement, 0.05);
  EXPECT_GT(density, 0.2);
  fs::remove_all(out);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
