// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's output room: the publishers (map_publisher.h's depth, cloud and
// keyframes, ~stats, track's ~pose and tf, the first keyframe's view frame
// on /tf_static), the watch for another parent of the camera frame, and
// the hand-over of each frame's outputs from the mapping thread
// (PrepareOutputs) to the publishing thread (PublishLoop, PublishFrame).
#include <algorithm>
#include <exception>
#include <utility>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "fpga_depth_mapper/MappingStats.h"
#include "mapping.h"
#include "mapping_internal.h"
#include "node_constants.h"

namespace fdm {

using mapping_internal::kWarnPeriod;

void Mapping::SetUpOutputs() {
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

void Mapping::PublishViewFrameLocked(const std_msgs::Header& header) {
  const auto all = mapper_->all_keyframes();
  if (all.size() != 1) return;  // not the map's first keyframe (or its replacement)
  std_msgs::Header world = header;
  world.frame_id = options_.world_frame;
  view_broadcaster_->sendTransform(ToTransformMsg(all[0]->camera_to_world, world, view_frame_));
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

}  // namespace fdm
