// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// offline_mapper: runs the keyframe pipeline over a TUM-layout dataset folder
// without ROS, as fast as it can (DESIGN.md section 8).
//
//   offline_mapper --dataset DIR --out OUT [--backend emulation|device-model|fpga]
//                  [--mode dataflow|concurrent|parallel] [--threads N] [--frames N] [--dump-raw]
//                  [--init empty|random|gt] [--init-from-gt-depth] [--seed S] [--downscale N]
//                  [--poses given|refine|track] [--datapath float|fixed]
//
// Poses come from the dataset's groundtruth.txt and are metric (--poses
// given, default), are refined against the keyframe by direct tracking with
// the given pose as prior (refine), or are tracked from the images alone
// (track: groundtruth.txt may be absent; LSD-SLAM's random first keyframe,
// arbitrary scale). Keyframes are not rescaled. Ground-truth depth is read
// only with --init gt.
// The output folder is never the input dataset nor a folder that is not an
// earlier output (marker file); --force replaces an earlier output. Every
// file is written atomically, keyframes as they are finalized (with --poses
// refine at the end, once the map's fit onto the given poses is known).
// SIGINT and SIGTERM finish the current frame, write the outputs and exit
// 130 / 143.
// Exit codes: 0 ok, 1 runtime error, 2 bad arguments, 130 / 143 interrupted.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <exception>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "fpga_depth_mapper/map_io.h"
#include "fpga_depth_mapper/param_domain.h"

