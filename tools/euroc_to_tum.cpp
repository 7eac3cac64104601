// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// euroc_to_tum: converts cam0 of a EuRoC MAV folder to the TUM layout
// (DESIGN.md section 8), composing the body ground truth with the cam0
// extrinsic (see tools/lib/euroc.h).
//
//   euroc_to_tum --euroc DIR --out DIR [--max-frames N] [--start S]
//
// Exit status: 0 on success, 1 on unusable input, 2 for bad arguments.
#include <chrono>
#include <iostream>
#include <string>

#include "cli.h"
#include "progress.h"
#include "lib/euroc.h"
#include "lib/output_guard.h"

int main(int argc, char** argv) {
  std::string euroc_dir, out_dir;
  fdm::euroc::ConvertOptions options;
  bool force = false;
  auto app =
      fdm::cli::MakeApp("euroc_to_tum", "Converts cam0 of a EuRoC MAV folder to the TUM layout.");
  app->add_option("--euroc", euroc_dir,
                  "EuRoC sequence: the folder containing mav0/, or mav0 itself")
      ->required()
      ->type_name("DIR");
  app->add_option("--out", out_dir,
                  "output TUM-layout folder (rgb/, rgb.txt, groundtruth.txt, camera.txt with "
                  "the distorted cam0 model)")
      ->required()
      ->type_name("DIR");
  app->add_flag("--force", force,
                "replace an earlier output of the package's tools (a folder with the marker "
                "file .fpga_depth_mapper_output), clearing it first");
  app->add_option("--max-frames", options.max_frames, "convert at most N images (0: all)")
      ->type_name("N")
      ->check(fdm::cli::kNonNegative);
  app->add_option("--start", options.start, "skip the first S images of cam0/data.csv")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  return fdm::cli::Main(*app, argc, argv, [&] {
    try {  // offline_mapper's folder guard: never into the input, never over data
      fdm::OutputOptions guard;
      guard.force = force;
      guard.input_dataset = euroc_dir;
      fdm::PrepareOutputFolder(out_dir, guard);
    } catch (const fdm::OutputFolderError& e) {
      throw fdm::cli::BadArgs(std::string("--out: ") + e.what());
    }
    const auto t0 = std::chrono::steady_clock::now();
    options.progress = fdm::cli::ProgressLine("euroc_to_tum", "frame", 10);
    const fdm::euroc::ConvertReport r = fdm::euroc::ConvertEurocToTum(euroc_dir, out_dir, options);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::cout << "euroc_to_tum: read " << r.mav0 << " (" << r.images_listed
              << " images listed), wrote " << r.written << " frames to " << out_dir;
    if (r.without_pose > 0) {
      std::cout << ", skipped " << r.without_pose << " without ground truth";
    }
    std::cout << " in " << s << " s\n"
              << "  camera " << r.sensor.camera.ToString() << "\n";
    return fdm::cli::kOk;
  });
}
