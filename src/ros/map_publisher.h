// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The node's map outputs (in its private namespace): depth with its
// camera_info, the colour preview depth_color, depth_variance, points and
// keyframe (node_constants.h). The mapping thread fills a MapOutputs for a
// frame (Extract): which outputs have subscribers, the current keyframe
// without its map, its images extracted in one pass over the map, and the
// keyframe a new one replaced. The publishing thread hands it to Publish,
// which builds each message into a reused buffer and publishes it, in the
// order: camera_info, depth, depth_color, depth_variance, points, keyframe
// (the replaced one first). A message built from the same keyframe state
// (equal KeyframeSignature) is published again as it is.
#ifndef FPGA_DEPTH_MAPPER_SRC_ROS_MAP_PUBLISHER_H_
#define FPGA_DEPTH_MAPPER_SRC_ROS_MAP_PUBLISHER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>

#include "fpga_depth_mapper/Keyframe.h"
#include "fpga_depth_mapper/camera.h"
#include "fpga_depth_mapper/depth_mapper.h"
#include "fpga_depth_mapper/keyframe.h"
#include "node_options.h"

namespace fdm {
namespace ros_node {

/// What a keyframe's published messages are made of: equal signatures,
/// equal messages.
struct KeyframeSignature {
  uint64_t generation = 0;  ///< the mapper's (ids restart after a reset)
  int id = -1, num_mapped = 0;
  bool finalized = false;
  double mean_idepth = 0;
  Eigen::Matrix4d camera_to_world = Eigen::Matrix4d::Zero();
  ros::Time stamp;       ///< of the messages' header
  std::string frame_id;  ///< of the same
  bool operator==(const KeyframeSignature& o) const {
    return generation == o.generation && id == o.id && num_mapped == o.num_mapped &&
           stamp == o.stamp && frame_id == o.frame_id && finalized == o.finalized &&
           mean_idepth == o.mean_idepth && camera_to_world == o.camera_to_world;
  }
};

/// One frame's map outputs, recycled with their buffers.
struct MapOutputs {
  bool depth = false, depth_info = false, color = false, variance = false, points = false,
       keyframe = false;  // wanted (subscribed) when the frame was processed
  std_msgs::Header kf_header, points_header;
  PinholeCamera camera;
  Keyframe current;             ///< the current keyframe without its map (id, pose, image, ...)
  KeyframeSignature signature;  ///< of `current` with its map
  KeyframeImages images;
  std::shared_ptr<const Keyframe> previous;  ///< new keyframe: the replaced one, final
  std_msgs::Header previous_header;
};

class MapPublisher {
 public:
  /// Advertises the outputs in pnh's namespace; options: the depth colour
  /// range, the point filter and frame, ~world_frame.
  MapPublisher(ros::NodeHandle pnh, const NodeOptions& options);
  /// Fills `out` for the outputs that have subscribers now, from the
  /// mapper's current keyframe: its images in one pass over the map (into
  /// out's recycled buffers), the keyframe without its map, the headers
  /// (header_of; the image's frame_id where it has none) and, for a new
  /// keyframe, the one it replaced. Nothing is wanted without a keyframe.
  /// The lease on the keyframe ends before it returns (the mapper would
  /// copy a leased map on the next frame). generation: the mapper's (ids
  /// restart after a reset). Returns the keyframe's valid points (0: none).
  int Extract(const DepthMapper& mapper, uint64_t generation, bool new_keyframe,
              const std::string& image_frame,
              const std::function<std_msgs::Header(const Keyframe&)>& header_of,
              MapOutputs* out) const;
  /// Builds and publishes out's wanted outputs (one thread only).
  void Publish(const MapOutputs& out);

 private:
  const NodeOptions& options_;
  image_transport::Publisher depth_color_pub_;
  ros::Publisher depth_pub_, depth_info_pub_, variance_pub_, points_pub_, keyframe_pub_;
  // The messages, refilled in place while no one else (an intra-process
  // subscriber) holds them, and the keyframe state each was last built from.
  sensor_msgs::ImagePtr depth_msg_, variance_msg_, color_msg_;
  sensor_msgs::PointCloud2Ptr points_msg_;
  fpga_depth_mapper::KeyframePtr keyframe_msg_, previous_msg_;
  KeyframeSignature depth_built_, color_built_, variance_built_, points_built_, keyframe_built_;
  KeyframeImages previous_images_;
};

}  // namespace ros_node
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_SRC_ROS_MAP_PUBLISHER_H_
