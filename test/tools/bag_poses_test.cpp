// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// add_poses_to_bag (tools/lib/bag_poses.h): ground-truth poses into an
// images-only bag as /tf, from TUM and EuRoC files; every input message
// kept; the input never written; bad ground truth and bags refused with
// the reason; the result read back by bag_to_tum; real EuRoC MH_05.
#include "lib/bag_poses.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>
#include <opencv2/core.hpp>

#include "fpga_depth_mapper/dataset.h"
#include "tool_test_util.h"

namespace fdm {
namespace {

namespace fs = std::filesystem;

using testing_util::ErrorOf;
using testing_util::TempDir;

using testing_util::ReadFile;

void WriteText(const std::string& file, const std::string& text) {
  std::ofstream(file) << text;
}

constexpr int kImages = 8;
constexpr int64_t kT0 = 1403638538577829376;  // EuRoC-like stamps, ns
constexpr int64_t kImagePeriod = 50'000'000;  // 20 Hz
constexpr int64_t kPosePeriod = 5'000'000;    // 200 Hz ground truth

/// A smooth trajectory: position linear in time, rotation about a fixed axis
/// at a constant rate (slerp and linear interpolation are exact on it).
Pose TruePose(int64_t ns) {
  const double t = static_cast<double>(ns - kT0) * 1e-9;
  Pose p = Pose::Identity();
  p.linear() = Eigen::AngleAxisd(0.3 + 0.2 * t, Eigen::Vector3d(1, 2, 3).normalized())
                   .toRotationMatrix();
  p.translation() = Eigen::Vector3d(1.0 + 0.4 * t, -2.0 + 0.1 * t, 0.5 - 0.2 * t);
  return p;
}

/// An images-only bag (EuRoC's layout: /cam0/image_raw with frame_id cam0,
/// an IMU topic, no camera_info, no tf); images at kT0 + i * kImagePeriod,
/// offset by 1.7 ms so that they fall between ground-truth samples.
void WriteImageBag(const std::string& file, const std::string& frame_id = "cam0",
                   int images = kImages) {
  rosbag::Bag bag(file, rosbag::bagmode::Write);
  for (int i = 0; i < images; ++i) {
    std_msgs::Header h;
    h.stamp.fromNSec(static_cast<uint64_t>(kT0 + i * kImagePeriod + 1'700'000));
    h.frame_id = frame_id;
    h.seq = static_cast<uint32_t>(i);
    cv::Mat grey(6, 8, CV_8UC1, cv::Scalar(10 + i));
    bag.write("/cam0/image_raw", h.stamp, *cv_bridge::CvImage(h, "mono8", grey).toImageMsg());
    sensor_msgs::Imu imu;
    imu.header = h;
    imu.header.frame_id = "imu4";
    bag.write("/imu0", h.stamp, imu);
  }
  bag.close();
}

/// TUM ground truth of TruePose at 200 Hz over [kT0, kT0 + span].
std::string TumText(int64_t span_ns) {
  std::ostringstream s;
  s << "# timestamp tx ty tz qx qy qz qw\n";
  for (int64_t ns = kT0; ns <= kT0 + span_ns; ns += kPosePeriod) {
    const Pose p = TruePose(ns);
    const Eigen::Quaterniond q(p.linear());
    s << FormatExact(euroc::NanosecondsToSeconds(ns)) << " " << FormatExact(p.translation().x())
      << " " << FormatExact(p.translation().y()) << " " << FormatExact(p.translation().z()) << " "
      << FormatExact(q.x()) << " " << FormatExact(q.y()) << " " << FormatExact(q.z()) << " "
      << FormatExact(q.w()) << "\n";
  }
  return s.str();
}

struct BagContents {
  std::map<std::string, size_t> count;  ///< messages per topic
  std::vector<geometry_msgs::TransformStamped> transforms;
  std::vector<sensor_msgs::CameraInfo> infos;
  std::vector<std_msgs::Header> images;
};

BagContents ReadBag(const std::string& file) {
  BagContents c;
  rosbag::Bag bag(file, rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    ++c.count[m.getTopic()];
    if (const auto tf = m.instantiate<tf2_msgs::TFMessage>()) {
      for (const auto& t : tf->transforms) c.transforms.push_back(t);
    } else if (const auto info = m.instantiate<sensor_msgs::CameraInfo>()) {
      c.infos.push_back(*info);
    } else if (m.getTopic() == "/cam0/image_raw") {
      c.images.push_back(m.instantiate<sensor_msgs::Image>()->header);
    }
  }
  return c;
}

Pose PoseOf(const geometry_msgs::TransformStamped& t) {
  const auto& p = t.transform.translation;
  const auto& q = t.transform.rotation;
  return PoseFromTranslationQuaternion(p.x, p.y, p.z, q.x, q.y, q.z, q.w);
}

double RotationError(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle();
}

AddPosesOptions TumOptions(const std::string& file) {
  AddPosesOptions o;
  o.format = GroundTruthFormat::kTum;
  o.groundtruth = file;
  return o;
}

TEST(BagPoses, TumPosesAtTheImageStampsEveryMessageKept) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  WriteText(dir / "gt.txt", TumText(kImages * kImagePeriod));
  const std::string before = ReadFile(dir / "in.bag");
  const AddPosesSummary s = AddPosesToBag(dir / "in.bag", dir / "out.bag", TumOptions(dir / "gt.txt"));
  EXPECT_EQ(ReadFile(dir / "in.bag"), before) << "the input bag was written";
  EXPECT_EQ(s.image_topic, "/cam0/image_raw");
  EXPECT_EQ(s.frame_id, "cam0");
  EXPECT_EQ(s.images, static_cast<size_t>(kImages));
  EXPECT_EQ(s.poses, static_cast<size_t>(kImages));
  EXPECT_EQ(s.messages, static_cast<size_t>(2 * kImages));
  EXPECT_EQ(s.camera_infos, 0u);  // no sensor.yaml
  const BagContents c = ReadBag(dir / "out.bag");
  EXPECT_EQ(c.count.at("/cam0/image_raw"), static_cast<size_t>(kImages));
  EXPECT_EQ(c.count.at("/imu0"), static_cast<size_t>(kImages));
  ASSERT_EQ(c.transforms.size(), static_cast<size_t>(kImages));
  for (int i = 0; i < kImages; ++i) {
    const geometry_msgs::TransformStamped& t = c.transforms[static_cast<size_t>(i)];
    EXPECT_EQ(t.header.frame_id, "world");
    EXPECT_EQ(t.child_frame_id, "cam0");
    EXPECT_EQ(t.header.stamp, c.images[static_cast<size_t>(i)].stamp) << "not at the image stamp";
    // TUM stamps are seconds in a double: 0.24 us resolution at 1.4e9 s,
    // 0.1 um of motion here.
    const Pose truth = TruePose(static_cast<int64_t>(t.header.stamp.toNSec()));
    EXPECT_LT((PoseOf(t).translation() - truth.translation()).norm(), 1e-6) << i;
    EXPECT_LT(RotationError(PoseOf(t), truth), 1e-6) << i;
  }
}

TEST(BagPoses, ReadBackByBagToTum) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag", "camera_optical");
  // camera_info (bag_to_tum needs it); add_poses_to_bag copies it.
  {
    rosbag::Bag bag(dir / "in.bag", rosbag::bagmode::Append);
    PinholeCamera cam;
    cam.width = 8;
    cam.height = 6;
    cam.fx = cam.fy = 10;
    cam.cx = 4;
    cam.cy = 3;
    for (int i = 0; i < kImages; ++i) {
      sensor_msgs::CameraInfo info = ToCameraInfo(cam);
      info.header.stamp.fromNSec(static_cast<uint64_t>(kT0 + i * kImagePeriod + 1'700'000));
      info.header.frame_id = "camera_optical";
      bag.write("/cam0/camera_info", info.header.stamp, info);
    }
  }
  WriteText(dir / "gt.txt", TumText(kImages * kImagePeriod));
  AddPosesToBag(dir / "in.bag", dir / "out.bag", TumOptions(dir / "gt.txt"));
  BagToTumOptions back;
  back.topics.image = "/cam0/image_raw";
  back.topics.camera_info = "/cam0/camera_info";
  const ConversionSummary r = ConvertBagToTum(dir / "out.bag", dir / "tum", back);
  EXPECT_EQ(r.frames, static_cast<size_t>(kImages));
  const std::vector<TimedPose> poses = ReadTrajectory(dir / "tum/groundtruth.txt");
  ASSERT_EQ(poses.size(), static_cast<size_t>(kImages));
  for (const TimedPose& p : poses) {
    const Pose truth = TruePose(std::llround(p.timestamp * 1e9));
    EXPECT_LT((p.camera_to_world.translation() - truth.translation()).norm(), 1e-6);
  }
}

