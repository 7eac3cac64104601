// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "mapping.h"

#include <cmath>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <cv_bridge/cv_bridge.h>
#include <nodelet/nodelet.h>  // NODELET_* logging macros
#include <sensor_msgs/image_encodings.h>
#include <tf2/exceptions.h>

#include "fpga_depth_mapper/MappingStats.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "fpga_depth_mapper/map_io.h"
#include "node_constants.h"

namespace fdm {
namespace {

constexpr double kWarnPeriod = 2.0;  // s between repeats of one kind of warning
constexpr uint32_t kInputQueue = 5;  // synchronizer queues (the mapping queue is one)

}  // namespace

struct Mapping::FrameRejected : std::runtime_error {
  FrameRejected(Reject r, const std::string& what) : std::runtime_error(what), reason(r) {}
  Reject reason;
};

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
      poses_(static_cast<size_t>(options.pose_buffer_size)),
      mapping_options_(options.mapping) {
  if (!backend_) throw std::invalid_argument("Mapping: null backend");
  options_.Validate();
  last_backend_ = backend_->Name();

  // Outputs first, so that a frame never finds a publisher missing.
  image_transport::ImageTransport pit(pnh_);
  depth_pub_ = pnh_.advertise<sensor_msgs::Image>(ros_node::kDepthTopic, 5);
  depth_info_pub_ = pnh_.advertise<sensor_msgs::CameraInfo>(ros_node::kDepthCameraInfoTopic, 5);
  variance_pub_ = pnh_.advertise<sensor_msgs::Image>(ros_node::kDepthVarianceTopic, 2);
  depth_color_pub_ = pit.advertise(ros_node::kDepthColorTopic, 2);
  points_pub_ = pnh_.advertise<sensor_msgs::PointCloud2>(ros_node::kPointsTopic, 2);
  keyframe_pub_ = pnh_.advertise<fpga_depth_mapper::Keyframe>(ros_node::kKeyframeTopic, 4);
  stats_pub_ = pnh_.advertise<fpga_depth_mapper::MappingStats>(ros_node::kStatsTopic, 10);
  reset_srv_ = pnh_.advertiseService(ros_node::kResetService, &Mapping::OnReset, this);
  save_srv_ = pnh_.advertiseService(ros_node::kSaveMapService, &Mapping::OnSaveMap, this);

  updater_.setHardwareID(backend_->Name());
  updater_.add("mapping", this, &Mapping::Diagnose);
  updater_.add(frequency_);
  diag_timer_ = pnh_.createTimer(ros::Duration(1.0), [this](const ros::TimerEvent&) {
    try {
      updater_.update();
    } catch (const std::exception& e) {
      NODELET_WARN_THROTTLE(kWarnPeriod, "diagnostics: %s", e.what());
    }
  });

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
  // The server reads the ~parameters (the same names) and calls back once.
  reconfigure_ = std::make_unique<dynamic_reconfigure::Server<fpga_depth_mapper::MappingConfig>>(
      reconfigure_mutex_, pnh_);
  reconfigure_->setCallback([this](fpga_depth_mapper::MappingConfig& c, uint32_t level) {
    OnReconfigure(c, level);
  });
#endif

  // Pose input.
  if (options_.pose_source == PoseSource::kTf) {
    tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
    tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_, true);
  } else {
    pose_sub_ = nh_.subscribe(ros_node::kPoseTopic, 100, &Mapping::OnPose, this);
  }

  worker_ = std::thread([this] { WorkerLoop(); });

  // Image + camera_info, paired by stamp.
  image_sub_.subscribe(it_, ros_node::kImageTopic, kInputQueue);
  info_sub_.subscribe(nh_, "camera_info", kInputQueue);
  sync_ = std::make_unique<
      message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>(
      image_sub_, info_sub_, kInputQueue);
  sync_->registerCallback(&Mapping::OnImage, this);

  NODELET_INFO("mapping: backend %s%s%s%s, poses from %s, world frame \"%s\"; image %s, camera_info %s",
               backend_->Name().c_str(), backend_note_.empty() ? "" : " (",
               backend_note_.c_str(), backend_note_.empty() ? "" : ")",
               options_.pose_source == PoseSource::kTf ? "tf2" : nh_.resolveName("pose").c_str(),
               options_.world_frame.c_str(), nh_.resolveName(ros_node::kImageTopic).c_str(),
               nh_.resolveName("camera_info").c_str());
}

