// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The keyframe pipeline of LSD-SLAM's mapping thread with one reference frame
// per update (SlamSystem::doMappingIteration without the tracker):
//   first frame           -> first keyframe (InitMode)
//   every later frame     -> keyframe selection; either
//     a map update of the current keyframe through the backend (double
//     buffered: the update writes a second buffer that is swapped in only on
//     success, so a failed update never destroys the keyframe), or
//     finalize the current keyframe and propagate its depth into the frame,
//     which becomes the new keyframe.
// Poses are metric: unlike LSD-SLAM, keyframes are never rescaled to mean
// inverse depth 1 (the selection score multiplies by the mean inverse depth
// and so is scale-free anyway). LSD-SLAM's thresholds that carry a unit of
// length (MAX_VAR, VAR_RANDOM_INIT_INITIAL, REG_DIST_VAR, MIN_DEPTH,
// MIN_EPL_LENGTH_SQUARED) are defined in its normalized scale, so the mapper
// expresses them in the current keyframe's metric scale (KeyframeParams):
// every update, filter and propagation then decides exactly as LSD-SLAM
// would on the rescaled keyframe.
#include "fpga_depth_mapper/depth_mapper.h"

#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "fpga_depth_mapper/depth_propagation.h"
#include "fpga_depth_mapper/keyframe_selection.h"
#include "fpga_depth_mapper/param_domain.h"
#include "fpga_depth_mapper/thread_pool.h"
#include "hw/kernel/kernel_types.h"