constexpr const char* kSensorYaml =
    "%YAML:1.0\n"
    "sensor_type: camera\n"
    "T_BS:\n"
    "  cols: 4\n"
    "  rows: 4\n"
    "  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,\n"
    "         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,\n"
    "        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,\n"
    "         0.0, 0.0, 0.0, 1.0]\n"
    "rate_hz: 20\n"
    "resolution: [8, 6]\n"
    "camera_model: pinhole\n"
    "intrinsics: [10.5, 10.25, 4.0, 3.0]\n"
    "distortion_model: radial-tangential\n"
    "distortion_coefficients: [-0.28, 0.07, 0.0002, 1.8e-05]\n";

TEST(BagPoses, EurocBodyPosesWithTheCameraExtrinsicAndCameraInfo) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  WriteText(dir / "sensor.yaml", kSensorYaml);
  const Pose camera_to_body = euroc::ReadCameraSensor(dir / "sensor.yaml").camera_to_body;
  // Body poses whose camera pose is TruePose.
  std::ostringstream csv;
  csv << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], "
         "q_RS_z []\n";
  for (int64_t ns = kT0; ns <= kT0 + kImages * kImagePeriod; ns += kPosePeriod) {
    const Pose body = TruePose(ns) * camera_to_body.inverse();
    const Eigen::Quaterniond q(body.linear());
    csv << ns << "," << FormatExact(body.translation().x()) << ","
        << FormatExact(body.translation().y()) << "," << FormatExact(body.translation().z()) << ","
        << FormatExact(q.w()) << "," << FormatExact(q.x()) << "," << FormatExact(q.y()) << ","
        << FormatExact(q.z()) << "\n";
  }
  WriteText(dir / "data.csv", csv.str());
  AddPosesOptions o;
  o.format = GroundTruthFormat::kEuroc;
  o.groundtruth = dir / "data.csv";
  o.sensor_yaml = dir / "sensor.yaml";
  const AddPosesSummary s = AddPosesToBag(dir / "in.bag", dir / "out.bag", o);
  EXPECT_EQ(s.poses, static_cast<size_t>(kImages));
  EXPECT_EQ(s.camera_info_topic, "/cam0/camera_info");
  EXPECT_EQ(s.camera_infos, static_cast<size_t>(kImages));
  const BagContents c = ReadBag(dir / "out.bag");
  ASSERT_EQ(c.transforms.size(), static_cast<size_t>(kImages));
  for (const auto& t : c.transforms) {
    // The slerp of body poses composed with T_BS: within float-free rounding
    // of the true camera pose (the body rotates about another point).
    const Pose truth = TruePose(static_cast<int64_t>(t.header.stamp.toNSec()));
    EXPECT_LT((PoseOf(t).translation() - truth.translation()).norm(), 1e-6);
    EXPECT_LT(RotationError(PoseOf(t), truth), 1e-6);
  }
  ASSERT_EQ(c.infos.size(), static_cast<size_t>(kImages));
  for (size_t i = 0; i < c.infos.size(); ++i) {
    EXPECT_EQ(c.infos[i].header.stamp, c.images[i].stamp);
    EXPECT_EQ(c.infos[i].header.frame_id, "cam0");
    EXPECT_EQ(c.infos[i].width, 8u);
    EXPECT_DOUBLE_EQ(c.infos[i].K[0], 10.5);
    EXPECT_EQ(c.infos[i].distortion_model, "plumb_bob");
    EXPECT_DOUBLE_EQ(c.infos[i].D[0], -0.28);
  }
  // Without sensor.yaml: the body's poses, no camera_info.
  o.sensor_yaml.clear();
  const AddPosesSummary b = AddPosesToBag(dir / "in.bag", dir / "body.bag", o);
  EXPECT_EQ(b.camera_infos, 0u);
  const BagContents cb = ReadBag(dir / "body.bag");
  ASSERT_FALSE(cb.transforms.empty());
  const Pose body_truth =
      TruePose(static_cast<int64_t>(cb.transforms[0].header.stamp.toNSec())) *
      camera_to_body.inverse();
  EXPECT_LT((PoseOf(cb.transforms[0]).translation() - body_truth.translation()).norm(), 1e-6);
}

