// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// ~camera_info_url's calibration files (camera_info_file.h): EuRoC's
// sensor.yaml, camera_calibration_parsers' YAML and INI, file:// and
// package:// URLs, refused files; frame ids with a leading slash; the
// causes of tf2 lookup failures in words.
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "camera_info_file.h"

namespace fdm {
namespace {

class TempFile {
 public:
  TempFile(const std::string& suffix, const std::string& text) {
    path_ = "/tmp/fdm_camera_info_test_" + std::to_string(::getpid()) + "_" +
            std::to_string(counter_++) + suffix;
    std::ofstream(path_) << text;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  const std::string& path() const { return path_; }

 private:
  static int counter_;
  std::string path_;
};
int TempFile::counter_ = 0;

// EuRoC MH_05's cam0/sensor.yaml as the dataset ships it (OpenCV's first line).
const char* kEurocSensor = R"(%YAML:1.0
sensor_type: camera
comment: VI-Sensor cam0 (MT9M034)
T_BS:
  cols: 4
  rows: 4
  data: [0.0148655429818, -0.999880929698, 0.00414029679422, -0.0216401454975,
         0.999557249008, 0.0149672133247, 0.025715529948, -0.064676986768,
        -0.0257744366974, 0.00375618835797, 0.999660727178, 0.00981073058949,
         0.0, 0.0, 0.0, 1.0]
rate_hz: 20
resolution: [752, 480]
camera_model: pinhole
intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv
distortion_model: radial-tangential
distortion_coefficients: [-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05]
)";

TEST(CameraInfoFile, ReadsEurocSensorYaml) {
  TempFile f("_sensor.yaml", kEurocSensor);
  const sensor_msgs::CameraInfo info = ReadCameraInfoFile(f.path());
  EXPECT_EQ(info.width, 752u);
  EXPECT_EQ(info.height, 480u);
  EXPECT_DOUBLE_EQ(info.K[0], 458.654);
  EXPECT_DOUBLE_EQ(info.K[4], 457.296);
  EXPECT_DOUBLE_EQ(info.K[2], 367.215);
  EXPECT_DOUBLE_EQ(info.K[5], 248.375);
  EXPECT_EQ(info.distortion_model, "plumb_bob");
  ASSERT_EQ(info.D.size(), 5u);
  EXPECT_DOUBLE_EQ(info.D[0], -0.28340811);
  EXPECT_DOUBLE_EQ(info.D[3], 1.76187114e-05);
  EXPECT_DOUBLE_EQ(info.D[4], 0.0);
  EXPECT_DOUBLE_EQ(info.P[0], 458.654);
  EXPECT_DOUBLE_EQ(info.R[8], 1.0);
  // The same through a file:// URL.
  EXPECT_EQ(ReadCameraInfoFile("file://" + f.path()).K[0], info.K[0]);
}

TEST(CameraInfoFile, ReadsCalibrationParsersYamlAndIni) {
  const std::string shipped = std::string(FDM_SOURCE_DIR) + "/config/tum_freiburg3.yaml";
  const sensor_msgs::CameraInfo yaml = ReadCameraInfoFile(shipped);
  EXPECT_EQ(yaml.width, 640u);
  EXPECT_DOUBLE_EQ(yaml.K[0], 535.4);
  EXPECT_DOUBLE_EQ(yaml.K[4], 539.2);
  EXPECT_DOUBLE_EQ(yaml.K[2], 320.1);
  EXPECT_DOUBLE_EQ(yaml.K[5], 247.6);
  TempFile ini(".ini", R"(# oST version 5.0 parameters

[image]

width
640

height
480

[narrow_stereo]

camera matrix
525.000000 0.000000 319.500000
0.000000 525.000000 239.500000
0.000000 0.000000 1.000000

distortion
0.100000 0.000000 0.000000 0.000000 0.000000

rectification
1.000000 0.000000 0.000000
0.000000 1.000000 0.000000
0.000000 0.000000 1.000000

projection
525.000000 0.000000 319.500000 0.000000
0.000000 525.000000 239.500000 0.000000
0.000000 0.000000 1.000000 0.000000
)");
  const sensor_msgs::CameraInfo from_ini = ReadCameraInfoFile(ini.path());
  EXPECT_EQ(from_ini.width, 640u);
  EXPECT_DOUBLE_EQ(from_ini.K[0], 525.0);
  ASSERT_GE(from_ini.D.size(), 1u);
  EXPECT_DOUBLE_EQ(from_ini.D[0], 0.1);
}

TEST(CameraInfoFile, ResolvesPackageUrls) {
  if (!std::getenv("ROS_PACKAGE_PATH")) GTEST_SKIP() << "ROS_PACKAGE_PATH not set";
  const sensor_msgs::CameraInfo info =
      ReadCameraInfoFile("package://fpga_depth_mapper/config/tum_freiburg3.yaml");
  EXPECT_DOUBLE_EQ(info.K[0], 535.4);
  EXPECT_THROW(ResolveCameraInfoUrl("package://no_such_package_xyz/a.yaml"),
               std::invalid_argument);
}

TEST(CameraInfoFile, RefusesWhatIsNoCalibration) {
  const auto message = [](const std::string& url) {
    try {
      ReadCameraInfoFile(url);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("/nonexistent/cam.yaml").find("cannot be opened"), std::string::npos);
  EXPECT_NE(message("http://host/cam.yaml").find("expected file:///PATH"), std::string::npos);
  EXPECT_NE(message("package://").find("expected package://PACKAGE/PATH"), std::string::npos);
  TempFile other(".yaml", "a: 1\nb: [2, 3]\n");
  EXPECT_NE(message(other.path()).find("neither a camera_calibration_parsers YAML"),
            std::string::npos);
  TempFile broken(".yaml", "a: [1, 2\n");
  EXPECT_NE(message(broken.path()).find("not valid YAML"), std::string::npos);
  std::string zero_fx = kEurocSensor;
  zero_fx.replace(zero_fx.find("458.654"), 7, "0");
  TempFile bad_k("_sensor.yaml", zero_fx);
  EXPECT_NE(message(bad_k.path()).find("fx > 0"), std::string::npos);
  std::string fisheye = kEurocSensor;
  fisheye.replace(fisheye.find("radial-tangential"), 17, "equidistant");
  TempFile bad_model("_sensor.yaml", fisheye);
  EXPECT_NE(message(bad_model.path()).find("only radial-tangential"), std::string::npos);
}

TEST(FrameIds, LeadingSlashIsStrippedOnce) {
  bool stripped = false;
  EXPECT_EQ(StripLeadingSlash("/openni_rgb_optical_frame", &stripped), "openni_rgb_optical_frame");
  EXPECT_TRUE(stripped);
  EXPECT_EQ(StripLeadingSlash("cam0", &stripped), "cam0");
  EXPECT_FALSE(stripped);
  EXPECT_EQ(StripLeadingSlash("", &stripped), "");
  EXPECT_FALSE(stripped);
}

TEST(TfFailure, CauseIsNamed) {
  EXPECT_NE(TfFailureCause("Invalid argument \"/world\" passed to lookupTransform argument "
                           "target_frame - in tf2 frame_ids cannot start with a '/' like: ")
                .find("leading slash"),
            std::string::npos);
  EXPECT_NE(TfFailureCause("Lookup would require extrapolation into the future.  Requested time "
                           "1 but the latest data is at time 0.5")
                .find("into the future"),
            std::string::npos);
  EXPECT_NE(TfFailureCause("Lookup would require extrapolation into the past.").find("older"),
            std::string::npos);
  EXPECT_NE(TfFailureCause("\"world\" passed to lookupTransform argument target_frame does not "
                           "exist. ")
                .find("frame unknown"),
            std::string::npos);
  EXPECT_NE(TfFailureCause("Could not find a connection between 'world' and 'cam' because they "
                           "are not part of the same tree.")
                .find("not connected"),
            std::string::npos);
}

}  // namespace
}  // namespace fdm

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