namespace {

constexpr const char* kUsage =
    "usage: offline_mapper --dataset DIR --out OUT [--backend emulation|device-model|fpga]\n"
    "                      [--mode dataflow|concurrent|parallel] [--threads N] [--frames N] [--dump-raw]\n"
    "                      [--init empty|random|gt] [--init-from-gt-depth] [--seed S]\n"
    "                      [--poses given|refine|track] [--refine-max-translation M]\n"
    "                      [--refine-max-rotation DEG] [--no-preview] [--quiet] [--force]\n"
    "                      [--fail-on-bad-frame]\n"
    "                      [--kf-dist-weight W] [--kf-usage-weight W] [--tracking-residual R]\n"
    "                      [--downscale N] [--datapath float|fixed]\n"
    "  --dataset DIR          TUM-layout folder (rgb.txt, groundtruth.txt, camera.txt)\n"
    "  --out OUT              output folder (camera.txt, depth/, keyframes.txt, stats.csv,\n"
    "                         map.ply, trajectory.txt, preview/, raw/ with --dump-raw); must be\n"
    "                         absent, empty or an earlier output of this tool, never the dataset\n"
    "  --force                replace an earlier output in OUT (removes its contents first)\n"
    "  --fail-on-bad-frame    stop at an unreadable frame (default: skip it with a warning)\n"
    "  --backend NAME         map-update backend (default emulation)\n"
    "  --mode MODE            emulation mode (default parallel)\n"
    "  --datapath D           the kernel's arithmetic: float (default) or fixed (integer scan\n"
    "                         pipeline, hw/README.md \"Fixed-point datapath\")\n"
    "  --threads N            emulation threads, 0 = all cores (default 0), at most the cores\n"
    "  --frames N             process at most N frames (default all)\n"
    "  --downscale N          average NxN pixel blocks of every image and scale the\n"
    "                         intrinsics to match (default 1): a 1280x960 camera runs on the\n"
    "                         752x480 accelerator design point with --downscale 2\n"
    "  --dump-raw             write the final map buffers raw/<ts>.map (DMA format)\n"
    "  --init MODE            first keyframe: empty (default; the full-range search creates\n"
    "                         hypotheses), random (LSD-SLAM), gt (from GT depth, evaluation aid)\n"
    "  --init-from-gt-depth   same as --init gt\n"
    "  --seed S               seed of --init random (default 1)\n"
    "  --poses MODE           given (default: groundtruth.txt as it is), refine (direct\n"
    "                         tracking against the keyframe, the given pose as prior; the map\n"
    "                         starts as LSD-SLAM's and is aligned to the given poses by a Sim3),\n"
    "                         track (images only; groundtruth.txt may be absent); both default\n"
    "                         to --init random\n"
    "  --refine-max-translation M, --refine-max-rotation DEG\n"
    "                         refine: a tracked pose farther from the given one is not used\n"
    "                         (defaults 0.05 m, 2 deg)\n"
    "  --kf-dist-weight, --kf-usage-weight, --tracking-residual\n"
    "                         LSD-SLAM's KFDistWeight (4), KFUsageWeight (3) and the tracking\n"
    "                         residual of the variance model (1)\n";

struct Args {
  std::string dataset, out;
  fdm::BackendOptions backend;
  long frames = -1;
  int downscale = 1;
  bool dump_raw = false, previews = true, quiet = false, force = false, fail_on_bad_frame = false;
  fdm::InitMode init = fdm::InitMode::kEmpty;
  bool init_given = false;
  fdm::PoseMode poses = fdm::PoseMode::kGiven;
  double refine_max_translation = 0.05, refine_max_rotation = 2.0;
  uint32_t seed = 1;
  double kf_dist_weight = 4.0, kf_usage_weight = 3.0, tracking_residual = 1.0;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
};

struct BadArgs : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

long ParseInt(const std::string& flag, const std::string& v, long min) {
  char* end = nullptr;
  errno = 0;
  const long n = std::strtol(v.c_str(), &end, 10);
  if (v.empty() || *end != '\0' || errno != 0 || n < min) {
    throw BadArgs(flag + ": expected an integer >= " + std::to_string(min) + ", got '" + v + "'");
  }
  return n;
}

double ParseDouble(const std::string& flag, const std::string& v) {
  char* end = nullptr;
  const double d = std::strtod(v.c_str(), &end);
  if (v.empty() || *end != '\0' || !std::isfinite(d) || d < 0) {
    throw BadArgs(flag + ": expected a finite number >= 0, got '" + v + "'");
  }
  return d;
}

Args ParseArgs(int argc, char** argv) {
  Args a;
  a.backend.backend = "emulation";
  a.backend.mode = fdm::EmulationMode::kParallel;
  a.backend.threads = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string f = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw BadArgs(f + " needs a value");
      return argv[++i];
    };
    if (f == "--help" || f == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (f == "--dataset") {
      a.dataset = value();
    } else if (f == "--out") {
      a.out = value();
    } else if (f == "--backend") {
      a.backend.backend = value();
      if (a.backend.backend != "emulation" && a.backend.backend != "device-model" &&
          a.backend.backend != "fpga" && a.backend.backend != "auto") {
        throw BadArgs("--backend: expected emulation, device-model or fpga, got '" +
                      a.backend.backend + "'");
      }
    } else if (f == "--mode") {
      const std::string v = value();
      try {
        a.backend.mode = fdm::ParseEmulationMode(v);
      } catch (const std::invalid_argument& e) {
        throw BadArgs(std::string("--mode: ") + e.what());
      }
    } else if (f == "--threads") {
      a.backend.threads = static_cast<int>(ParseInt(f, value(), 0));
      const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
      if (a.backend.threads > cores) {
        throw BadArgs("--threads " + std::to_string(a.backend.threads) + ": this machine has " +
                      std::to_string(cores) + " cores; expected 0 (all) to " +
                      std::to_string(cores));
      }
    } else if (f == "--force") {
      a.force = true;
    } else if (f == "--fail-on-bad-frame") {
      a.fail_on_bad_frame = true;
    } else if (f == "--frames") {
      a.frames = ParseInt(f, value(), 1);
    } else if (f == "--downscale") {
      a.downscale = static_cast<int>(ParseInt(f, value(), 1));
      if (a.downscale > 64) throw BadArgs("--downscale: at most 64, got " + std::to_string(a.downscale));
    } else if (f == "--dump-raw") {
      a.dump_raw = true;
    } else if (f == "--no-preview") {
      a.previews = false;
    } else if (f == "--quiet") {
      a.quiet = true;
    } else if (f == "--init") {
      const std::string v = value();
      try {
        a.init = fdm::ParseInitMode(v);
      } catch (const std::invalid_argument& e) {
        throw BadArgs(std::string("--init: ") + e.what());
      }
      a.init_given = true;
    } else if (f == "--init-from-gt-depth") {
      a.init = fdm::InitMode::kGroundTruth;
      a.init_given = true;
    } else if (f == "--poses") {
      const std::string v = value();
      try {
        a.poses = fdm::ParsePoseMode(v);
      } catch (const std::invalid_argument& e) {
        throw BadArgs(std::string("--poses: ") + e.what());
      }
    } else if (f == "--refine-max-translation") {
      a.refine_max_translation = ParseDouble(f, value());
    } else if (f == "--refine-max-rotation") {
      a.refine_max_rotation = ParseDouble(f, value());
    } else if (f == "--seed") {
      a.seed = static_cast<uint32_t>(ParseInt(f, value(), 0));
    } else if (f == "--kf-dist-weight") {
      a.kf_dist_weight = ParseDouble(f, value());
    } else if (f == "--kf-usage-weight") {
      a.kf_usage_weight = ParseDouble(f, value());
    } else if (f == "--tracking-residual") {
      a.tracking_residual = ParseDouble(f, value());
    } else if (f == "--datapath") {
      const std::string v = value();
      try {
        a.datapath = fdm::ParseDatapath(v);
      } catch (const std::invalid_argument& e) {
        throw BadArgs(std::string("--datapath: ") + e.what());
      }
    } else {
      throw BadArgs("unknown argument '" + f + "'");
    }
  }
  if (a.dataset.empty()) throw BadArgs("--dataset is required");
  if (a.out.empty()) throw BadArgs("--out is required");
  if (a.poses != fdm::PoseMode::kGiven && !a.init_given) a.init = fdm::InitMode::kRandom;
  if (a.poses != fdm::PoseMode::kGiven && a.init == fdm::InitMode::kEmpty) {
    throw BadArgs("--poses refine and track need --init random or gt (an empty first keyframe "
                  "has no depth to track against)");
  }
  if (!(a.refine_max_translation > 0) || !(a.refine_max_rotation > 0)) {
    throw BadArgs("--refine-max-translation and --refine-max-rotation must be > 0");
  }
  if (a.downscale > 1 && a.init == fdm::InitMode::kGroundTruth) {
    throw BadArgs("--init gt reads full-resolution depth: it cannot be combined with --downscale");
  }
  return a;
}

