// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The keyframe pipeline (no ROS): per frame, update the current keyframe's
// map through a MapUpdateBackend, decide on new keyframes (LSD-SLAM's rule),
// propagate depth into a new keyframe, finalize the old one.
// Used by offline_mapper and the ROS node alike.
#ifndef FPGA_DEPTH_MAPPER_DEPTH_MAPPER_H_
#define FPGA_DEPTH_MAPPER_DEPTH_MAPPER_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/keyframe.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "fpga_depth_mapper/pose.h"
#include "fpga_depth_mapper/tracker.h"
#include "fpga_depth_mapper/two_view_init.h"
#include "hw/kernel/param_block.h"

namespace fdm {

enum class InitMode {
  kEmpty,        ///< no hypotheses: the full-range search creates them (default; metric poses)
  kRandom,       ///< LSD-SLAM's random initialization around inverse depth 1
  kGroundTruth,  ///< from Frame::gt_depth (an evaluation aid)
  /// track: the relative pose of the first frame and a later one with
  /// enough parallax (TwoViewInitializer), then the first keyframe mapped
  /// from empty with that frame; the frames in between stay out of the map
  /// (PoseOutcome::kInitializing)
  kTwoView,
};
/// "empty" / "random" / "gt" / "two-view"; throws std::invalid_argument otherwise.
InitMode ParseInitMode(const std::string& name);
std::string ToString(InitMode mode);

/// Where the pose of a frame comes from.
enum class PoseMode {
  kGiven,   ///< Frame::camera_to_world as it is (default)
  /// tracked against the keyframe with the given motion as prior, in the
  /// given poses' metric frame from the first frame on
  kRefine,
  kTrack,   ///< tracked from images alone; Frame::camera_to_world is ignored
};
/// "given" / "refine" / "track"; throws std::invalid_argument otherwise.
PoseMode ParsePoseMode(const std::string& name);
std::string ToString(PoseMode mode);

/// What happened to the pose of a frame.
enum class PoseOutcome {
  /// pose mode given: the given pose was used; refine: the keyframe had no
  /// depth to track against yet (its first update), the given motion was used
  kGiven,
  kFirst,            ///< the first frame (keyframe) of refine or track
  kTracked,          ///< refine or track: the tracked pose was used
  kRefineFellBack,   ///< refine: tracking failed or left the prior; the given motion was used
  kLost,             ///< track: tracking failed; not mapped
  /// init mode two-view: the frame was handed to the initializer before it
  /// succeeded (the first frame, which becomes the first keyframe, and the
  /// frames up to the second view); not mapped, no pose
  kInitializing,
  /// init mode two-view: the second view; its pose from the initializer
  /// (refined by tracking), mapped into the new first keyframe
  kTwoView,
};
const char* ToString(PoseOutcome outcome);

struct MappingOptions {
  /// Algorithm thresholds (LSD-SLAM defaults); size, intrinsics and pose
  /// are filled in per update. Five of them carry a length unit and are, as
  /// in LSD-SLAM, meant for a keyframe of mean inverse depth 1: max_var,
  /// var_random_init_initial, reg_dist_var, min_depth and
  /// min_epl_length_squared. LSD-SLAM rescales each keyframe to that scale;
  /// the metric mapper instead converts these five into each keyframe's
  /// scale (its mean inverse depth), which gives the same behaviour.
  ParamBlock params = DefaultParamBlock();

  // Keyframe selection (LSD-SLAM SlamSystem / TrackableKeyFrameSearch).
  double kf_dist_weight = 4.0;   ///< KFDistWeight
  double kf_usage_weight = 3.0;  ///< KFUsageWeight
  int initialization_phase_count = 5;  ///< INITIALIZATION_PHASE_COUNT
  int min_updates_per_keyframe = 5;    ///< MIN_NUM_MAPPED: updates before a new keyframe may be made

  // Depth propagation (LSD-SLAM propagateDepth).
  float max_diff_constant = 40.0f * 40.0f;  ///< MAX_DIFF_CONSTANT
  float max_diff_grad_mult = 0.5f * 0.5f;   ///< MAX_DIFF_GRAD_MULT
  float diff_fac_prop_merge = 1.0f;         ///< DIFF_FAC_PROP_MERGE