namespace fdm {

namespace {

// The two-view start's first update searches this many times the inliers'
// largest disparity (DepthMapper::Impl::TwoViewFrame).
constexpr double kFirstUpdateCropMargin = 1.25;

// The initializer's options: track's start as given; refine's re-map with
// its own parallax bound.
TwoViewOptions InitializerOptions(const MappingOptions& options) {
  TwoViewOptions o = options.two_view;
  if (options.pose_mode == PoseMode::kRefine) {
    o.min_parallax_deg = options.refine_two_view_min_parallax_deg;
  }
  return o;
}

[[noreturn]] void Fail(const char* file, int line, const std::string& what) {
  std::ostringstream s;
  s << file << ":" << line << ": " << what;
  throw std::invalid_argument(s.str());
}
#define FDM_FAIL(what) Fail(__FILE__, __LINE__, (what))

double MsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

KeyframeSelectionOptions SelectionOptions(const MappingOptions& o) {
  KeyframeSelectionOptions s;
  s.dist_weight = o.kf_dist_weight;
  s.usage_weight = o.kf_usage_weight;
  s.initialization_phase_count = o.initialization_phase_count;
  s.min_updates = o.min_updates_per_keyframe;
  return s;
}

PropagationOptions PropOptions(const MappingOptions& o) {
  PropagationOptions p;
  p.max_diff_constant = o.max_diff_constant;
  p.max_diff_grad_mult = o.max_diff_grad_mult;
  p.diff_fac_prop_merge = o.diff_fac_prop_merge;
  return p;
}

// Ensures a continuous CV_8UC1 copy owned by the caller.
cv::Mat OwnedImage(const cv::Mat& image) { return image.clone(); }

// LSD-SLAM rescales each new keyframe so that its mean inverse depth is 1
// (createKeyFrame) and states its thresholds in that scale. Here the map stays
// metric: with s the keyframe's mean inverse depth (1/m), a normalized inverse
// depth is idepth / s, a normalized variance var / s^2 and a normalized
// translation t * s. The thresholds in those units are converted so that
// every comparison equals LSD-SLAM's on the rescaled keyframe. Unknown scale
// (s not positive: an empty first keyframe before its first update) keeps
// the values as given, i.e. LSD-SLAM's initial scale of inverse depth 1.
// Without this, REG_DIST_VAR dominates the point variances on far scenes
// (corridor: s ~ 0.3, i.e. 11x too large) and the variance-weighted
// regularization degenerates to a nearly unweighted 5x5 mean.
ParamBlock KeyframeParams(const ParamBlock& lsd, double scale) {
  if (!(scale > 0) || !std::isfinite(scale)) return lsd;
  ParamBlock p = lsd;
  const float s = static_cast<float>(scale), s2 = s * s;
  p.max_var = lsd.max_var * s2;
  p.var_random_init_initial = lsd.var_random_init_initial * s2;
  p.reg_dist_var = lsd.reg_dist_var * s2;
  p.min_depth = lsd.min_depth / s;
  p.min_epl_length_squared = lsd.min_epl_length_squared / s2;
  return p;
}

}  // namespace

InitMode ParseInitMode(const std::string& name) {
  if (name == "empty") return InitMode::kEmpty;
  if (name == "random") return InitMode::kRandom;
  if (name == "gt") return InitMode::kGroundTruth;
  if (name == "two-view") return InitMode::kTwoView;
  throw std::invalid_argument("unknown init mode '" + name +
                              "' (expected empty, random, gt or two-view)");
}

std::string ToString(InitMode mode) {
  switch (mode) {
    case InitMode::kEmpty: return "empty";
    case InitMode::kRandom: return "random";
    case InitMode::kGroundTruth: return "gt";
    case InitMode::kTwoView: return "two-view";
  }
  return "?";
}

PoseMode ParsePoseMode(const std::string& name) {
  if (name == "given") return PoseMode::kGiven;
  if (name == "refine") return PoseMode::kRefine;
  if (name == "track") return PoseMode::kTrack;
  throw std::invalid_argument("unknown pose mode '" + name + "' (expected given, refine or track)");
}

std::string ToString(PoseMode mode) {
  switch (mode) {
    case PoseMode::kGiven: return "given";
    case PoseMode::kRefine: return "refine";
    case PoseMode::kTrack: return "track";
  }
  return "?";
}

const char* ToString(PoseOutcome outcome) {
  switch (outcome) {
    case PoseOutcome::kGiven: return "given";
    case PoseOutcome::kFirst: return "first";
    case PoseOutcome::kTracked: return "tracked";
    case PoseOutcome::kRefineFellBack: return "refine_fell_back";
    case PoseOutcome::kLost: return "lost";
    case PoseOutcome::kInitializing: return "initializing";
    case PoseOutcome::kTwoView: return "two_view";
  }
  return "?";
}

const char* ToString(FrameSkip skip) {
  switch (skip) {
    case FrameSkip::kNone: return "none";
    case FrameSkip::kDark: return "dark";
    case FrameSkip::kSaturated: return "saturated";
    case FrameSkip::kLowTexture: return "low_texture";
  }
  return "?";
}

std::string StartReport::Explain() const {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(1);
  if (frames == 0) return "no frame was processed";
  const int skipped = dark + saturated + low_texture;
  if (skipped == frames) {
    s << "every frame was skipped: " << dark << " dark, " << saturated << " saturated, "
      << low_texture << " with too little texture to become a keyframe";
    return s.str();
  }
  if (keyframes == 0 && two_view_attempts > 0) {
    s << "the two-view start never succeeded in " << two_view_attempts << " frames (last: "
      << ToString(last_two_view) << "): best median flow " << best_flow_px << " px of the "
      << best_flow_gate_px << " px gate";
    s.precision(2);
    s << ", homography ratio " << best_homography_ratio
      << (best_homography_ratio > 0.45 ? " (planar or a pure rotation)" : "");
    s.precision(1);
    s << ", parallax " << best_parallax_deg << " deg";
    if (skipped > 0) s << "; " << skipped << " frames skipped (dark, saturated, no texture)";
    return s.str();
  }
  if (keyframes == 0) {
    s << "no keyframe was created from " << frames << " frames (" << skipped << " skipped)";
    return s.str();
  }
  s << keyframes << " keyframes and " << updates << " updates from " << frames
    << " frames hold no valid point";
  if (skipped > 0) {
    s << "; skipped: " << dark << " dark, " << saturated << " saturated, " << low_texture
      << " low texture";
  }
  if (stale_keyframes > 0) s << "; " << stale_keyframes << " empty keyframes replaced";
  if (lost > 0) s << "; " << lost << " frames lost by the tracker";
  return s.str();
}

void MappingOptions::Validate() const {
  auto bad = [](const std::string& name, double v, const std::string& need) {
    std::ostringstream s;
    s << "MappingOptions." << name << " = " << v << ": must be " << need;
    throw std::invalid_argument(s.str());
  };
  auto finite_nonneg = [&](const std::string& name, double v) {
    if (!(std::isfinite(v) && v >= 0)) bad(name, v, "finite and >= 0");
  };
  auto finite_pos = [&](const std::string& name, double v) {
    if (!(std::isfinite(v) && v > 0)) bad(name, v, "finite and > 0");
  };
  if (params.magic != kParamBlockMagic) bad("params.magic", params.magic, "kParamBlockMagic");
  if (params.version != kParamBlockVersion) {
    bad("params.version", params.version, "kParamBlockVersion");
  }
  finite_nonneg("kf_dist_weight", kf_dist_weight);
  finite_nonneg("kf_usage_weight", kf_usage_weight);
  if (initialization_phase_count < 1) {
    bad("initialization_phase_count", initialization_phase_count, ">= 1");
  }
  if (min_updates_per_keyframe < 0) bad("min_updates_per_keyframe", min_updates_per_keyframe, ">= 0");
  finite_pos("max_diff_constant", max_diff_constant);
  finite_nonneg("max_diff_grad_mult", max_diff_grad_mult);
  finite_pos("diff_fac_prop_merge", diff_fac_prop_merge);
  finite_pos("var_gt_init_initial", var_gt_init_initial);
  finite_nonneg("min_frame_interval", min_frame_interval);
  finite_nonneg("reset_on_time_jump_back", reset_on_time_jump_back);
  if (max_keyframes < 0) bad("max_keyframes", max_keyframes, ">= 0 (0 = keep all)");
  if (threads < 1 || threads > ThreadPool::kMaxThreads) {
    bad("threads", threads, "in [1, " + std::to_string(ThreadPool::kMaxThreads) + "]");
  }
  ValidateThresholds(params);
  tracker.Validate();
  finite_pos("refine_max_translation", refine_max_translation);
  finite_pos("refine_max_rotation_deg", refine_max_rotation_deg);
  finite_pos("motion_prior_max_scale", motion_prior_max_scale);
  if (!(std::isfinite(refine_max_scale_step) && refine_max_scale_step >= 1)) {
    bad("refine_max_scale_step", refine_max_scale_step, "finite and >= 1");
  }
  finite_nonneg("refine_min_scale_baseline", refine_min_scale_baseline);
  finite_nonneg("refine_two_view_min_parallax_deg", refine_two_view_min_parallax_deg);
  // 0 (no prior) or a deviation whose information 1 / sigma^2 is finite.
  auto prior_sigma = [&](const std::string& name, double v) {
    if (!(std::isfinite(v) && (v == 0 || (v >= kMinPriorSigma && v <= kMaxPriorSigma)))) {
      std::ostringstream need;
      need << "0 (no prior) or in [" << kMinPriorSigma << ", " << kMaxPriorSigma << "]";
      bad(name, v, need.str());
    }
  };
  if (two_view_map_between < 0 || two_view_map_between > 1000) {
    bad("two_view_map_between", two_view_map_between, "in [0, 1000]");
  }
  prior_sigma("refine_prior_translation", refine_prior_translation);
  prior_sigma("refine_prior_rotation_deg", refine_prior_rotation_deg);
  if (!(refine_scale_memory >= 0 && refine_scale_memory <= 1)) {
    bad("refine_scale_memory", refine_scale_memory, "in [0, 1]");
  }
  if (dark_level < 0 || dark_level > 254) bad("dark_level", dark_level, "in [0, 254]");
  if (saturated_level <= dark_level || saturated_level > 255) {
    bad("saturated_level", saturated_level, "in (dark_level, 255]");
  }
  if (!(max_clipped_share > 0 && max_clipped_share <= 1)) {
    bad("max_clipped_share", max_clipped_share, "in (0, 1]");
  }
  if (!(min_keyframe_gradient_share >= 0 && min_keyframe_gradient_share < 1)) {
    bad("min_keyframe_gradient_share", min_keyframe_gradient_share, "in [0, 1)");
  }
  if (min_keyframe_valid_points < 0) bad("min_keyframe_valid_points", min_keyframe_valid_points, ">= 0");
  if (stale_keyframe_updates < 1) bad("stale_keyframe_updates", stale_keyframe_updates, ">= 1");
  if (pose_mode == PoseMode::kTrack && init_mode == InitMode::kEmpty) {
    throw std::invalid_argument(
        "MappingOptions: pose mode track needs a first keyframe with depth to track against: "
        "init mode two-view or random (LSD-SLAM), not empty");
  }
  two_view.Validate();
  if (init_mode == InitMode::kTwoView) {
    if (pose_mode != PoseMode::kTrack) {
      throw std::invalid_argument(
          "MappingOptions: init mode two-view estimates the first poses from the images: pose "
          "mode track (given and refine start at once from the given poses)");
    }
    if (min_updates_per_keyframe < 1) {
      bad("min_updates_per_keyframe", min_updates_per_keyframe,
          ">= 1 with init mode two-view (the second view's update must not make a keyframe)");
    }
  }
  if (two_view_refine_passes < 0 || two_view_refine_passes > 10) {
    bad("two_view_refine_passes", two_view_refine_passes, "in [0, 10]");
  }
}

struct DepthMapper::Impl {
  PinholeCamera camera;
  MappingOptions options;
  std::shared_ptr<MapUpdateBackend> backend;

  std::vector<std::shared_ptr<Keyframe>> keyframes;  // oldest first; back() is current
  // Handed-out references to back() still held (Lease). A holder may read
  // it on another thread without any lock (~save_map does); its release
  // store, paired with WritableCurrent's acquire load, orders those reads
  // before the mapper reuses the map buffer. shared_ptr::use_count() alone
  // would not: it is a relaxed load (a data race under TSan, and on ARM).
  std::shared_ptr<std::atomic<int>> current_leases = std::make_shared<std::atomic<int>>(0);
  std::shared_ptr<const Keyframe> Lease() const;
  std::vector<MapPoint> scratch;                      // second map buffer
  // The threads of keyframe creation's filters, of the tracker and of its
  // reference (options.threads > 1): the backend's own pool when it has
  // one of that size (the map update, the tracking and the filters never
  // run at the same time), else one of the mapper's. And the filters'
  // buffers, kept across keyframes.
  std::shared_ptr<ThreadPool> filter_pool;
  KeyframeFilterScratch filter_scratch;
  // Sets filter_pool for options.threads and makes the tracker (on that
  // pool if options.tracker.threads is the same count).
  void SetThreads(const MappingOptions& options);
  bool has_last = false;
  double last_timestamp = 0;
  int next_id = 0;
  // Normalization scale of the current keyframe (KeyframeParams): its mean
  // inverse depth when it got its first points (after propagation, as
  // LSD-SLAM's rescale; after the first update for an empty first keyframe).
  // 0 = not known yet.
  double scale = 0;

