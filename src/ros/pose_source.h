// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Where the node takes each image's camera-to-world pose from (~pose_mode
// given and refine; track needs none): one interface over the three
// ~pose_source kinds,
//   tf     tf2: ~world_frame -> the image's frame at its stamp
//   topic  the nearest geometry_msgs/PoseStamped of the pose topic
//   odom   the nearest nav_msgs/Odometry (~body_frame in ~world_frame) times
//          the camera's static extrinsic ~body_frame -> the image's frame
//          from tf2
// Lookup returns the pose or throws FrameRejected naming why there is none
// (kPose; kExtrinsic for odom's missing extrinsic). The topic kinds buffer
// the messages (PoseTopicBuffer): Insert from the subscriber's thread,
// Lookup waits up to ~tf_timeout for a pose not arrived yet.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_POSE_SOURCE_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_POSE_SOURCE_H_

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include <std_msgs/Header.h>
#include <tf2_ros/buffer.h>

#include "fpga_depth_mapper/pose.h"
#include "frame_rejected.h"
#include "node_options.h"
#include "pose_buffer.h"

namespace fdm {
namespace ros_node {

class CameraPoseSource {
 public:
  virtual ~CameraPoseSource() = default;
  /// The camera-to-world pose of the image of `image` (its stamp and
  /// frame_id, without a leading slash). Throws FrameRejected.
  virtual Pose Lookup(const std_msgs::Header& image) = 0;
};

/// The poses of a pose / odometry topic, thread-safe.
class PoseTopicBuffer {
 public:
  /// capacity: poses kept (~pose_buffer_size); tolerance: the largest
  /// stamp difference of a match (~pose_tolerance); timeout: the longest
  /// wait for one (~tf_timeout); topic: named in the messages.
  PoseTopicBuffer(size_t capacity, double tolerance, double timeout, std::string topic);
  void Insert(double stamp, const Pose& pose);
  /// Drops the poses newer than `stamp` (time jumped back, a far-future stamp).
  void DropAfter(double stamp);
  /// The pose nearest to t within the tolerance, waiting up to the timeout
  /// for one after the window (or Stop). Throws FrameRejected(kPose).
  Pose Nearest(double t);
  /// Ends every wait at once (the node is stopping).
  void Stop();

 private:
  const double tolerance_, timeout_;
  const std::string topic_;
  std::mutex mutex_;
  std::condition_variable cv_;
  PoseBuffer poses_;
  bool stop_ = false;
};

/// ~pose_source tf. on_failure runs before a failed lookup throws (the
/// node clears a tf buffer a far-future stamp may have spoilt).
class TfPoseSource : public CameraPoseSource {
 public:
  TfPoseSource(const tf2_ros::Buffer* tf, std::string world_frame, double timeout,
               std::function<void()> on_failure);
  Pose Lookup(const std_msgs::Header& image) override;

 private:
  const tf2_ros::Buffer* tf_;
  const std::string world_frame_;
  const double timeout_;
  const std::function<void()> on_failure_;
};

/// ~pose_source topic.
class TopicPoseSource : public CameraPoseSource {
 public:
  explicit TopicPoseSource(PoseTopicBuffer* poses) : poses_(poses) {}
  Pose Lookup(const std_msgs::Header& image) override {
    return poses_->Nearest(image.stamp.toSec());
  }

 private:
  PoseTopicBuffer* poses_;
};

/// ~pose_source odom: the body's pose times the camera extrinsic (the
/// latest transform: the mounting is static, tf_static serves).
class OdometryPoseSource : public CameraPoseSource {
 public:
  OdometryPoseSource(PoseTopicBuffer* poses, const tf2_ros::Buffer* tf, std::string body_frame,
                     double timeout);
  Pose Lookup(const std_msgs::Header& image) override;
  /// The camera's pose in the body frame. Throws FrameRejected(kExtrinsic).
  Pose Extrinsic(const std_msgs::Header& image) const;

 private:
  PoseTopicBuffer* poses_;
  const tf2_ros::Buffer* tf_;
  const std::string body_frame_;
  const double timeout_;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_POSE_SOURCE_H_
