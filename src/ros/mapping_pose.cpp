// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's pose-source room: the pose input chosen by ~pose_source (tf2,
// the pose topic or odometry with the extrinsic from tf2; none in track),
// the pose and odometry callbacks that fill the pose buffer, each mapped
// frame's pose outcome (ReportPoseOutcome: skipped, lost, the two-view
// start, refine's fallback) and, in track, the tracked pose (~pose, tf).
#include <exception>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "camera_info_file.h"
#include "mapping.h"
#include "mapping_internal.h"
#include "node_constants.h"

namespace fdm {

using mapping_internal::kWarnPeriod;

std::string Mapping::SetUpPoseInput() {
  const bool track = options_.mapping.pose_mode == PoseMode::kTrack;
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

  return poses_from;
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

}  // namespace fdm
