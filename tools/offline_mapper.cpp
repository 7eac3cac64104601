// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// offline_mapper: runs the keyframe pipeline over a TUM-layout dataset folder
// without ROS, as fast as it can (DESIGN.md section 8).
//
//   offline_mapper --dataset DIR --out OUT [--backend emulation|device-model|fpga]
//                  [--mode dataflow|concurrent|parallel] [--threads N] [--frames N] [--dump-raw]
//                  [--datapath float|fixed] [--device-model-datapath float|fixed]
//                  [--init empty|random|gt|two-view] [--init-from-gt-depth] [--seed S] [--downscale N]
//                  [--poses given|refine|track]
//
// Poses come from the dataset's groundtruth.txt and are metric (--poses
// given, default), are refined against the keyframe by direct tracking with
// the given pose as prior (refine), or are tracked from the images alone
// (track: groundtruth.txt may be absent; arbitrary scale). Both start with a
// two-view initialization of the first keyframe (--init two-view) unless
// --init random (LSD-SLAM) or gt is given. Keyframes are not rescaled. Ground-truth depth is read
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
#include <utility>
#include <vector>

#include "cli.h"
#include "fpga_depth_mapper/backend_factory.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "fpga_depth_mapper/map_io.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/two_view_init.h"

namespace {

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
  double refine_prior_translation = 0.0, refine_prior_rotation = 0.0;
  std::string refine_scale = "keyframe";
  double refine_scale_memory = fdm::MappingOptions().refine_scale_memory;
  int tracker_min_level = 1;
  double two_view_min_flow = fdm::TwoViewOptions().min_median_flow;
  double two_view_max_homography_ratio = fdm::TwoViewOptions().max_homography_ratio;
  double two_view_pixel_sigma = fdm::TwoViewOptions().pixel_sigma;
  double two_view_min_parallax = fdm::TwoViewOptions().min_parallax_deg;
  double refine_two_view_min_parallax = fdm::MappingOptions().refine_two_view_min_parallax_deg;
  int two_view_passes = fdm::MappingOptions().two_view_refine_passes;
  int two_view_map_between = fdm::MappingOptions().two_view_map_between;
  uint32_t seed = 1;
  double kf_dist_weight = 4.0, kf_usage_weight = 3.0, tracking_residual = 1.0;
  fdm::Datapath datapath = fdm::Datapath::kFloat;
};

using fdm::cli::BadArgs;