  ParamBlock ScaledParams() const { return KeyframeParams(options.params, scale); }

  // Tracking state of refine / track (PoseMode).
  std::unique_ptr<SE3Tracker> tracker;
  bool has_used = false, has_prev_used = false;
  Pose last_used = Pose::Identity(), prev_used = Pose::Identity(), last_given = Pose::Identity();
  // The stamp of last_used and the time from prev_used to it (s; the
  // constant-velocity prior scales that motion to the gap before each frame).
  double last_used_time = 0, velocity_interval = 0;

  // InitMode::kTwoView: the initializer and its first frame until the
  // first keyframe exists.
  std::unique_ptr<TwoViewInitializer> two_view;
  Frame two_view_first;
  // The frames since two_view_first (track: mapped once the start is
  // found, MappingOptions::two_view_map_between), oldest first.
  std::vector<Frame> two_view_between;
  // True while those frames are mapped: they lie between the first keyframe
  // and the second view already mapped into it, so none becomes a keyframe
  // (one frame's result makes at most one keyframe, the one it reports).
  bool mapping_two_view_between = false;
  // > 0: the max_epl_length_crop of the next update (the two-view start's
  // first one), then back to the options' value.
  float first_update_crop = 0;
  // Hands `frame` to the initializer; on success creates the first keyframe.
  FrameResult TwoViewFrame(const Frame& frame, FrameResult result);
  void StartTwoView(const Frame& frame, FrameResult* result);
  // The first update's search length after a two-view relative pose.
  float FirstUpdateCrop(const TwoViewResult& tv) const;
  // The longest first-update search the kernel's scan bound allows (px).
  float KernelCrop() const;
  // refine: while the first keyframe is young, its frames are mapped with the
  // given poses and handed to the initializer; once it finds a wide-baseline
  // relative pose, the keyframe is mapped anew from it (true: `result` is
  // that update). Tracking starts after that, or once the initializer gives
  // up (or when refine_two_view_start is false).
  bool refine_two_view = false;
  bool RefineTwoView(const Frame& frame, FrameResult* result);

  // The map side of ProcessFrame for a frame whose pose is decided; usage
  // >= 0 replaces the projected point usage of keyframe selection (the
  // tracker's pointUsage).
  FrameResult MapFrame(const Frame& frame, double usage, FrameResult result);
  // Tracks `frame` for track; fills result's pose fields and returns the
  // pose to map with, or false if the frame is lost.
  bool TrackFrame(const Frame& frame, FrameResult* result, double* usage);
  // refine: the same against the keyframe from the given motion; always a
  // pose to map with (the tracked one, or the given motion).
  void RefineFrame(const Frame& frame, FrameResult* result, double* usage);
  // Tracks `frame` against `kf` from the camera_to_world `prior` into
  // result->tracking (and tracking_ran, tracking_prior).
  const TrackingResult& TrackAgainst(const Keyframe& kf, const Frame& frame, const Pose& prior,
                                     const PosePrior* pose_prior,
                                     FrameResult* result);
  // The given pose of the frame being mapped, and of the current keyframe's
  // frame (refine keeps the given baseline length to it).
  Pose frame_given = Pose::Identity(), keyframe_given = Pose::Identity();
  // refine (RefineScale::kKeyframe): sums g.t and t.t of the frames
  // tracked on the current keyframe (given and tracked translations from
  // it), and the scale they give (1 until enough).
  double scale_gt = 0, scale_tt = 0;
  double KeyframeScaleFit() const;
  // Valid points of the current keyframe after its last change.
  int current_valid = 0;
  StartReport report;
  // FrameSkip for the exposure of `image` (dark or saturated), kNone if fine.
  FrameSkip Exposure(const cv::Mat& image) const;
  // The image has enough texture to become a keyframe.
  bool KeyframeTexture(const cv::Mat& image) const;
  // A new keyframe without depth at the frame's pose (the first one, or the
  // replacement of an empty one).
  FrameResult StartKeyframe(const Frame& frame, FrameResult result,
                            std::chrono::steady_clock::time_point t0);