  // Initialization.
  InitMode init_mode = InitMode::kEmpty;
  uint32_t random_seed = 1;
  float var_gt_init_initial = 0.01f * 0.01f;  ///< VAR_GT_INIT_INITIAL
  /// InitMode::kTwoView: the initializer, and how often the second view's
  /// pose is re-tracked against the first keyframe's new depth and the
  /// keyframe mapped again from empty with it (0 = the two-view pose as is).
  TwoViewOptions two_view;
  int two_view_refine_passes = 0;
  /// track, init two-view: up to this many of the frames between the two
  /// views (the latest) are kept and, once the start is found, tracked
  /// against the first keyframe and mapped, so that its depth comes from
  /// all of them and not from two (0 = off: they stay unmapped).
  int two_view_map_between = 40;

  /// Frames whose timestamp is not after the previous one's by more than
  /// this are rejected as stale (s); a jump back by more than
  /// reset_on_time_jump_back resets the mapper.
  double min_frame_interval = 0.0;
  double reset_on_time_jump_back = 1.0;

  /// Pose source (PoseMode) and the tracker of refine and track.
  PoseMode pose_mode = PoseMode::kGiven;
  TrackerOptions tracker;
  /// refine: a tracked pose farther than this from its prior (the given
  /// motion since the last frame, from the last pose used: camera centre
  /// distance, m; rotation angle, degrees) is not used.
  double refine_max_translation = 0.05;
  double refine_max_rotation_deg = 2.0;
  /// refine: a Gaussian prior in the tracker (PosePrior) on the given
  /// relative pose of the frame to its keyframe, standard deviation per
  /// axis of the translation (m) and rotation (degrees); 0 = no prior on
  /// those axes (the tracker alone, the prior only its start). The photometric
  /// error then moves the pose away from the given one only as far as the
  /// images say it must: precise poses stay, jittery ones are corrected.
  /// Domain: 0 or in [kMinPriorSigma, kMaxPriorSigma].
  double refine_prior_translation = 0.0;
  double refine_prior_rotation_deg = 0.0;
  static constexpr double kMinPriorSigma = 1e-6, kMaxPriorSigma = 1e3;
  /// refine: where the map's scale comes from. kKeyframe (default): the
  /// frames are tracked as they are, and when a keyframe is done its depth
  /// (and with it the next keyframe's, its pose's distance to the old one)
  /// is scaled by the least-squares fit of its frames' given translations
  /// from the keyframe onto the tracked ones (sum g.t / sum t.t over every
  /// frame tracked on it: the baselines of many frames, the longest weigh
  /// most), within [1 / refine_max_scale_step, refine_max_scale_step] and
  /// only once sum t.t reaches refine_min_scale_baseline^2. kBaseline: each
  /// tracked frame keeps the given poses' distance to its keyframe (the
  /// tracker corrects rotation and direction only). kMap: the tracked pose
  /// as it is (the scale of the first updates' given baselines).
  enum class RefineScale { kKeyframe, kBaseline, kMap };
  RefineScale refine_scale = RefineScale::kKeyframe;
  double refine_max_scale_step = 1.25;
  /// refine with init empty: the first keyframe's frames are mapped with the
  /// given poses (outcome given) and handed to the two-view initializer
  /// (`two_view`); when it finds a relative pose with enough parallax, the
  /// first keyframe is mapped anew from empty with that frame at the images'
  /// relative pose and the given baseline length (outcome two_view), and
  /// tracking starts; also when it gives up or a second keyframe exists. The
  /// first frames' small disparities are swamped by a given pose's jitter
  /// (0.3 deg is 2.7 px at 640x480); the images' wide-baseline pose is not.
  bool refine_two_view_start = true;
  /// The re-map's view needs this median parallax (deg; it replaces
  /// two_view.min_parallax_deg there): it replaces a depth the given poses
  /// already made, so it waits for a wider view than track's start, which
  /// has nothing (at 0.5 deg the slow rendered corridor's refine was 1.20 %
  /// median against 0.70 %).
  double refine_two_view_min_parallax_deg = 1.0;
  /// kKeyframe: the weight the earlier keyframes' frames keep in the next
  /// fit (their sums times this at each new keyframe; 0 = each keyframe's
  /// own frames alone), in [0, 1].
  double refine_scale_memory = 1.0;
  double refine_min_scale_baseline = 0.02;
  /// track: the constant-velocity prior of the tracker extrapolates the
  /// last relative motion (between the last two frames used) over the time
  /// since the last frame, scaled along its screw by the ratio of the stamp
  /// gaps (ConstantVelocityPrior): a frame after two dropped ones starts
  /// from three frames' motion. The ratio is clamped to [0,
  /// motion_prior_max_scale]; > 0.
  double motion_prior_max_scale = 5.0;