// The signal that asked to stop (SIGINT / SIGTERM), 0 = none.
volatile sig_atomic_t g_stop_signal = 0;

void OnStopSignal(int signal) { g_stop_signal = signal; }

void InstallStopHandlers() {
  struct sigaction action {};
  action.sa_handler = OnStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: a blocking wait returns
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(std::floor(q * (v.size() - 1) + 0.5)));
  return v[k];
}

class Progress {
 public:
  Progress(size_t total, bool quiet) : total_(total), quiet_(quiet), tty_(isatty(2) != 0) {}
  void Show(size_t done, size_t keyframes, double last_ms, double density) {
    if (quiet_) return;
    const size_t step = std::max<size_t>(1, total_ / 20);
    if (!tty_ && done != total_ && done % step != 0) return;
    const int width = 30;
    const int filled = total_ ? static_cast<int>(width * done / total_) : width;
    char line[256];
    std::snprintf(line, sizeof(line), "[%s%s] frame %zu/%zu  keyframes %zu  update %.1f ms  density %.3f",
                  std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(), done,
                  total_, keyframes, last_ms, density);
    std::cerr << (tty_ ? "\r" : "") << line << (tty_ ? "" : "\n") << std::flush;
  }
  void End() {
    if (!quiet_ && tty_) std::cerr << "\n";
  }

 private:
  size_t total_;
  bool quiet_, tty_;
};

double Density(const fdm::Keyframe& kf) {
  const double n = static_cast<double>(kf.width()) * kf.height();
  return n > 0 ? kf.CountValid() / n : 0.0;
}

