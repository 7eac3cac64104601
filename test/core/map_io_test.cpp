// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "fpga_depth_mapper/map_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include <opencv2/imgcodecs.hpp>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

PinholeCamera TestCamera() {
  PinholeCamera c;
  c.fx = 100;
  c.fy = 110;
  c.cx = 20;
  c.cy = 15;
  c.width = 40;
  c.height = 30;
  return c;
}

MapPoint Published(float idepth, float var) {
  MapPoint p = MakeHypothesis(idepth, var, 10.0f);
  p.idepth_smoothed = idepth;
  p.idepth_var_smoothed = var;
  return p;
}

std::shared_ptr<Keyframe> MakeKeyframe(int id, double ts, const PinholeCamera& c) {
  auto kf = std::make_shared<Keyframe>();
  kf->id = id;
  kf->timestamp = ts;
  kf->image = cv::Mat(c.height, c.width, CV_8UC1);
  for (int y = 0; y < c.height; ++y)
    for (int x = 0; x < c.width; ++x) kf->image.at<uint8_t>(y, x) = static_cast<uint8_t>(x * 5 + y);
  kf->map.assign(static_cast<size_t>(c.width) * c.height, EmptyMapPoint());
  return kf;
}

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() /
                     ("fdm_map_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

std::vector<float> ReadPlyVertices(const std::string& file, const PlyHeader& h) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  std::vector<float> v(static_cast<size_t>(h.vertex_count) * 5);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(v.size() * 4));
  EXPECT_TRUE(in.good());
  return v;
}

TEST(MapIoTest, RawMapRoundTripIs24BytesPerPixel) {
  const PinholeCamera c = TestCamera();
  auto kf = MakeKeyframe(0, 1.0, c);
  kf->map[17] = Published(0.5f, 0.01f);
  kf->map[17].blacklisted = -3;
  kf->map[17].skip_updates = 2;
  kf->map[17].outcome = static_cast<uint8_t>(PointOutcome::kUpdated);
  const std::string dir = TempDir("raw");
  fs::create_directories(dir);
  const std::string file = dir + "/a.map";
  WriteRawMap(file, kf->map);
  EXPECT_EQ(fs::file_size(file), 24u * c.width * c.height);
  const std::vector<MapPoint> back = ReadRawMap(file, kf->map.size());
  ASSERT_EQ(back.size(), kf->map.size());
  EXPECT_EQ(std::memcmp(back.data(), kf->map.data(), back.size() * sizeof(MapPoint)), 0);
  EXPECT_THROW(ReadRawMap(file, kf->map.size() + 1), MapIoError);
  fs::remove_all(dir);
}

