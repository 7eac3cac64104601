// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// bag_to_tum: writes a TUM-layout dataset folder from a rosbag's image,
// camera_info, /tf and (optional) depth topics. See tools/lib/bag_conversion.h.
#include <cstdlib>
#include <iostream>
#include <string>

#include "cli.h"
#include "progress.h"
#include "lib/bag_conversion.h"
#include "lib/output_guard.h"

int main(int argc, char** argv) {
  std::string bag, out;
  fdm::BagToTumOptions options;
  bool force = false;
  auto app = fdm::cli::MakeApp(
      "bag_to_tum",
      "Writes a TUM-layout dataset folder from a rosbag's image, camera_info, /tf "
      "and (optional) depth topics.");
  app->add_option("--bag", bag, "bag to read")->required()->type_name("FILE.bag");
  app->add_option("--out", out, "TUM-layout folder to write")->required()->type_name("DIR");
  app->add_flag("--force", force,
                "replace an earlier output of the package's tools (a folder with the marker "
                "file .fpga_depth_mapper_output), clearing it first");
  app->add_flag(
      "--no-depth", [&](int64_t) { options.read_depth = false; }, "ignore the depth topic");
  app->add_option("--pose-tolerance", options.pose_tolerance,
                  "max |tf stamp - image stamp|, s (0: equal stamps)")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  fdm::AddTopicFlags(*app, &options.topics);
  return fdm::cli::Main(*app, argc, argv, [&] {
    try {  // offline_mapper's folder guard: absent, empty or an earlier output
      fdm::CheckFolderHoldsNoInput(out, {bag});
      fdm::OutputOptions guard;
      guard.force = force;
      fdm::PrepareOutputFolder(out, guard);
    } catch (const fdm::OutputFolderError& e) {
      throw fdm::cli::BadArgs(std::string("--out: ") + e.what());
    }
    options.progress = fdm::cli::ProgressLine("bag_to_tum", "image");
    const fdm::ConversionSummary s = fdm::ConvertBagToTum(bag, out, options);
    std::cout << "bag_to_tum: wrote " << s.frames << " frames (" << s.depth_frames
              << " with depth) to " << out;
    if (s.skipped_no_pose > 0) std::cout << "; " << s.skipped_no_pose << " images had no pose";
    if (s.skipped_other > 0) {
      std::cout << "; " << s.skipped_other << " messages dropped (depth without image or "
                << "stamps out of order)";
    }
    if (s.depth_pixels_dropped > 0) {
      std::cout << "; " << s.depth_pixels_dropped
                << " depth pixels beyond the PNG range stored as unknown";
    }
    std::cout << std::endl;
    return fdm::cli::kOk;
  });
}
