// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/euroc.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

namespace fdm {
namespace euroc {
namespace {

namespace fs = std::filesystem;

constexpr int64_t kT0 = 1403638538000000000;  // ns
constexpr int kW = 16, kH = 12;

std::string Exact(double v) { return FormatExact(v); }

/// Analytic body motion: p(t) = p0 + v t, R(t) = rotation about `axis` by w t.
struct Motion {
  Eigen::Vector3d p0{1.0, -2.0, 0.5}, v{0.3, 0.1, -0.2};
  Eigen::Vector3d axis = Eigen::Vector3d(0.2, -0.5, 1.0).normalized();
  double w = 0.8;  // rad/s
  Pose At(int64_t t_ns) const {
    const double t = static_cast<double>(t_ns - kT0) * 1e-9;
    Pose p = Pose::Identity();
    p.linear() = Eigen::AngleAxisd(0.3 + w * t, axis).toRotationMatrix();
    p.translation() = p0 + v * t;
    return p;
  }
};

/// A known, non-trivial camera-to-body extrinsic.
Pose KnownExtrinsic() {
  Pose p = Pose::Identity();
  p.linear() = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(-0.0216, -0.0647, 0.0098);
  return p;
}

class EurocTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = (fs::temp_directory_path() /
            ("fdm_euroc_test_" + std::to_string(getpid()) + "_" + info->name()))
               .string();
    fs::remove_all(dir_);
    fs::create_directories(dir_ + "/seq/mav0/cam0/data");
    fs::create_directories(dir_ + "/seq/mav0/state_groundtruth_estimate0");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string M(const std::string& rel) const { return dir_ + "/seq/mav0/" + rel; }
  void Write(const std::string& path, const std::string& text) const {
    std::ofstream(path) << text;
  }

  std::string SensorYaml(bool header, const std::string& model = "radial-tangential") const {
    const Eigen::Matrix4d t = KnownExtrinsic().matrix();
    std::ostringstream y;
    if (header) y << "%YAML:1.0\n";
    y << "# General sensor definitions.\nsensor_type: camera\ncomment: hand-made cam0\n\n"
      << "# Sensor extrinsics wrt. the body-frame.\nT_BS:\n  cols: 4\n  rows: 4\n  data: [";
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        y << Exact(t(r, c)) << (r == 3 && c == 3 ? "]\n" : ", ");
      }
      if (r < 3) y << "\n         ";
    }
    y << "\n# Camera specific definitions.\nrate_hz: 20\nresolution: [" << kW << ", " << kH
      << "]\ncamera_model: pinhole\nintrinsics: [12.5, 12.25, 7.75, 5.5] #fu, fv, cu, cv\n"
      << "distortion_model: " << model
      << "\ndistortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]\n";
    return y.str();
  }

  /// 5 images at kT0 + 12.5 ms + k * 50 ms; ground truth every 20 ms from kT0
  /// to kT0 + 200 ms, so the last image (212.5 ms) has none.
  void WriteSequence(bool yaml_header) {
    Write(M("cam0/sensor.yaml"), SensorYaml(yaml_header));
    std::ostringstream csv;
    csv << "#timestamp [ns],filename\n";
    images_.clear();
    for (int k = 0; k < 5; ++k) {
      const int64_t t = kT0 + 12'500'000 + k * 50'000'000LL;
      stamps_.push_back(t);
      csv << t << "," << t << ".png\n";
      cv::Mat im(kH, kW, CV_8UC1);
      cv::randu(im, 0, 256);
      images_.push_back(im);
      cv::imwrite(M("cam0/data/" + std::to_string(t) + ".png"), im);
    }
    Write(M("cam0/data.csv"), csv.str());
    std::ostringstream gt;
    gt << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
          "q_RS_y [], q_RS_z [], v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1]\n";
    for (int j = 0; j <= 10; ++j) {
      const int64_t t = kT0 + j * 20'000'000LL;
      const Pose p = motion_.At(t);
      const Eigen::Quaterniond q(p.linear());
      gt << t << "," << Exact(p.translation().x()) << "," << Exact(p.translation().y()) << ","
         << Exact(p.translation().z()) << "," << Exact(q.w()) << "," << Exact(q.x()) << ","
         << Exact(q.y()) << "," << Exact(q.z()) << ",0.3,0.1,-0.2\n";
    }
    Write(M("state_groundtruth_estimate0/data.csv"), gt.str());
  }