// The command line into `a`; CheckArgs then checks the combinations.
void AddFlags(CLI::App& app, Args* a) {
  a->backend.backend = "emulation";
  a->backend.mode = fdm::EmulationMode::kParallel;
  a->backend.threads = 0;
  app.add_option("--dataset", a->dataset,
                 "TUM-layout folder (rgb.txt, groundtruth.txt, camera.txt)")
      ->required()
      ->type_name("DIR");
  app.add_option("--out", a->out,
                 "output folder (camera.txt, depth/, keyframes.txt, stats.csv, map.ply, "
                 "trajectory.txt, preview/, raw/ with --dump-raw); must be absent, empty or an "
                 "earlier output of this tool, never the dataset")
      ->required()
      ->type_name("OUT");
  app.add_flag("--force", a->force,
               "replace an earlier output in OUT (removes its contents first)");
  app.add_flag("--fail-on-bad-frame", a->fail_on_bad_frame,
               "stop at an unreadable frame (default: skip it with a warning)");
  app.add_option("--backend", a->backend.backend, "map-update backend")
      ->type_name("NAME")
      ->check(CLI::IsMember({"emulation", "device-model", "fpga", "auto"}));
  fdm::cli::AddParsed(app, "--mode", &a->backend.mode, fdm::ParseEmulationMode, "emulation mode",
                      "parallel")
      ->type_name("dataflow|concurrent|parallel");
  fdm::cli::AddParsed(app, "--datapath", &a->datapath, fdm::ParseDatapath,
                      "the kernel's arithmetic (hw/README.md \"Fixed-point datapath\")", "float")
      ->type_name("float|fixed");
  fdm::cli::AddParsed(app, "--device-model-datapath", &a->backend.model_datapath,
                      fdm::ParseDatapath,
                      "--backend device-model: the model stands in for a core built with this "
                      "datapath only (a --datapath it lacks is refused at open, as a board's "
                      "bitstream would be)",
                      "both, as the emulation")
      ->type_name("float|fixed");
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--threads", a->backend.threads,
                 "emulation and tracker threads, 0 = all cores, at most the cores")
      ->type_name("N")
      ->check(CLI::Validator(
          [cores](std::string& v) -> std::string {
            char* end = nullptr;
            const long n = std::strtol(v.c_str(), &end, 10);
            if (v.empty() || *end != '\0' || n < 0 || n > cores) {
              return v + ": this machine has " + std::to_string(cores) +
                     " cores; expected 0 (all) to " + std::to_string(cores);
            }
            return std::string();
          },
          "0.." + std::to_string(cores)));
  app.add_option("--frames", a->frames, "process at most N frames (default all)")
      ->type_name("N")
      ->check(fdm::cli::kPositive)
      ->default_str("all");
  app.add_option("--downscale", a->downscale,
                 "average NxN pixel blocks of every image and scale the intrinsics to match: a "
                 "1280x960 camera runs on the 752x480 accelerator design point with --downscale 2")
      ->type_name("N")
      ->check(CLI::Range(1, 64));
  app.add_flag("--dump-raw", a->dump_raw, "write the final map buffers raw/<ts>.map (DMA format)");
  app.add_flag(
      "--no-preview", [a](int64_t) { a->previews = false; }, "write no preview/ PNGs");
  app.add_flag(
      "--no-hardware-model", [a](int64_t) { a->backend.model_hardware = false; },
      "no cycle simulation after each update (stats.csv modelled_hw_ms 0; the maps are the "
      "same): it costs ~0.6x the update's CPU on the mapping thread, which the node runs elsewhere");
  app.add_flag("--quiet", a->quiet, "no progress output");
  fdm::cli::AddParsed(
      app, "--init", &a->init,
      [a](const std::string& v) {
        a->init_given = true;
        return fdm::ParseInitMode(v);
      },
      "first keyframe: empty (the full-range search creates hypotheses), random "
      "(LSD-SLAM), gt (from GT depth, evaluation aid), two-view (refine / track: the relative "
      "pose of the first frame and a later one with enough parallax, the first keyframe mapped "
      "from it; the frames in between are tracked and mapped once it is found, "
      "--two-view-map-between)",
      "empty")
      ->type_name("empty|random|gt|two-view");
  app.add_flag(
      "--init-from-gt-depth",
      [a](int64_t) {
        a->init = fdm::InitMode::kGroundTruth;
        a->init_given = true;
      },
      "same as --init gt");
  app.add_option("--seed", a->seed, "seed of --init random")
      ->type_name("S")
      ->check(fdm::cli::kNonNegative);
  fdm::cli::AddParsed(app, "--poses", &a->poses, fdm::ParsePoseMode,
                      "given (groundtruth.txt as it is), refine (each frame tracked against its "
                      "keyframe from the given motion; keyframes at their given poses, the map "
                      "metric from the first frame), track (images only; groundtruth.txt may be "
                      "absent; starts with --init two-view)",
                      "given")
      ->type_name("given|refine|track");
  app.add_option("--refine-max-translation", a->refine_max_translation,
                 "refine: a tracked pose farther from the given one is not used, m")
      ->type_name("M")
      ->check(fdm::cli::kPositive);
  app.add_option("--refine-scale", a->refine_scale,
                 "refine: where the map's scale comes from: keyframe (each keyframe's depth "
                 "scaled to fit its frames' given baselines), baseline (each tracked frame keeps "
                 "the given distance to its keyframe) or map (the tracked poses as they are)")
      ->type_name("keyframe|baseline|map")
      ->check(CLI::IsMember({"keyframe", "baseline", "map"}));
  app.add_option("--refine-scale-memory", a->refine_scale_memory,
                 "refine, --refine-scale keyframe: weight of the earlier keyframes' frames in "
                 "each keyframe's scale fit (0 = its own frames alone)")
      ->type_name("W")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--refine-max-rotation", a->refine_max_rotation,
                 "refine: a tracked pose farther from the given one is not used, deg")
      ->type_name("DEG")
      ->check(fdm::cli::kPositive);
  const CLI::Validator prior_sigma = fdm::cli::FiniteNumber(
      [](double v) {
        return v == 0 || (v >= fdm::MappingOptions::kMinPriorSigma &&
                          v <= fdm::MappingOptions::kMaxPriorSigma);
      },
      "0 or a number in [1e-6, 1e3]");
  app.add_option("--refine-prior-translation", a->refine_prior_translation,
                 "refine: standard deviation of the given relative pose's translation in the "
                 "tracker's Gaussian prior, m per axis (0 = no prior, else in [1e-6, 1e3])")
      ->type_name("M")
      ->check(prior_sigma);
  app.add_option("--refine-prior-rotation", a->refine_prior_rotation,
                 "refine: standard deviation of the given relative pose's rotation in the "
                 "tracker's Gaussian prior, deg per axis (0 = no prior, else in [1e-6, 1e3])")
      ->type_name("DEG")
      ->check(prior_sigma);
  app.add_option("--two-view-min-flow", a->two_view_min_flow,
                 "--init two-view: median corner flow before the two-view geometry is tried, in "
                 "focal lengths (pixels / fx, the same motion at any image size; 0.03 is 16 px at "
                 "640x480)")
      ->type_name("F")
      ->check(fdm::cli::kNonNegative);
  app.add_option("--two-view-max-homography-ratio", a->two_view_max_homography_ratio,
                 "--init two-view (track's start, refine's re-map of the first keyframe): ORB-SLAM's "
                 "model selection, RH = SH / (SH + SF); a view whose RH is above this is refused as "
                 "a rotation or a plane, in (0, 1]")
      ->type_name("RH");
  app.add_option("--two-view-pixel-sigma", a->two_view_pixel_sigma,
                 "--init two-view: sigma of the model selection's scores, pixels (ORB-SLAM's 1; "
                 "the node's ~two_view_pixel_sigma)")
      ->type_name("PX");
  app.add_option("--two-view-min-parallax", a->two_view_min_parallax,
                 "--init two-view (track's start): median triangulation angle of the inliers "
                 "before a view is accepted, deg (ORB-SLAM's 1)")
      ->type_name("DEG");
  app.add_option("--refine-two-view-min-parallax", a->refine_two_view_min_parallax,
                 "refine: the same for the two-view re-map of the first keyframe, deg")
      ->type_name("DEG")
      ->check(fdm::cli::kNonNegative);
  app.add_option("--two-view-map-between", a->two_view_map_between,
                 "--init two-view: the latest N frames between the two views are tracked and "
                 "mapped once the start is found (0 = none)")
      ->type_name("N")
      ->check(CLI::Range(0, 1000));
  app.add_option("--two-view-passes", a->two_view_passes,
                 "--init two-view: re-track the second view against the new first keyframe and "
                 "map it again, this many times")
      ->type_name("N")
      ->check(CLI::Range(0, 10));
  app.add_option("--tracker-min-level", a->tracker_min_level,
                 "refine / track: finest pyramid level tracked on (LSD-SLAM: 1, half "
                 "resolution; 0 = full resolution, more accurate, about 4x the points)")
      ->type_name("L")
      ->check(CLI::Range(0, 3));
  app.add_option("--kf-dist-weight", a->kf_dist_weight, "LSD-SLAM's KFDistWeight")
      ->type_name("W")
      ->check(fdm::cli::kNonNegative);
  app.add_option("--kf-usage-weight", a->kf_usage_weight, "LSD-SLAM's KFUsageWeight")
      ->type_name("W")
      ->check(fdm::cli::kNonNegative);
  app.add_option("--tracking-residual", a->tracking_residual,
                 "tracking residual of the variance model")
      ->type_name("R")
      ->check(fdm::cli::kNonNegative);
}