TEST(BagPoses, ImagesOutsideTheGroundTruthCountedAndAllOutsideRefused) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  // Ground truth over the middle images only: 2 before, some after.
  std::string gt = TumText(3 * kImagePeriod);
  WriteText(dir / "gt.txt", gt);
  const AddPosesSummary s = AddPosesToBag(dir / "in.bag", dir / "out.bag", TumOptions(dir / "gt.txt"));
  EXPECT_EQ(s.poses, 3u);
  EXPECT_EQ(s.before_start, 0u);
  EXPECT_EQ(s.after_end, static_cast<size_t>(kImages - 3));
  // A ground truth on another clock (seconds from 0): refused, both spans named.
  WriteText(dir / "zero.txt", "0.0 0 0 0 0 0 0 1\n1.0 0 0 0 0 0 0 1\n");
  const std::string e = ErrorOf([&] {
    AddPosesToBag(dir / "in.bag", dir / "bad.bag", TumOptions(dir / "zero.txt"));
  });
  EXPECT_NE(e.find("none of the 8 images"), std::string::npos) << e;
  EXPECT_NE(e.find("same clock"), std::string::npos) << e;
  EXPECT_NE(e.find("1403638538.579"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "bad.bag")) << "a failed run left a bag";
  // A gap wider than --max-gap is not bridged.
  WriteText(dir / "gap.txt", "1403638538.5 0 0 0 0 0 0 1\n1403638540.0 0 0 0 0 0 0 1\n");
  AddPosesOptions o = TumOptions(dir / "gap.txt");
  const std::string g = ErrorOf([&] { AddPosesToBag(dir / "in.bag", dir / "gap.bag", o); });
  EXPECT_NE(g.find(std::to_string(kImages) + " in gaps"), std::string::npos) << g;
  o.max_gap = 2.0;
  EXPECT_EQ(AddPosesToBag(dir / "in.bag", dir / "gap.bag", o).poses, static_cast<size_t>(kImages));
}