Mapping::~Mapping() {
  sync_.reset();
  image_sub_.unsubscribe();
  info_sub_.unsubscribe();
  {
    std::lock_guard<std::mutex> lock(queue_mutex_);
    stop_ = true;
  }
  queue_cv_.notify_all();
  pose_cv_.notify_all();
  if (worker_.joinable()) worker_.join();
}

void Mapping::OnImage(const sensor_msgs::ImageConstPtr& image,
                      const sensor_msgs::CameraInfoConstPtr& info) {
  try {
    auto input = std::make_unique<Input>();
    input->image = image;
    input->info = info;
    input->received = ros::WallTime::now();
    ++received_;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (pending_) ++dropped_;  // the newest frame wins
      pending_ = std::move(input);
    }
    queue_cv_.notify_one();
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "image callback: %s; frame dropped", e.what());
  }
}

void Mapping::OnPose(const geometry_msgs::PoseStampedConstPtr& pose) {
  try {
    if (!pose->header.frame_id.empty() && pose->header.frame_id != options_.world_frame) {
      NODELET_WARN_THROTTLE(kWarnPeriod,
                            "pose in frame \"%s\", expected ~world_frame \"%s\"; pose dropped",
                            pose->header.frame_id.c_str(), options_.world_frame.c_str());
      return;
    }
    Pose camera_to_world;
    try {
      camera_to_world = PoseFromMsg(pose->pose);
    } catch (const std::invalid_argument& e) {
      NODELET_WARN_THROTTLE(kWarnPeriod, "invalid pose at %.6f: %s; pose dropped",
                            pose->header.stamp.toSec(), e.what());
      return;
    }
    {
      std::lock_guard<std::mutex> lock(pose_mutex_);
      poses_.Insert(pose->header.stamp.toSec(), camera_to_world);
    }
    pose_cv_.notify_all();
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "pose callback: %s", e.what());
  }
}

void Mapping::WorkerLoop() {
  while (true) {
    std::unique_ptr<Input> input;
    {
      std::unique_lock<std::mutex> lock(queue_mutex_);
      queue_cv_.wait(lock, [this] { return stop_ || pending_; });
      if (stop_) return;
      input = std::move(pending_);
    }
    try {
      ProcessInput(*input);
    } catch (const FrameRejected& e) {
      ++rejected_;
      {
        std::lock_guard<std::mutex> lock(diag_mutex_);
        last_reject_ = e.what();
      }
      // One call site per kind, so that one kind does not mute another.
      switch (e.reason) {
        case Reject::kImage:
          NODELET_WARN_THROTTLE(kWarnPeriod, "bad image: %s; frame dropped", e.what());
          break;
        case Reject::kCamera:
          NODELET_WARN_THROTTLE(kWarnPeriod, "bad camera_info: %s; frame dropped", e.what());
          break;
        case Reject::kPose:
          NODELET_WARN_THROTTLE(kWarnPeriod, "no pose: %s; frame dropped", e.what());
          break;
        case Reject::kTime:
          NODELET_WARN_THROTTLE(kWarnPeriod, "time: %s", e.what());
          break;
        case Reject::kMapping:
          NODELET_WARN_THROTTLE(kWarnPeriod, "mapping: %s; frame dropped", e.what());
          break;
      }
    } catch (const std::exception& e) {
      ++rejected_;
      NODELET_WARN_THROTTLE(kWarnPeriod, "frame dropped: %s", e.what());
    }
  }
}

