// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The ROS mapping component, hosted by MappingNodelet (and through it by
// mapping_node): subscribes to image (raw, or JPEG / PNG CompressedImage) +
// camera_info, takes poses from tf2, a PoseStamped topic or an Odometry
// topic with the camera extrinsic from tf2 (or none: ~pose_mode track), runs the DepthMapper on its own worker thread with a
// queue of ~queue_size frames (when full the oldest waiting frame is
// dropped, counted; a frame that waited longer than ~queue_max_age is dropped
// when a newer one waits: FrameQueue) and publishes
// depth, variance, colour preview, points, keyframes, stats and diagnostics.
// Every callback catches: a bad frame is dropped with a throttled warning.
// Mapping wires the node's units: the input stage (input_stage.h: decode,
// camera, rectify, ~downscale), the stamp check (stamp_order.h), the pose
// source (pose_source.h: tf, pose topic or odometry behind one interface),
// the mapper (the core's DepthMapper) and the map outputs (map_publisher.h);
// each stage's refusal is a FrameRejected (frame_rejected.h). Its
// definitions stand in one file per responsibility: mapping.cpp (wiring,
// the mapping thread, resets), mapping_input.cpp (image and camera_info
// callbacks, pairing, the frame queue's producer), mapping_pose.cpp (pose
// input, pose outcome, the tracked pose), mapping_outputs.cpp (publishers,
// the publishing thread), mapping_services.cpp (~reset, ~save_map) and
// mapping_diagnostics.cpp.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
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
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include "fpga_depth_mapper/Keyframe.h"
#include "fpga_depth_mapper/MappingStats.h"
#include "fpga_depth_mapper/SaveMap.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/hardware_model_worker.h"
#include "fpga_depth_mapper/keyframe_archive.h"
#include "fpga_depth_mapper/map_update_backend.h"
#include "frame_queue.h"
#include "frame_rejected.h"
#include "input_stage.h"
#include "map_publisher.h"
#include "msg_conversion.h"
#include "node_options.h"
#include "pose_source.h"
#include "stamp_order.h"
#include "stamp_pairing.h"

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
    std_msgs::Header header;                     ///< the image's
    sensor_msgs::ImageConstPtr image;            ///< ~image_transport raw
    sensor_msgs::CompressedImageConstPtr compressed;  ///< ~image_transport compressed
    sensor_msgs::CameraInfoConstPtr info;
    ros::WallTime received;
  };
  using Reject = ros_node::Reject;
  using FrameRejected = ros_node::FrameRejected;

  // For the NODELET_* logging macros.
  const std::string& getName() const { return name_; }

  // The constructor's steps, in its order. Outputs (mapping_outputs.cpp):
  // map_publisher_, ~stats, track's ~pose, tf and the tf watch, the view
  // frame's broadcaster.
  void SetUpOutputs();
  // ~reset and ~save_map (mapping_services.cpp).
  void SetUpServices();
  // The updater and its wall-clock timer (mapping_diagnostics.cpp).
  void SetUpDiagnostics();
#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
  void SetUpReconfigure();