  void ValidateFrame(const Frame& frame, bool first) const;
  std::shared_ptr<Keyframe> MakeKeyframe(const Frame& frame);
  std::vector<MapPoint> InitialMap(const Frame& frame, const cv::Mat& image) const;
  ParamBlock UpdateParams(const Keyframe& kf, const Pose& frame_from_keyframe) const;
  // The current keyframe for writing: a copy if anyone else holds it.
  Keyframe& WritableCurrent();
  void PushKeyframe(std::shared_ptr<Keyframe> kf);
};

void DepthMapper::Impl::SetThreads(const MappingOptions& o) {
  const int threads = o.threads;
  const int current = filter_pool ? filter_pool->size() : 1;
  if (threads != current) {
    std::shared_ptr<ThreadPool> shared = backend->thread_pool();
    if (threads <= 1) {
      filter_pool.reset();
    } else if (shared && shared->size() == threads) {
      filter_pool = std::move(shared);
    } else {
      filter_pool = std::make_shared<ThreadPool>(threads);
    }
  }
  tracker.reset(new SE3Tracker(camera, o.tracker,
                               filter_pool && filter_pool->size() == o.tracker.threads
                                   ? filter_pool
                                   : nullptr));
}

Keyframe& DepthMapper::Impl::WritableCurrent() {
  std::shared_ptr<Keyframe>& slot = keyframes.back();
  if (current_leases->load(std::memory_order_acquire) > 0 || slot.use_count() > 1) {
    slot = std::make_shared<Keyframe>(*slot);
    current_leases = std::make_shared<std::atomic<int>>(0);
  }
  return *slot;
}

std::shared_ptr<const Keyframe> DepthMapper::Impl::Lease() const {
  const std::shared_ptr<Keyframe>& slot = keyframes.back();
  std::shared_ptr<std::atomic<int>> leases = current_leases;
  leases->fetch_add(1, std::memory_order_relaxed);  // the caller serializes with the mapper
  return std::shared_ptr<const Keyframe>(
      slot.get(), [keep = slot, leases = std::move(leases)](const Keyframe*) {
        leases->fetch_sub(1, std::memory_order_release);
      });
}

void DepthMapper::Impl::PushKeyframe(std::shared_ptr<Keyframe> kf) {
  keyframes.push_back(std::move(kf));
  current_leases = std::make_shared<std::atomic<int>>(0);
  if (options.max_keyframes > 0 && keyframes.size() > static_cast<size_t>(options.max_keyframes)) {
    keyframes.erase(keyframes.begin(),
                    keyframes.end() - static_cast<std::ptrdiff_t>(options.max_keyframes));
  }
}

void DepthMapper::Impl::ValidateFrame(const Frame& frame, bool first) const {
  std::ostringstream s;
  s.precision(17);
  if (frame.image.empty() || frame.image.type() != CV_8UC1) {
    s << "frame " << frame.timestamp << ": image must be CV_8UC1 (mono8), got "
      << (frame.image.empty() ? std::string("an empty image")
                              : "type " + std::to_string(frame.image.type()) + " with " +
                                    std::to_string(frame.image.channels()) + " channel(s)");
    FDM_FAIL(s.str());
  }
  if (frame.image.cols != camera.width || frame.image.rows != camera.height) {
    s << "frame " << frame.timestamp << ": image is " << frame.image.cols << "x"
      << frame.image.rows << ", the camera is " << camera.width << "x" << camera.height;
    FDM_FAIL(s.str());
  }
  std::string why;
  if (!IsValidPose(frame.camera_to_world, &why)) {
    s << "frame " << frame.timestamp << ": " << why;
    FDM_FAIL(s.str());
  }
  if (options.init_mode == InitMode::kGroundTruth && first) {
    if (frame.gt_depth.empty() || frame.gt_depth.type() != CV_32FC1 ||
        frame.gt_depth.cols != camera.width || frame.gt_depth.rows != camera.height) {
      s << "frame " << frame.timestamp << ": init mode gt needs Frame::gt_depth as CV_32FC1 "
        << camera.width << "x" << camera.height << ", got "
        << (frame.gt_depth.empty() ? std::string("none")
                                   : std::to_string(frame.gt_depth.cols) + "x" +
                                         std::to_string(frame.gt_depth.rows) + " type " +
                                         std::to_string(frame.gt_depth.type()));
      FDM_FAIL(s.str());
    }
  }
}

std::vector<MapPoint> DepthMapper::Impl::InitialMap(const Frame& frame,
                                                    const cv::Mat& image) const {
  const int w = camera.width, h = camera.height;
  std::vector<MapPoint> map(static_cast<size_t>(w) * h, EmptyMapPoint());
  const ParamBlock& p = options.params;
  switch (options.init_mode) {
    case InitMode::kEmpty:
    case InitMode::kTwoView:
      break;  // the full-range search of the first updates creates the hypotheses
    case InitMode::kRandom: {
      // initializeRandomly: around inverse depth 1 (LSD-SLAM's scale).
      const std::vector<float> max_grad = MaxGradients(image);
      std::mt19937 rng(options.random_seed);
      std::uniform_int_distribution<int> uniform(0, 100000);
      for (int y = 1; y < h - 1; ++y) {
        for (int x = 1; x < w - 1; ++x) {
          const size_t i = static_cast<size_t>(y) * w + x;
          if (max_grad[i] > p.min_abs_grad_create) {
            const float idepth = 0.5f + 1.0f * (static_cast<float>(uniform(rng)) / 100000.0f);
            MapPoint& m = map[i];
            m = MakeHypothesis(idepth, p.var_random_init_initial, 20.0f);
            m.idepth_smoothed = idepth;
            m.idepth_var_smoothed = p.var_random_init_initial;
          }
        }
      }
      break;
    }
    case InitMode::kGroundTruth: {
      // initializeFromGTDepth.
      for (int y = 0; y < h; ++y) {
        const float* d = frame.gt_depth.ptr<float>(y);
        for (int x = 0; x < w; ++x) {
          if (std::isfinite(d[x]) && d[x] > 0) {
            const float idepth = 1.0f / d[x];
            MapPoint& m = map[static_cast<size_t>(y) * w + x];
            m = MakeHypothesis(idepth, options.var_gt_init_initial, 20.0f);
            m.idepth_smoothed = idepth;
            m.idepth_var_smoothed = options.var_gt_init_initial;
          }
        }
      }
      break;
    }
  }
  return map;
}

std::shared_ptr<Keyframe> DepthMapper::Impl::MakeKeyframe(const Frame& frame) {
  auto kf = std::make_shared<Keyframe>();
  kf->timestamp = frame.timestamp;
  kf->image = OwnedImage(frame.image);
  kf->camera_to_world = frame.camera_to_world;
  return kf;
}

ParamBlock DepthMapper::Impl::UpdateParams(const Keyframe& kf,
                                           const Pose& frame_from_keyframe) const {
  ParamBlock p = ScaledParams();
  if (first_update_crop > 0) p.max_epl_length_crop = first_update_crop;
  p.width = static_cast<uint32_t>(camera.width);
  p.height = static_cast<uint32_t>(camera.height);
  p.fx = static_cast<float>(camera.fx);
  p.fy = static_cast<float>(camera.fy);
  p.cx = static_cast<float>(camera.cx);
  p.cy = static_cast<float>(camera.cy);
  const Eigen::Matrix3d r = frame_from_keyframe.linear();
  const Eigen::Vector3d t = frame_from_keyframe.translation();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) p.r[3 * i + j] = static_cast<float>(r(i, j));
    p.t[i] = static_cast<float>(t[i]);
  }
  // Counted with this frame and this update, as LSD-SLAM counts them when it
  // maps a tracked frame.
  p.num_frames_tracked_on_keyframe = static_cast<float>(kf.num_frames_tracked + 1);
  p.num_mapped_on_keyframe = static_cast<float>(kf.num_mapped + 1);
  return p;
}

DepthMapper::DepthMapper(const PinholeCamera& camera, const MappingOptions& options,
                         std::shared_ptr<MapUpdateBackend> backend)
    : impl_(new Impl) {
  camera.Validate();
  if (camera.HasDistortion()) {
    throw std::invalid_argument("DepthMapper needs an undistorted camera, got " +
                                camera.ToString());
  }
  options.Validate();
  if (!backend) throw std::invalid_argument("DepthMapper: backend is null");
  impl_->camera = camera;
  impl_->options = options;
  impl_->backend = std::move(backend);
  impl_->two_view.reset(new TwoViewInitializer(camera, InitializerOptions(options)));
  impl_->SetThreads(options);
}

DepthMapper::~DepthMapper() = default;

FrameResult DepthMapper::ProcessFrame(const Frame& frame) {
  Impl& m = *impl_;
  if (!std::isfinite(frame.timestamp)) {
    std::ostringstream s;
    s << "frame timestamp " << frame.timestamp << " is not finite";
    FDM_FAIL(s.str());
  }
  FrameResult result;
  result.timestamp = frame.timestamp;
  bool do_reset = false;
  if (m.has_last) {
    const double dt = frame.timestamp - m.last_timestamp;
    if (m.options.reset_on_time_jump_back > 0 && dt < -m.options.reset_on_time_jump_back) {
      do_reset = true;
    } else if (dt <= m.options.min_frame_interval) {
      std::ostringstream s;
      s.precision(17);
      s << "stale frame: timestamp " << frame.timestamp << " is not after the previous frame's "
        << m.last_timestamp << " by more than " << m.options.min_frame_interval
        << " s (a jump back by more than " << m.options.reset_on_time_jump_back
        << " s resets the mapper)";
      FDM_FAIL(s.str());
    }
  }
  // Everything is checked before anything changes.
  m.ValidateFrame(frame, m.keyframes.empty() || do_reset);
  if (do_reset) {
    Reset();  // a bag loop: start over
    result.reset = true;
  }
  ++m.report.frames;

  result.camera_to_world = frame.camera_to_world;
  m.frame_given = frame.camera_to_world;
  result.skipped = m.Exposure(frame.image);
  if (result.skipped != FrameSkip::kNone) {
    (result.skipped == FrameSkip::kDark ? m.report.dark : m.report.saturated) += 1;
    result.keyframe_id = m.keyframes.empty() ? -1 : m.keyframes.back()->id;
    m.has_last = true;
    m.last_timestamp = frame.timestamp;
    return result;
  }
  if (m.options.pose_mode == PoseMode::kGiven) return m.MapFrame(frame, -1, result);
  if (m.options.init_mode == InitMode::kTwoView && m.keyframes.empty()) {
    result = m.TwoViewFrame(frame, result);
    m.has_last = true;
    m.last_timestamp = frame.timestamp;
    return result;
  }
  double usage = -1;
  if (m.options.pose_mode == PoseMode::kRefine) {
    m.RefineFrame(frame, &result, &usage);
    if (m.refine_two_view && m.keyframes.size() == 1 && m.RefineTwoView(frame, &result)) {
      m.last_used = result.camera_to_world;
      m.last_given = frame.camera_to_world;
      m.has_used = true;
      return result;
    }
  } else if (!m.TrackFrame(frame, &result, &usage)) {
    ++m.report.lost;
    m.has_last = true;
    m.last_timestamp = frame.timestamp;
    return result;
  }
  Frame posed = frame;
  posed.camera_to_world = result.camera_to_world;
  const Pose given = frame.camera_to_world;
  result = m.MapFrame(posed, usage, result);
  if (result.skipped != FrameSkip::kNone) return result;  // not used: no pose history
  m.prev_used = m.last_used;
  m.has_prev_used = m.has_used;
  m.velocity_interval = m.has_used ? frame.timestamp - m.last_used_time : 0;
  m.last_used_time = frame.timestamp;
  m.last_used = result.camera_to_world;
  m.has_used = true;
  m.last_given = given;
  return result;
}