int Run(const Args& args) {
  fdm::DatasetOptions dataset_options;
  dataset_options.require_poses = args.poses != fdm::PoseMode::kTrack;
  const fdm::TumDataset dataset(args.dataset, dataset_options);
  if (dataset.size() == 0) throw std::runtime_error(args.dataset + ": no frames with poses");
  if (args.init == fdm::InitMode::kGroundTruth && !dataset.has_depth()) {
    throw std::runtime_error(args.dataset + ": --init gt needs depth.txt (ground-truth depth)");
  }
  const size_t total = args.frames > 0 ? std::min(dataset.size(), static_cast<size_t>(args.frames))
                                       : dataset.size();
  std::string note;
  std::shared_ptr<fdm::MapUpdateBackend> backend = fdm::CreateBackend(args.backend, &note);
  if (!note.empty() && !args.quiet) std::cerr << "backend: " << note << "\n";
  const fdm::PinholeCamera camera = dataset.camera().Downscaled(args.downscale);
  const std::string size_problem =
      fdm::ImageSizeProblem(camera.width, camera.height, backend->size_limit());
  if (!size_problem.empty()) throw BadArgs(backend->Name() + ": " + size_problem);

  fdm::MappingOptions options;
  options.init_mode = args.init;
  options.random_seed = args.seed;
  options.kf_dist_weight = args.kf_dist_weight;
  options.kf_usage_weight = args.kf_usage_weight;
  options.params.tracking_residual = static_cast<float>(args.tracking_residual);
  fdm::SetDatapath(args.datapath, &options.params);
  options.pose_mode = args.poses;
  options.refine_max_translation = args.refine_max_translation;
  options.refine_max_rotation_deg = args.refine_max_rotation;
  fdm::DepthMapper mapper(camera, options, backend);

  fdm::OutputOptions out_options;
  out_options.dump_raw = args.dump_raw;
  out_options.previews = args.previews;
  out_options.force = args.force;
  out_options.input_dataset = args.dataset;
  fdm::MapOutputWriter writer(args.out, camera, out_options);

  if (!args.quiet) {
    std::cerr << "offline_mapper: " << total << " frames of " << args.dataset << ", camera "
              << camera.ToString() << ", backend " << backend->Name() << ", init "
              << fdm::ToString(args.init) << ", poses " << fdm::ToString(args.poses) << "\n";
  }
  Progress progress(total, args.quiet);
  std::vector<double> update_ms, update_cpu_ms, tracking_ms;
  std::vector<fdm::TimedPose> trajectory;
  size_t tracked = 0, refine_fell_back = 0, lost = 0;
  double last_ms = 0;
  size_t fallbacks = 0, skipped = 0, processed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (size_t i = 0; i < total && g_stop_signal == 0; ++i) {
    const fdm::DatasetFrame& df = dataset.frames()[i];
    fdm::Frame frame;
    frame.timestamp = df.timestamp;
    try {
      frame.image = fdm::DownscaleImage(dataset.LoadImage(i), args.downscale);
    } catch (const fdm::DatasetError& e) {
      if (args.fail_on_bad_frame) throw;
      ++skipped;
      std::cerr << "\noffline_mapper: warning: frame " << i << " skipped: " << e.what() << "\n";
      continue;
    }
    ++processed;
    frame.camera_to_world = df.camera_to_world;
    if (args.init == fdm::InitMode::kGroundTruth && !mapper.current_keyframe()) {
      frame.gt_depth = dataset.LoadDepth(i);
      if (frame.gt_depth.empty()) {
        throw std::runtime_error(df.image_path + ": --init gt but this frame has no depth");
      }
    }
    // Process CPU time (all threads) as well as wall time: on a loaded machine
    // the wall time says little about the work.
    const std::clock_t cpu0 = std::clock();
    const fdm::FrameResult r = mapper.ProcessFrame(frame);
    const double cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
    const auto kf = mapper.current_keyframe();
    if (r.tracking_ran) tracking_ms.push_back(r.tracking.ms);
    tracked += r.pose_outcome == fdm::PoseOutcome::kTracked ? 1 : 0;
    refine_fell_back += r.pose_outcome == fdm::PoseOutcome::kRefineFellBack ? 1 : 0;
    lost += r.pose_outcome == fdm::PoseOutcome::kLost ? 1 : 0;
    if (r.mapped || r.new_keyframe) trajectory.push_back({frame.timestamp, r.camera_to_world});
    if (r.new_keyframe && args.poses != fdm::PoseMode::kRefine) {
      // The keyframe this one replaced is final: write it now, so that an
      // interrupted run keeps it. (refine: the map's fit onto the given
      // poses changes until the end, so its keyframes are written then.)
      const auto all = mapper.all_keyframes();
      if (all.size() >= 2) writer.AddKeyframe(*all[all.size() - 2]);
    }
    if (r.mapped) {
      last_ms = r.update.wall_ms;
      update_ms.push_back(r.update.wall_ms);
      update_cpu_ms.push_back(cpu_ms);
      fallbacks += r.update.fell_back ? 1 : 0;
      fdm::StatsRow row;
      row.frame_timestamp = frame.timestamp;
      row.keyframe_timestamp = kf->timestamp;
      row.update_ms = r.update.wall_ms;
      row.modelled_hw_ms = r.update.modelled_hw_ms;
      row.points_scanned = r.update.stats.points_scanned;
      row.valid_points = r.update.stats.valid_points;
      row.keyframe_id = r.keyframe_id;
      row.scan_steps = r.update.stats.scan_steps;
      row.keyframe_score = r.keyframe_score;
      row.point_usage = r.point_usage;
      row.backend = r.update.backend;
      row.fell_back = r.update.fell_back;
      if (r.tracking_ran) {
        row.tracking_ms = r.tracking.ms;
        row.tracking_residual = r.tracking.residual;
        row.tracking_usage = r.tracking.point_usage;
      }
      row.pose_outcome = fdm::ToString(r.pose_outcome);
      writer.AddStats(row);
    }
    progress.Show(i + 1, mapper.all_keyframes().size(), last_ms, Density(*kf));
  }
  progress.End();
  mapper.Finish();
  // refine: the map was built in the tracker's frame; carry keyframes and
  // trajectory into the frame of the given poses (identity otherwise).
  const fdm::Sim3 world_from_map = mapper.world_from_map();
  std::vector<std::shared_ptr<const fdm::Keyframe>> keyframes = mapper.all_keyframes();
  if (!world_from_map.IsIdentity()) {
    for (auto& kf : keyframes) {
      kf = std::make_shared<const fdm::Keyframe>(fdm::TransformKeyframe(*kf, world_from_map));
    }
    for (fdm::TimedPose& p : trajectory) p.camera_to_world = world_from_map.Apply(p.camera_to_world);
  }
  for (size_t k = writer.keyframes_written(); k < keyframes.size(); ++k) {
    writer.AddKeyframe(*keyframes[k]);
  }
  const int64_t vertices = writer.Finish();
  fdm::WriteTrajectory(args.out + "/trajectory.txt", trajectory,
                       "fpga_depth_mapper trajectory (poses " + fdm::ToString(args.poses) +
                           "): timestamp tx ty tz qx qy qz qw (camera-to-world), one line per "
                           "mapped frame");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  int64_t valid = 0, pixels = 0;
  for (const auto& kf : keyframes) {
    valid += kf->CountValid();
    pixels += static_cast<int64_t>(kf->width()) * kf->height();
  }
  std::printf(
      "SUMMARY frames=%zu keyframes=%zu updates=%zu median_update_ms=%.2f p95_update_ms=%.2f "
      "median_update_cpu_ms=%.2f density_last=%.4f density_pooled=%.4f ply_points=%lld "
      "fallbacks=%zu skipped_frames=%zu seconds=%.1f backend=%s poses=%s tracked=%zu "
      "refine_fell_back=%zu lost=%zu median_tracking_ms=%.2f map_scale=%.6f out=%s%s\n",
      processed, keyframes.size(), update_ms.size(), Percentile(update_ms, 0.5),
      Percentile(update_ms, 0.95), Percentile(update_cpu_ms, 0.5),
      keyframes.empty() ? 0.0 : Density(*keyframes.back()),
      pixels ? static_cast<double>(valid) / pixels : 0.0, static_cast<long long>(vertices),
      fallbacks, skipped, seconds, backend->Name().c_str(), fdm::ToString(args.poses).c_str(),
      tracked, refine_fell_back, lost, Percentile(tracking_ms, 0.5), world_from_map.scale,
      args.out.c_str(), g_stop_signal != 0 ? " interrupted=1" : "");
  if (skipped > 0) {
    std::cerr << "offline_mapper: warning: " << skipped << " unreadable frame(s) skipped\n";
  }
  if (g_stop_signal != 0) {
    std::cerr << "offline_mapper: interrupted by signal " << g_stop_signal << " after "
              << processed + skipped << " of " << total << " frames; outputs written\n";
    return 128 + g_stop_signal;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  try {
    args = ParseArgs(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "offline_mapper: " << e.what() << "\n" << kUsage;
    return 2;
  }
  InstallStopHandlers();
  try {
    return Run(args);
  } catch (const BadArgs& e) {
    std::cerr << "offline_mapper: " << e.what() << "\n";
    return 2;
  } catch (const fdm::OutputFolderError& e) {
    std::cerr << "offline_mapper: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "\noffline_mapper: error: " << e.what() << "\n";
    return 1;
  }
}
