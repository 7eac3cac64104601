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

#include "lib/renderer.h"

namespace {

constexpr int kUsageError = 2;

const char* const kUsage =
    "usage: render_dataset --scene desk|room|corridor --out DIR [options]\n"
    "  --frames N          number of frames (default 60)\n"
    "  --fps F             frame rate, Hz (default 30)\n"
    "  --start-time T      timestamp of the first frame, s (default 1, > 0)\n"
    "  --seed S            texture / noise seed, unsigned integer (default 1)\n"
    "  --width W           image width (default 640)\n"
    "  --height H          image height (default 480)\n"
    "  --supersample K     K x K jittered samples per pixel, 1..8 (default 2)\n"
    "  --noise SIGMA       Gaussian sensor noise, grey levels (default 0)\n"
    "  --exposure-drift A  relative gain drift amplitude, [0, 1) (default 0)\n"
    "  --motion-blur N     sub-frame poses averaged over half a frame period (default 1 = off)\n"
    "  --threads T         row-parallel render threads (default 1)\n"
    "  --pose-jitter DEG,M independent per-frame noise on the written groundtruth.txt, sigma per\n"
    "                      axis of the rotation (deg) and translation (m), e.g. 0.3,0.003\n"
    "                      (mocap-like); the images stay exact, the exact poses go to\n"
    "                      groundtruth_exact.txt\n"
    "  --pose-drift DEG,M  random-walk drift on groundtruth.txt (odometry-like), sigma per axis\n"
    "                      of the increment over one second, deg/sqrt(s) and m/sqrt(s)\n"
    "  --preview FILE.png  contact sheet: first / middle / last frame and depth\n"
    "Intrinsics: fx = fy = 525 * W / 640, cx = (W - 1) / 2, cy = (H - 1) / 2, no distortion.\n";

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

double ParseDouble(const std::string& flag, const std::string& text) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty() || !std::isfinite(v)) {
    throw UsageError(flag + " expects a number, got '" + text + "'");
  }
  return v;
}

long long ParseInt(const std::string& flag, const std::string& text, long long lo, long long hi) {
  size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) {
    throw UsageError(flag + " expects an integer, got '" + text + "'");
  }
  if (v < lo || v > hi) {
    throw UsageError(flag + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                     "], got " + text);
  }
  return v;
}

fdm::render::DatasetJob ParseArgs(int argc, char** argv) {
  fdm::render::DatasetJob job;
  job.scene.clear();
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::cout << kUsage;
      std::exit(0);
    }
    if (flag.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + flag + "'");
    if (i + 1 >= argc) throw UsageError(flag + " needs a value");
    const std::string value = argv[++i];
    if (flag == "--scene") {
      job.scene = value;
    } else if (flag == "--out") {
      job.out = value;
    } else if (flag == "--frames") {
      job.frames = static_cast<int>(ParseInt(flag, value, 1, 1000000));
    } else if (flag == "--fps") {
      job.fps = ParseDouble(flag, value);
    } else if (flag == "--start-time") {
      job.start_time = ParseDouble(flag, value);
      if (!(job.start_time > 0)) {
        throw UsageError("--start-time must be positive, got " + value);
      }
    } else if (flag == "--seed") {
      job.seed =
          static_cast<uint64_t>(ParseInt(flag, value, 0, std::numeric_limits<long long>::max()));
    } else if (flag == "--width") {
      job.width = static_cast<int>(ParseInt(flag, value, 1, 16384));
    } else if (flag == "--height") {
      job.height = static_cast<int>(ParseInt(flag, value, 1, 16384));
    } else if (flag == "--supersample") {
      job.render.supersample = static_cast<int>(ParseInt(flag, value, 1, 8));
    } else if (flag == "--noise") {
      job.render.noise_sigma = ParseDouble(flag, value);
    } else if (flag == "--exposure-drift") {
      job.render.exposure_drift = ParseDouble(flag, value);
    } else if (flag == "--motion-blur") {
      job.render.motion_blur = static_cast<int>(ParseInt(flag, value, 1, 64));
    } else if (flag == "--threads") {
      job.render.threads = static_cast<int>(ParseInt(flag, value, 1, 256));
    } else if (flag == "--pose-jitter" || flag == "--pose-drift") {
      const size_t comma = value.find(',');
      if (comma == std::string::npos) throw UsageError(flag + " expects DEG,M, got '" + value + "'");
      const double deg = ParseDouble(flag, value.substr(0, comma));
      const double m = ParseDouble(flag, value.substr(comma + 1));
      if (flag == "--pose-jitter") {
        job.pose_noise.jitter_rotation_deg = deg;
        job.pose_noise.jitter_translation_m = m;
      } else {
        job.pose_noise.drift_rotation_deg = deg;
        job.pose_noise.drift_translation_m = m;
      }
    } else if (flag == "--preview") {
      job.preview = value;
    } else {
      throw UsageError("unknown flag '" + flag + "'");
    }
  }
  if (job.scene.empty()) throw UsageError("--scene is required (desk, room or corridor)");
  if (job.out.empty()) throw UsageError("--out is required");
  try {
    job.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  return job;
}

}  // namespace

int main(int argc, char** argv) {
  fdm::render::DatasetJob job;
  try {
    job = ParseArgs(argc, argv);
  } catch (const UsageError& e) {
    std::cerr << "render_dataset: " << e.what() << "\n" << kUsage;
    return kUsageError;
  }
  try {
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
  } catch (const std::exception& e) {
    std::cerr << "render_dataset: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
