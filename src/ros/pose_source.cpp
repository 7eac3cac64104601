// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "pose_source.h"

#include <chrono>
#include <exception>
#include <sstream>
#include <utility>

#include "camera_info_file.h"
#include "msg_conversion.h"

namespace fdm {
namespace ros_node {

PoseTopicBuffer::PoseTopicBuffer(size_t capacity, double tolerance, double timeout,
                                 std::string topic)
    : tolerance_(tolerance), timeout_(timeout), topic_(std::move(topic)), poses_(capacity) {}

void PoseTopicBuffer::Insert(double stamp, const Pose& pose) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    poses_.Insert(stamp, pose);
  }
  cv_.notify_all();
}

void PoseTopicBuffer::DropAfter(double stamp) {
  std::lock_guard<std::mutex> lock(mutex_);
  poses_.DropAfter(stamp);
}

void PoseTopicBuffer::Stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

Pose PoseTopicBuffer::Nearest(double t) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_);
  // Wait until a pose after the window exists (the nearest one cannot
  // change any more), the time is up or the node stops.
  while (!stop_ && !poses_.HasPoseAfter(t + tolerance_) &&
         std::chrono::steady_clock::now() < deadline) {
    if (cv_.wait_until(lock, deadline) == std::cv_status::timeout) break;
  }
  Pose pose;
  double found = 0;
  if (!poses_.Nearest(t, tolerance_, &pose, &found)) {
    std::ostringstream s;
    s << "no valid pose on " << topic_ << " within " << tolerance_ << " s of " << std::fixed << t
      << " (" << poses_.size() << " buffered)";
    throw FrameRejected(Reject::kPose, s.str());
  }
  return pose;
}

TfPoseSource::TfPoseSource(const tf2_ros::Buffer* tf, std::string world_frame, double timeout,
                           std::function<void()> on_failure)
    : tf_(tf),
      world_frame_(std::move(world_frame)),
      timeout_(timeout),
      on_failure_(std::move(on_failure)) {}

Pose TfPoseSource::Lookup(const std_msgs::Header& image) {
  const ros::Time stamp = image.stamp;
  if (image.frame_id.empty()) {
    throw FrameRejected(Reject::kPose, "image without header.frame_id: cannot look up tf");
  }
  std::string error;
  if (!tf_->canTransform(world_frame_, image.frame_id, stamp, ros::Duration(timeout_), &error)) {
    if (on_failure_) on_failure_();
    std::ostringstream s;
    s << "tf " << world_frame_ << " -> " << image.frame_id << " at " << std::fixed
      << stamp.toSec() << " not available within " << timeout_ << " s: " << TfFailureCause(error)
      << " (tf2: " << error << ")";
    throw FrameRejected(Reject::kPose, s.str());
  }
  try {
    return PoseFromMsg(tf_->lookupTransform(world_frame_, image.frame_id, stamp).transform);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kPose, std::string("tf: ") + e.what());
  }
}

OdometryPoseSource::OdometryPoseSource(PoseTopicBuffer* poses, const tf2_ros::Buffer* tf,
                                       std::string body_frame, double timeout)
    : poses_(poses), tf_(tf), body_frame_(std::move(body_frame)), timeout_(timeout) {}

Pose OdometryPoseSource::Lookup(const std_msgs::Header& image) {
  const Pose camera_to_body = Extrinsic(image);
  return poses_->Nearest(image.stamp.toSec()) * camera_to_body;
}

Pose OdometryPoseSource::Extrinsic(const std_msgs::Header& image) const {
  if (image.frame_id.empty()) {
    throw FrameRejected(Reject::kExtrinsic,
                        "image without header.frame_id: cannot look up the camera extrinsic");
  }
  std::string error;
  if (!tf_->canTransform(body_frame_, image.frame_id, ros::Time(0), ros::Duration(timeout_),
                         &error)) {
    std::ostringstream s;
    s << "tf " << body_frame_ << " -> " << image.frame_id << " (~body_frame to the "
      << "image's frame) not available within " << timeout_ << " s: " << TfFailureCause(error)
      << " (tf2: " << error << ")"
      << "; publish the camera's mounting, e.g. with tf2_ros static_transform_publisher";
    throw FrameRejected(Reject::kExtrinsic, s.str());
  }
  try {
    return PoseFromMsg(tf_->lookupTransform(body_frame_, image.frame_id, ros::Time(0)).transform);
  } catch (const std::exception& e) {
    throw FrameRejected(Reject::kExtrinsic, std::string("tf: ") + e.what());
  }
}

}  // namespace ros_node
}  // namespace fdm
