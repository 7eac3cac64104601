// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// render_dataset: renders a synthetic sequence with exact ground truth into
// the TUM layout of DESIGN.md section 8 (see tools/lib/renderer.h).
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <limits>
#include <stdexcept>
#include <string>

#include "cli.h"
#include "lib/renderer.h"

namespace {

// "DEG,M" of --pose-jitter / --pose-drift.
void ParsePair(const std::string& flag, const std::string& text, double* deg, double* m) {
  const size_t comma = text.find(',');
  std::string a = text.substr(0, comma),
              b = comma == std::string::npos ? "" : text.substr(comma + 1);
  if (comma == std::string::npos || !fdm::cli::kFinite(a).empty() ||
      !fdm::cli::kFinite(b).empty()) {
    throw CLI::ValidationError(flag, "expected DEG,M (two numbers), got '" + text + "'");
  }
  *deg = std::stod(a);
  *m = std::stod(b);
}

}  // namespace

int main(int argc, char** argv) {
  fdm::render::DatasetJob job;
  job.scene.clear();
  auto app = fdm::cli::MakeApp(
      "render_dataset",
      "Renders a synthetic sequence with exact ground truth into the TUM layout. Intrinsics: "
      "fx = fy = 525 * W / 640, cx = (W - 1) / 2, cy = (H - 1) / 2, no distortion.");
  app->add_option("--scene", job.scene, "desk, room or corridor")
      ->required()
      ->type_name("desk|room|corridor");
  app->add_option("--out", job.out, "output folder (TUM layout)")->required()->type_name("DIR");
  app->add_option("--frames", job.frames, "number of frames")
      ->type_name("N")
      ->check(CLI::Range(1, 1000000));
  app->add_option("--fps", job.fps, "frame rate, Hz")->type_name("F")->check(fdm::cli::kFinite);
  app->add_option("--start-time", job.start_time, "timestamp of the first frame, s (> 0)")
      ->type_name("T")
      ->check(fdm::cli::kPositive);
  app->add_option("--seed", job.seed, "texture / noise seed, unsigned integer")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  app->add_option("--width", job.width, "image width")->type_name("W")->check(CLI::Range(1, 16384));
  app->add_option("--height", job.height, "image height")
      ->type_name("H")
      ->check(CLI::Range(1, 16384));
  app->add_option("--supersample", job.render.supersample, "K x K jittered samples per pixel")
      ->type_name("K")
      ->check(CLI::Range(1, 8));
  app->add_option("--noise", job.render.noise_sigma, "Gaussian sensor noise, grey levels")
      ->type_name("SIGMA")
      ->check(fdm::cli::kFinite);
  app->add_option("--exposure-drift", job.render.exposure_drift,
                  "relative gain drift amplitude, [0, 1)")
      ->type_name("A")
      ->check(fdm::cli::kFinite);
  app->add_option("--motion-blur", job.render.motion_blur,
                  "sub-frame poses averaged over half a frame period (1 = off)")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  app->add_option("--threads", job.render.threads, "row-parallel render threads")
      ->type_name("T")
      ->check(CLI::Range(1, 256));
  app->add_option_function<std::string>(
         "--pose-jitter",
         [&](const std::string& v) {
           ParsePair("--pose-jitter", v, &job.pose_noise.jitter_rotation_deg,
                     &job.pose_noise.jitter_translation_m);
         },
         "independent per-frame noise on the written groundtruth.txt, sigma per axis of the "
         "rotation (deg) and translation (m), e.g. 0.3,0.003 (mocap-like); the images stay "
         "exact, the exact poses go to groundtruth_exact.txt")
      ->type_name("DEG,M");
  app->add_option_function<std::string>(
         "--pose-drift",
         [&](const std::string& v) {
           ParsePair("--pose-drift", v, &job.pose_noise.drift_rotation_deg,
                     &job.pose_noise.drift_translation_m);
         },
         "random-walk drift on groundtruth.txt (odometry-like), sigma per axis of the increment "
         "over one second, deg/sqrt(s) and m/sqrt(s)")
      ->type_name("DEG,M");
  app->add_option("--preview", job.preview, "contact sheet: first / middle / last frame and depth")
      ->type_name("FILE.png");
  return fdm::cli::Main(*app, argc, argv, [&] {
    try {
      job.Validate();
    } catch (const std::invalid_argument& e) {
      throw fdm::cli::BadArgs(e.what());
    }
    std::cout << "render_dataset: scene " << job.scene << ", " << job.frames << " frames "
              << job.width << "x" << job.height << " at " << job.fps << " fps -> " << job.out
              << std::endl;
    const fdm::render::DatasetSummary s = fdm::render::RenderDataset(job, &std::cout);
    std::cout << std::fixed << std::setprecision(3) << "done: " << s.frames << " frames, "
              << s.seconds_per_frame << " s/frame wall, " << s.cpu_seconds_per_frame
              << " s/frame cpu (" << job.render.threads << " thread"
              << (job.render.threads == 1 ? "" : "s") << "), gradient share (>5) "
              << std::setprecision(3) << s.gradient_share << ", depth " << s.min_depth << " - "
              << s.max_depth << " m, unknown depth " << s.unknown_depth_share
              << ", motion per frame " << s.mean_translation_per_frame * 100 << " cm "
              << s.mean_rotation_per_frame << " deg" << std::endl;
    if (!job.preview.empty()) std::cout << "preview: " << job.preview << std::endl;
    return fdm::cli::kOk;
  });
}
