// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Mapping's input room: the image (raw or compressed) and camera_info
// callbacks, their pairing by stamp (StampPairing, or the ~camera_info_url
// file's camera for every image), the camera_info watch (CheckCameraInfo)
// and the frame queue's producer side (Enqueue).
#include <cmath>
#include <exception>
#include <sstream>
#include <utility>

#include <nodelet/nodelet.h>  // NODELET_* logging macros

#include "camera_info_file.h"
#include "mapping.h"
#include "mapping_internal.h"
#include "node_constants.h"

namespace fdm {
namespace {

using mapping_internal::kWarnPeriod;
using mapping_internal::SteadySeconds;

constexpr uint32_t kInputQueue = 5;  // subscriber queues (the mapping queue: ~queue_size)
// Images waiting for their camera_info, and camera_infos kept for pairing
// (StampPairing; the wait is also bounded by ~camera_info_timeout).
constexpr size_t kPairingImages = 32, kPairingInfos = 64;

}  // namespace

void Mapping::SetUpImageInput(std::string* image_topic_out, std::string* info_from_out) {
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

  *image_topic_out = image_topic;
  *info_from_out = info_from;
}

void Mapping::OnRawImage(const std_msgs::Header& header) {
  std::lock_guard<std::mutex> lock(watch_mutex_);
  last_image_frame_ = header.frame_id;
  last_raw_image_ = ros::WallTime::now();
  last_raw_image_stamp_ = header.stamp.toSec();
  ++raw_images_;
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

}  // namespace fdm