#endif
  // The pose input of ~pose_source (none in track); returns where the poses
  // come from, for the start's INFO line (mapping_pose.cpp).
  std::string SetUpPoseInput();
  // Pairing and the image and camera_info subscriptions; image_topic and
  // info_from for the start's INFO line (mapping_input.cpp).
  void SetUpImageInput(std::string* image_topic, std::string* info_from);

  // Every image and camera_info as it arrives: paired by stamp (pairing_),
  // the pairs go to Enqueue.
  void OnImage(const sensor_msgs::ImageConstPtr& image);
  void OnCompressedImage(const sensor_msgs::CompressedImageConstPtr& image);
  void OnInfo(const sensor_msgs::CameraInfoConstPtr& info);
  using Pairing = ros_node::StampPairing<std::shared_ptr<Input>, sensor_msgs::CameraInfoConstPtr>;
  void AddImage(std::shared_ptr<Input> input);
  void Deliver(std::vector<Pairing::Pair> pairs);
  void Enqueue(std::unique_ptr<Input> input);
  // The camera_info watch's view of every image and camera_info.
  void OnRawImage(const std_msgs::Header& header);
  // The image's header with its frame id read without a leading slash (one
  // INFO line the first time).
  std_msgs::Header ImageHeader(const std_msgs::Header& header);
  // A frame id of a message (pose, odometry) without a leading slash.
  std::string ReadFrameId(const std::string& frame_id, const char* what);
  // Wall-clock throttle of the rejection warnings (sim time may stand still
  // or run slowly during a replay): true if the warning of `kind` is due.
  bool WarningDue(int kind);
  void OnRawInfo(const sensor_msgs::CameraInfoConstPtr& info);
  // Warns when images arrive without a camera_info of the same stamp.
  void CheckCameraInfo();
  // track with ~publish_tf: warns when another publisher gives the camera
  // frame a parent (the tracked tf would be its second parent).
  void OnForeignTf(const ros::MessageEvent<tf2_msgs::TFMessage const>& event);
  void OnPose(const geometry_msgs::PoseStampedConstPtr& pose);
  void OnOdometry(const nav_msgs::OdometryConstPtr& odometry);
  // Checks the frame of a pose message, converts and buffers it; false (and
  // counted, with a throttled warning) if it is dropped.
  bool BufferPose(const std_msgs::Header& header, const geometry_msgs::Pose& pose,
                  const char* what);
  bool OnReset(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool OnSaveMap(fpga_depth_mapper::SaveMap::Request& request,
                 fpga_depth_mapper::SaveMap::Response& response);
  void Diagnose(diagnostic_updater::DiagnosticStatusWrapper& status);

  void WorkerLoop();
  // One frame, in order: decode (input_), the camera (UseCameraLocked),
  // rectify and downscale (input_), the stamp (CheckStampLocked), the pose
  // (pose_source_), the mapper (StartMapperLocked, ProcessFrame), the
  // archive (ArchiveReplacedKeyframeLocked), the outputs (PrepareOutputs).
  // Throws FrameRejected.
  void ProcessInput(const Input& input);
  // The camera of `info` for the mapper: a new one resets the map.
  void UseCameraLocked(const sensor_msgs::CameraInfo& info);
  // Time (StampOrder): a stamp far ahead of the clock is refused (its pose
  // dropped, tf cleared); a jump resets the map and clears tf; a frame out
  // of order is dropped. Throws FrameRejected(kTime).
  void CheckStampLocked(double stamp);
  // The mapper of the current camera (made after a reset), with the
  // options dynamic_reconfigure stored since the last frame.
  void StartMapperLocked(std::unique_ptr<MappingOptions> new_options);
  // A new keyframe: its header kept, the one it replaced into the archive.
  void ArchiveReplacedKeyframeLocked(const std_msgs::Header& header, const FrameResult& result);
  // The map's first keyframe: its pose as view_frame_ on /tf_static (rviz
  // frames the map on it).
  void PublishViewFrameLocked(const std_msgs::Header& header);
  void ReportPoseOutcome(const std_msgs::Header& header, const FrameResult& result);
  // track: ~pose and (~publish_tf) tf ~world_frame -> header.frame_id.
  void PublishTrackedPose(const std_msgs::Header& header, const Pose& camera_to_world);
  // Wall times of one frame's stages (ms), for ~stats.
  struct StageTimes {
    double input = 0, pose = 0, mapper = 0;
  };
  // One frame's outputs: extracted from the map on the mapping thread
  // (PrepareOutputs, one pass over the map), built into messages and
  // published in order by the publishing thread (PublishLoop: the map's
  // through map_publisher_, the stats last). Recycled with their buffers.
  using KeyframeSignature = ros_node::KeyframeSignature;
  struct Outputs : ros_node::MapOutputs {
    fpga_depth_mapper::MappingStatsPtr stats;  ///< all but latency_ms and publish_ms
    bool mapped = false, fell_back = false;
    std::string backend, note;
  };
  void PrepareOutputs(const Input& input, const FrameResult& result, const StageTimes& times);
  void PublishLoop();
  void PublishFrame(Outputs& out);
  std_msgs::Header KeyframeHeader(const Keyframe& keyframe) const;
  void ResetLocked(const std::string& why);
  // Empties tf2's buffer (after a time jump or a far-future stamp, whose
  // transforms would make tf2 drop the current ones as TF_OLD_DATA).
  void ClearTfLocked(const std::string& why);
  void UpdateArchiveFiguresLocked();

  const std::string name_;
  const NodeOptions options_;
  ros::NodeHandle nh_, pnh_;
  std::shared_ptr<MapUpdateBackend> backend_;
  const std::string backend_note_;

  // Inputs.
  image_transport::ImageTransport it_;
  image_transport::SubscriberFilter image_sub_;
  message_filters::Subscriber<sensor_msgs::CompressedImage> compressed_sub_;
  message_filters::Subscriber<sensor_msgs::CameraInfo> info_sub_;
  // Images with their camera_info by stamp (the latest camera_info stamped
  // before an image when none has its stamp: StampPairing).
  std::mutex pairing_mutex_;
  std::unique_ptr<Pairing> pairing_;
  // ~camera_info_url: the file's intrinsics, for every image (no camera_info topic).
  sensor_msgs::CameraInfoConstPtr file_info_;
  std::atomic<bool> slash_reported_{false};
  std::mutex throttle_mutex_;
  std::map<int, ros::WallTime> last_warning_;
  ros::Subscriber pose_sub_;
  std::unique_ptr<tf2_ros::Buffer> tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  // Poses of the `pose` topic (camera) or the `odom` topic (~body_frame);
  // null with ~pose_source tf and in track.
  std::unique_ptr<ros_node::PoseTopicBuffer> pose_topic_;
  // Each image's pose (~pose_source); null in track.
  std::unique_ptr<ros_node::CameraPoseSource> pose_source_;

  // Outputs.
  std::unique_ptr<ros_node::MapPublisher> map_publisher_;  // depth, points, keyframes, ...
  ros::Publisher stats_pub_;
  ros::Publisher tracked_pose_pub_;  // pose_mode track
  std::unique_ptr<tf2_ros::TransformBroadcaster> tf_broadcaster_;  // track and ~publish_tf
  std::unique_ptr<tf2_ros::StaticTransformBroadcaster> view_broadcaster_;
  std::string view_frame_;  // <node name>/first_keyframe
  ros::Subscriber tf_watch_sub_, tf_static_watch_sub_;  // OnForeignTf
  ros::ServiceServer reset_srv_, save_srv_;
  diagnostic_updater::Updater updater_;
  double rate_min_, rate_max_;  // referenced by frequency_
  diagnostic_updater::FrequencyStatus frequency_;
  ros::WallTimer diag_timer_;

  // Queue of ~queue_size frames, filled by Enqueue, emptied by the worker.
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  ros_node::FrameQueue<std::unique_ptr<Input>> pending_;
  bool stop_ = false;

  // The mapper and what belongs to it; worker and services lock it.
  std::mutex mapper_mutex_;
  ros_node::InputStage input_;  // the camera, rectification and ~downscale
  std::unique_ptr<DepthMapper> mapper_;
  uint64_t map_generation_ = 0;  // mappers made so far (KeyframeSignature)
  KeyframeArchive archive_;  // the finalized keyframes, compact and bounded
  MappingOptions mapping_options_;
  bool tf_suspect_ = false;  // cleared tf after a future stamp: clear again on the next failure
  std::map<int, std_msgs::Header> keyframe_headers_;  // exact stamps and frames
  ros_node::StampOrder stamp_order_;  // the stamps mapped, the clock, time jumps
  // ~init_mode two-view: the headers of the frames handed to the start (the
  // first keyframe's exact stamp when it succeeds).
  static constexpr size_t kMaxInitializingHeaders = 128;
  std::deque<std_msgs::Header> initializing_headers_;

  // dynamic_reconfigure: the callback stores, the worker copies.
  std::mutex config_mutex_;
  std::unique_ptr<MappingOptions> config_pending_;
#ifdef FDM_HAVE_DYNAMIC_RECONFIGURE
  boost::recursive_mutex reconfigure_mutex_;
  std::unique_ptr<dynamic_reconfigure::Server<fpga_depth_mapper::MappingConfig>> reconfigure_;
  void OnReconfigure(fpga_depth_mapper::MappingConfig& config, uint32_t level);
  fpga_depth_mapper::MappingConfig last_good_config_;  // the values in use (config_mutex_)
  bool have_good_config_ = false;
#endif

  // Counters (diagnostics and ~stats).
  std::atomic<uint64_t> received_{0}, dropped_{0}, rejected_{0}, mapped_{0}, fallbacks_{0},
      resets_{0}, tf_clears_{0}, out_of_order_{0}, evict_failures_{0}, lost_{0},
      refine_fell_back_{0}, rejected_poses_{0}, initializing_{0}, queue_peak_{0}, skipped_{0},
      dropped_too_old_{0};  // of dropped_: waited longer than ~queue_max_age
  // ~init_mode two-view: frames still to be tracked in order after the
  // start (~start_frames_in_order); while > 0, Enqueue drops nothing.
  std::atomic<int> in_order_left_{0};
  // The archive's figures for the diagnostics (which must not take mapper_mutex_).
  std::atomic<uint64_t> archive_keyframes_{0}, archive_bytes_{0}, archive_evicted_{0},
      archive_on_disk_{0};
  // camera_info watch (OnRawImage / OnRawInfo / OnImage, read by the timer).
  std::mutex watch_mutex_;
  ros::WallTime last_raw_image_, last_raw_info_, last_paired_;  // last_paired_: an exact pair
  double last_raw_image_stamp_ = 0, last_raw_info_stamp_ = 0;
  std::string last_image_frame_;  // the camera frame of the latest image
  uint64_t raw_images_ = 0, raw_infos_ = 0;
  std::mutex diag_mutex_;
  double latency_sum_ = 0, latency_max_ = 0;  // s, since the last diagnostics update
  uint64_t latency_count_ = 0;
  double last_latency_ = 0;
  std::string last_backend_, last_fallback_note_, last_reject_;
  std::string two_view_state_;  // ~init_mode two-view: the start's last status ("" once done)
  // Why the map has no point yet (StartReport::Explain; "" once it has), and
  // the wall time of the last mapped frame (or of the first frame received
  // since): ~stall_warn_s without progress is a diagnostics ERROR.
  std::string start_state_;
  ros::WallTime last_progress_, last_received_;
  bool progress_clock_started_ = false;

  // The cycle simulation of each update's workload (~model_hardware_time),
  // off the mapping thread; null with it off.
  std::unique_ptr<HardwareModelWorker> hardware_model_;
  uint64_t model_failures_reported_ = 0;  // publishing thread only

  // Outputs handed from the mapping thread to the publishing thread: a
  // bounded FIFO (the mapping thread waits when it is full, so every
  // processed frame's outputs are published, in order) and the free list.
  static constexpr size_t kMaxQueuedOutputs = 2;
  std::mutex out_mutex_;
  std::condition_variable out_cv_;       // publishing thread: an Outputs queued, or stop
  std::condition_variable out_room_cv_;  // mapping thread: room in the queue
  std::deque<std::unique_ptr<Outputs>> out_queue_;
  std::vector<std::unique_ptr<Outputs>> out_free_;
  bool out_stop_ = false;

  std::thread publisher_;  // before the worker, which hands it the outputs
  std::thread worker_;  // last: started when everything else exists
};

}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_MAPPING_H_