  /// Frames the camera cannot map are skipped before anything else
  /// (FrameResult::skipped): a share of at least max_clipped_share of the
  /// pixels at or below dark_level is dark, at or above saturated_level
  /// saturated. A frame becomes a keyframe only with at least
  /// min_keyframe_gradient_share of its pixels above the map update's
  /// creation gradient (min_abs_grad_create): a frame of too little texture
  /// is mapped into the current keyframe as any other frame, or skipped if
  /// there is none yet. A keyframe that holds fewer than
  /// min_keyframe_valid_points valid points after stale_keyframe_updates
  /// updates is replaced by the next frame that can be one (given, refine:
  /// an empty keyframe at that frame's pose).
  int dark_level = 8;
  int saturated_level = 247;
  double max_clipped_share = 0.95;
  double min_keyframe_gradient_share = 0.01;
  int min_keyframe_valid_points = 100;
  int stale_keyframe_updates = 10;

  /// Threads (the caller's included) of keyframe creation's filter passes
  /// (max gradients, regularize, fill holes of finalization and
  /// propagation) and of the tracker's reference, on a pool the mapper keeps
  /// (the backend's, MapUpdateBackend::thread_pool, when it has this many
  /// threads; the tracker runs on it too when TrackerOptions::threads is the
  /// same); the maps are byte-identical at any value. offline_mapper and the
  /// node use the emulation's ~threads.
  int threads = 1;

  /// Keep at most this many keyframes in all_keyframes() (the oldest
  /// finalized ones are dropped; each holds a 24-byte-per-pixel map), 0 = all.
  /// The offline mapper keeps all; a live node should bound it.
  int max_keyframes = 0;