  static void ExpectError(const std::function<void()>& f, const std::vector<std::string>& parts) {
    try {
      f();
      ADD_FAILURE() << "no DatasetError thrown; expected one containing " << parts[0];
    } catch (const DatasetError& e) {
      for (const std::string& p : parts) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
            << "message '" << e.what() << "' lacks '" << p << "'";
      }
    }
  }

  std::string dir_;
  Motion motion_;
  std::vector<int64_t> stamps_;
  std::vector<cv::Mat> images_;
};

TEST_F(EurocTest, SensorYamlWithAndWithoutDirective) {
  for (bool header : {true, false}) {
    Write(M("cam0/sensor.yaml"), SensorYaml(header));
    const CameraSensor s = ReadCameraSensor(M("cam0/sensor.yaml"));
    EXPECT_EQ(s.camera.fx, 12.5);
    EXPECT_EQ(s.camera.fy, 12.25);
    EXPECT_EQ(s.camera.cx, 7.75);
    EXPECT_EQ(s.camera.cy, 5.5);
    EXPECT_EQ(s.camera.width, kW);
    EXPECT_EQ(s.camera.height, kH);
    EXPECT_EQ(s.camera.distortion.k1, -0.28340811);
    EXPECT_EQ(s.camera.distortion.p2, 1.76187114e-05);
    EXPECT_EQ(s.camera.distortion.k3, 0.0);
    EXPECT_EQ(s.rate_hz, 20.0);
    EXPECT_LT((s.camera_to_body.matrix() - KnownExtrinsic().matrix()).cwiseAbs().maxCoeff(), 1e-12);
    const auto raw = ReadSimpleYaml(M("cam0/sensor.yaml"));
    EXPECT_EQ(raw.at("T_BS.rows"), "4");
    EXPECT_EQ(raw.at("comment"), "hand-made cam0");
  }
}

// sensor.yaml is read by yaml-cpp: any YAML layout of the same keys is
// accepted (block sequences, flow mappings), and what YAML forbids or the
// file must not contain is an error naming the file and the line.
TEST_F(EurocTest, SensorYamlIsFullYaml) {
  const std::string yaml = SensorYaml(false);
  std::string block = yaml;
  const std::string flow = "intrinsics: [12.5, 12.25, 7.75, 5.5]";
  ASSERT_NE(block.find(flow), std::string::npos);
  block.replace(block.find(flow), flow.size(),
                "intrinsics:\n  - 12.5\n  - 12.25\n  - 7.75 # cu\n  - 5.5");
  const std::string rows = "T_BS:\n  cols: 4\n  rows: 4\n";
  ASSERT_NE(block.find(rows), std::string::npos);
  block.replace(block.find(rows), rows.size(), "T_BS:\n  {cols: 4, rows: 4,\n");
  block.replace(block.find("]\n\n# Camera"), 2, "]}\n");
  Write(M("cam0/sensor.yaml"), block);
  const CameraSensor s = ReadCameraSensor(M("cam0/sensor.yaml"));
  EXPECT_EQ(s.camera.fx, 12.5);
  EXPECT_EQ(s.camera.cy, 5.5);
  EXPECT_LT((s.camera_to_body.matrix() - KnownExtrinsic().matrix()).cwiseAbs().maxCoeff(), 1e-12);

  Write(M("cam0/sensor.yaml"), yaml + "rate_hz: 30\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":", "duplicate key 'rate_hz'"});
  Write(M("cam0/sensor.yaml"), "- 1\n- 2\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":1: ", "expected a mapping"});
  Write(M("cam0/sensor.yaml"), "rate_hz: 20\n  resolution: [2, 2]\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":2: ", "not valid YAML"});
  std::string nested = yaml;
  nested.replace(nested.find(flow), flow.size(), "intrinsics: [12.5, [12.25], 7.75, 5.5]");
  Write(M("cam0/sensor.yaml"), nested);
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":18: ", "intrinsics must be a sequence of numbers"});
  Write(M("cam0/sensor.yaml"), "");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); }, {"missing key 'T_BS.data'"});
}