float DepthMapper::Impl::KernelCrop() const {
  const ParamBlock& lsd = options.params;
  // The longest crop whose scan fits kMaxScanSteps (MaxScanStepsFor), in
  // whole pixels so that rounding cannot tip it over.
  return std::floor((static_cast<float>(kMaxScanSteps) - 5.0f - lsd.min_epl_length_crop) *
                    lsd.gradient_sample_dist);
}

float DepthMapper::Impl::FirstUpdateCrop(const TwoViewResult& tv) const {
  const ParamBlock& lsd = options.params;
  const float kernel_crop = KernelCrop();
  return std::min(kernel_crop,
                  std::max(lsd.max_epl_length_crop,
                           static_cast<float>(kFirstUpdateCropMargin * tv.max_disparity_px)));
}

bool DepthMapper::Impl::RefineTwoView(const Frame& frame, FrameResult* result) {
  if (!refine_two_view) return false;
  const Keyframe& first = *keyframes.back();
  if (!two_view->started()) {
    // The first keyframe's image is the initializer's first frame.
    if (two_view->Start(first.image) != TwoViewStatus::kNeedMoreMotion) {
      refine_two_view = false;
      return false;
    }
  }
  result->two_view = two_view->Add(frame.image);
  result->two_view_ran = true;
  const TwoViewResult& tv = result->two_view;
  if (IsTerminal(tv.status)) {
    // No wide-baseline relative pose from this keyframe: its depth stays the
    // given poses' and tracking starts.
    refine_two_view = false;
    two_view->Reset();
    return false;
  }
  const double baseline = (first.camera_to_world.inverse() * frame.camera_to_world).translation().norm();
  if (!tv.ok() || !(baseline > 0)) return false;
  // The first keyframe's depth anew from empty, its first update with this
  // frame at the images' relative pose and the given poses' baseline length
  // (the wide baseline's relative pose from the images is better than the
  // given one, whose jitter swamps the first frames' small disparities).
  if (tv.max_disparity_px > KernelCrop()) {
    // The first update could not search as far as this view's near points:
    // the given poses' depth stays (a real motion-capture pose, TUM
    // fr3_teddy: 137 px at a 25 px flow gate, and the re-map was worse).
    refine_two_view = false;
    two_view->Reset();
    return false;
  }
  Frame first_frame;
  first_frame.timestamp = first.timestamp;
  first_frame.image = first.image;
  first_frame.camera_to_world = first.camera_to_world;
  const Pose first_given = keyframe_given;
  const int first_id = first.id;
  keyframes.clear();
  current_leases = std::make_shared<std::atomic<int>>(0);
  next_id = first_id;
  --report.keyframes;
  scale_gt = scale_tt = 0;  // the frames tracked on the old depth say nothing of the new one's scale
  const Pose frame_given_now = frame_given;
  frame_given = first_given;
  FrameResult unused;
  MapFrame(first_frame, -1, unused);
  frame_given = frame_given_now;
  Pose second_from_first = tv.second_from_first;
  second_from_first.translation() *= baseline;
  Frame second = frame;
  second.camera_to_world = Orthonormalized(first_frame.camera_to_world * second_from_first.inverse());
  first_update_crop = FirstUpdateCrop(tv);
  FrameResult mapped;
  try {
    mapped = MapFrame(second, -1, *result);
  } catch (...) {
    first_update_crop = 0;
    throw;
  }
  first_update_crop = 0;
  mapped.pose_outcome = PoseOutcome::kTwoView;
  mapped.camera_to_world = second.camera_to_world;
  *result = mapped;
  refine_two_view = false;
  two_view->Reset();
  return true;
}

void DepthMapper::Impl::StartTwoView(const Frame& frame, FrameResult* result) {
  result->two_view.status = two_view->Start(frame.image);
  two_view_between.clear();
  if (two_view->started()) {
    two_view_first.timestamp = frame.timestamp;
    two_view_first.image = OwnedImage(frame.image);
    two_view_first.camera_to_world = frame.camera_to_world;
  }
}