TEST(BagPoses, BadGroundTruthRefusedWithFileAndLine) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  const std::pair<const char*, const char*> cases[] = {
      {"", "no poses"},
      {"# only a comment\n", "no poses"},
      {"1403638538.6 0 0 nan 0 0 0 1\n", ":1"},
      {"1403638538.6 0 0 0 0 0 0 1\n1403638538.5 0 0 0 0 0 0 1\n", "strictly increasing"},
      {"1403638538.6 0 0 0 0 0 0 2\n", ":1"},
      {"1403638538.6 0 0 0 0 0 1\n", ":1"},
  };
  for (const auto& [text, expected] : cases) {
    WriteText(dir / "gt.txt", text);
    const std::string e = ErrorOf([&] {
      AddPosesToBag(dir / "in.bag", dir / "out.bag", TumOptions(dir / "gt.txt"));
    });
    EXPECT_NE(e.find(expected), std::string::npos) << "'" << text << "': " << e;
    EXPECT_NE(e.find("gt.txt"), std::string::npos) << e;
  }
  WriteText(dir / "data.csv", "1403638538577829376,1,2,nan,1,0,0,0\n");
  AddPosesOptions o;
  o.format = GroundTruthFormat::kEuroc;
  o.groundtruth = dir / "data.csv";
  const std::string e = ErrorOf([&] { AddPosesToBag(dir / "in.bag", dir / "out.bag", o); });
  EXPECT_NE(e.find("not finite"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "out.bag"));
}