  /// Throws std::invalid_argument naming the first bad option.
  void Validate() const;
};

/// One input frame. image: CV_8UC1 of the camera's size, undistorted.
struct Frame {
  double timestamp = 0;
  cv::Mat image;
  Pose camera_to_world = Pose::Identity();
  cv::Mat gt_depth;  ///< CV_32FC1 metres, only read with InitMode::kGroundTruth
};

/// Why a frame was not used at all (FrameResult::skipped).
enum class FrameSkip {
  kNone,
  kDark,        ///< MappingOptions::max_clipped_share of the pixels at or below dark_level
  kSaturated,   ///< the same at or above saturated_level
  kLowTexture,  ///< no keyframe yet and too few gradient pixels to become one
};
const char* ToString(FrameSkip skip);

struct FrameResult {
  double timestamp = 0;          ///< of the frame
  /// Not used (no pose, no update, no keyframe) and why; the mapper's state
  /// is as before the frame but for the counts of start_report().
  FrameSkip skipped = FrameSkip::kNone;
  bool mapped = false;           ///< a map update ran
  bool new_keyframe = false;     ///< this frame became the new keyframe
  int keyframe_id = -1;          ///< current keyframe after this frame
  double keyframe_score = 0;     ///< LSD-SLAM closeness score of this frame
  double point_usage = 0;        ///< share of keyframe points visible in this frame
  MapUpdateResult update;        ///< valid if mapped
  /// The mapper was reset before this frame (its timestamp jumped back by
  /// more than MappingOptions::reset_on_time_jump_back, e.g. a bag loop).
  bool reset = false;
  double keyframe_ms = 0;        ///< time of initialization / finalize + propagation, if new_keyframe
  int propagated_points = 0;     ///< valid points of the new keyframe after propagation, if new_keyframe
  /// The pose used for this frame (given, refined or tracked; for a lost
  /// frame the tracker's estimate, which was not used), in the mapper's
  /// frame (DepthMapper::world_from_map).
  Pose camera_to_world = Pose::Identity();
  PoseOutcome pose_outcome = PoseOutcome::kGiven;
  bool tracking_ran = false;     ///< refine / track: the tracker ran (tracking valid)
  /// The tracker's initial camera_to_world (the prior: constant velocity,
  /// or the given pose's motion), in the mapper's frame; valid if tracking_ran.
  Pose tracking_prior = Pose::Identity();
  /// tracking.ms: the whole tracking step of this frame (the keyframe's
  /// TrackingReference, the frame's pyramid and SE3Tracker::Track).
  TrackingResult tracking;
  bool two_view_ran = false;     ///< init mode two-view: the initializer ran (two_view valid)
  /// The frame that found the two-view start: the frames in between that
  /// were then tracked and mapped (MappingOptions::two_view_map_between),
  /// oldest first, each at its tracked pose in the map frame. They precede
  /// this frame in time: a trajectory puts them after the first keyframe
  /// and before this frame.
  struct PosedStamp {
    double timestamp = 0;
    Pose camera_to_world = Pose::Identity();
  };
  std::vector<PosedStamp> two_view_between_mapped;
  TwoViewResult two_view;
  /// A keyframe with fewer than MappingOptions::min_keyframe_valid_points
  /// after stale_keyframe_updates updates was replaced by this frame.
  bool replaced_stale_keyframe = false;
};

/// What the mapper has seen since the last reset, for "why is there no map".
struct StartReport {
  int frames = 0;                ///< frames processed
  int dark = 0, saturated = 0, low_texture = 0;  ///< skipped (FrameSkip)
  int keyframes = 0;             ///< keyframes created
  int updates = 0;               ///< map updates run
  int stale_keyframes = 0;       ///< replaced (FrameResult::replaced_stale_keyframe)
  int lost = 0;                  ///< track: frames lost
  /// init mode two-view: the best attempt so far (largest median flow; its
  /// homography ratio and parallax) and the last status.
  int two_view_attempts = 0;
  double best_flow_px = 0, best_flow_gate_px = 0;
  double best_homography_ratio = 0, best_parallax_deg = 0;
  TwoViewStatus last_two_view = TwoViewStatus::kNotStarted;
  /// One sentence naming why no map point exists yet ("" once one exists).
  std::string Explain() const;
};

/// The rigid motion `motion` scaled along its screw: exp(scale * log(motion))
/// in se(3) (scale 2 is the motion twice, 0.5 half of it; scale 1 returns
/// `motion`). Rotations up to just below 180 degrees.
Pose ScaledMotion(const Pose& motion, double scale);

/// The constant-velocity prior of refine / track: the camera_to_world
/// `last` (at the last frame) moved on by the relative motion from
/// `previous` to `last` (last_interval s apart), scaled to `interval` s (the
/// time since the last frame): ScaledMotion by interval / last_interval,
/// clamped to [0, max_scale]. Equal intervals give last * previous^-1 *
/// last. Throws std::invalid_argument unless last_interval > 0, interval >=
/// 0 and max_scale > 0 (finite).
Pose ConstantVelocityPrior(const Pose& last, const Pose& previous, double last_interval,
                           double interval, double max_scale);

/// Not thread-safe: calls must be serialized. Keyframes handed out
/// (current_keyframe, all_keyframes) are never modified afterwards: while a
/// caller holds one, the mapper works on a copy. A holder may read it on any
/// thread without a lock; dropping it (a release) orders those reads before
/// the mapper reuses its memory.
class DepthMapper {
 public:
  /// camera: undistorted pinhole of the frames. Throws std::invalid_argument
  /// on bad camera or options.
  DepthMapper(const PinholeCamera& camera, const MappingOptions& options,
              std::shared_ptr<MapUpdateBackend> backend);
  ~DepthMapper();

  /// Processes one frame. Throws std::invalid_argument (wrong size or type,
  /// non-finite pose, stale timestamp) with the mapper state unchanged.
  /// With PoseMode kRefine / kTrack the frame is first tracked against the
  /// current keyframe (FrameResult::tracking); a failed track is counted in
  /// the result, never thrown.
  FrameResult ProcessFrame(const Frame& frame);

  /// Finalizes the current keyframe (fill holes + regularize, as LSD-SLAM's
  /// finalizeKeyFrame) so that all_keyframes() holds final states. Call at
  /// the end of a sequence.
  void Finish();
  /// Forgets all keyframes.
  void Reset();

  /// Replaces the options (e.g. from dynamic_reconfigure); takes effect with
  /// the next frame. Throws std::invalid_argument if invalid.
  void SetOptions(const MappingOptions& options);
  const MappingOptions& options() const;
  const PinholeCamera& camera() const;
  MapUpdateBackend& backend();

  /// The state of the start: what the frames so far did, for a caller that
  /// must say why nothing was mapped (offline_mapper's exit, the node's
  /// diagnostics).
  const StartReport& start_report() const;

  /// The keyframe being refined, or nullptr before the first frame.
  std::shared_ptr<const Keyframe> current_keyframe() const;
  /// Every keyframe so far, oldest first (finalized ones and the current one).
  std::vector<std::shared_ptr<const Keyframe>> all_keyframes() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_DEPTH_MAPPER_H_