FrameResult DepthMapper::Impl::TwoViewFrame(const Frame& frame, FrameResult result) {
  result.pose_outcome = PoseOutcome::kInitializing;
  if (!two_view->started()) {
    StartTwoView(frame, &result);
    return result;
  }
  result.two_view = two_view->Add(frame.image);
  result.two_view_ran = true;
  const TwoViewResult tv = result.two_view;
  ++report.two_view_attempts;
  report.last_two_view = tv.status;
  if (tv.median_flow_px >= report.best_flow_px) {
    report.best_flow_px = tv.median_flow_px;
    report.best_homography_ratio = tv.homography_ratio;
    report.best_parallax_deg = tv.median_parallax_deg;
  }
  report.best_flow_gate_px = two_view->options().min_median_flow * camera.fx;
  if (IsTerminal(tv.status)) {
    StartTwoView(frame, &result);  // ORB-SLAM's restart: this frame is the new first one
    result.two_view.status = tv.status;
    return result;
  }
  if (!tv.ok()) {
    if (options.two_view_map_between > 0) {
      if (static_cast<int>(two_view_between.size()) >= options.two_view_map_between) {
        two_view_between.erase(two_view_between.begin());  // the nearest to the second view stay
      }
      Frame kept;
      kept.timestamp = frame.timestamp;
      kept.image = OwnedImage(frame.image);
      kept.camera_to_world = frame.camera_to_world;
      two_view_between.push_back(std::move(kept));
    }
    return result;
  }

  // The scale: mean inverse depth 1 (LSD-SLAM).
  const double baseline = tv.mean_idepth;
  Pose frame_from_first = tv.second_from_first;
  frame_from_first.translation() *= baseline;
  const double first_scale = tv.mean_idepth / baseline;

  Frame first = two_view_first;
  first.camera_to_world = Pose::Identity();  // the map frame's origin
  Frame second = frame;
  const int first_id = next_id;
  auto start_first_keyframe = [&]() {
    std::vector<std::shared_ptr<Keyframe>>().swap(keyframes);
    next_id = first_id;
    FrameResult unused;
    MapFrame(first, -1, unused);
    scale = first_scale;
  };
  // The first update creates every hypothesis with a search from infinity
  // along the epipolar line, cropped to max_epl_length_crop pixels
  // (LSD-SLAM's MAX_EPL_LENGTH_CROP, 30 px, meant for 640x480 and the small
  // baselines of its frame-to-frame updates). The two-view baseline is wide:
  // its disparities reach past the crop on near points and at larger image
  // sizes (1280x720 room: most of the image; the search then matched
  // something within 30 px and the map was wrong everywhere), so this one
  // update searches as far as the inliers' largest disparity with a margin,
  // within the kernel's scan bound.
  const float crop = FirstUpdateCrop(tv);
  FrameResult mapped;
  for (int pass = 0;; ++pass) {
    // The first keyframe from empty, its first update with the second view
    // (the full-range search on every pixel).
    start_first_keyframe();
    second.camera_to_world = Orthonormalized(frame_from_first.inverse());
    first_update_crop = crop;
    try {
      mapped = MapFrame(second, -1, result);
    } catch (...) {
      first_update_crop = 0;
      throw;
    }
    first_update_crop = 0;
    if (pass >= options.two_view_refine_passes) break;
    const Keyframe& kf = *keyframes.back();
    const TrackingReference reference(kf, camera, options.tracker.max_level,
                                      options.tracker.min_level, filter_pool.get());
    const TrackingResult t = tracker->Track(reference, frame.image, frame_from_first);
    if (!t.ok()) break;
    frame_from_first = Orthonormalized(t.frame_from_keyframe);
  }
  const Pose second_pose = second.camera_to_world;

  // The tracking state: the second view's pose and a velocity of the mean
  // motion per frame since the first.
  const Eigen::AngleAxisd aa(second_pose.linear());
  auto between = [&](double f) {  // the pose a share f of the way from the first to the second
    Pose p = Pose::Identity();
    p.linear() = Eigen::AngleAxisd(aa.angle() * f, aa.axis()).toRotationMatrix();
    p.translation() = second_pose.translation() * f;
    return p;
  };
  // The frames in between, tracked against the new keyframe from where
  // they lie on the way and mapped (the first keyframe's depth from all its
  // frames, not two), none of them a new keyframe; a frame the tracker
  // loses is left out.
  const double span = frame.timestamp - two_view_first.timestamp;
  mapping_two_view_between = true;
  struct BetweenDone {
    bool* flag;
    ~BetweenDone() { *flag = false; }
  } between_done{&mapping_two_view_between};
  for (const Frame& b : two_view_between) {
    const double share = span > 0 ? (b.timestamp - two_view_first.timestamp) / span : 0.5;
    FrameResult scratch;
    const TrackingResult& t = TrackAgainst(*keyframes.back(), b, between(share), nullptr, &scratch);
    if (!t.ok()) continue;
    Frame posed = b;
    posed.camera_to_world = Orthonormalized(keyframes.back()->camera_to_world *
                                            t.frame_from_keyframe.inverse());
    MapFrame(posed, t.point_usage, scratch);
    mapped.two_view_between_mapped.push_back({posed.timestamp, posed.camera_to_world});
  }
  two_view_between.clear();
  last_used = second_pose;
  prev_used = Orthonormalized(between(1.0 - 1.0 / std::max(tv.frames, 1)));
  has_used = has_prev_used = true;
  last_used_time = frame.timestamp;
  velocity_interval = (frame.timestamp - two_view_first.timestamp) / std::max(tv.frames, 1);
  last_given = frame.camera_to_world;
  mapped.pose_outcome = PoseOutcome::kTwoView;
  mapped.camera_to_world = second_pose;
  two_view->Reset();
  two_view_first = Frame();
  return mapped;
}

const TrackingResult& DepthMapper::Impl::TrackAgainst(const Keyframe& kf, const Frame& frame,
                                                     const Pose& prior, const PosePrior* pose_prior,
                                                     FrameResult* result) {
  // The keyframe's reference is built anew per frame: the last update
  // changed its depth. It is built on the mapper's pool (the same result
  // at any thread count). tracking.ms is the whole step: reference, the
  // frame's pyramid and Track.
  const auto tracking_start = std::chrono::steady_clock::now();
  const TrackingReference reference(kf, camera, options.tracker.max_level,
                                    options.tracker.min_level, filter_pool.get());
  result->tracking =
      tracker->Track(reference, frame.image, prior.inverse() * kf.camera_to_world, pose_prior);
  result->tracking.ms = MsSince(tracking_start);
  result->tracking_ran = true;
  result->tracking_prior = prior;
  return result->tracking;
}

bool DepthMapper::Impl::TrackFrame(const Frame& frame, FrameResult* result, double* usage) {
  if (keyframes.empty()) {
    // LSD-SLAM's start (init mode random): the first keyframe at the origin
    // of the map frame with its random depth.
    result->pose_outcome = PoseOutcome::kFirst;
    result->camera_to_world = Pose::Identity();
    return true;
  }
  const Keyframe& kf = *keyframes.back();
  Pose init_map;
  if (has_prev_used) {
    // Constant velocity over the real gap (frames dropped upstream).
    init_map = ConstantVelocityPrior(last_used, prev_used, velocity_interval,
                                     frame.timestamp - last_used_time,
                                     options.motion_prior_max_scale);
  } else {
    init_map = last_used;
  }
  const TrackingResult& t = TrackAgainst(kf, frame, init_map, nullptr, result);
  const Pose tracked_map = Orthonormalized(kf.camera_to_world * t.frame_from_keyframe.inverse());
  // LSD-SLAM: lost if diverged, or not good once the initialization phase is over.
  const bool failed = t.status == TrackingStatus::kDiverged ||
                      t.status == TrackingStatus::kDegenerate ||
                      t.status == TrackingStatus::kNoReference;
  const bool good =
      !failed && (static_cast<int>(keyframes.size()) <= options.initialization_phase_count || t.ok());
  if (good) {
    result->camera_to_world = tracked_map;
    result->pose_outcome = PoseOutcome::kTracked;
    *usage = t.point_usage;
    return true;
  }
  result->camera_to_world = tracked_map;
  result->pose_outcome = PoseOutcome::kLost;
  result->keyframe_id = kf.id;
  has_prev_used = false;  // no velocity across a lost frame
  return false;
}

void DepthMapper::Impl::RefineFrame(const Frame& frame, FrameResult* result, double* usage) {
  if (keyframes.empty()) {
    // The first keyframe at its given pose: the map is in the given poses'
    // frame and scale from the start.
    result->pose_outcome = PoseOutcome::kFirst;
    result->camera_to_world = frame.camera_to_world;
    refine_two_view = options.refine_two_view_start && options.init_mode == InitMode::kEmpty;
    two_view->Reset();
    return;
  }
  const Keyframe& kf = *keyframes.back();
  // The prior: the given motion since the last frame used, from the pose
  // used for it (the given poses' jitter relative to the keyframe is what
  // the tracker corrects; their absolute drift is not the map's concern).
  const Pose prior = has_used ? Orthonormalized(last_used * (last_given.inverse() * frame.camera_to_world))
                              : frame.camera_to_world;
  result->camera_to_world = prior;
  if (keyframes.size() > 1) refine_two_view = false;
  result->pose_outcome = PoseOutcome::kRefineFellBack;
  // The Gaussian prior's mean: the given pose relative to the keyframe's
  // given pose (where the keyframe sits).
  const PosePrior pose_prior = PosePrior::FromSigmas(
      frame.camera_to_world.inverse() * keyframe_given, options.refine_prior_translation,
      options.refine_prior_rotation_deg * M_PI / 180.0);
  const TrackingResult& t = TrackAgainst(kf, frame, prior, &pose_prior, result);
  if (t.status == TrackingStatus::kNoReference) {
    // The keyframe has no depth yet (its first update is this frame's).
    result->pose_outcome = PoseOutcome::kGiven;
    return;
  }
  const bool failed = t.status == TrackingStatus::kDiverged ||
                      t.status == TrackingStatus::kDegenerate;
  if (failed || !(static_cast<int>(keyframes.size()) <= options.initialization_phase_count || t.ok())) {
    return;
  }
  Pose keyframe_from_frame = Orthonormalized(t.frame_from_keyframe.inverse());
  if (options.refine_scale == MappingOptions::RefineScale::kBaseline) {
    // The tracked direction of travel, the given length.
    const double given_length = (keyframe_given.inverse() * frame.camera_to_world).translation().norm();
    const double tracked_length = keyframe_from_frame.translation().norm();
    if (tracked_length > 1e-9) {
      keyframe_from_frame.translation() *= given_length / tracked_length;
    }
  }
  const Pose tracked = Orthonormalized(kf.camera_to_world * keyframe_from_frame);
  const Pose diff = prior.inverse() * tracked;
  const Eigen::Vector3d given_t = (keyframe_given.inverse() * frame.camera_to_world).translation();
  const double angle_deg = Eigen::AngleAxisd(diff.linear()).angle() * 180.0 / M_PI;
  if (diff.translation().norm() > options.refine_max_translation ||
      angle_deg > options.refine_max_rotation_deg) {
    return;
  }
  result->camera_to_world = tracked;
  result->pose_outcome = PoseOutcome::kTracked;
  *usage = t.point_usage;
  scale_gt += given_t.dot(keyframe_from_frame.translation());
  scale_tt += keyframe_from_frame.translation().squaredNorm();
}

