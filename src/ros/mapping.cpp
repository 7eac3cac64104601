// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's core: the constructor that wires the rooms (outputs, services,
// diagnostics, pose input, the threads, image input), the mapping thread
// (WorkerLoop, ProcessInput: camera, stamp, pose, mapper, archive) and
// resets. The rooms: mapping_input.cpp, mapping_pose.cpp,
// mapping_outputs.cpp, mapping_services.cpp, mapping_diagnostics.cpp.
#include "mapping.h"

#include <malloc.h>
#include <pthread.h>

#include <exception>
#include <stdexcept>
#include <utility>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "mapping_internal.h"

namespace fdm {
namespace {

using mapping_internal::kWarnPeriod;
using mapping_internal::SteadySeconds;

// Names the calling thread (top -H, perf, /proc/<pid>/task/*/comm; at most
// 15 characters). Cosmetic: a failure is ignored.
void NameThisThread(const char* name) { pthread_setname_np(pthread_self(), name); }

}  // namespace

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
MappingOptions ApplyConfig(const fpga_depth_mapper::MappingConfig& c, const MappingOptions& base) {
  MappingOptions o = base;
  ParamBlock& p = o.params;
  p.min_abs_grad_create = static_cast<float>(c.min_abs_grad_create);
  p.min_abs_grad_decrease = static_cast<float>(c.min_abs_grad_decrease);
  p.min_epl_length_squared = static_cast<float>(c.min_epl_length_squared);
  p.min_epl_grad_squared = static_cast<float>(c.min_epl_grad_squared);
  p.min_epl_angle_squared = static_cast<float>(c.min_epl_angle_squared);
  p.min_depth = static_cast<float>(c.min_depth);
  p.stereo_epl_var_fac = static_cast<float>(c.stereo_epl_var_fac);
  p.max_error_stereo = static_cast<float>(c.max_error_stereo);
  p.min_distance_error_stereo = static_cast<float>(c.min_distance_error_stereo);
  p.camera_pixel_noise2 = static_cast<float>(c.camera_pixel_noise2);
  p.tracking_residual = static_cast<float>(c.tracking_residual);
  p.options = c.use_subpixel_stereo ? (p.options | kOptionSubpixelStereo)
                                    : (p.options & ~kOptionSubpixelStereo);
  p.options = c.allow_negative_idepths ? (p.options | kOptionAllowNegativeIdepths)
                                       : (p.options & ~kOptionAllowNegativeIdepths);
  p.max_var = static_cast<float>(c.max_var);
  p.succ_var_inc_fac = static_cast<float>(c.succ_var_inc_fac);
  p.fail_var_inc_fac = static_cast<float>(c.fail_var_inc_fac);
  p.diff_fac_observe = static_cast<float>(c.diff_fac_observe);
  p.val_sum_min_for_keep = static_cast<float>(c.val_sum_min_for_keep);
  p.reg_dist_var = static_cast<float>(c.reg_dist_var);
  o.kf_dist_weight = c.kf_dist_weight;
  o.kf_usage_weight = c.kf_usage_weight;
  return o;
}
#endif

Mapping::Mapping(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeOptions& options,
                 std::shared_ptr<MapUpdateBackend> backend, const std::string& backend_note,
                 const std::string& name)
    : name_(name),
      options_(options),
      nh_(nh),
      pnh_(pnh),
      backend_(std::move(backend)),
      backend_note_(backend_note),
      it_(nh),
      updater_(nh, pnh, name),
      rate_min_(options.expected_rate_min),
      rate_max_(options.expected_rate_max),
      frequency_(diagnostic_updater::FrequencyStatusParam(&rate_min_, &rate_max_, 0.0, 5),
                 "map update rate"),
      input_(options.downscale,
             backend_ ? backend_->size_limit() : ImageSizeLimit::kDesignPoint),
      archive_(options.archive),
      mapping_options_(options.mapping) {
  if (!backend_) throw std::invalid_argument("Mapping: null backend");
  options_.Validate();
  last_backend_ = backend_->Name();

  SetUpOutputs();  // first, so that a frame never finds a publisher missing
  SetUpServices();
  SetUpDiagnostics();
#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
  SetUpReconfigure();
#endif
  const std::string poses_from = SetUpPoseInput();

  if (options_.backend.model_hardware) {
    hardware_model_ = std::make_unique<HardwareModelWorker>();
  }
  publisher_ = std::thread([this] {
    NameThisThread("fdm_publish");
    PublishLoop();
  });
  worker_ = std::thread([this] {
    NameThisThread("fdm_mapping");
    WorkerLoop();
  });

  std::string image_topic, info_from;
  SetUpImageInput(&image_topic, &info_from);

  NODELET_INFO("mapping: backend %s%s%s%s, pose mode %s, poses from %s, world frame \"%s\"; "
               "image %s (%s), camera_info %s",
               backend_->Name().c_str(), backend_note_.empty() ? "" : " (",
               backend_note_.c_str(), backend_note_.empty() ? "" : ")",
               ToString(options_.mapping.pose_mode).c_str(), poses_from.c_str(),
               options_.world_frame.c_str(), image_topic.c_str(),
               ToString(options_.image_input).c_str(), info_from.c_str());
  if (!archive_.evict_note().empty()) NODELET_INFO("%s", archive_.evict_note().c_str());
}

Mapping::~Mapping() {
  image_sub_.unsubscribe();
  compressed_sub_.unsubscribe();
  info_sub_.unsubscribe();
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  if (pose_topic_) pose_topic_->Stop();
  if (worker_.joinable()) worker_.join();
  // Then the publishing thread, once it has published what the worker handed it.
  {
    std::lock_guard<std::mutex> lock(out_mutex_);
    out_stop_ = true;
  }
  out_cv_.notify_all();
  if (publisher_.joinable()) publisher_.join();
}

bool Mapping::WarningDue(int kind) {
  const ros::WallTime now = ros::WallTime::now();
  std::lock_guard<std::mutex> lock(throttle_mutex_);
  auto it = last_warning_.find(kind);
  if (it != last_warning_.end() && (now - it->second).toSec() < kWarnPeriod) return false;
  last_warning_[kind] = now;
  return true;
}

void Mapping::WorkerLoop() {
  while (true) {
    std::unique_ptr<Input> input;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [this] { return stop_ || !pending_.empty(); });
      if (stop_) return;
      // Frames that waited longer than ~queue_max_age go when a newer one
      // waits (not while the start's frames are kept in order).
      const double max_age = in_order_left_ > 0 ? 0.0 : options_.queue_max_age;
      size_t too_old = 0;
      pending_.Pop(SteadySeconds(), max_age, &input, &too_old);
      dropped_ += too_old;
      dropped_too_old_ += too_old;
    }
    try {
      ProcessInput(*input);
    } catch (const FrameRejected& e) {
      ++rejected_;
      {
        std::lock_guard<std::mutex> lock(diag_mutex_);
        last_reject_ = e.what();
      }
      // Throttled per kind on wall time (one kind does not mute another;
      // sim time may stand still or crawl in a replay).
      if (WarningDue(static_cast<int>(e.reason))) {
        switch (e.reason) {
          case Reject::kImage:
            NODELET_WARN("bad image: %s; frame dropped", e.what());
            break;
          case Reject::kCamera:
            NODELET_WARN("bad camera_info: %s; frame dropped", e.what());
            break;
          case Reject::kPose:
            NODELET_WARN("no pose: %s; frame dropped (%lu frames rejected so far)", e.what(),
                         static_cast<unsigned long>(rejected_.load()));
            break;
          case Reject::kExtrinsic:
            NODELET_WARN("no camera extrinsic: %s; frame dropped", e.what());
            break;
          case Reject::kTime:
            NODELET_WARN("time: %s", e.what());
            break;
          case Reject::kMapping:
            NODELET_WARN("mapping: %s; frame dropped", e.what());
            break;
        }
      }
    } catch (const std::exception& e) {
      ++rejected_;
      NODELET_WARN_THROTTLE(kWarnPeriod, "frame dropped: %s", e.what());
    }
  }
}

