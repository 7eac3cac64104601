// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "mapping.h"

#include <malloc.h>
#include <pthread.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <utility>

#include <cv_bridge/cv_bridge.h>
#include <nodelet/nodelet.h>  // NODELET_* logging macros
#include <sensor_msgs/image_encodings.h>
#include <tf2/exceptions.h>

#include "camera_info_file.h"
#include "fpga_depth_mapper/MappingStats.h"
#include "fpga_depth_mapper/image_scaling.h"
#include "fpga_depth_mapper/map_io.h"
#include "node_constants.h"

namespace fdm {
namespace {

constexpr double kWarnPeriod = 2.0;  // s between repeats of one kind of warning
constexpr uint32_t kInputQueue = 5;  // subscriber queues (the mapping queue: ~queue_size)
// Images waiting for their camera_info, and camera_infos kept for pairing
// (StampPairing; the wait is also bounded by ~camera_info_timeout).
constexpr size_t kPairingImages = 32, kPairingInfos = 64;

// Names the calling thread (top -H, perf, /proc/<pid>/task/*/comm; at most
// 15 characters). Cosmetic: a failure is ignored.
void NameThisThread(const char* name) { pthread_setname_np(pthread_self(), name); }

// Seconds on a monotonic clock (the frame queue's ages).
double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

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

  // Outputs first, so that a frame never finds a publisher missing.
  map_publisher_ = std::make_unique<ros_node::MapPublisher>(pnh_, options_);
  stats_pub_ = pnh_.advertise<fpga_depth_mapper::MappingStats>(ros_node::kStatsTopic, 10);
  const bool track = options_.mapping.pose_mode == PoseMode::kTrack;
  if (track) {
    tracked_pose_pub_ =
        pnh_.advertise<geometry_msgs::PoseStamped>(ros_node::kTrackedPoseTopic, 10);
    if (options_.publish_tf) {
      tf_broadcaster_ = std::make_unique<tf2_ros::TransformBroadcaster>();
      tf_watch_sub_ = nh_.subscribe("/tf", 100, &Mapping::OnForeignTf, this);
      tf_static_watch_sub_ = nh_.subscribe("/tf_static", 100, &Mapping::OnForeignTf, this);
    }
  }
  {
    std::string ns = pnh_.getNamespace();
    if (!ns.empty() && ns[0] == '/') ns.erase(0, 1);
    view_frame_ = (ns.empty() ? std::string() : ns + "/") + ros_node::kViewFrameSuffix;
  }
  view_broadcaster_ = std::make_unique<tf2_ros::StaticTransformBroadcaster>();
  reset_srv_ = pnh_.advertiseService(ros_node::kResetService, &Mapping::OnReset, this);
  save_srv_ = pnh_.advertiseService(ros_node::kSaveMapService, &Mapping::OnSaveMap, this);