TEST(BagPoses, BadBagsAndOptionsRefused) {
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  WriteText(dir / "gt.txt", TumText(kImages * kImagePeriod));
  const std::string before = ReadFile(dir / "in.bag");
  // The input as output, also through another path.
  for (const std::string& out : {dir / "in.bag", dir / "./in.bag"}) {
    const std::string e = ErrorOf([&] {
      AddPosesToBag(dir / "in.bag", out, TumOptions(dir / "gt.txt"));
    });
    EXPECT_NE(e.find("is the input bag"), std::string::npos) << e;
  }
  EXPECT_EQ(ReadFile(dir / "in.bag"), before);
  // Not a bag.
  WriteText(dir / "junk.bag", "no bag");
  EXPECT_NE(ErrorOf([&] {
              AddPosesToBag(dir / "junk.bag", dir / "o.bag", TumOptions(dir / "gt.txt"));
            }).find("cannot open bag"),
            std::string::npos);
  // Images without a frame_id: the child frame must be named.
  WriteImageBag(dir / "noframe.bag", "");
  EXPECT_NE(ErrorOf([&] {
              AddPosesToBag(dir / "noframe.bag", dir / "o.bag", TumOptions(dir / "gt.txt"));
            }).find("--frame-id"),
            std::string::npos);
  AddPosesOptions named = TumOptions(dir / "gt.txt");
  named.frame_id = "cam0";
  EXPECT_EQ(AddPosesToBag(dir / "noframe.bag", dir / "o.bag", named).frame_id, "cam0");
  // Several image topics: choose one.
  {
    rosbag::Bag bag(dir / "two.bag", rosbag::bagmode::Write);
    std_msgs::Header h;
    h.stamp.fromNSec(static_cast<uint64_t>(kT0 + 10'000'000));
    h.frame_id = "cam0";
    const auto img = cv_bridge::CvImage(h, "mono8", cv::Mat(2, 2, CV_8UC1)).toImageMsg();
    bag.write("/cam0/image_raw", h.stamp, *img);
    bag.write("/cam1/image_raw", h.stamp, *img);
  }
  const std::string two = ErrorOf([&] {
    AddPosesToBag(dir / "two.bag", dir / "o.bag", TumOptions(dir / "gt.txt"));
  });
  EXPECT_NE(two.find("several image topics (/cam0/image_raw, /cam1/image_raw)"), std::string::npos)
      << two;
  AddPosesOptions cam1 = TumOptions(dir / "gt.txt");
  cam1.image_topic = "/cam1/image_raw";
  EXPECT_EQ(AddPosesToBag(dir / "two.bag", dir / "o.bag", cam1).poses, 1u);
}

TEST(BagPoses, ASecondParentRefusedOrReplaced) {
  TempDir dir("bag_poses");
  WriteText(dir / "gt.txt", TumText(kImages * kImagePeriod));
  WriteImageBag(dir / "images.bag");
  // A bag that has its poses already (world -> cam0): adding a second parent
  // is refused; --replace drops the old transforms.
  AddPosesToBag(dir / "images.bag", dir / "posed.bag", TumOptions(dir / "gt.txt"));
  const std::string e = ErrorOf([&] {
    AddPosesToBag(dir / "posed.bag", dir / "twice.bag", TumOptions(dir / "gt.txt"));
  });
  EXPECT_NE(e.find("already has world -> cam0"), std::string::npos) << e;
  EXPECT_NE(e.find("second parent"), std::string::npos) << e;
  AddPosesOptions o = TumOptions(dir / "gt.txt");
  o.replace_existing = true;
  const AddPosesSummary s = AddPosesToBag(dir / "posed.bag", dir / "twice.bag", o);
  EXPECT_EQ(s.replaced, static_cast<size_t>(kImages));
  EXPECT_EQ(ReadBag(dir / "twice.bag").transforms.size(), static_cast<size_t>(kImages));
}

