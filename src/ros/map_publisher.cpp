// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "map_publisher.h"

#include <boost/make_shared.hpp>
#include <sensor_msgs/CameraInfo.h>

#include "msg_conversion.h"
#include "node_constants.h"

namespace fdm {
namespace ros_node {
namespace {

// The message in `msg` to fill again, or a new one if someone else (an
// intra-process subscriber) still holds it: published messages are never
// modified.
template <typename M>
M& Refillable(boost::shared_ptr<M>* msg) {
  if (!*msg || msg->use_count() > 1) *msg = boost::make_shared<M>();
  return **msg;
}

}  // namespace

MapPublisher::MapPublisher(ros::NodeHandle pnh, const NodeOptions& options) : options_(options) {
  image_transport::ImageTransport pit(pnh);
  depth_pub_ = pnh.advertise<sensor_msgs::Image>(kDepthTopic, 5);
  depth_info_pub_ = pnh.advertise<sensor_msgs::CameraInfo>(kDepthCameraInfoTopic, 5);
  variance_pub_ = pnh.advertise<sensor_msgs::Image>(kDepthVarianceTopic, 2);
  depth_color_pub_ = pit.advertise(kDepthColorTopic, 2);
  points_pub_ = pnh.advertise<sensor_msgs::PointCloud2>(kPointsTopic, 2);
  keyframe_pub_ = pnh.advertise<fpga_depth_mapper::Keyframe>(kKeyframeTopic, 4);
}

void MapPublisher::SetWanted(MapOutputs* out) const {
  out->depth_info = depth_info_pub_.getNumSubscribers() > 0;
  out->depth = depth_pub_.getNumSubscribers() > 0;
  out->color = depth_color_pub_.getNumSubscribers() > 0;
  out->variance = variance_pub_.getNumSubscribers() > 0;
  out->points = points_pub_.getNumSubscribers() > 0;
  out->keyframe = keyframe_pub_.getNumSubscribers() > 0;
}

void MapPublisher::Publish(const MapOutputs& out) {
  const PinholeCamera& camera = out.camera;
  const std_msgs::Header& kf_header = out.kf_header;
  // A message built from the same keyframe state is published again as it
  // is (a frame that did not change the keyframe: not mapped, lost).
  const KeyframeSignature& sig = out.signature;
  if (out.depth || out.color || out.depth_info) {
    // camera_info first: a synchronizing consumer then has it when the depth arrives.
    depth_info_pub_.publish(ToCameraInfoMsg(camera, kf_header));
    if (!(depth_msg_ && depth_built_ == sig)) {
      FillFloatImageMsg(out.images.depth, kf_header, &Refillable(&depth_msg_));
      depth_built_ = sig;
    }
    depth_pub_.publish(depth_msg_);
    if (out.color) {
      if (!(color_msg_ && color_built_ == sig)) {
        FillDepthColorMsg(out.images.depth, options_.depth_color_min, options_.depth_color_max,
                          kf_header, &Refillable(&color_msg_));
        color_built_ = sig;
      }
      depth_color_pub_.publish(color_msg_);
    }
  }
  if (out.variance) {
    if (!(variance_msg_ && variance_built_ == sig)) {
      FillFloatImageMsg(out.images.variance, kf_header, &Refillable(&variance_msg_));
      variance_built_ = sig;
    }
    variance_pub_.publish(variance_msg_);
  }
  if (out.points) {
    if (!(points_msg_ && points_built_ == sig)) {
      FillPointCloudMsg(out.current, out.images, camera, options_.points, out.points_header,
                        options_.points_in_world, &Refillable(&points_msg_));
      points_built_ = sig;
    }
    points_pub_.publish(points_msg_);
  }
  if (out.keyframe) {
    if (out.previous) {
      out.previous->PublishedImages(&previous_images_);
      FillKeyframeMsg(*out.previous, previous_images_, camera, options_.world_frame,
                      out.previous_header, &Refillable(&previous_msg_));
      keyframe_pub_.publish(previous_msg_);
    }
    if (!(keyframe_msg_ && keyframe_built_ == sig)) {
      FillKeyframeMsg(out.current, out.images, camera, options_.world_frame, kf_header,
                      &Refillable(&keyframe_msg_));
      keyframe_built_ = sig;
    }
    keyframe_pub_.publish(keyframe_msg_);
  }
}

}  // namespace ros_node
}  // namespace fdm