void Mapping::ProcessInput(const Input& input) {
  const std_msgs::Header& header = input.header;
  const double stamp = header.stamp.toSec();
  StageTimes times;
  const ros::WallTime input_start = ros::WallTime::now();

  const cv::Mat mono = ros_node::InputStage::Decode(input.image, input.compressed, *input.info);

  // dynamic_reconfigure: copy what the callback stored.
  std::unique_ptr<MappingOptions> new_options;
  {
    std::lock_guard<std::mutex> config_lock(config_mutex_);
    new_options = std::move(config_pending_);
  }

  std::lock_guard<std::mutex> lock(mapper_mutex_);
  UseCameraLocked(*input.info);
  Frame frame;
  frame.timestamp = stamp;
  frame.image = input_.Rectify(mono);
  times.input = (ros::WallTime::now() - input_start).toSec() * 1e3;

  CheckStampLocked(stamp);
  // track: images only (the pose is ignored).
  if (mapping_options_.pose_mode != PoseMode::kTrack) {
    const ros::WallTime pose_start = ros::WallTime::now();
    frame.camera_to_world = pose_source_->Lookup(header);
    times.pose = (ros::WallTime::now() - pose_start).toSec() * 1e3;
  }

  StartMapperLocked(std::move(new_options));

  FrameResult result;
  const ros::WallTime start = ros::WallTime::now();
  try {
    result = mapper_->ProcessFrame(frame);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kMapping, e.what());
  }
  times.mapper = (ros::WallTime::now() - start).toSec() * 1e3;
  // The cycle simulation of this update, on its own thread (the backend
  // handed the workload out instead of simulating it here).
  if (hardware_model_ && result.update.workload) {
    hardware_model_->Submit(stamp, std::move(result.update.workload),
                            DatapathOf(mapper_->options().params));
  }
  result.update.workload.reset();
  stamp_order_.Accept(stamp);
  ReportPoseOutcome(header, result);
  if (result.new_keyframe) {
    ArchiveReplacedKeyframeLocked(header, result);
    PublishViewFrameLocked(header);
  }
  PrepareOutputs(input, result, times);
}

