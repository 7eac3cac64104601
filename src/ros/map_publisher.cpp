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

int MapPublisher::Extract(const DepthMapper& mapper, uint64_t generation, bool new_keyframe,
                          const std::string& image_frame,
                          const std::function<std_msgs::Header(const Keyframe&)>& header_of,
                          MapOutputs* out) const {
  out->depth_info = depth_info_pub_.getNumSubscribers() > 0;
  out->depth = depth_pub_.getNumSubscribers() > 0;
  out->color = depth_color_pub_.getNumSubscribers() > 0;
  out->variance = variance_pub_.getNumSubscribers() > 0;
  out->points = points_pub_.getNumSubscribers() > 0;
  out->keyframe = keyframe_pub_.getNumSubscribers() > 0;
  out->previous.reset();
  const bool want_keyframe =
      out->depth || out->color || out->depth_info || out->variance || out->points || out->keyframe;
  out->camera = mapper.camera();
  int valid_points = 0;
  bool have_keyframe = false;
  {
    // A lease on the current keyframe, released here, before the next
    // frame (held across ProcessFrame, it would make the mapper copy the map).
    const std::shared_ptr<const Keyframe> keyframe = mapper.current_keyframe();
    have_keyframe = keyframe && want_keyframe;
    // Every output's images in one pass over the map (each output alone
    // would read the whole 24-byte-per-pixel map again), into the recycled
    // buffers.
    if (have_keyframe) keyframe->PublishedImages(&out->images);
    valid_points = !keyframe ? 0 : have_keyframe ? out->images.valid : keyframe->CountValid();
    if (have_keyframe) {
      // What the point cloud and the keyframe message take of the keyframe
      // besides its images (the image copied: the lease ends here).
      Keyframe& meta = out->current;
      meta.id = keyframe->id;
      meta.timestamp = keyframe->timestamp;
      keyframe->image.copyTo(meta.image);
      meta.camera_to_world = keyframe->camera_to_world;
      meta.num_frames_tracked = keyframe->num_frames_tracked;
      meta.num_mapped = keyframe->num_mapped;
      meta.mean_idepth = keyframe->mean_idepth;
      meta.finalized = keyframe->finalized;
      KeyframeSignature& sig = out->signature;
      sig.generation = generation;
      sig.id = keyframe->id;
      sig.num_mapped = keyframe->num_mapped;
      sig.finalized = keyframe->finalized;
      sig.mean_idepth = keyframe->mean_idepth;
      sig.camera_to_world = keyframe->camera_to_world.matrix();
      out->kf_header = header_of(*keyframe);
      if (out->kf_header.frame_id.empty()) out->kf_header.frame_id = image_frame;
      sig.stamp = out->kf_header.stamp;
      sig.frame_id = out->kf_header.frame_id;
      out->points_header = out->kf_header;
      if (options_.points_in_world) out->points_header.frame_id = options_.world_frame;
      if (out->keyframe && new_keyframe) {
        // The keyframe this one replaced, in its final state (never modified
        // again: held without a lease).
        const auto all = mapper.all_keyframes();
        if (all.size() >= 2) {
          out->previous = all[all.size() - 2];
          out->previous_header = header_of(*out->previous);
          if (out->previous_header.frame_id.empty()) {
            out->previous_header.frame_id = out->kf_header.frame_id;
          }
        }
      }
    }
  }
  if (!have_keyframe) {
    out->depth = out->depth_info = out->color = out->variance = out->points = out->keyframe =
        false;
  }
  return valid_points;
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