double DepthMapper::Impl::KeyframeScaleFit() const {
  if (options.pose_mode != PoseMode::kRefine ||
      options.refine_scale != MappingOptions::RefineScale::kKeyframe) {
    return 1;
  }
  const double min_tt = options.refine_min_scale_baseline * options.refine_min_scale_baseline;
  if (!(scale_tt >= min_tt) || !(scale_tt > 0) || !(scale_gt > 0)) return 1;
  const double s = scale_gt / scale_tt, bound = options.refine_max_scale_step;
  return std::min(bound, std::max(1.0 / bound, s));
}

FrameSkip DepthMapper::Impl::Exposure(const cv::Mat& image) const {
  size_t dark = 0, saturated = 0;
  const int dl = options.dark_level, sl = options.saturated_level;
  for (int y = 0; y < image.rows; ++y) {
    const uint8_t* row = image.ptr<uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) {
      dark += row[x] <= dl;
      saturated += row[x] >= sl;
    }
  }
  const double n = static_cast<double>(image.total());
  if (dark >= options.max_clipped_share * n) return FrameSkip::kDark;
  if (saturated >= options.max_clipped_share * n) return FrameSkip::kSaturated;
  if (dark + saturated >= options.max_clipped_share * n) {
    return dark >= saturated ? FrameSkip::kDark : FrameSkip::kSaturated;
  }
  return FrameSkip::kNone;
}

bool DepthMapper::Impl::KeyframeTexture(const cv::Mat& image) const {
  if (options.min_keyframe_gradient_share <= 0) return true;
  // LSD-SLAM's central-difference gradient, on every second row and column.
  const float threshold = options.params.min_abs_grad_create;
  const float t2 = 4.0f * threshold * threshold;  // (2 g)^2
  size_t strong = 0, samples = 0;
  for (int y = 1; y + 1 < image.rows; y += 2) {
    const uint8_t* up = image.ptr<uint8_t>(y - 1);
    const uint8_t* row = image.ptr<uint8_t>(y);
    const uint8_t* down = image.ptr<uint8_t>(y + 1);
    for (int x = 1; x + 1 < image.cols; x += 2) {
      const float gx = static_cast<float>(row[x + 1]) - static_cast<float>(row[x - 1]);
      const float gy = static_cast<float>(down[x]) - static_cast<float>(up[x]);
      strong += gx * gx + gy * gy > t2;
      ++samples;
    }
  }
  return samples > 0 &&
         static_cast<double>(strong) >= options.min_keyframe_gradient_share * static_cast<double>(samples);
}

FrameResult DepthMapper::Impl::StartKeyframe(const Frame& frame, FrameResult result,
                                             std::chrono::steady_clock::time_point t0) {
  auto kf = MakeKeyframe(frame);
  kf->map = InitialMap(frame, kf->image);
  kf->mean_idepth = kf->ComputeMeanIdepth(&current_valid);
  kf->id = next_id++;
  PushKeyframe(kf);
  keyframe_given = frame_given;
  ++report.keyframes;
  scale = kf->mean_idepth;
  has_last = true;
  last_timestamp = frame.timestamp;
  result.new_keyframe = true;
  result.keyframe_id = kf->id;
  result.keyframe_ms = MsSince(t0);
  result.propagated_points = current_valid;
  return result;
}