TEST(MapIoTest, OutputFolderHasEveryFileOfTheDesign) {
  const PinholeCamera c = TestCamera();
  auto kf0 = MakeKeyframe(0, 10.5, c);
  auto kf1 = MakeKeyframe(1, 11.25, c);
  // kf0: three published points, one invalid, one valid without smoothing,
  // one farther than the PNG range (in the PLY, unknown in the PNG).
  kf0->map[3 * c.width + 4] = Published(0.5f, 0.01f);     // 2 m
  kf0->map[10 * c.width + 20] = Published(0.25f, 0.02f);  // 4 m, at the principal point
  kf0->map[29 * c.width + 39] = Published(0.05f, 0.03f);  // 20 m
  kf0->map[5 * c.width + 5] = MakeHypothesis(1.0f, 0.01f, 1.0f);  // no smoothed value
  // kf1: one point at the principal point, 1 m, pose translated and rotated.
  kf1->map[15 * c.width + 20] = Published(1.0f, 0.04f);
  kf1->camera_to_world.linear() =
      Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  kf1->camera_to_world.translation() = Eigen::Vector3d(1, 2, 3);
  const std::vector<std::shared_ptr<const Keyframe>> kfs = {kf0, kf1};

  const std::string dir = TempDir("out");
  OutputOptions options;
  options.dump_raw = true;
  MapOutputWriter writer(dir, c, options);
  StatsRow row;
  row.frame_timestamp = 10.6;
  row.keyframe_timestamp = 10.5;
  row.update_ms = 12.25;
  row.points_scanned = 100;
  row.valid_points = 3;
  row.backend = "emulation/parallel";
  writer.AddStats(row);
  const int64_t vertices = writer.WriteKeyframes(kfs);
  EXPECT_EQ(vertices, 4);

  // camera.txt reads back as the pinhole.
  const PinholeCamera back = ReadCameraFile(dir + "/camera.txt");
  EXPECT_DOUBLE_EQ(back.fx, c.fx);
  EXPECT_EQ(back.width, c.width);
  EXPECT_FALSE(back.HasDistortion());

  // stats.csv: header row + one row.
  std::ifstream stats(dir + "/stats.csv");
  std::string header, line;
  std::getline(stats, header);
  std::getline(stats, line);
  EXPECT_EQ(header.rfind("frame_timestamp,keyframe_timestamp,update_ms,modelled_hw_ms,"
                         "points_scanned,valid_points",
                         0),
            0u);
  EXPECT_EQ(line.rfind("10.600000,10.500000,12.250,0.000,100,3,", 0), 0u) << line;

  // keyframes.txt: one line per keyframe with the depth path and pose.
  std::ifstream list(dir + "/keyframes.txt");
  std::vector<std::string> lines;
  while (std::getline(list, line)) {
    if (!line.empty() && line[0] != '#') lines.push_back(line);
  }
  ASSERT_EQ(lines.size(), 2u);
  std::istringstream l1(lines[1]);
  double ts, tx, ty, tz, qx, qy, qz, qw;
  std::string path;
  l1 >> ts >> path >> tx >> ty >> tz >> qx >> qy >> qz >> qw;
  EXPECT_DOUBLE_EQ(ts, 11.25);
  EXPECT_EQ(path, "depth/11.250000.png");
  EXPECT_DOUBLE_EQ(tx, 1);
  EXPECT_DOUBLE_EQ(tz, 3);
  EXPECT_NEAR(std::abs(qz), std::sqrt(0.5), 1e-12);

  // Depth PNGs: 16-bit, 5000 per metre; the 20 m point is unknown.
  const cv::Mat png = cv::imread(dir + "/depth/10.500000.png", cv::IMREAD_UNCHANGED);
  ASSERT_EQ(png.type(), CV_16UC1);
  EXPECT_EQ(png.at<uint16_t>(3, 4), 10000);
  EXPECT_EQ(png.at<uint16_t>(10, 20), 20000);
  EXPECT_EQ(png.at<uint16_t>(29, 39), 0);
  EXPECT_EQ(png.at<uint16_t>(5, 5), 0);
  EXPECT_EQ(cv::countNonZero(png), 2);
  EXPECT_TRUE(fs::exists(dir + "/preview/10.500000.png"));
  EXPECT_TRUE(fs::exists(dir + "/preview/11.250000.png"));

  // Raw dumps.
  EXPECT_EQ(fs::file_size(dir + "/raw/10.500000.map"), 24u * c.width * c.height);
  EXPECT_EQ(fs::file_size(dir + "/raw/11.250000.map"), 24u * c.width * c.height);

  // map.ply: binary little-endian, x y z intensity variance, 4 vertices.
  const PlyHeader h = ReadPlyHeader(dir + "/map.ply");
  EXPECT_EQ(h.format, "binary_little_endian 1.0");
  EXPECT_EQ(h.vertex_count, 4);
  const std::vector<std::string> props = {"float x", "float y", "float z", "float intensity",
                                          "float variance"};
  EXPECT_EQ(h.properties, props);
  EXPECT_EQ(fs::file_size(dir + "/map.ply"), h.data_offset + 4u * 5u * 4u);
  const std::vector<float> v = ReadPlyVertices(dir + "/map.ply", h);
  // Vertex 0: kf0 pixel (4,3) at 2 m: x = (4-20)/100*2, y = (3-15)/110*2.
  EXPECT_NEAR(v[0], -0.32f, 1e-6);
  EXPECT_NEAR(v[1], -12.0f / 110 * 2, 1e-6);
  EXPECT_NEAR(v[2], 2.0f, 1e-6);
  EXPECT_EQ(v[3], static_cast<float>(4 * 5 + 3));
  EXPECT_NEAR(v[4], 0.01f, 1e-9);
  // Vertex 3: kf1 principal point at 1 m -> camera (0,0,1) -> world (1,2,4).
  EXPECT_NEAR(v[15], 1.0f, 1e-6);
  EXPECT_NEAR(v[16], 2.0f, 1e-6);
  EXPECT_NEAR(v[17], 4.0f, 1e-6);
  EXPECT_NEAR(v[19], 0.04f, 1e-9);
  fs::remove_all(dir);
}

TEST(MapIoTest, PreviewColoursKnownDepthAndDimsTheRest) {
  const PinholeCamera c = TestCamera();
  auto kf = MakeKeyframe(0, 1.0, c);
  kf->map[2 * c.width + 2] = Published(1.0f, 0.01f);
  const cv::Mat p = RenderDepthPreview(*kf, 2.0);
  ASSERT_EQ(p.type(), CV_8UC3);
  EXPECT_EQ(p.size(), kf->image.size());
  const uint8_t grey = kf->image.at<uint8_t>(0, 0);
  EXPECT_EQ(p.at<cv::Vec3b>(0, 0), cv::Vec3b(grey / 2, grey / 2, grey / 2));
  const cv::Vec3b coloured = p.at<cv::Vec3b>(2, 2);
  EXPECT_FALSE(coloured[0] == coloured[1] && coloured[1] == coloured[2]);
}

TEST(MapIoTest, ErrorsNameTheFile) {
  try {
    ReadPlyHeader("/nonexistent/dir/map.ply");
    FAIL() << "no exception";
  } catch (const MapIoError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/map.ply"), std::string::npos);
  }
  EXPECT_THROW(WriteRawMap("/nonexistent/dir/a.map", {}), MapIoError);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