void Mapping::StartMapperLocked(std::unique_ptr<MappingOptions> new_options) {
  if (!mapper_) {
    mapper_ = std::make_unique<DepthMapper>(input_.camera(), mapping_options_, backend_);
    ++map_generation_;
    if (mapping_options_.init_mode == InitMode::kTwoView) {
      in_order_left_ = options_.start_frames_in_order;
    }
    NODELET_INFO("mapping %s%s", input_.camera().ToString().c_str(),
                 options_.downscale > 1
                     ? (" (downscaled by " + std::to_string(options_.downscale) + ")").c_str()
                     : "");
  }
  if (new_options) {
    new_options->max_keyframes = kMapperKeyframes;
    try {
      mapper_->SetOptions(*new_options);
      mapping_options_ = *new_options;
    } catch (const std::exception& e) {
      NODELET_WARN("dynamic_reconfigure values rejected: %s", e.what());
    }
  }
}

void Mapping::ArchiveReplacedKeyframeLocked(const std_msgs::Header& header,
                                            const FrameResult& result) {
  keyframe_headers_[result.keyframe_id] = header;
  // The keyframe this one replaced is final: into the archive, compact.
  const auto all = mapper_->all_keyframes();
  if (all.size() >= 2 && !result.replaced_stale_keyframe) {
    try {
      archive_.Add(*all[all.size() - 2], mapper_->camera());
    } catch (const std::exception& e) {
      ++evict_failures_;
      NODELET_WARN_THROTTLE(kWarnPeriod, "map archive: %s", e.what());
    }
    UpdateArchiveFiguresLocked();
  }
  // Headers of keyframes no longer held by the mapper are not needed.
  while (keyframe_headers_.size() > static_cast<size_t>(kMapperKeyframes)) {
    keyframe_headers_.erase(keyframe_headers_.begin());
  }
}

void Mapping::UseCameraLocked(const sensor_msgs::CameraInfo& info) {
  const bool new_camera = input_.UseCamera(info, [this](const PinholeCamera& now) {
    if (!mapper_) return;
    NODELET_WARN("camera_info changed (now %s): the map is reset", now.ToString().c_str());
    ResetLocked("camera changed");
  });
  if (!new_camera) return;
  if (!input_.size_problem().empty()) {
    NODELET_ERROR("backend %s cannot map this camera: %s", backend_->Name().c_str(),
                  input_.size_problem().c_str());
  }
  mapper_.reset();
}