TEST_F(EurocTest, ComposedPosesAreInterpolatedBodyTimesExtrinsic) {
  WriteSequence(true);
  const std::string out = dir_ + "/tum";
  size_t progress_calls = 0;
  ConvertOptions opt;
  opt.progress = [&](size_t done, size_t total) {
    ++progress_calls;
    EXPECT_EQ(total, 4u);
    EXPECT_EQ(done, progress_calls);
  };
  const ConvertReport r = ConvertEurocToTum(dir_ + "/seq", out, opt);  // folder above mav0
  EXPECT_EQ(r.images_listed, 5u);
  EXPECT_EQ(r.written, 4u);
  EXPECT_EQ(r.without_pose, 1u);
  EXPECT_EQ(progress_calls, 4u);

  const PinholeCamera cam = ReadCameraFile(out + "/camera.txt");
  EXPECT_EQ(cam.fx, 12.5);
  EXPECT_EQ(cam.distortion.k2, 0.07395907);
  DatasetOptions dopt;
  dopt.undistort = false;
  dopt.association_tolerance = 1e-6;
  TumDataset ds(out, dopt);
  ASSERT_EQ(ds.size(), 4u);
  for (size_t k = 0; k < 4; ++k) {
    const DatasetFrame& f = ds.frames()[k];
    EXPECT_NEAR(f.timestamp, stamps_[k] * 1e-9, 1e-6);
    // Independent expectation: the analytic body pose at the image time (the
    // interpolation of samples of a constant-velocity, constant-rate motion is
    // exact), composed with the known extrinsic.
    const Pose expected = motion_.At(stamps_[k]) * KnownExtrinsic();
    EXPECT_LT((f.camera_to_world.matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-9)
        << "frame " << k << "\n"
        << f.camera_to_world.matrix() << "\nexpected\n"
        << expected.matrix();
    // The camera centre is the body position plus the rotated lever arm.
    const Eigen::Vector3d centre = motion_.At(stamps_[k]).translation() +
                                   motion_.At(stamps_[k]).linear() * KnownExtrinsic().translation();
    EXPECT_LT((f.camera_to_world.translation() - centre).norm(), 1e-9);
    EXPECT_EQ(cv::norm(ds.LoadImage(k), images_[k], cv::NORM_INF), 0.0) << "frame " << k;
  }
  // The inverse composition T_BS * T_WB is clearly different (the test can fail).
  const Pose wrong = KnownExtrinsic() * motion_.At(stamps_[1]);
  EXPECT_GT((ds.frames()[1].camera_to_world.matrix() - wrong.matrix()).cwiseAbs().maxCoeff(), 0.1);
}

TEST_F(EurocTest, InterpolationIsLinearAndSlerp) {
  std::vector<BodyState> s(2);
  s[0].stamp_ns = 1000;
  s[1].stamp_ns = 2000;
  s[1].body_to_world.translation() = Eigen::Vector3d(1, 2, 3);
  s[1].body_to_world.linear() = Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  Pose p;
  ASSERT_TRUE(InterpolateBodyPose(s, 1250, 10'000, &p));
  EXPECT_LT((p.translation() - Eigen::Vector3d(0.25, 0.5, 0.75)).norm(), 1e-12);
  const Eigen::AngleAxisd aa(p.linear());
  EXPECT_NEAR(aa.angle(), 0.25, 1e-12);
  EXPECT_NEAR(aa.axis().y(), 1.0, 1e-12);
  EXPECT_FALSE(InterpolateBodyPose(s, 999, 10'000, &p));
  EXPECT_FALSE(InterpolateBodyPose(s, 2001, 10'000, &p));
  EXPECT_FALSE(InterpolateBodyPose(s, 1500, 999, &p));  // gap too large
  ASSERT_TRUE(InterpolateBodyPose(s, 2000, 999, &p));   // exact sample needs no gap
  EXPECT_EQ(p.translation().z(), 3.0);
  EXPECT_EQ(NanosecondsToSeconds(1403638538577829376), 1403638538.577829376);
}

TEST_F(EurocTest, StartAndMaxFramesAndMav0Folder) {
  WriteSequence(false);
  ConvertOptions opt;
  opt.start = 1;
  opt.max_frames = 2;
  const ConvertReport r = ConvertEurocToTum(dir_ + "/seq/mav0", dir_ + "/tum", opt);
  EXPECT_EQ(r.written, 2u);
  const auto rgb = ReadTimedPathList(dir_ + "/tum/rgb.txt");
  ASSERT_EQ(rgb.size(), 2u);
  EXPECT_NEAR(rgb[0].timestamp, stamps_[1] * 1e-9, 1e-6);
  EXPECT_NEAR(rgb[1].timestamp, stamps_[2] * 1e-9, 1e-6);
  opt.start = 5;
  ExpectError([&] { ConvertEurocToTum(dir_ + "/seq", dir_ + "/tum2", opt); },
              {"data.csv: ", "--start 5 but only 5"});
  ExpectError([&] { ConvertEurocToTum(dir_, dir_ + "/tum3"); }, {"not a EuRoC folder"});
}

TEST_F(EurocTest, BadInputNamesFileAndLine) {
  WriteSequence(true);
  Write(M("cam0/sensor.yaml"), SensorYaml(true, "equidistant"));
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":20: ", "unsupported distortion_model 'equidistant'"});
  Write(M("cam0/sensor.yaml"), "T_BS:\n  data: [1, 0, 0]\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":2: ", "T_BS.data has 3 values, expected 16"});
  Write(M("cam0/sensor.yaml"), "T_BS:\n  data: [1, 0, 0,\n    0, 1]\nnot yaml\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":4: ", "expected 'key: value'"});
  Write(M("cam0/sensor.yaml"), "T_BS:\n  data: [1, 0, 0,\n");
  ExpectError([&] { ReadCameraSensor(M("cam0/sensor.yaml")); },
              {M("cam0/sensor.yaml") + ":3: ", "not valid YAML", "end of sequence flow"});

  Write(M("cam0/data.csv"), "#timestamp [ns],filename\n100,a.png\n100,b.png\n");
  ExpectError([&] { ReadImageList(M("cam0/data.csv")); },
              {M("cam0/data.csv") + ":3: ", "strictly increasing"});
  Write(M("cam0/data.csv"), "#timestamp [ns],filename\n100;a.png\n");
  ExpectError([&] { ReadImageList(M("cam0/data.csv")); },
              {M("cam0/data.csv") + ":2: ", "expected 2 fields"});
  Write(M("cam0/data.csv"), "1.5e9,a.png\n");
  ExpectError([&] { ReadImageList(M("cam0/data.csv")); },
              {M("cam0/data.csv") + ":1: ", "timestamp is not an integer"});

  const std::string gt = M("state_groundtruth_estimate0/data.csv");
  Write(gt, "#h\n100,0,0,0,1,0,0,0\n200,0,0,nan,1,0,0,0\n");
  ExpectError([&] { ReadGroundTruth(gt); }, {gt + ":3: ", "p_z is not finite"});
  Write(gt, "100,0,0,0,1,0,0,0\n200,0,0,0,0.9,0,0,0\n");
  ExpectError([&] { ReadGroundTruth(gt); }, {gt + ":2: ", "quaternion is not unit"});
  Write(gt, "200,0,0,0,1,0,0,0\n100,0,0,0,1,0,0,0\n");
  ExpectError([&] { ReadGroundTruth(gt); }, {gt + ":2: ", "strictly increasing"});
  Write(gt, "200,0,0,0,1,0,0\n");
  ExpectError([&] { ReadGroundTruth(gt); }, {gt + ":1: ", "at least 8 fields"});

  // Wrong image size names the image and the yaml.
  WriteSequence(true);
  cv::imwrite(M("cam0/data/" + std::to_string(stamps_[2]) + ".png"),
              cv::Mat(kH + 1, kW, CV_8UC1, cv::Scalar(3)));
  ExpectError([&] { ConvertEurocToTum(dir_ + "/seq", dir_ + "/tum"); },
              {std::to_string(stamps_[2]) + ".png: ", "is 16x13", "sensor.yaml says 16x12"});
  fs::remove(M("cam0/data/" + std::to_string(stamps_[2]) + ".png"));
  ExpectError([&] { ConvertEurocToTum(dir_ + "/seq", dir_ + "/tum"); },
              {M("cam0/data.csv") + ":4: ", "image does not exist"});
}

// Rebuilds an EuRoC folder from the provenance copies of the shared MH_05
// excerpt (sensor.yaml, ground-truth rows, the first images) and checks that
// the converter reproduces its groundtruth.txt.
TEST_F(EurocTest, ReproducesSharedMh05GroundTruth) {
  const fs::path data = fs::path(FDM_SOURCE_DIR) / ".." / "shared" / "data" / "euroc_mh05";
  if (!fs::exists(data / "source_meta" / "cam0_sensor.yaml")) {
    GTEST_SKIP() << "no shared EuRoC data at " << data;
  }
  fs::copy_file(data / "source_meta" / "cam0_sensor.yaml", M("cam0/sensor.yaml"));
  fs::copy_file(data / "source_meta" / "state_groundtruth_estimate0_subset.csv",
                M("state_groundtruth_estimate0/data.csv"));
  const auto rgb = ReadTimedPathList((data / "rgb.txt").string());
  std::ostringstream csv;
  csv << "#timestamp [ns],filename\n";
  const size_t n = 6;
  for (size_t i = 0; i < n; ++i) {
    std::string name = fs::path(rgb[i].path).stem().string();  // "<s>.<9 digits>"
    name.erase(name.find('.'), 1);
    csv << name << "," << name << ".png\n";
    fs::copy_file(data / rgb[i].path, M("cam0/data/" + name + ".png"));
  }
  Write(M("cam0/data.csv"), csv.str());
  const ConvertReport r = ConvertEurocToTum(dir_ + "/seq", dir_ + "/tum");
  ASSERT_EQ(r.written, n);
  const auto mine = ReadTrajectory(dir_ + "/tum/groundtruth.txt");
  const auto ref = ReadTrajectory((data / "groundtruth.txt").string());
  ASSERT_EQ(mine.size(), n);
  for (size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(mine[i].timestamp, ref[i].timestamp, 1e-6);
    const Pose d = ref[i].camera_to_world.inverse() * mine[i].camera_to_world;
    EXPECT_LT(d.translation().norm(), 1e-5) << "frame " << i;
    EXPECT_LT(Eigen::AngleAxisd(d.linear()).angle(), 1e-5) << "frame " << i;
  }
  EXPECT_EQ(ReadCameraFile(dir_ + "/tum/camera.txt").distortion.k1,
            ReadCameraFile((data / "camera.txt").string()).distortion.k1);
}

}  // namespace
}  // namespace euroc
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