void Mapping::ProcessInput(const Input& input) {
  const sensor_msgs::Image& image = *input.image;
  const double stamp = image.header.stamp.toSec();

  cv::Mat mono;
  try {
    mono = ToMono8(image);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kImage, e.what());
  }

  // dynamic_reconfigure: copy what the callback stored.
  std::unique_ptr<MappingOptions> new_options;
  {
    std::lock_guard<std::mutex> lock(config_mutex_);
    new_options = std::move(config_pending_);
  }

  std::lock_guard<std::mutex> lock(mapper_mutex_);
  if (!rectifier_ || !rectifier_->SameCamera(*input.info)) {
    std::unique_ptr<ImageRectifier> rectifier;
    try {
      rectifier = std::make_unique<ImageRectifier>(*input.info);
    } catch (const std::exception& e) {
      throw FrameRejected(Reject::kCamera, e.what());
    }
    if (mapper_) {
      NODELET_WARN("camera_info changed (now %s): the map is reset",
                   rectifier->camera().ToString().c_str());
      ResetLocked("camera changed");
    }
    // The size check of the backend, once per camera (the first
    // camera_info): a camera larger than the accelerator's design point is
    // refused with the limit and the way out, and so is every frame of it.
    PinholeCamera mapped;
    try {
      mapped = rectifier->camera().Downscaled(options_.downscale);
    } catch (const std::exception& e) {
      throw FrameRejected(Reject::kCamera, std::string("~downscale: ") + e.what());
    }
    size_problem_ = ImageSizeProblem(mapped.width, mapped.height, backend_->size_limit());
    if (!size_problem_.empty()) {
      NODELET_ERROR("backend %s cannot map this camera: %s", backend_->Name().c_str(),
                    size_problem_.c_str());
    }
    rectifier_ = std::move(rectifier);
    mapping_camera_ = mapped;
    mapper_.reset();
  }
  if (!size_problem_.empty()) throw FrameRejected(Reject::kCamera, size_problem_);
  cv::Mat rectified;
  try {
    rectified = DownscaleImage(rectifier_->Rectify(mono), options_.downscale);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kImage, e.what());
  }

  // Time: a jump back (bag loop, restarted source) resets the map; a
  // smaller step back is a stale frame.
  if (have_last_stamp_ && stamp <= last_stamp_) {
    const double back = last_stamp_ - stamp;
    if (back > mapping_options_.reset_on_time_jump_back) {
      std::ostringstream s;
      s << "stamp " << std::fixed << stamp << " is " << back << " s before the previous frame's ("
        << last_stamp_ << "): time jumped back, the map is reset";
      NODELET_WARN_THROTTLE(kWarnPeriod, "%s", s.str().c_str());
      ResetLocked("time jumped back");
      {
        std::lock_guard<std::mutex> pose_lock(pose_mutex_);
        poses_.DropAfter(stamp + options_.pose_tolerance);
      }
    } else {
      std::ostringstream s;
      s << "stamp " << std::fixed << stamp << " not after the previous frame's " << last_stamp_
        << "; frame dropped";
      throw FrameRejected(Reject::kTime, s.str());
    }
  }

  Frame frame;
  frame.timestamp = stamp;
  frame.image = rectified;
  frame.camera_to_world = LookupPose(image);

  if (!mapper_) {
    mapper_ = std::make_unique<DepthMapper>(mapping_camera_, mapping_options_, backend_);
    NODELET_INFO("mapping %s%s", mapping_camera_.ToString().c_str(),
                 options_.downscale > 1
                     ? (" (downscaled by " + std::to_string(options_.downscale) + ")").c_str()
                     : "");
  }
  if (new_options) {
    try {
      mapper_->SetOptions(*new_options);
      mapping_options_ = *new_options;
    } catch (const std::exception& e) {
      NODELET_WARN("dynamic_reconfigure values rejected: %s", e.what());
    }
  }

  FrameResult result;
  const ros::WallTime start = ros::WallTime::now();
  try {
    result = mapper_->ProcessFrame(frame);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kMapping, e.what());
  }
  const double update_wall_ms = (ros::WallTime::now() - start).toSec() * 1e3;
  last_stamp_ = stamp;
  have_last_stamp_ = true;
  if (result.new_keyframe) keyframe_headers_[result.keyframe_id] = image.header;
  PublishOutputs(input, result, update_wall_ms);
}

Pose Mapping::LookupPose(const sensor_msgs::Image& image) {
  const ros::Time stamp = image.header.stamp;
  if (options_.pose_source == PoseSource::kTf) {
    if (image.header.frame_id.empty()) {
      throw FrameRejected(Reject::kPose, "image without header.frame_id: cannot look up tf");
    }
    std::string error;
    if (!tf_buffer_->canTransform(options_.world_frame, image.header.frame_id, stamp,
                                  ros::Duration(options_.tf_timeout), &error)) {
      std::ostringstream s;
      s << "tf " << options_.world_frame << " -> " << image.header.frame_id << " at " << std::fixed
        << stamp.toSec() << " not available within " << options_.tf_timeout << " s: " << error;
      throw FrameRejected(Reject::kPose, s.str());
    }
    try {
      const geometry_msgs::TransformStamped t =
          tf_buffer_->lookupTransform(options_.world_frame, image.header.frame_id, stamp);
      return PoseFromMsg(t.transform);
    } catch (const std::exception& e) {
      throw FrameRejected(Reject::kPose, std::string("tf: ") + e.what());
    }
  }

  // PoseStamped topic: nearest within the tolerance, waiting up to
  // tf_timeout for a pose that has not arrived yet.
  const double t = stamp.toSec();
  std::unique_lock<std::mutex> lock(pose_mutex_);
  Pose pose;
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(options_.tf_timeout);
  while (true) {
    // Wait until a pose after the window exists (the nearest one cannot
    // change any more) or the time is up.
    if (poses_.HasPoseAfter(t + options_.pose_tolerance) ||
        std::chrono::steady_clock::now() >= deadline) {
      break;
    }
    if (pose_cv_.wait_until(lock, deadline) == std::cv_status::timeout) break;
    std::lock_guard<std::mutex> queue_lock(queue_mutex_);
    if (stop_) break;
  }
  double found = 0;
  if (!poses_.Nearest(t, options_.pose_tolerance, &pose, &found)) {
    std::ostringstream s;
    s << "no valid pose on " << nh_.resolveName(ros_node::kPoseTopic) << " within "
      << options_.pose_tolerance << " s of " << std::fixed << t << " (" << poses_.size()
      << " buffered)";
    throw FrameRejected(Reject::kPose, s.str());
  }
  return pose;
}