TEST(BagPoses, ToolExitCodes) {
  using testing_util::RunTool;
  if (!testing_util::ToolBuilt("add_poses_to_bag")) GTEST_SKIP() << "add_poses_to_bag not built";
  TempDir dir("bag_poses");
  WriteImageBag(dir / "in.bag");
  WriteText(dir / "gt.txt", TumText(kImages * kImagePeriod));
  auto run = [&](const std::vector<std::string>& args) { return RunTool("add_poses_to_bag", args); };
  const auto ok = run({"--bag", dir / "in.bag", "--out", dir / "out.bag", "--tum", dir / "gt.txt"});
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_NE(ok.output.find("8 transforms world -> cam0"), std::string::npos) << ok.output;
  const auto none = run({"--bag", dir / "in.bag", "--out", dir / "o.bag"});
  EXPECT_EQ(none.exit_code, 2) << none.output;
  EXPECT_NE(none.output.find("--tum FILE or --euroc FILE"), std::string::npos) << none.output;
  const auto both = run({"--bag", dir / "in.bag", "--out", dir / "o.bag", "--tum", dir / "gt.txt",
                         "--euroc", dir / "gt.txt"});
  EXPECT_EQ(both.exit_code, 2) << both.output;
  const auto yaml = run({"--bag", dir / "in.bag", "--out", dir / "o.bag", "--tum", dir / "gt.txt",
                         "--sensor-yaml", dir / "gt.txt"});
  EXPECT_EQ(yaml.exit_code, 2) << yaml.output;
  const auto same =
      run({"--bag", dir / "in.bag", "--out", dir / "in.bag", "--tum", dir / "gt.txt"});
  EXPECT_EQ(same.exit_code, 2) << same.output;
  WriteText(dir / "empty.txt", "");
  const auto empty =
      run({"--bag", dir / "in.bag", "--out", dir / "o.bag", "--tum", dir / "empty.txt"});
  EXPECT_EQ(empty.exit_code, 1) << empty.output;
  EXPECT_NE(empty.output.find("no poses"), std::string::npos) << empty.output;
}

/// Real data: the first 20 frames of the shared EuRoC MH_05 excerpt as an
/// images-only bag, with the ground truth's provenance copies (body poses
/// at 200 Hz, cam0 sensor.yaml) give the camera poses of its groundtruth.txt
/// (computed independently, T_WB * T_BS, 7 digits).
TEST(BagPoses, RealEurocMh05MatchesItsCameraGroundTruth) {
  const fs::path data = fs::path(FDM_SOURCE_DIR) / ".." / "shared" / "data" / "euroc_mh05";
  const fs::path meta = data / "source_meta";
  if (!fs::exists(meta / "state_groundtruth_estimate0_subset.csv")) {
    GTEST_SKIP() << "no shared EuRoC data at " << data;
  }
  TempDir dir("bag_poses");
  std::vector<int64_t> stamps;
  {
    std::ifstream rgb(data / "rgb.txt");
    rosbag::Bag bag(dir / "in.bag", rosbag::bagmode::Write);
    for (std::string line; std::getline(rgb, line) && stamps.size() < 20;) {
      if (line.empty() || line[0] == '#') continue;
      const std::string t = line.substr(0, line.find(' '));  // "s.nnnnnnnnn"
      const size_t dot = t.find('.');
      const int64_t ns = std::stoll(t.substr(0, dot)) * 1'000'000'000 + std::stoll(t.substr(dot + 1));
      stamps.push_back(ns);
      std_msgs::Header h;
      h.stamp.fromNSec(static_cast<uint64_t>(ns));
      h.frame_id = "cam0";
      bag.write("/cam0/image_raw", h.stamp,
                *cv_bridge::CvImage(h, "mono8", cv::Mat(480, 752, CV_8UC1, cv::Scalar(0)))
                     .toImageMsg());
    }
  }
  AddPosesOptions o;
  o.format = GroundTruthFormat::kEuroc;
  o.groundtruth = (meta / "state_groundtruth_estimate0_subset.csv").string();
  o.sensor_yaml = (meta / "cam0_sensor.yaml").string();
  const AddPosesSummary s = AddPosesToBag(dir / "in.bag", dir / "out.bag", o);
  EXPECT_EQ(s.poses, 20u);
  EXPECT_EQ(s.camera_infos, 20u);
  const std::vector<TimedPose> gt = ReadTrajectory((data / "groundtruth.txt").string());
  const BagContents c = ReadBag(dir / "out.bag");
  ASSERT_EQ(c.transforms.size(), 20u);
  for (size_t i = 0; i < 20; ++i) {
    EXPECT_EQ(static_cast<int64_t>(c.transforms[i].header.stamp.toNSec()), stamps[i]);
    EXPECT_NEAR(gt[i].timestamp, c.transforms[i].header.stamp.toSec(), 1e-6);
    const Pose p = PoseOf(c.transforms[i]);
    EXPECT_LT((p.translation() - gt[i].camera_to_world.translation()).norm(), 2e-6) << i;
    EXPECT_LT(RotationError(p, gt[i].camera_to_world), 1e-6) << i;
  }
  EXPECT_DOUBLE_EQ(c.infos.at(0).K[0], 458.654);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
