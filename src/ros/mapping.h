// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The ROS mapping component, hosted by MappingNodelet (and through it by
// mapping_node): subscribes to image + camera_info, takes poses from tf2 or
// a PoseStamped topic, runs the DepthMapper on its own worker thread with a
// queue of one (the newest frame wins, drops are counted) and publishes
// depth, variance, colour preview, points, keyframes, stats and diagnostics.
// Every callback catches: a bad frame is dropped with a throttled warning.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <geometry_msgs/PoseStamped.h>
#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "fpga_depth_mapper/SaveMap.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "msg_conversion.h"
#include "node_options.h"
#include "pose_buffer.h"

#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
#include <dynamic_reconfigure/server.h>

#include "fpga_depth_mapper/MappingConfig.h"
#endif

namespace fdm {

/// Applies a dynamic_reconfigure config to options (the thresholds of
/// cfg/Mapping.cfg and the keyframe weights); the rest is kept.
#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
MappingOptions ApplyConfig(const fpga_depth_mapper::MappingConfig& config,
                           const MappingOptions& base);
#endif

class Mapping {
 public:
  /// nh: namespace of the inputs; pnh: private namespace of outputs,
  /// services and dynamic_reconfigure. backend: the map-update backend
  /// (from CreateBackend); backend_note: what CreateBackend said about it.
  /// name: logger name (the nodelet's). Starts the worker thread.
  Mapping(ros::NodeHandle nh, ros::NodeHandle pnh, const NodeOptions& options,
          std::shared_ptr<MapUpdateBackend> backend, const std::string& backend_note,
          const std::string& name);
  /// Stops the worker (finishing the frame in progress).
  ~Mapping();
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;

 private:
  struct Input {
    sensor_msgs::ImageConstPtr image;
    sensor_msgs::CameraInfoConstPtr info;
    ros::WallTime received;
  };
  enum class Reject { kImage, kCamera, kPose, kTime, kMapping };
  struct FrameRejected;

  // For the NODELET_* logging macros.
  const std::string& getName() const { return name_; }

  void OnImage(const sensor_msgs::ImageConstPtr& image,
               const sensor_msgs::CameraInfoConstPtr& info);
  void OnPose(const geometry_msgs::PoseStampedConstPtr& pose);
  bool OnReset(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool OnSaveMap(fpga_depth_mapper::SaveMap::Request& request,
                 fpga_depth_mapper::SaveMap::Response& response);
  void Diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  void WorkerLoop();
  void ProcessInput(const Input& input);
  Pose LookupPose(const sensor_msgs::Image& image);
  void PublishOutputs(const Input& input, const FrameResult& result, double update_wall_ms);
  std_msgs::Header KeyframeHeader(const Keyframe& keyframe) const;
  void ResetLocked(const std::string& why);

  const std::string name_;
  const NodeOptions options_;
  ros::NodeHandle nh_, pnh_;
  std::shared_ptr<MapUpdateBackend> backend_;
  const std::string backend_note_;

  // Inputs.
  image_transport::ImageTransport it_;
  image_transport::SubscriberFilter image_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, sensor_msgs::CameraInfo>>
      sync_;
  ros::Subscriber pose_sub_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;

  // Outputs.
  image_transport::Publisher depth_color_pub_;
  ros::Publisher depth_pub_, depth_info_pub_, variance_pub_, points_pub_, keyframe_pub_, stats_pub_;
  ros::ServiceServer reset_srv_, save_srv_;
  diagnostic_updater::Updater updater_;
  double rate_min_, rate_max_;  // referenced by frequency_
  diagnostic_updater::FrequencyStatus frequency_;
  ros::Timer diag_timer_;

  // Queue of one, filled by OnImage, emptied by the worker.
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::unique_ptr<Input> pending_;
  bool stop_ = false;

  // Poses of the `pose` topic.
  std::mutex pose_mutex_;
  std::condition_variable pose_cv_;
  PoseBuffer poses_;

  // The mapper and what belongs to it; worker and services lock it.
  std::mutex mapper_mutex_;
  std::unique_ptr<ImageRectifier> rectifier_;
  PinholeCamera mapping_camera_;  ///< rectifier_'s camera downscaled by ~downscale
  std::string size_problem_;      ///< non-empty: the backend cannot map this camera
  std::unique_ptr<DepthMapper> mapper_;
  MappingOptions mapping_options_;
  std::map<int, std_msgs::Header> keyframe_headers_;  // exact stamps and frames
  double last_stamp_ = 0;
  bool have_last_stamp_ = false;

  // dynamic_reconfigure: the callback stores, the worker copies.
  std::mutex config_mutex_;
  std::unique_ptr<MappingOptions> config_pending_;
#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<fpga_depth_mapper::MappingConfig>> reconfigure_;
  void OnReconfigure(fpga_depth_mapper::MappingConfig& config, uint32_t level);
#endif

  // Counters (diagnostics and ~stats).
  std::atomic<uint64_t> received_{0}, dropped_{0}, rejected_{0}, mapped_{0}, fallbacks_{0},
      resets_{0};
  std::mutex diag_mutex_;
  double latency_sum_ = 0, latency_max_ = 0;  // s, since the last diagnostics update
  uint64_t latency_count_ = 0;
  double last_latency_ = 0;
  std::string last_backend_, last_fallback_note_, last_reject_;

  std::thread worker_;  // last: started when everything else exists
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_