std_msgs::Header Mapping::KeyframeHeader(const Keyframe& keyframe) const {
  auto it = keyframe_headers_.find(keyframe.id);
  if (it != keyframe_headers_.end()) return it->second;
  std_msgs::Header header;
  header.stamp.fromSec(keyframe.timestamp);
  return header;
}

void Mapping::PublishOutputs(const Input& input, const FrameResult& result,
                             double update_wall_ms) {
  std::shared_ptr<const Keyframe> keyframe = mapper_->current_keyframe();
  const PinholeCamera& camera = mapper_->camera();

  if (keyframe) {
    std_msgs::Header kf_header = KeyframeHeader(*keyframe);
    if (kf_header.frame_id.empty()) kf_header.frame_id = input.image->header.frame_id;
    const bool want_depth =
        depth_pub_.getNumSubscribers() > 0 || depth_color_pub_.getNumSubscribers() > 0;
    if (want_depth || depth_info_pub_.getNumSubscribers() > 0) {
      const cv::Mat depth = keyframe->DepthMeters();
      // camera_info first: a synchronizing consumer then has it when the depth arrives.
      depth_info_pub_.publish(ToCameraInfoMsg(camera, kf_header));
      depth_pub_.publish(ToFloatImageMsg(depth, kf_header));
      if (depth_color_pub_.getNumSubscribers() > 0) {
        cv_bridge::CvImage color(kf_header, sensor_msgs::image_encodings::BGR8,
                                 DepthToColor(depth, options_.depth_color_min,
                                              options_.depth_color_max));
        depth_color_pub_.publish(color.toImageMsg());
      }
    }
    if (variance_pub_.getNumSubscribers() > 0) {
      variance_pub_.publish(ToFloatImageMsg(keyframe->InverseDepthVariance(), kf_header));
    }
    if (points_pub_.getNumSubscribers() > 0) {
      std_msgs::Header points_header = kf_header;
      if (options_.points_in_world) points_header.frame_id = options_.world_frame;
      points_pub_.publish(ToPointCloudMsg(*keyframe, camera, options_.points, points_header,
                                          options_.points_in_world));
    }
    if (keyframe_pub_.getNumSubscribers() > 0) {
      if (result.new_keyframe) {
        // The keyframe this one replaced, in its final state.
        const auto all = mapper_->all_keyframes();
        if (all.size() >= 2) {
          const Keyframe& previous = *all[all.size() - 2];
          std_msgs::Header h = KeyframeHeader(previous);
          if (h.frame_id.empty()) h.frame_id = kf_header.frame_id;
          keyframe_pub_.publish(ToKeyframeMsg(previous, camera, options_.world_frame, h));
        }
      }
      keyframe_pub_.publish(ToKeyframeMsg(*keyframe, camera, options_.world_frame, kf_header));
    }
  }

  // Latency: the frame's stamp to now (ROS time: sim time on replay).
  const double latency = (ros::Time::now() - input.image->header.stamp).toSec();
  if (result.mapped) {
    ++mapped_;
    frequency_.tick();
    if (result.update.fell_back) ++fallbacks_;
  }
  {
    std::lock_guard<std::mutex> lock(diag_mutex_);
    latency_sum_ += latency;
    latency_max_ = std::max(latency_max_, latency);
    ++latency_count_;
    last_latency_ = latency;
    if (result.mapped && !result.update.backend.empty()) last_backend_ = result.update.backend;
    if (result.update.fell_back) last_fallback_note_ = result.update.note;
  }

  auto stats = boost::make_shared<fpga_depth_mapper::MappingStats>();
  stats->header = input.image->header;
  stats->backend = result.mapped ? result.update.backend : backend_->Name();
  stats->keyframe_id = static_cast<uint32_t>(std::max(0, result.keyframe_id));
  stats->mapped = result.mapped;
  stats->update_ms = static_cast<float>(result.mapped ? result.update.wall_ms : 0.0);
  stats->frame_ms = static_cast<float>(update_wall_ms);
  stats->modelled_hw_ms = static_cast<float>(result.update.modelled_hw_ms);
  stats->points_scanned = result.update.stats.points_scanned;
  stats->scan_steps = result.update.stats.scan_steps;
  stats->valid_points = keyframe ? static_cast<uint32_t>(keyframe->CountValid()) : 0u;
  stats->fallbacks = fallbacks_;
  stats->dropped_frames = dropped_;
  stats->rejected_frames = rejected_;
  stats->new_keyframe = result.new_keyframe;
  stats->latency_ms = static_cast<float>(latency * 1e3);
  stats_pub_.publish(stats);
}

