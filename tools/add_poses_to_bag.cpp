// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// add_poses_to_bag: writes a new bag with every message of a bag plus the
// poses of a TUM or EuRoC ground-truth file as /tf (world -> the camera's
// frame at each image stamp), e.g. for the public EuRoC bags, which carry
// images but no camera pose. See tools/lib/bag_poses.h.
#include <iostream>
#include <string>

#include "cli.h"
#include "lib/output_guard.h"
#include "lib/bag_poses.h"
#include "progress.h"

int main(int argc, char** argv) {
  std::string in, out, tum, euroc;
  fdm::AddPosesOptions options;
  auto app = fdm::cli::MakeApp(
      "add_poses_to_bag",
      "Writes a new bag: every message of --bag plus the poses of a TUM or EuRoC ground-truth "
      "file as /tf (world -> camera frame, interpolated to each image stamp); with a EuRoC "
      "sensor.yaml the camera pose T_WB * T_BS and, if the bag has none, camera_info.");
  app->add_option("--bag", in, "bag to read (never written)")->required()->type_name("FILE.bag");
  app->add_option("--out", out,
                  "bag to write (another file; replaced when complete, a failed run leaves none)")
      ->required()
      ->type_name("FILE.bag");
  auto* tum_opt = app->add_option("--tum", tum,
                                  "TUM ground truth: timestamp tx ty tz qx qy qz qw (s, "
                                  "camera-to-world)")
                      ->type_name("FILE");
  auto* euroc_opt = app->add_option("--euroc", euroc,
                                    "EuRoC ground truth: state_groundtruth_estimate0/data.csv "
                                    "(ns, body-to-world)")
                        ->type_name("FILE");
  tum_opt->excludes(euroc_opt);
  app->add_option("--sensor-yaml", options.sensor_yaml,
                  "with --euroc: the camera's sensor.yaml (mav0/cam0/sensor.yaml): T_BS, and "
                  "camera_info if the bag has none")
      ->type_name("FILE")
      ->needs(euroc_opt);
  app->add_option("--image-topic", options.image_topic,
                  "image topic (default: the bag's only image topic)")
      ->type_name("T");
  app->add_option("--camera-info-topic", options.camera_info_topic,
                  "camera_info written from --sensor-yaml (default: beside the image topic)")
      ->type_name("T");
  app->add_option("--tf-topic", options.tf_topic, "tf topic")->type_name("T");
  app->add_option("--world-frame", options.world_frame, "parent frame (the node's ~world_frame)")
      ->type_name("W");
  app->add_option("--frame-id", options.frame_id,
                  "child frame (default: the images' header.frame_id, which the node looks up)")
      ->type_name("F");
  app->add_option("--max-gap", options.max_gap, "widest ground-truth gap interpolated over, s")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  app->add_flag("--replace", options.replace_existing,
                "drop transforms of the bag that already give the child frame a parent");
  app->add_option("--compression", options.compression, "chunk compression: none, lz4 or bz2")
      ->type_name("C")
      ->check(fdm::cli::Checked(fdm::ValidateBagCompression));
  return fdm::cli::Main(*app, argc, argv, [&] {
    if (tum.empty() == euroc.empty()) {
      throw fdm::cli::BadArgs("one of --tum FILE or --euroc FILE is required");
    }
    options.format = tum.empty() ? fdm::GroundTruthFormat::kEuroc : fdm::GroundTruthFormat::kTum;
    options.groundtruth = tum.empty() ? euroc : tum;
    try {  // never a device (e.g. /dev/null), never an input
      fdm::CheckOutputFile(out, {in, options.groundtruth, options.sensor_yaml});
    } catch (const fdm::OutputFolderError& e) {
      throw fdm::cli::BadArgs(std::string("--out: ") + e.what());
    }
    options.progress = fdm::cli::ProgressLine("add_poses_to_bag", "message", 200);
    fdm::AddPosesSummary s;
    try {
      s = fdm::AddPosesToBag(in, out, options);
    } catch (const fdm::BagOptionError& e) {
      throw fdm::cli::BadArgs(e.what());  // e.g. --out naming the input
    }
    std::cout << "add_poses_to_bag: wrote " << out << ": " << s.messages << " messages of " << in
              << " and " << s.poses << " transforms " << options.world_frame << " -> "
              << s.frame_id << " on " << options.tf_topic << " for the " << s.images
              << " images on " << s.image_topic;
    if (s.camera_infos > 0) {
      std::cout << "; " << s.camera_infos << " camera_info on " << s.camera_info_topic
                << " from " << options.sensor_yaml;
    }
    if (s.replaced > 0) std::cout << "; " << s.replaced << " earlier transforms replaced";
    std::cout << "\n";
    const size_t without = s.before_start + s.after_end + s.in_gap;
    if (without > 0) {
      std::cout << "  " << without << " images without a pose (no transform): " << s.before_start
                << " before the ground truth starts, " << s.after_end << " after it ends, "
                << s.in_gap << " in gaps wider than " << options.max_gap << " s\n";
    }
    if (options.format == fdm::GroundTruthFormat::kEuroc && options.sensor_yaml.empty()) {
      std::cout << "  note: without --sensor-yaml these are the body's poses; the node needs "
                   "the camera's (give the body -> camera transform on tf, or --sensor-yaml)\n";
    }
    return fdm::cli::kOk;
  });
}