void CheckArgs(Args* a) {
  if (a->poses == fdm::PoseMode::kTrack && !a->init_given) a->init = fdm::InitMode::kTwoView;
  if (a->poses == fdm::PoseMode::kTrack && a->init == fdm::InitMode::kEmpty) {
    throw BadArgs(
        "--poses track needs --init two-view, random or gt (an empty first keyframe has no "
        "depth to track against)");
  }
  if (a->poses != fdm::PoseMode::kTrack && a->init == fdm::InitMode::kTwoView) {
    throw BadArgs(
        "--init two-view estimates the first poses from the images: it needs --poses track "
        "(given and refine start at once from the given poses)");
  }
  if (a->downscale > 1 && a->init == fdm::InitMode::kGroundTruth) {
    throw BadArgs("--init gt reads full-resolution depth: it cannot be combined with --downscale");
  }
  if (a->backend.model_datapath && a->backend.backend != "device-model") {
    throw BadArgs("--device-model-datapath needs --backend device-model");
  }
  // The core's own domains, checked here so that a value it refuses is a bad
  // argument (exit 2) before anything is read, not a runtime error later.
  // One two-view option at a time, so that the message names the flag.
  const std::pair<const char*, double fdm::TwoViewOptions::*> two_view_flags[] = {
      {"--two-view-min-flow", &fdm::TwoViewOptions::min_median_flow},
      {"--two-view-max-homography-ratio", &fdm::TwoViewOptions::max_homography_ratio},
      {"--two-view-pixel-sigma", &fdm::TwoViewOptions::pixel_sigma},
      {"--two-view-min-parallax", &fdm::TwoViewOptions::min_parallax_deg}};
  fdm::TwoViewOptions given;
  given.min_median_flow = a->two_view_min_flow;
  given.max_homography_ratio = a->two_view_max_homography_ratio;
  given.pixel_sigma = a->two_view_pixel_sigma;
  given.min_parallax_deg = a->two_view_min_parallax;
  for (const auto& flag : two_view_flags) {
    try {
      fdm::TwoViewOptions two_view;
      two_view.*flag.second = given.*flag.second;
      two_view.Validate();
    } catch (const std::invalid_argument& e) {
      throw BadArgs(std::string(flag.first) + ": " + e.what());
    }
  }
  try {
    fdm::ParamBlock params = fdm::MappingOptions().params;
    params.tracking_residual = static_cast<float>(a->tracking_residual);
    fdm::ValidateThresholds(params);
  } catch (const std::invalid_argument& e) {
    throw BadArgs(std::string("--tracking-residual: ") + e.what());
  }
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
  const size_t k =
      std::min(v.size() - 1, static_cast<size_t>(std::floor(q * (v.size() - 1) + 0.5)));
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
    std::snprintf(line, sizeof(line),
                  "[%s%s] frame %zu/%zu  keyframes %zu  update %.1f ms  density %.3f",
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
  const size_t total =
      args.frames > 0 ? std::min(dataset.size(), static_cast<size_t>(args.frames)) : dataset.size();
  std::string note;
  fdm::BackendOptions backend_options = args.backend;
  backend_options.datapath = args.datapath;  // the fpga / device-model core must compute it
  std::shared_ptr<fdm::MapUpdateBackend> backend = fdm::CreateBackend(backend_options, &note);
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
  // The tracker (refine / track) and keyframe creation run on as many
  // threads as the emulation.
  options.tracker.threads =
      args.backend.threads > 0
          ? args.backend.threads
          : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.threads = options.tracker.threads;  // keyframe creation's filters too
  options.refine_max_translation = args.refine_max_translation;
  options.refine_max_rotation_deg = args.refine_max_rotation;
  options.refine_prior_translation = args.refine_prior_translation;
  options.refine_prior_rotation_deg = args.refine_prior_rotation;
  options.refine_scale_memory = args.refine_scale_memory;
  options.refine_scale = args.refine_scale == "map"        ? fdm::MappingOptions::RefineScale::kMap
                         : args.refine_scale == "baseline" ? fdm::MappingOptions::RefineScale::kBaseline
                                                           : fdm::MappingOptions::RefineScale::kKeyframe;
  options.tracker.min_level = args.tracker_min_level;
  options.two_view.min_median_flow = args.two_view_min_flow;
  options.two_view.max_homography_ratio = args.two_view_max_homography_ratio;
  options.two_view.pixel_sigma = args.two_view_pixel_sigma;
  options.two_view.min_parallax_deg = args.two_view_min_parallax;
  options.refine_two_view_min_parallax_deg = args.refine_two_view_min_parallax;
  options.two_view_refine_passes = args.two_view_passes;
  options.two_view_map_between = args.two_view_map_between;
  fdm::DepthMapper mapper(camera, options, backend);

  fdm::OutputOptions out_options;
  out_options.dump_raw = args.dump_raw;
  out_options.previews = args.previews;
  out_options.force = args.force;
  out_options.input_dataset = args.dataset;
  fdm::MapOutputWriter writer(args.out, camera, out_options);
  size_t finished = 0;  // keyframes of mapper.all_keyframes() written

  if (!args.quiet) {
    std::cerr << "offline_mapper: " << total << " frames of " << args.dataset << ", camera "
              << camera.ToString() << ", backend " << backend->Name() << ", init "
              << fdm::ToString(args.init) << ", poses " << fdm::ToString(args.poses) << "\n";
  }
  Progress progress(total, args.quiet);
  std::vector<double> update_ms, update_cpu_ms, tracking_ms;
  std::vector<fdm::TimedPose> trajectory;
  size_t tracked = 0, refine_fell_back = 0, lost = 0, initializing = 0;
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
    initializing += r.pose_outcome == fdm::PoseOutcome::kInitializing ? 1 : 0;
    if (r.pose_outcome == fdm::PoseOutcome::kTwoView) {
      // The first view became the first keyframe now: its line first.
      const auto first = mapper.all_keyframes().front();
      trajectory.push_back({first->timestamp, first->camera_to_world});
      // Then the frames in between, mapped at their tracked poses.
      for (const auto& b : r.two_view_between_mapped) {
        trajectory.push_back({b.timestamp, b.camera_to_world});
      }
      if (!args.quiet) {
        std::fprintf(stderr,
                     "\noffline_mapper: two-view initialization: frames %.6f -> %.6f (%d frames), "
                     "%d corners tracked, %d inliers, median flow %.1f px, parallax %.2f deg, "
                     "homography ratio %.3f, largest disparity %.1f px; %zu frames in between "
                     "tracked and mapped\n",
                     first->timestamp, frame.timestamp, r.two_view.frames, r.two_view.tracked,
                     r.two_view.inliers, r.two_view.median_flow_px, r.two_view.median_parallax_deg,
                     r.two_view.homography_ratio, r.two_view.max_disparity_px,
                     r.two_view_between_mapped.size());
      }
    }
    if (r.mapped || r.new_keyframe) trajectory.push_back({frame.timestamp, r.camera_to_world});
    if (r.replaced_stale_keyframe && !args.quiet) {
      std::fprintf(stderr,
                   "\noffline_mapper: frame %zu: the keyframe had no points after %d updates; "
                   "this frame replaces it\n",
                   i, options.stale_keyframe_updates);
    }
    if (r.new_keyframe) {
      // The keyframes before the current one are final: write those not
      // written yet now, so that an interrupted run keeps them (all of
      // them are held: MappingOptions::max_keyframes is 0 here).
      const auto all = mapper.all_keyframes();
      for (; finished + 1 < all.size(); ++finished) writer.AddKeyframe(*all[finished]);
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
    progress.Show(i + 1, mapper.all_keyframes().size(), last_ms, kf ? Density(*kf) : 0.0);
  }
  progress.End();
  mapper.Finish();
  const std::vector<std::shared_ptr<const fdm::Keyframe>> keyframes = mapper.all_keyframes();
  for (; finished < keyframes.size(); ++finished) writer.AddKeyframe(*keyframes[finished]);
  const int64_t vertices = writer.Finish();
  fdm::WriteTrajectory(args.out + "/trajectory.txt", trajectory,
                       "fpga_depth_mapper trajectory (poses " + fdm::ToString(args.poses) +
                           "): timestamp tx ty tz qx qy qz qw (camera-to-world), one line per "
                           "mapped frame");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const fdm::StartReport& report = mapper.start_report();
  int64_t valid = 0, pixels = 0;
  for (const auto& kf : keyframes) {
    valid += kf->CountValid();
    pixels += static_cast<int64_t>(kf->width()) * kf->height();
  }
  std::printf(
      "SUMMARY frames=%zu keyframes=%zu updates=%zu median_update_ms=%.2f p95_update_ms=%.2f "
      "median_update_cpu_ms=%.2f density_last=%.4f density_pooled=%.4f ply_points=%lld "
      "fallbacks=%zu skipped_frames=%zu seconds=%.1f backend=%s poses=%s tracked=%zu "
      "refine_fell_back=%zu lost=%zu initializing=%zu median_tracking_ms=%.2f dark=%d "
      "saturated=%d low_texture=%d stale_keyframes=%d out=%s%s\n",
      processed, keyframes.size(), update_ms.size(), Percentile(update_ms, 0.5),
      Percentile(update_ms, 0.95), Percentile(update_cpu_ms, 0.5),
      keyframes.empty() ? 0.0 : Density(*keyframes.back()),
      pixels ? static_cast<double>(valid) / pixels : 0.0, static_cast<long long>(vertices),
      fallbacks, skipped, seconds, backend->Name().c_str(), fdm::ToString(args.poses).c_str(),
      tracked, refine_fell_back, lost, initializing, Percentile(tracking_ms, 0.5), report.dark,
      report.saturated, report.low_texture, report.stale_keyframes, args.out.c_str(),
      g_stop_signal != 0 ? " interrupted=1" : "");
  if (skipped > 0) {
    std::cerr << "offline_mapper: warning: " << skipped << " unreadable frame(s) skipped\n";
  }
  if (report.dark + report.saturated + report.low_texture > 0) {
    std::cerr << "offline_mapper: warning: " << report.dark << " dark, " << report.saturated
              << " saturated and " << report.low_texture
              << " low-texture frame(s) skipped (not mapped)\n";
  }
  if (g_stop_signal != 0) {
    std::cerr << "offline_mapper: interrupted by signal " << g_stop_signal << " after "
              << processed + skipped << " of " << total << " frames; outputs written\n";
    return 128 + g_stop_signal;
  }
  if (valid == 0) {
    // Never an empty map reported as success.
    std::cerr << "offline_mapper: error: the map is empty: "
              << (processed == 0 ? "every one of the " + std::to_string(total) +
                                       " frames was unreadable (warnings above)"
                                 : report.Explain())
              << "; outputs written to " << args.out << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  Args args;
  auto app = fdm::cli::MakeApp(
      "offline_mapper",
      "Maps a TUM-layout dataset offline: the per-frame map update on the chosen backend, "
      "keyframes, depth PNGs, map.ply and statistics into OUT. SIGINT / SIGTERM finish the "
      "frame, write the outputs and exit 130 / 143.");
  AddFlags(*app, &args);
  return fdm::cli::Main(*app, argc, argv, [&] {
    CheckArgs(&args);
    InstallStopHandlers();
    try {
      return Run(args);
    } catch (const fdm::OutputFolderError& e) {
      throw BadArgs(e.what());
    }
  });
}
