// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// tum_to_bag: writes a TUM-layout dataset folder as a rosbag (mono8 images,
// raw or as JPEG / PNG CompressedImage, camera_info, /tf world -> camera optical frame, optional 32FC1 GT depth).
// See tools/lib/bag_conversion.h for the bag contents.
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli.h"
#include "progress.h"
#include "lib/bag_conversion.h"
#include "lib/output_guard.h"

int main(int argc, char** argv) {
  std::string dataset, out;
  fdm::TumToBagOptions options;
  auto app = fdm::cli::MakeApp(
      "tum_to_bag",
      "Writes a TUM-layout dataset folder as a rosbag (mono8 images, camera_info, "
      "/tf world -> camera optical frame, optional 32FC1 ground-truth depth).");
  app->add_option("--dataset", dataset,
                  "TUM-layout folder (rgb.txt, groundtruth.txt, camera.txt, [depth.txt])")
      ->required()
      ->type_name("DIR");
  app->add_option("--out", out,
                  "bag to write (replaced when complete; a failed run leaves no partial bag)")
      ->required()
      ->type_name("FILE.bag");
  app->add_flag(
      "--no-depth", [&](int64_t) { options.write_depth = false; },
      "do not write the ground-truth depth topic");
  app->add_flag(
      "--no-poses", [&](int64_t) { options.write_poses = false; },
      "do not write /tf (images and camera_info only: --poses track, or add_poses_to_bag)");
  app->add_option("--compression", options.compression, "chunk compression: none, lz4 or bz2")
      ->type_name("C")
      ->check(fdm::cli::Checked(fdm::ValidateBagCompression));
  app->add_option("--image-format", options.image_format,
                  "raw (sensor_msgs/Image), or jpeg / png (sensor_msgs/CompressedImage on "
                  "<image topic>/compressed)")
      ->type_name("F")
      ->check(fdm::cli::Checked(fdm::ValidateBagImageFormat));
  app->add_option("--jpeg-quality", options.jpeg_quality, "JPEG quality, 1..100")
      ->type_name("Q")
      ->check(CLI::Range(1, 100));
  app->add_option("--tolerance", options.association_tolerance,
                  "image <-> pose / depth association, s")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  fdm::AddTopicFlags(*app, &options.topics);
  return fdm::cli::Main(*app, argc, argv, [&] {
    try {  // never a device, never into the dataset (e.g. --out DATASET/rgb.txt)
      fdm::CheckOutputFile(out, {}, {dataset});
    } catch (const fdm::OutputFolderError& e) {
      throw fdm::cli::BadArgs(std::string("--out: ") + e.what());
    }
    options.progress = fdm::cli::ProgressLine("tum_to_bag", "frame");
    const fdm::ConversionSummary s = fdm::ConvertTumToBag(dataset, out, options);
    std::cout << "tum_to_bag: wrote " << s.frames << " frames (" << s.depth_frames
              << " with depth) to " << out;
    if (s.skipped_no_pose > 0) {
      std::cout << "; " << s.skipped_no_pose << " images without a pose were left out";
    }
    std::cout << std::endl;
    return fdm::cli::kOk;
  });
}