void Mapping::CheckStampLocked(double stamp) {
  const ros::Time clock = ros::Time::now();
  ros_node::StampOrder::Limits limits;
  limits.max_ahead = options_.max_stamp_ahead;
  limits.jump_forward = options_.reset_on_time_jump_forward;
  limits.jump_back = mapping_options_.reset_on_time_jump_back;
  const ros_node::StampOrder::Verdict verdict =
      stamp_order_.Check(stamp, clock.isZero() ? 0.0 : clock.toSec(), limits);
  out_of_order_ = stamp_order_.out_of_order();
  switch (verdict.kind) {
    case ros_node::StampOrder::Verdict::kMap:
      if (!verdict.message.empty()) NODELET_WARN("%s", verdict.message.c_str());
      return;
    case ros_node::StampOrder::Verdict::kAhead:
      // Its transform would make tf2 drop the current ones, and its pose
      // (from the pose topic) would be the "nearest" for later frames.
      ClearTfLocked("a stamp ahead of the clock");
      tf_suspect_ = true;
      if (pose_topic_) pose_topic_->DropAfter(clock.toSec() + options_.max_stamp_ahead);
      throw FrameRejected(Reject::kTime, verdict.message);
    case ros_node::StampOrder::Verdict::kOutOfOrder:
      throw FrameRejected(Reject::kTime, verdict.message);
    case ros_node::StampOrder::Verdict::kJump: {
      NODELET_WARN("%s", verdict.message.c_str());
      const char* why = verdict.back ? "time jumped back" : "time jumped forward";
      ResetLocked(why);
      ClearTfLocked(why);
      if (verdict.back && pose_topic_) pose_topic_->DropAfter(stamp + options_.pose_tolerance);
      return;
    }
  }
}

void Mapping::ResetLocked(const std::string& why) {
  // Destroyed, not only emptied: the next frame makes a new mapper.
  mapper_.reset();
  archive_.Clear();
  if (!archive_.evict_note().empty()) NODELET_INFO("%s", archive_.evict_note().c_str());
  UpdateArchiveFiguresLocked();
  std::map<int, std_msgs::Header>().swap(keyframe_headers_);
  initializing_headers_.clear();
  {
    std::lock_guard<std::mutex> lock(diag_mutex_);
    two_view_state_.clear();
  }
  stamp_order_.Reset();
  ++resets_;
  // Give the freed keyframes back to the system.
  malloc_trim(0);
  NODELET_INFO("map reset (%s)", why.c_str());
}

void Mapping::UpdateArchiveFiguresLocked() {
  archive_keyframes_ = archive_.keyframes_in_memory();
  archive_bytes_ = archive_.bytes_in_memory();
  archive_evicted_ = archive_.evicted();
  archive_on_disk_ = archive_.keyframes_on_disk();
}

void Mapping::ClearTfLocked(const std::string& why) {
  // Only the poses of pose_source tf are at risk; odom's buffer holds the
  // static camera extrinsic, which would not come again.
  if (!tf_buffer_ || options_.pose_source != PoseSource::kTf) return;
  tf_buffer_->clear();
  ++tf_clears_;
  NODELET_INFO("tf buffer cleared (%s)", why.c_str());
}

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
void Mapping::SetUpReconfigure() {
  // The server reads the ~parameters (the same names) and calls back once.
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<fpga_depth_mapper::MappingConfig>>(
      reconfigure_mutex_, pnh_);
  reconfigure_->setCallback([this](fpga_depth_mapper::MappingConfig& c, uint32_t level) {
    OnReconfigure(c, level);
  });
}

void Mapping::OnReconfigure(fpga_depth_mapper::MappingConfig& config, uint32_t) {
  try {
    // The ~parameters outside cfg/Mapping.cfg stay as loaded.
    MappingOptions updated = ApplyConfig(config, options_.mapping);
    updated.Validate();
    std::lock_guard<std::mutex> lock(config_mutex_);
    config_pending_ = std::make_unique<MappingOptions>(updated);
    last_good_config_ = config;
    have_good_config_ = true;
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "dynamic_reconfigure: %s; values not applied", e.what());
    // The server publishes `config` as the current values: the ones in use,
    // not the refused ones (a NaN was shown as current).
    std::lock_guard<std::mutex> lock(config_mutex_);
    if (have_good_config_) config = last_good_config_;
  }
}
#endif

}  // namespace fdm