  updater_.setHardwareID(backend_->Name());
  updater_.add("mapping", this, &Mapping::Diagnose);
  updater_.add(frequency_);
  // A wall-clock timer: roscpp serves timers on ROS time by polling every
  // millisecond under use_sim_time (a replay), a thread of its own the node
  // does not need otherwise.
  diag_timer_ = pnh_.createWallTimer(ros::WallDuration(1.0), [this](const ros::WallTimerEvent&) {
    try {
      CheckCameraInfo();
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

  // Pose input: none in track mode; tf2 also for the extrinsic of odom.
  std::string poses_from = "none (pose_mode track)";
  if (!track) {
    if (options_.pose_source != PoseSource::kTopic) {
      tf_buffer_ = std::make_unique<tf2_ros::Buffer>(ros::Duration(30.0));
      tf_listener_ = std::make_unique<tf2_ros::TransformListener>(*tf_buffer_, nh_, true);
    }
    if (options_.pose_source == PoseSource::kTf) {
      // The far-future transform may have come after the first clear.
      pose_source_ = std::make_unique<ros_node::TfPoseSource>(
          tf_buffer_.get(), options_.world_frame, options_.tf_timeout, [this] {
            if (!tf_suspect_) return;
            ClearTfLocked("no transform after a stamp ahead of the clock");
            tf_suspect_ = false;
          });
      poses_from = "tf2";
    } else if (options_.pose_source == PoseSource::kTopic) {
      pose_topic_ = std::make_unique<ros_node::PoseTopicBuffer>(
          static_cast<size_t>(options_.pose_buffer_size), options_.pose_tolerance,
          options_.tf_timeout, nh_.resolveName(ros_node::kPoseTopic));
      pose_source_ = std::make_unique<ros_node::TopicPoseSource>(pose_topic_.get());
      pose_sub_ = nh_.subscribe(ros_node::kPoseTopic, 100, &Mapping::OnPose, this);
      poses_from = nh_.resolveName(ros_node::kPoseTopic);
    } else {
      pose_topic_ = std::make_unique<ros_node::PoseTopicBuffer>(
          static_cast<size_t>(options_.pose_buffer_size), options_.pose_tolerance,
          options_.tf_timeout, nh_.resolveName(ros_node::kOdometryTopic));
      pose_source_ = std::make_unique<ros_node::OdometryPoseSource>(
          pose_topic_.get(), tf_buffer_.get(), options_.body_frame, options_.tf_timeout);
      pose_sub_ = nh_.subscribe(ros_node::kOdometryTopic, 100, &Mapping::OnOdometry, this);
      poses_from = nh_.resolveName(ros_node::kOdometryTopic) + " (" + options_.body_frame +
                   ", extrinsic from tf2)";
    }
  }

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

  // Image + camera_info, paired by stamp (StampPairing: the camera_info of
  // the image's stamp, else the latest one stamped before it).
  const int64_t pairing_window = static_cast<int64_t>(options_.camera_info_timeout * 1e9);
  pairing_ = std::make_unique<Pairing>(kPairingImages, kPairingInfos, pairing_window,
                                       pairing_window);
  std::string image_topic = nh_.resolveName(ros_node::kImageTopic);
  std::string info_from = nh_.resolveName("camera_info");
  if (!options_.camera_info_url.empty()) {
    // The file's intrinsics override the topic's: no camera_info subscription
    // (EuRoC bags have none; TUM bags carry OpenNI's defaults).
    auto info = boost::make_shared<sensor_msgs::CameraInfo>(
        ReadCameraInfoFile(options_.camera_info_url));
    file_info_ = info;
    std::ostringstream s;
    s << options_.camera_info_url << " (" << info->width << "x" << info->height << ", fx "
      << info->K[0] << " fy " << info->K[4] << " cx " << info->K[2] << " cy " << info->K[5]
      << ", " << info->D.size() << " distortion coefficients; the camera_info topic is not read)";
    info_from = s.str();
  } else {
    info_sub_.subscribe(nh_, "camera_info", kInputQueue);
  }
  if (options_.image_input == ImageInput::kRaw) {
    image_sub_.subscribe(it_, ros_node::kImageTopic, kInputQueue);
    image_sub_.registerCallback(&Mapping::OnImage, this);
  } else {
    image_topic += ros_node::kCompressedSuffix;
    compressed_sub_.subscribe(nh_, image_topic, kInputQueue);
    compressed_sub_.registerCallback(&Mapping::OnCompressedImage, this);
  }
  if (!file_info_) info_sub_.registerCallback(&Mapping::OnInfo, this);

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

void Mapping::OnRawImage(const std_msgs::Header& header) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  last_image_frame_ = header.frame_id;
  last_raw_image_ = ros::WallTime::now();
  last_raw_image_stamp_ = header.stamp.toSec();
  ++raw_images_;
}

void Mapping::OnForeignTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event) {
  try {
    const std::string publisher = event.getPublisherName();
    if (publisher == ros::this_node::getName()) return;  // our own tracked pose
    std::string camera;
    {
      std::lock_guard<std::mutex> lock(watch_mutex_);
      camera = last_image_frame_;
    }
    if (camera.empty()) return;
    const auto strip = [](const std::string& f) { return !f.empty() && f[0] == '/' ? f.substr(1) : f; };
    for (const geometry_msgs::TransformStamped& t : event.getMessage()->transforms) {
      if (strip(t.child_frame_id) != strip(camera)) continue;
      NODELET_WARN_THROTTLE(kWarnPeriod,
                            "tf from %s already gives the camera frame \"%s\" the parent \"%s\": "
                            "the tracked pose this node publishes as %s -> %s is a second parent "
                            "(a tf frame has one parent; lookups through it become ambiguous). "
                            "Set ~publish_tf:=false (the pose stays on ~pose), or remove the "
                            "other transform (e.g. a bag's /tf: rosbag filter, or "
                            "tum_to_bag --no-poses)",
                            publisher.c_str(), camera.c_str(), t.header.frame_id.c_str(),
                            options_.world_frame.c_str(), camera.c_str());
      return;
    }
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "tf watch: %s", e.what());
  }
}

void Mapping::OnRawInfo(const sensor_msgs::CameraInfoConstPtr& info) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  last_raw_info_ = ros::WallTime::now();
  last_raw_info_stamp_ = info->header.stamp.toSec();
  ++raw_infos_;
}

void Mapping::CheckCameraInfo() {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  if (raw_images_ == 0 || file_info_) return;
  const ros::WallTime now = ros::WallTime::now();
  const double since_image = (now - last_raw_image_).toSec();
  const double since_pair = last_paired_.isZero() ? 1e9 : (now - last_paired_).toSec();
  // Images arrive, but none was paired with its camera_info for a while.
  if (since_image > options_.camera_info_timeout || since_pair <= options_.camera_info_timeout) {
    return;
  }
  if (raw_infos_ == 0 || (now - last_raw_info_).toSec() > options_.camera_info_timeout) {
    NODELET_WARN_THROTTLE(kWarnPeriod,
                          "images arrive on %s but no camera_info on %s for %.1f s: nothing is "
                          "mapped",
                          image_sub_.getTopic().c_str(), nh_.resolveName("camera_info").c_str(),
                          options_.camera_info_timeout);
  } else {
    const double ahead = last_raw_info_stamp_ - last_raw_image_stamp_;
    NODELET_WARN_THROTTLE(kWarnPeriod,
                          "camera_info stamps do not match the image stamps: the last camera_info "
                          "(%.6f) is stamped %.6f s %s the last image (%.6f); each image is "
                          "mapped with the latest camera_info stamped before it (within %.1f s, "
                          "~camera_info_timeout): stamp camera_info with its image's header stamp",
                          last_raw_info_stamp_, std::abs(ahead), ahead >= 0 ? "ahead of" : "behind",
                          last_raw_image_stamp_, options_.camera_info_timeout);
  }
}

std_msgs::Header Mapping::ImageHeader(const std_msgs::Header& header) {
  std_msgs::Header h = header;
  bool stripped = false;
  h.frame_id = StripLeadingSlash(header.frame_id, &stripped);
  if (stripped && !slash_reported_.exchange(true)) {
    NODELET_INFO("image frame_id \"%s\" is read as \"%s\" (tf2 frame ids have no leading "
                 "slash; ROS 1 bags such as TUM RGB-D's carry it): every frame id with a leading "
                 "slash is read without it",
                 header.frame_id.c_str(), h.frame_id.c_str());
  }
  return h;
}

std::string Mapping::ReadFrameId(const std::string& frame_id, const char* what) {
  bool stripped = false;
  std::string f = StripLeadingSlash(frame_id, &stripped);
  if (stripped && !slash_reported_.exchange(true)) {
    NODELET_INFO("%s frame id \"%s\" is read as \"%s\" (tf2 frame ids have no leading slash): "
                 "every frame id with a leading slash is read without it",
                 what, frame_id.c_str(), f.c_str());
  }
  return f;
}

bool Mapping::WarningDue(int kind) {
  const ros::WallTime now = ros::WallTime::now();
  std::lock_guard<std::mutex> lock(throttle_mutex_);
  auto it = last_warning_.find(kind);
  if (it != last_warning_.end() && (now - it->second).toSec() < kWarnPeriod) return false;
  last_warning_[kind] = now;
  return true;
}

void Mapping::OnImage(const sensor_msgs::ImageConstPtr& image) {
  auto input = std::make_shared<Input>();
  input->header = ImageHeader(image->header);
  OnRawImage(input->header);
  input->image = image;
  AddImage(std::move(input));
}

void Mapping::OnCompressedImage(const sensor_msgs::CompressedImageConstPtr& image) {
  auto input = std::make_shared<Input>();
  input->header = ImageHeader(image->header);
  OnRawImage(input->header);
  input->compressed = image;
  AddImage(std::move(input));
}

void Mapping::AddImage(std::shared_ptr<Input> input) {
  if (file_info_) {
    // ~camera_info_url: every image has its camera.
    auto paired = std::make_unique<Input>(*input);
    paired->info = file_info_;
    Enqueue(std::move(paired));
    return;
  }
  std::vector<Pairing::Pair> pairs;
  {
    std::lock_guard<std::mutex> lock(pairing_mutex_);
    const int64_t stamp = static_cast<int64_t>(input->header.stamp.toNSec());
    pairs = pairing_->AddImage(stamp, std::move(input));
  }
  Deliver(std::move(pairs));
}

void Mapping::OnInfo(const sensor_msgs::CameraInfoConstPtr& info) {
  OnRawInfo(info);
  std::vector<Pairing::Pair> pairs;
  {
    std::lock_guard<std::mutex> lock(pairing_mutex_);
    pairs = pairing_->AddInfo(static_cast<int64_t>(info->header.stamp.toNSec()), info);
  }
  Deliver(std::move(pairs));
}

void Mapping::Deliver(std::vector<Pairing::Pair> pairs) {
  for (Pairing::Pair& pair : pairs) {
    auto input = std::make_unique<Input>(*pair.image);
    input->info = pair.info;
    if (pair.exact) {
      std::lock_guard<std::mutex> lock(watch_mutex_);
      last_paired_ = ros::WallTime::now();
    }
    Enqueue(std::move(input));
  }
}

void Mapping::Enqueue(std::unique_ptr<Input> input) {
  try {
    input->received = ros::WallTime::now();
    ++received_;
    {
      std::lock_guard<std::mutex> lock(diag_mutex_);
      if (!progress_clock_started_) {
        last_progress_ = input->received;
        progress_clock_started_ = true;
      }
      last_received_ = input->received;
    }
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      // Full: the oldest waiting frame goes (with ~queue_size 1 the newest
      // frame wins). The two-view start and the frames right after it: in
      // order (up to kMaxQueueSize, no age bound).
      const size_t capacity = in_order_left_ > 0 ? static_cast<size_t>(kMaxQueueSize)
                                                 : static_cast<size_t>(options_.queue_size);
      dropped_ += pending_.Push(std::move(input), SteadySeconds(), capacity);
      if (pending_.size() > queue_peak_) queue_peak_ = pending_.size();
    }
    queue_cv_.notify_one();
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "image callback: %s; frame dropped", e.what());
  }
}