void Mapping::ResetLocked(const std::string& why) {
  if (mapper_) mapper_->Reset();
  keyframe_headers_.clear();
  have_last_stamp_ = false;
  ++resets_;
  NODELET_INFO("map reset (%s)", why.c_str());
}

bool Mapping::OnReset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& response) {
  try {
    std::lock_guard<std::mutex> lock(mapper_mutex_);
    ResetLocked("~reset called");
    response.success = true;
    response.message = "map reset";
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "~reset: %s", e.what());
    response.success = false;
    response.message = e.what();
  }
  return true;
}

bool Mapping::OnSaveMap(fpga_depth_mapper::SaveMap::Request& request,
                        fpga_depth_mapper::SaveMap::Response& response) {
  try {
    if (request.path.empty()) throw std::invalid_argument("empty path");
    std::lock_guard<std::mutex> lock(mapper_mutex_);
    if (!mapper_) throw std::runtime_error("no map yet (no frame mapped)");
    const auto keyframes = mapper_->all_keyframes();
    response.points_written = WriteMapPly(request.path, keyframes, mapper_->camera());
    response.success = true;
    response.message = "wrote " + std::to_string(response.points_written) + " points of " +
                       std::to_string(keyframes.size()) + " keyframes to " + request.path;
    NODELET_INFO("~save_map: %s", response.message.c_str());
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "~save_map %s: %s", request.path.c_str(), e.what());
    response.success = false;
    response.message = e.what();
    response.points_written = 0;
  }
  return true;
}

void Mapping::Diagnose(diagnostic_updater::DiagnosticStatusWrapper& status) {
  std::lock_guard<std::mutex> lock(diag_mutex_);
  const double mean_latency = latency_count_ > 0 ? latency_sum_ / latency_count_ : 0.0;
  status.summary(diagnostic_msgs::DiagnosticStatus::OK, "mapping");
  if (fallbacks_ > 0) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::WARN,
                         "%lu hardware failures redone in the emulation",
                         static_cast<unsigned long>(fallbacks_.load()));
  }
  if (latency_count_ > 0 && mean_latency > options_.max_latency) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::WARN, "latency %.3f s > %.3f s",
                         mean_latency, options_.max_latency);
  }
  if (received_ > 0 && mapped_ == 0) {
    status.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                        "frames received but none mapped: " + last_reject_);
  }
  status.add("backend", backend_->Name());
  status.add("backend in use", last_backend_);
  status.add("device status", fallbacks_ > 0 ? "failed, fell back: " + last_fallback_note_
                                              : (backend_note_.empty() ? "ok" : backend_note_));
  status.add("frames received", received_.load());
  status.add("frames mapped", mapped_.load());
  status.add("frames dropped (mapper busy)", dropped_.load());
  status.add("frames rejected (bad input)", rejected_.load());
  status.add("last rejection", last_reject_);
  status.add("fallbacks", fallbacks_.load());
  status.add("resets", resets_.load());
  status.addf("latency mean (s)", "%.4f", mean_latency);
  status.addf("latency max (s)", "%.4f", latency_max_);
  status.addf("latency last (s)", "%.4f", last_latency_);
  latency_sum_ = 0;
  latency_max_ = 0;
  latency_count_ = 0;
}

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
void Mapping::OnReconfigure(fpga_depth_mapper::MappingConfig& config, uint32_t) {
  try {
    // The ~parameters outside cfg/Mapping.cfg stay as loaded.
    MappingOptions updated = ApplyConfig(config, options_.mapping);
    updated.Validate();
    std::lock_guard<std::mutex> lock(config_mutex_);
    config_pending_ = std::make_unique<MappingOptions>(updated);
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "dynamic_reconfigure: %s; values not applied", e.what());
  }
}
#endif

}  // namespace fdm