FrameResult DepthMapper::Impl::MapFrame(const Frame& frame, double usage, FrameResult result) {
  Impl& m = *this;
  const auto t0 = std::chrono::steady_clock::now();
  // A keyframe without depth (InitMode kEmpty) comes only from a frame with
  // texture to map: a blank first keyframe would never be replaced.
  const bool starts_empty = options.init_mode == InitMode::kEmpty ||
                            options.init_mode == InitMode::kTwoView;
  if (m.keyframes.empty()) {
    if (starts_empty && !m.KeyframeTexture(frame.image)) {
      result.skipped = FrameSkip::kLowTexture;
      ++m.report.low_texture;
      m.has_last = true;
      m.last_timestamp = frame.timestamp;
      return result;
    }
    return m.StartKeyframe(frame, result, t0);
  }
  {
    // A keyframe that has not got its points after several updates (a
    // frame of little texture, a dark one that passed the exposure check)
    // is replaced by this frame if it can be a keyframe (the poses are given:
    // track has nothing to re-start from).
    const Keyframe& cur = *m.keyframes.back();
    if (options.pose_mode != PoseMode::kTrack && cur.num_mapped >= options.stale_keyframe_updates &&
        m.current_valid < options.min_keyframe_valid_points && m.KeyframeTexture(frame.image)) {
      m.keyframes.pop_back();
      m.current_leases = std::make_shared<std::atomic<int>>(0);
      ++m.report.stale_keyframes;
      result.replaced_stale_keyframe = true;
      return m.StartKeyframe(frame, result, t0);
    }
  }

  const Keyframe& kf = *m.keyframes.back();
  const KeyframeSelectionOptions selection = SelectionOptions(m.options);
  KeyframeDecision decision;
  if (usage >= 0) {
    // The tracker's pointUsage, as LSD-SLAM: DecideKeyframe's own usage (a
    // projection of every map point, ~26 M instructions at 640x480) is not
    // needed; the same score and threshold.
    decision.usage = usage;
    decision.score = KeyframeScore((kf.camera_to_world.inverse() * frame.camera_to_world).translation(),
                                   kf.mean_idepth, usage, selection);
    decision.threshold = KeyframeScoreThreshold(static_cast<int>(m.keyframes.size()), selection);
    decision.new_keyframe = kf.num_mapped >= selection.min_updates && decision.score > decision.threshold;
  } else {
    decision = DecideKeyframe(kf, m.camera, frame.camera_to_world,
                              static_cast<int>(m.keyframes.size()), selection,
                              m.filter_pool.get());
  }
  result.keyframe_score = decision.score;
  result.point_usage = decision.usage;
  const Pose frame_from_keyframe = frame.camera_to_world.inverse() * kf.camera_to_world;

  // A frame with too little texture does not become a keyframe (its update
  // is harmless: little is observed in it).
  if (decision.new_keyframe && !m.KeyframeTexture(frame.image)) decision.new_keyframe = false;
  if (m.mapping_two_view_between) decision.new_keyframe = false;
  // refine: the first keyframe stays while the two-view start may still
  // re-map it (its reference is this keyframe's image), for at most
  // two_view.max_frames updates.
  if (decision.new_keyframe && m.refine_two_view && m.keyframes.size() == 1 &&
      kf.num_mapped < m.options.two_view.max_frames) {
    decision.new_keyframe = false;
  }
  if (decision.new_keyframe) {
    // finalizeKeyFrame into a second buffer (the update's spare: no copy of
    // the map), then propagate; commit only at the end. Both in the old
    // keyframe's scale, as LSD-SLAM rescales only after propagation and its
    // filters.
    const ParamBlock params = m.ScaledParams();
    std::vector<MapPoint> finalized;
    finalized.swap(m.scratch);
    FinalizeKeyframeMap(kf.image, params, kf.map, &finalized, m.filter_pool.get(),
                        &m.filter_scratch);
    auto next = m.MakeKeyframe(frame);
    PropagateDepth(finalized, kf.image, next->image, frame_from_keyframe, m.camera, params,
                   PropOptions(m.options), &next->map, m.filter_pool.get(), &m.filter_scratch);
    // refine: both maps, and the new keyframe's distance to the old one, in
    // the scale its frames' given baselines fit.
    const double fit = m.KeyframeScaleFit();
    if (fit != 1) {
      ScaleMapDepth(static_cast<float>(fit), &finalized);
      ScaleMapDepth(static_cast<float>(fit), &next->map);
    }
    if (m.options.pose_mode == PoseMode::kRefine) {
      // Each keyframe sits at its given pose: its depth is in its own
      // camera's frame, and the frames tracked against it are posed
      // relative to it, so the map never drifts from the given poses.
      next->camera_to_world = m.frame_given;
      result.camera_to_world = next->camera_to_world;
    }
    // The frames so far, in the new scale, weigh in the next fit.
    m.scale_gt *= m.options.refine_scale_memory * fit;
    m.scale_tt *= m.options.refine_scale_memory * fit * fit;
    int propagated = 0;
    next->mean_idepth = next->ComputeMeanIdepth(&propagated);
    next->id = m.next_id++;
    Keyframe& old = m.WritableCurrent();
    old.map.swap(finalized);
    m.scratch.swap(finalized);  // the old map's buffer is the next update's spare
    old.mean_idepth = old.ComputeMeanIdepth();
    old.finalized = true;
    m.PushKeyframe(next);
    m.keyframe_given = m.frame_given;
    m.current_valid = propagated;
    ++m.report.keyframes;
    m.scale = next->mean_idepth;
    m.has_last = true;
    m.last_timestamp = frame.timestamp;
    result.new_keyframe = true;
    result.keyframe_id = next->id;
    result.keyframe_ms = MsSince(t0);
    result.propagated_points = propagated;
    return result;
  }

  const ParamBlock params = m.UpdateParams(kf, frame_from_keyframe);
  cv::Mat frame_image = frame.image.isContinuous() ? frame.image : frame.image.clone();
  MapUpdateRequest request;
  request.params = &params;
  request.map_in = kf.map.data();
  request.keyframe_image = kf.image.ptr<uint8_t>();
  request.frame_image = frame_image.ptr<uint8_t>();
  m.scratch.resize(kf.map.size());
  MapUpdateResult update = m.backend->Update(request, m.scratch.data());  // throws: state unchanged
  Keyframe& out = m.WritableCurrent();  // (kf may be gone: only `out` from here on)
  out.map.swap(m.scratch);
  out.num_frames_tracked += 1;
  out.num_mapped += 1;
  out.finalized = false;
  out.mean_idepth = out.ComputeMeanIdepth(&m.current_valid);
  ++m.report.updates;
  if (!(m.scale > 0)) m.scale = out.mean_idepth;
  m.has_last = true;
  m.last_timestamp = frame.timestamp;
  result.mapped = true;
  result.keyframe_id = out.id;
  result.update = std::move(update);
  return result;
}

void DepthMapper::Finish() {
  Impl& m = *impl_;
  if (m.keyframes.empty()) return;
  if (m.keyframes.back()->finalized) return;
  Keyframe& kf = m.WritableCurrent();
  FinalizeKeyframeMap(kf.image, m.ScaledParams(), &kf.map, m.filter_pool.get(), &m.filter_scratch);
  const double fit = m.KeyframeScaleFit();
  if (fit != 1) ScaleMapDepth(static_cast<float>(fit), &kf.map);
  m.scale_gt = m.scale_tt = 0;
  kf.mean_idepth = kf.ComputeMeanIdepth();
  kf.finalized = true;
}

void DepthMapper::Reset() {
  Impl& m = *impl_;
  // Release the memory, not only the contents.
  std::vector<std::shared_ptr<Keyframe>>().swap(m.keyframes);
  m.current_leases = std::make_shared<std::atomic<int>>(0);
  std::vector<MapPoint>().swap(m.scratch);
  m.filter_scratch = KeyframeFilterScratch();  // releases the buffers
  m.has_last = false;
  m.last_timestamp = 0;
  m.scale = 0;
  m.has_used = m.has_prev_used = false;
  m.last_used_time = m.velocity_interval = 0;
  m.current_valid = 0;
  m.refine_two_view = false;
  m.scale_gt = m.scale_tt = 0;
  m.report = StartReport();
  m.two_view->Reset();
  m.two_view_first = Frame();
  m.two_view_between.clear();
}

const StartReport& DepthMapper::start_report() const { return impl_->report; }

Pose ScaledMotion(const Pose& motion, double scale) {
  if (scale == 1) return motion;
  return Orthonormalized(Se3Exp(scale * Se3Log(motion)));
}

Pose ConstantVelocityPrior(const Pose& last, const Pose& previous, double last_interval,
                           double interval, double max_scale) {
  if (!(std::isfinite(last_interval) && last_interval > 0) ||
      !(std::isfinite(interval) && interval >= 0) || !(std::isfinite(max_scale) && max_scale > 0)) {
    std::ostringstream s;
    s << "ConstantVelocityPrior: needs last_interval > 0 (got " << last_interval
      << " s), interval >= 0 (" << interval << " s) and max_scale > 0 (" << max_scale << ")";
    throw std::invalid_argument(s.str());
  }
  const double scale = std::min(interval / last_interval, max_scale);
  const Pose motion = previous.inverse() * last;  // the last frame in the previous one's
  return Orthonormalized(last * ScaledMotion(motion, scale));
}

void DepthMapper::SetOptions(const MappingOptions& options) {
  options.Validate();
  impl_->two_view.reset(new TwoViewInitializer(impl_->camera, InitializerOptions(options)));  // starts over
  impl_->SetThreads(options);
  impl_->options = options;
}

const MappingOptions& DepthMapper::options() const { return impl_->options; }
const PinholeCamera& DepthMapper::camera() const { return impl_->camera; }
MapUpdateBackend& DepthMapper::backend() { return *impl_->backend; }

std::shared_ptr<const Keyframe> DepthMapper::current_keyframe() const {
  if (impl_->keyframes.empty()) return nullptr;
  return impl_->Lease();
}

std::vector<std::shared_ptr<const Keyframe>> DepthMapper::all_keyframes() const {
  // Only the current keyframe is ever written again: the older ones are
  // shared as they are.
  std::vector<std::shared_ptr<const Keyframe>> all(impl_->keyframes.begin(), impl_->keyframes.end());
  if (!all.empty()) all.back() = impl_->Lease();
  return all;
}

}  // namespace fdm