void Mapping::OnPose(const geometry_msgs::PoseStampedConstPtr& pose) {
  try {
    BufferPose(pose->header, pose->pose, "pose");
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "pose callback: %s", e.what());
  }
}

void Mapping::OnOdometry(const nav_msgs::OdometryConstPtr& odometry) {
  try {
    // The pose only: pose.covariance and the twist are not used.
    const std::string child = ReadFrameId(odometry->child_frame_id, "odometry child");
    if (!child.empty() && child != options_.body_frame) {
      ++rejected_poses_;
      NODELET_WARN_THROTTLE(kWarnPeriod,
                            "odometry of child_frame_id \"%s\", expected ~body_frame \"%s\"; "
                            "odometry dropped",
                            odometry->child_frame_id.c_str(), options_.body_frame.c_str());
      return;
    }
    BufferPose(odometry->header, odometry->pose.pose, "odometry");
  } catch (const std::exception& e) {
    NODELET_WARN_THROTTLE(kWarnPeriod, "odometry callback: %s", e.what());
  }
}

bool Mapping::BufferPose(const std_msgs::Header& header, const geometry_msgs::Pose& msg,
                         const char* what) {
  const std::string frame = ReadFrameId(header.frame_id, what);
  if (!frame.empty() && frame != options_.world_frame) {
    ++rejected_poses_;
    NODELET_WARN_THROTTLE(kWarnPeriod, "%s in frame \"%s\", expected ~world_frame \"%s\"; %s dropped",
                          what, header.frame_id.c_str(), options_.world_frame.c_str(), what);
    return false;
  }
  Pose pose;
  try {
    pose = PoseFromMsg(msg);
  } catch (const std::invalid_argument& e) {
    ++rejected_poses_;
    NODELET_WARN_THROTTLE(kWarnPeriod, "invalid %s at %.6f: %s; %s dropped (%lu so far)", what,
                          header.stamp.toSec(), e.what(), what,
                          static_cast<unsigned long>(rejected_poses_.load()));
    return false;
  }
  pose_topic_->Insert(header.stamp.toSec(), pose);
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

void Mapping::PublishViewFrameLocked(const std_msgs::Header& header) {
  const auto all = mapper_->all_keyframes();
  if (all.size() != 1) return;  // not the map's first keyframe (or its replacement)
  std_msgs::Header world = header;
  world.frame_id = options_.world_frame;
  view_broadcaster_->sendTransform(ToTransformMsg(all[0]->camera_to_world, world, view_frame_));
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

void Mapping::ReportPoseOutcome(const std_msgs::Header& header, const FrameResult& result) {
  const PoseMode mode = mapping_options_.pose_mode;
  {
    const std::shared_ptr<const Keyframe> current = mapper_->current_keyframe();
    const bool has_points = current && current->mean_idepth > 0;
    std::lock_guard<std::mutex> lock(diag_mutex_);
    start_state_ = has_points ? std::string() : mapper_->start_report().Explain();
  }
  if (result.skipped != FrameSkip::kNone) {
    ++skipped_;
    NODELET_WARN_THROTTLE(kWarnPeriod,
                          "frame at %.6f skipped: %s (~dark_level %d, ~saturated_level %d, "
                          "~max_clipped_share %.2f; %lu skipped so far)",
                          header.stamp.toSec(), ToString(result.skipped),
                          mapping_options_.dark_level, mapping_options_.saturated_level,
                          mapping_options_.max_clipped_share,
                          static_cast<unsigned long>(skipped_.load()));
    return;
  }
  if (result.replaced_stale_keyframe) {
    NODELET_WARN("keyframe without points after %d updates replaced by the frame at %.6f",
                 mapping_options_.stale_keyframe_updates, header.stamp.toSec());
  }
  if (result.pose_outcome == PoseOutcome::kLost) {
    ++lost_;
    if (in_order_left_ > 0) --in_order_left_;
    NODELET_WARN_THROTTLE(kWarnPeriod,
                          "tracking lost at %.6f (%s, residual %.2f, usage %.2f); frame not mapped "
                          "(%lu lost so far)",
                          header.stamp.toSec(), ToString(result.tracking.status),
                          result.tracking.residual, result.tracking.point_usage,
                          static_cast<unsigned long>(lost_.load()));
    return;
  }
  if (result.pose_outcome == PoseOutcome::kInitializing) {
    // ~init_mode two-view before it succeeds: no pose, no map yet; ~stats
    // says pose_outcome "initializing", the diagnostics the start's state.
    ++initializing_;
    initializing_headers_.push_back(header);  // one of them becomes the first keyframe
    while (initializing_headers_.size() > kMaxInitializingHeaders) initializing_headers_.pop_front();
    const TwoViewResult& tv = result.two_view;
    std::ostringstream s;
    s << "two-view start (~init_mode two-view): " << ToString(tv.status);
    if (result.two_view_ran) {
      s << ", " << tv.frames << " frames after the first view, median corner flow " << std::fixed
        << std::setprecision(1) << tv.median_flow_px << " px (needs "
        << mapping_options_.two_view.min_median_flow * input_.camera().fx << " px, ~two_view_min_flow "
        << std::setprecision(3) << mapping_options_.two_view.min_median_flow << " focal lengths)"
        << std::setprecision(1);
      if (tv.median_parallax_deg > 0) s << ", parallax " << tv.median_parallax_deg << " deg";
    } else {
      s << ", this frame is the first view";
    }
    if (IsTerminal(tv.status)) s << "; started over from this frame";
    const std::string state = s.str();
    {
      std::lock_guard<std::mutex> lock(diag_mutex_);
      two_view_state_ = state;
    }
    NODELET_INFO_THROTTLE(kWarnPeriod,
                          "%s at %.6f; frame not mapped, no pose yet (%lu frames so far; the "
                          "camera must move sideways for parallax)",
                          state.c_str(), header.stamp.toSec(),
                          static_cast<unsigned long>(initializing_.load()));
    return;
  }
  if (result.pose_outcome == PoseOutcome::kTwoView) {
    // The first view is the first keyframe now: its exact header, and in
    // track its pose (the map's origin) before the second view's.
    const std::shared_ptr<const Keyframe> first = mapper_->current_keyframe();
    std_msgs::Header first_header;
    first_header.stamp.fromSec(first ? first->timestamp : 0);
    first_header.frame_id = header.frame_id;
    for (const std_msgs::Header& h : initializing_headers_) {
      if (first && h.stamp.toSec() == first->timestamp) first_header = h;
    }
    initializing_headers_.clear();
    if (first) keyframe_headers_[first->id] = first_header;
    {
      std::lock_guard<std::mutex> lock(diag_mutex_);
      two_view_state_.clear();
    }
    const TwoViewResult& tv = result.two_view;
    NODELET_INFO("two-view start done at %.6f, %d frames after the first view (%.6f): median "
                 "flow %.1f px, parallax %.2f deg, %d inliers; %s",
                 header.stamp.toSec(), tv.frames, first_header.stamp.toSec(), tv.median_flow_px,
                 tv.median_parallax_deg, tv.inliers,
                 mode == PoseMode::kRefine
                     ? "refine: the first keyframe mapped anew at the images' relative pose"
                     : "first keyframe made, tracking");
    if (mode == PoseMode::kTrack && first) PublishTrackedPose(first_header, first->camera_to_world);
  }
  if (result.pose_outcome != PoseOutcome::kTwoView && in_order_left_ > 0) --in_order_left_;
  if (result.pose_outcome == PoseOutcome::kRefineFellBack) {
    ++refine_fell_back_;
    const std::string why = result.tracking.ok()
                                ? std::string("tracked pose too far from the given one")
                                : std::string("tracking ") + ToString(result.tracking.status);
    NODELET_WARN_THROTTLE(kWarnPeriod,
                          "refine at %.6f: %s (~refine_max_translation %.3f m, "
                          "~refine_max_rotation_deg %.2f); the given pose was used (%lu so far)",
                          header.stamp.toSec(), why.c_str(),
                          mapping_options_.refine_max_translation,
                          mapping_options_.refine_max_rotation_deg,
                          static_cast<unsigned long>(refine_fell_back_.load()));
  }
  if (mode != PoseMode::kTrack) return;
  PublishTrackedPose(header, result.camera_to_world);
}

void Mapping::PublishTrackedPose(const std_msgs::Header& header, const Pose& camera_to_world) {
  // track: the map frame is ~world_frame.
  std_msgs::Header world = header;
  world.frame_id = options_.world_frame;
  auto pose = boost::make_shared<geometry_msgs::PoseStamped>();
  pose->header = world;
  pose->pose = ToPoseMsg(camera_to_world);
  tracked_pose_pub_.publish(pose);
  if (tf_broadcaster_ && !header.frame_id.empty()) {
    tf_broadcaster_->sendTransform(ToTransformMsg(camera_to_world, world, header.frame_id));
  }
}

std_msgs::Header Mapping::KeyframeHeader(const Keyframe& keyframe) const {
  auto it = keyframe_headers_.find(keyframe.id);
  if (it != keyframe_headers_.end()) return it->second;
  std_msgs::Header header;
  header.stamp.fromSec(keyframe.timestamp);
  return header;
}

void Mapping::PrepareOutputs(const Input& input, const FrameResult& result,
                             const StageTimes& times) {
  const ros::WallTime prepare_start = ros::WallTime::now();
  std::unique_ptr<Outputs> out;
  {
    // Wait for room: the outputs of every processed frame are published.
    std::unique_lock<std::mutex> lock(out_mutex_);
    out_room_cv_.wait(lock, [this] { return out_queue_.size() < kMaxQueuedOutputs; });
    if (!out_free_.empty()) {
      out = std::move(out_free_.back());
      out_free_.pop_back();
    }
  }
  if (!out) out = std::make_unique<Outputs>();
  const int valid_points = map_publisher_->Extract(
      *mapper_, map_generation_, result.new_keyframe, input.header.frame_id,
      [this](const Keyframe& keyframe) { return KeyframeHeader(keyframe); }, out.get());
  out->mapped = result.mapped;
  out->fell_back = result.update.fell_back;
  out->backend = result.update.backend;
  out->note = result.update.note;

  auto stats = boost::make_shared<fpga_depth_mapper::MappingStats>();
  stats->header = input.header;
  stats->backend = result.mapped ? result.update.backend : backend_->Name();
  stats->keyframe_id = static_cast<uint32_t>(std::max(0, result.keyframe_id));
  stats->mapped = result.mapped;
  stats->update_ms = static_cast<float>(result.mapped ? result.update.wall_ms : 0.0);
  stats->frame_ms = static_cast<float>(times.mapper);
  stats->input_ms = static_cast<float>(times.input);
  stats->pose_ms = static_cast<float>(times.pose);
  if (result.update.modelled_hw_ms > 0) {  // a backend that simulated inline: this frame's
    stats->modelled_hw_ms = static_cast<float>(result.update.modelled_hw_ms);
    stats->modelled_hw_stamp = input.header.stamp;
  }
  stats->points_scanned = result.update.stats.points_scanned;
  stats->scan_steps = result.update.stats.scan_steps;
  stats->valid_points = static_cast<uint32_t>(valid_points);
  stats->new_keyframe = result.new_keyframe;
  stats->pose_outcome = ToString(result.pose_outcome);
  stats->skipped = result.skipped == FrameSkip::kNone ? std::string() : ToString(result.skipped);
  {
    std::lock_guard<std::mutex> lock(diag_mutex_);
    stats->start_state = start_state_;
  }
  stats->tracking_ran = result.tracking_ran;
  if (result.tracking_ran) {
    stats->tracking_status = ToString(result.tracking.status);
    stats->tracking_ms = static_cast<float>(result.tracking.ms);
    stats->tracking_residual = static_cast<float>(result.tracking.residual);
    stats->tracking_usage = static_cast<float>(result.tracking.point_usage);
  }
  out->stats = stats;
  stats->output_ms = static_cast<float>((ros::WallTime::now() - prepare_start).toSec() * 1e3);
  {
    std::lock_guard<std::mutex> lock(out_mutex_);
    out_queue_.push_back(std::move(out));
  }
  out_cv_.notify_one();
}

void Mapping::PublishLoop() {
  while (true) {
    std::unique_ptr<Outputs> out;
    {
      std::unique_lock<std::mutex> lock(out_mutex_);
      // Stopping drains the queue: the frames processed are all published.
      out_cv_.wait(lock, [this] { return out_stop_ || !out_queue_.empty(); });
      if (out_queue_.empty()) return;
      out = std::move(out_queue_.front());
      out_queue_.pop_front();
    }
    out_room_cv_.notify_one();
    try {
      PublishFrame(*out);
    } catch (const std::exception& e) {
      NODELET_WARN_THROTTLE(kWarnPeriod, "publishing: %s; outputs of the frame lost", e.what());
    }
    out->stats.reset();
    out->previous.reset();
    std::lock_guard<std::mutex> lock(out_mutex_);
    out_free_.push_back(std::move(out));
  }
}

void Mapping::PublishFrame(Outputs& out) {
  const ros::WallTime publish_start = ros::WallTime::now();
  map_publisher_->Publish(out);

  // Latency: the frame's stamp to now (ROS time: sim time on replay).
  fpga_depth_mapper::MappingStats& stats = *out.stats;
  const double latency = (ros::Time::now() - stats.header.stamp).toSec();
  if (out.mapped) {
    ++mapped_;
    frequency_.tick();
    if (out.fell_back) ++fallbacks_;
  }
  {
    std::lock_guard<std::mutex> lock(diag_mutex_);
    if (out.mapped || stats.new_keyframe) last_progress_ = ros::WallTime::now();  // into the map
    latency_sum_ += latency;
    latency_max_ = std::max(latency_max_, latency);
    ++latency_count_;
    last_latency_ = latency;
    if (out.mapped && !out.backend.empty()) last_backend_ = out.backend;
    if (out.fell_back) last_fallback_note_ = out.note;
  }
  if (hardware_model_) {
    const HardwareModelWorker::Figure figure = hardware_model_->latest();
    const HardwareModelWorker::Counts counts = hardware_model_->counts();
    if (figure.valid && !(stats.modelled_hw_ms > 0)) {
      stats.modelled_hw_ms = static_cast<float>(figure.ms);
      stats.modelled_hw_stamp.fromSec(figure.key);
    }
    stats.modelled_updates = counts.modelled;
    stats.unmodelled_updates = counts.skipped;
    if (counts.failed > model_failures_reported_) {
      model_failures_reported_ = counts.failed;
      NODELET_WARN_THROTTLE(kWarnPeriod, "cycle simulation failed on %lu updates so far",
                            static_cast<unsigned long>(counts.failed));
    }
  }
  stats.fallbacks = fallbacks_;
  stats.dropped_frames = dropped_;
  stats.rejected_frames = rejected_;
  stats.latency_ms = static_cast<float>(latency * 1e3);
  stats.lost_frames = lost_;
  stats.refine_fell_back = refine_fell_back_;
  stats.rejected_poses = rejected_poses_;
  stats.publish_ms = static_cast<float>((ros::WallTime::now() - publish_start).toSec() * 1e3);
  stats_pub_.publish(out.stats);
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
    {
      // Written under a temporary name and renamed: a device (/dev/full),
      // folder or fifo would be replaced by a regular file (any peer on the
      // ROS network can call this service), and the evict file would lose
      // the evicted keyframes every later save reads.
      namespace fs = std::filesystem;
      std::error_code ec;
      const fs::file_status st = fs::status(request.path, ec);
      if (fs::exists(st) && !fs::is_regular_file(st)) {
        throw std::invalid_argument("exists and is not a regular file (a device, folder or fifo "
                                    "is never replaced)");
      }
      const std::string& evict = options_.archive.evict_file;
      if (!evict.empty()) {
        const fs::path target = fs::weakly_canonical(fs::absolute(request.path), ec);
        const fs::path evicted = fs::weakly_canonical(fs::absolute(evict), ec);
        if (target == evicted || (fs::exists(evict, ec) && fs::equivalent(request.path, evict, ec))) {
          throw std::invalid_argument("is ~evict_file, which holds the evicted keyframes: save "
                                      "the map elsewhere");
        }
      }
    }
    const ros::WallTime start = ros::WallTime::now();
    // A snapshot under the lock (shared, immutable vertices and keyframe);
    // the file is written without it, so mapping goes on meanwhile.
    KeyframeArchive::Snapshot snapshot;
    std::shared_ptr<const Keyframe> current;
    PinholeCamera camera;
    {
      std::lock_guard<std::mutex> lock(mapper_mutex_);
      if (!mapper_ && archive_.keyframes_in_memory() == 0 && archive_.keyframes_on_disk() == 0) {
        throw std::runtime_error("no map yet (no frame mapped)");
      }
      snapshot = archive_.TakeSnapshot();
      if (mapper_) {
        current = mapper_->current_keyframe();
        camera = mapper_->camera();
      }
    }
    std::vector<float> current_vertices;
    if (current) AppendPlyVertices(*current, camera, &current_vertices);
    std::vector<const std::vector<float>*> parts;
    for (const auto& p : snapshot.parts) parts.push_back(p.get());
    parts.push_back(&current_vertices);
    const size_t keyframes = snapshot.keyframes + (current ? 1 : 0);
    response.points_written = static_cast<uint64_t>(WritePlyVertices(
        request.path, parts, keyframes, snapshot.evict_file, snapshot.evict_bytes,
        snapshot.evict_offset));
    const double seconds = (ros::WallTime::now() - start).toSec();
    std::error_code ec;
    const uintmax_t bytes = std::filesystem::file_size(request.path, ec);
    std::ostringstream s;
    s << "wrote " << response.points_written << " points of " << keyframes << " keyframes ("
      << (ec ? 0 : bytes) << " bytes) to " << request.path << " in " << std::fixed
      << std::setprecision(3) << seconds << " s";
    response.success = true;
    response.message = s.str();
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
  std::string why = !start_state_.empty()      ? start_state_
                    : !two_view_state_.empty() ? two_view_state_
                                               : last_reject_;
  if (why.empty()) why = "frames arrive and none is mapped (see ~stats)";
  // A stall: frames arrived since the last mapped one, for ~stall_warn_s
  // (a camera that stopped sending is not one; the rate status says so).
  const double stalled = progress_clock_started_ && last_received_ > last_progress_
                             ? (ros::WallTime::now() - last_progress_).toSec()
                             : 0;
  if (received_ > 0 && stalled > options_.stall_warn_s) {
    status.mergeSummaryf(diagnostic_msgs::DiagnosticStatus::ERROR,
                         "nothing mapped for %.0f s (~stall_warn_s %.0f): %s", stalled,
                         options_.stall_warn_s, why.c_str());
  } else if (received_ > 0 && mapped_ == 0) {
    status.mergeSummary(diagnostic_msgs::DiagnosticStatus::WARN,
                        "frames received but none mapped yet: " + why);
  } else if (!two_view_state_.empty()) {  // started over after a reset
    status.mergeSummary(diagnostic_msgs::DiagnosticStatus::OK, two_view_state_);
  }
  status.add("backend", backend_->Name());
  status.add("backend in use", last_backend_);
  status.add("device status", fallbacks_ > 0 ? "failed, fell back: " + last_fallback_note_
                                              : (backend_note_.empty() ? "ok" : backend_note_));
  status.add("frames received", received_.load());
  status.add("frames mapped", mapped_.load());
  status.add("frames dropped (mapper busy)", dropped_.load());
  status.add("frames dropped after waiting longer than ~queue_max_age", dropped_too_old_.load());
  status.add("queue size (~queue_size)", options_.queue_size);
  status.add("queue age bound (~queue_max_age, s)", options_.queue_max_age);
  status.add("queue peak (frames waiting)", queue_peak_.load());
  status.add("frames rejected (bad input)", rejected_.load());
  status.add("frames skipped (dark, saturated, no texture)", skipped_.load());
  status.add("why no map", start_state_.empty() ? std::string("-") : start_state_);
  status.add("pose mode", ToString(options_.mapping.pose_mode));
  status.add("init mode", ToString(options_.mapping.init_mode));
  status.add("frames of the two-view start (not mapped)", initializing_.load());
  status.add("two-view start", two_view_state_.empty() ? std::string("-") : two_view_state_);
  status.add("frames lost (tracking failed, not mapped)", lost_.load());
  status.add("frames refined with the given pose (refine fell back)", refine_fell_back_.load());
  status.add("pose messages rejected (invalid)", rejected_poses_.load());
  status.add("last rejection", last_reject_);
  status.add("fallbacks", fallbacks_.load());
  status.add("resets", resets_.load());
  status.add("frames dropped as out of order (stamp)", out_of_order_.load());
  status.add("tf buffer clears", tf_clears_.load());
  const uint64_t stored = archive_keyframes_, bytes = archive_bytes_;
  status.add("keyframes in memory (finalized)", stored);
  status.addf("map memory (MB)", "%.1f", bytes / (1024.0 * 1024.0));
  status.addf("bytes per finalized keyframe", "%.0f",
              stored > 0 ? static_cast<double>(bytes) / static_cast<double>(stored) : 0.0);
  status.add("keyframes evicted (" + ToString(options_.archive.policy) + ")",
             archive_evicted_.load());
  status.add("keyframes on disk", archive_on_disk_.load());
  status.add("evict failures", evict_failures_.load());
  if (hardware_model_) {
    const HardwareModelWorker::Counts counts = hardware_model_->counts();
    status.add("hardware model: updates simulated", counts.modelled);
    status.add("hardware model: updates skipped (simulation busy)", counts.skipped);
  }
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
