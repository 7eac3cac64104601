// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// camera_info_yaml: writes the intrinsics of a dataset's camera.txt (TUM
// layout) or of a EuRoC cam0/sensor.yaml as a camera_calibration_parsers
// YAML file, for mapping_node's ~camera_info_url (or any camera driver's
// camera_info_url):
//
//   camera_info_yaml --camera DATASET/camera.txt --out cam.yaml [--camera-name N] [--force]
//   camera_info_yaml --sensor-yaml mav0/cam0/sensor.yaml --out cam0.yaml
//
// The output is written under a temporary name and renamed when complete;
// an existing file is replaced only with --force, never a device, a folder
// or the input itself. Exit status: 0 ok, 1 unusable input or write
// failure, 2 bad arguments or a refused output.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>

#include <camera_calibration_parsers/parse.h>
#include <sensor_msgs/CameraInfo.h>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "lib/bag_conversion.h"
#include "lib/euroc.h"

namespace {

// The output must be absent or a regular file (replaced only with --force),
// never the input; its extension tells camera_calibration_parsers the format.
void CheckOutput(const std::string& out, const std::string& input, bool force) {
  namespace fs = std::filesystem;
  const std::string ext = fs::path(out).extension().string();
  if (ext != ".yaml" && ext != ".yml") {
    throw fdm::cli::BadArgs("--out " + out + ": expected a .yaml or .yml file name");
  }
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(out, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_regular_file(st)) {
    throw fdm::cli::BadArgs("--out " + out + ": exists and is not a regular file (a device, "
                            "folder or link is never replaced)");
  }
  if (fs::equivalent(out, input, ec)) {
    throw fdm::cli::BadArgs("--out " + out + " is the input " + input);
  }
  if (!force) {
    throw fdm::cli::BadArgs("--out " + out + " exists; pass --force to replace it");
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string camera_txt, sensor_yaml, out, name = "camera";
  bool force = false;
  auto app = fdm::cli::MakeApp(
      "camera_info_yaml",
      "Writes camera.txt (TUM layout) or a EuRoC sensor.yaml as a camera_calibration_parsers "
      "YAML file (mapping_node ~camera_info_url).");
  auto* cam = app->add_option("--camera", camera_txt, "camera.txt: fx fy cx cy width height "
                                                     "[, k1 k2 p1 p2 k3]")
                  ->type_name("FILE");
  auto* sensor = app->add_option("--sensor-yaml", sensor_yaml, "EuRoC mav0/cam0/sensor.yaml")
                     ->type_name("FILE");
  cam->excludes(sensor);
  sensor->excludes(cam);
  app->add_option("--out", out, "YAML file to write (.yaml / .yml)")->required()->type_name("FILE");
  app->add_option("--camera-name", name, "camera_name in the file")->type_name("NAME");
  app->add_flag("--force", force, "replace an existing output file");
  return fdm::cli::Main(*app, argc, argv, [&] {
    if (camera_txt.empty() == sensor_yaml.empty()) {
      throw fdm::cli::BadArgs("give one of --camera and --sensor-yaml");
    }
    const std::string input = camera_txt.empty() ? sensor_yaml : camera_txt;
    CheckOutput(out, input, force);
    const fdm::PinholeCamera camera = camera_txt.empty()
                                          ? fdm::euroc::ReadCameraSensor(sensor_yaml).camera
                                          : fdm::ReadCameraFile(camera_txt);
    camera.Validate();
    // Temporary name with the same extension, renamed when complete.
    const std::filesystem::path target(out);
    const std::string tmp = (target.parent_path() / ("." + target.stem().string() + ".tmp-" +
                                                    std::to_string(::getpid()) +
                                                    target.extension().string()))
                                .string();
    if (!camera_calibration_parsers::writeCalibration(tmp, name, fdm::ToCameraInfo(camera))) {
      std::remove(tmp.c_str());
      throw std::runtime_error(out + ": camera_calibration_parsers could not write it");
    }
    if (std::rename(tmp.c_str(), out.c_str()) != 0) {
      std::remove(tmp.c_str());
      throw std::runtime_error(out + ": cannot rename the temporary file into place");
    }
    std::cout << "camera_info_yaml: wrote " << out << " (" << camera.ToString() << ")\n";
    return fdm::cli::kOk;
  });
}
