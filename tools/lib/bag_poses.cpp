// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/bag_poses.h"

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <sstream>

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <tf2_msgs/TFMessage.h>

#include "fpga_depth_mapper/dataset.h"

namespace fdm {

namespace {

namespace fs = std::filesystem;

constexpr const char* kImageType = "sensor_msgs/Image";
constexpr const char* kCompressedType = "sensor_msgs/CompressedImage";
constexpr const char* kCameraInfoType = "sensor_msgs/CameraInfo";
constexpr const char* kTfType = "tf2_msgs/TFMessage";
constexpr const char* kTfStaticTopic = "/tf_static";

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw BagConversionError(where + ": " + what);
}

std::string StripSlash(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}


/// image_transport's camera_info beside an image topic.
std::string CameraInfoBeside(const std::string& image_topic) {
  const size_t slash = image_topic.rfind('/');
  return (slash == std::string::npos ? std::string() : image_topic.substr(0, slash + 1)) +
         "camera_info";
}

/// The header of an image message (raw or compressed), or null.
std::unique_ptr<std_msgs::Header> ImageHeader(const rosbag::MessageInstance& m) {
  if (const auto raw = m.instantiate<sensor_msgs::Image>()) {
    return std::make_unique<std_msgs::Header>(raw->header);
  }
  if (const auto compressed = m.instantiate<sensor_msgs::CompressedImage>()) {
    return std::make_unique<std_msgs::Header>(compressed->header);
  }
  return nullptr;
}

bool SameFile(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(b, ec) && fs::equivalent(a, b, ec)) return true;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

std::vector<euroc::BodyState> ReadGroundTruthPoses(const std::string& file,
                                                   GroundTruthFormat format) {
  std::vector<euroc::BodyState> samples;
  if (format == GroundTruthFormat::kEuroc) {
    samples = euroc::ReadGroundTruth(file);
  } else {
    for (const TimedPose& p : ReadTrajectory(file)) {
      euroc::BodyState s;
      s.stamp_ns = std::llround(p.timestamp * 1e9);
      s.body_to_world = p.camera_to_world;
      samples.push_back(s);
    }
  }
  if (samples.empty()) {
    throw DatasetError(file + ": no poses listed (an empty " +
                       (format == GroundTruthFormat::kEuroc ? "EuRoC data.csv" : "TUM file") +
                       ")");
  }
  return samples;
}

AddPosesSummary AddPosesToBag(const std::string& in_bag, const std::string& out_bag,
                              const AddPosesOptions& options) {
  ValidateBagCompression(options.compression);
  if (!(options.max_gap >= 0) || !std::isfinite(options.max_gap)) {
    throw BagOptionError("max gap " + std::to_string(options.max_gap) + ": expected >= 0 s");
  }
  if (options.world_frame.empty()) throw BagOptionError("world frame: empty");
  if (SameFile(in_bag, out_bag)) {
    throw BagOptionError("output " + out_bag + " is the input bag: write a new bag (the input " +
                         "is never written)");
  }
  if (options.format == GroundTruthFormat::kTum && !options.sensor_yaml.empty()) {
    throw BagOptionError("a sensor.yaml goes with EuRoC ground truth (TUM poses are already "
                         "the camera's)");
  }
  const std::vector<euroc::BodyState> samples =
      ReadGroundTruthPoses(options.groundtruth, options.format);
  std::unique_ptr<euroc::CameraSensor> sensor;
  if (!options.sensor_yaml.empty()) {
    sensor = std::make_unique<euroc::CameraSensor>(euroc::ReadCameraSensor(options.sensor_yaml));
  }
  const Pose camera_to_body = sensor ? sensor->camera_to_body : Pose::Identity();
  const int64_t max_gap_ns = std::llround(options.max_gap * 1e9);

  rosbag::Bag bag;
  OpenBagForReading(bag, in_bag);
  const std::map<std::string, std::string> types = BagTopicTypes(bag);
  AddPosesSummary summary;
  summary.groundtruth_start = euroc::NanosecondsToSeconds(samples.front().stamp_ns);
  summary.groundtruth_end = euroc::NanosecondsToSeconds(samples.back().stamp_ns);

  // The image topic.
  summary.image_topic = options.image_topic;
  if (summary.image_topic.empty()) {
    std::vector<std::string> images;
    for (const auto& [topic, type] : types) {
      if (type == kImageType || type == kCompressedType) images.push_back(topic);
    }
    if (images.size() != 1) {
      std::string list;
      for (const std::string& t : images) list += (list.empty() ? "" : ", ") + t;
      Fail(in_bag, images.empty()
                       ? std::string("no image topic (sensor_msgs/Image or CompressedImage)")
                       : "several image topics (" + list + "): choose one with --image-topic");
    }
    summary.image_topic = images.front();
  }
  {
    auto it = types.find(summary.image_topic);
    if (it == types.end()) Fail(in_bag, "no topic " + summary.image_topic);
    if (it->second != kImageType && it->second != kCompressedType) {
      Fail(in_bag, "topic " + summary.image_topic + " has type " + it->second +
                       ", expected sensor_msgs/Image or sensor_msgs/CompressedImage");
    }
  }
  for (const std::string& topic : {options.tf_topic, std::string(kTfStaticTopic)}) {
    auto it = types.find(topic);
    if (it != types.end() && it->second != kTfType && it->second != "tf/tfMessage") {
      Fail(in_bag, "tf topic " + topic + " has type " + it->second + ", expected " + kTfType);
    }
  }

  // The child frame: the option, or the images' frame_id.
  summary.frame_id = StripSlash(options.frame_id);
  std::string image_frame;
  {
    rosbag::View images(bag, rosbag::TopicQuery(summary.image_topic));
    summary.images = images.size();
    if (summary.images == 0) Fail(in_bag, "image topic " + summary.image_topic + " is empty");
    const auto header = ImageHeader(*images.begin());
    if (!header) Fail(in_bag, "cannot read the first image on " + summary.image_topic);
    image_frame = StripSlash(header->frame_id);
  }
  if (summary.frame_id.empty()) {
    if (image_frame.empty()) {
      Fail(in_bag, "the images on " + summary.image_topic +
                       " have no header.frame_id: name the camera frame with --frame-id");
    }
    summary.frame_id = image_frame;
  }
  const std::string world = StripSlash(options.world_frame);
  if (world == summary.frame_id) {
    throw BagOptionError("world frame and child frame are both '" + world + "'");
  }

  // Transforms that already give the child frame a parent.
  auto gives_parent = [&](const geometry_msgs::TransformStamped& t) {
    return StripSlash(t.child_frame_id) == summary.frame_id;
  };
  {
    rosbag::View tf(bag, rosbag::TopicQuery(std::vector<std::string>{options.tf_topic,
                                                                      kTfStaticTopic}));
    for (const rosbag::MessageInstance& m : tf) {
      const auto msg = m.instantiate<tf2_msgs::TFMessage>();
      if (!msg) continue;
      for (const geometry_msgs::TransformStamped& t : msg->transforms) {
        if (!gives_parent(t) || options.replace_existing) continue;
        Fail(in_bag, m.getTopic() + " already has " + StripSlash(t.header.frame_id) + " -> " +
                         summary.frame_id + " (at " + FormatTimestamp(t.header.stamp.toSec()) +
                         "): a second parent of " + summary.frame_id +
                         " breaks tf; drop those with --replace, or choose another --frame-id");
      }
    }
  }

  // camera_info from sensor.yaml when the bag has none.
  summary.camera_info_topic =
      options.camera_info_topic.empty() ? CameraInfoBeside(summary.image_topic)
                                        : options.camera_info_topic;
  const bool write_info = sensor && types.count(summary.camera_info_topic) == 0;
  if (!write_info) summary.camera_info_topic.clear();
  sensor_msgs::CameraInfo info;
  if (write_info) info = ToCameraInfo(sensor->camera);

  bool first_image = true;
  WriteBagAtomically(out_bag, options.compression, [&](rosbag::Bag& out) {
    rosbag::View view(bag);
    const size_t total = view.size();
    size_t done = 0;
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      if (options.replace_existing && (topic == options.tf_topic || topic == kTfStaticTopic)) {
        const auto msg = m.instantiate<tf2_msgs::TFMessage>();
        if (msg) {
          tf2_msgs::TFMessage kept;
          for (const auto& t : msg->transforms) {
            if (gives_parent(t)) {
              ++summary.replaced;
            } else {
              kept.transforms.push_back(t);
            }
          }
          if (kept.transforms.size() != msg->transforms.size()) {
            if (!kept.transforms.empty()) out.write(topic, m.getTime(), kept);
            ++summary.messages;
            if (options.progress) options.progress(++done, total);
            continue;
          }
        }
      }
      if (topic == summary.image_topic) {
        const auto header = ImageHeader(m);
        if (!header) Fail(in_bag, "cannot read an image on " + topic);
        const int64_t ns = static_cast<int64_t>(header->stamp.toNSec());
        const double s = header->stamp.toSec();
        if (first_image) summary.images_start = s;
        summary.images_start = std::min(summary.images_start, s);
        summary.images_end = first_image ? s : std::max(summary.images_end, s);
        first_image = false;
        if (options.frame_id.empty() && StripSlash(header->frame_id) != summary.frame_id) {
          Fail(in_bag, topic + " at " + FormatTimestamp(s) + ": frame_id '" + header->frame_id +
                           "' after '" + summary.frame_id +
                           "' on earlier images: name one frame with --frame-id");
        }
        Pose tracked_to_world;
        if (ns < samples.front().stamp_ns) {
          ++summary.before_start;
        } else if (ns > samples.back().stamp_ns) {
          ++summary.after_end;
        } else if (!euroc::InterpolateBodyPose(samples, ns, max_gap_ns, &tracked_to_world)) {
          ++summary.in_gap;
        } else {
          tf2_msgs::TFMessage tf;
          tf.transforms.push_back(ToTransformStamped(tracked_to_world * camera_to_body,
                                                     header->stamp, world, summary.frame_id));
          out.write(options.tf_topic, m.getTime(), tf);
          ++summary.poses;
        }
        if (write_info) {
          info.header = *header;
          out.write(summary.camera_info_topic, m.getTime(), info);
          ++summary.camera_infos;
        }
      }
      out.write(topic, m.getTime(), m, m.getConnectionHeader());
      ++summary.messages;
      if (options.progress) options.progress(++done, total);
    }
    if (summary.poses == 0) {
      std::ostringstream s;
      s << "none of the " << summary.images << " images on " << summary.image_topic
        << " (stamps " << FormatTimestamp(summary.images_start) << " .. "
        << FormatTimestamp(summary.images_end) << " s) has a pose in " << options.groundtruth
        << " (" << FormatTimestamp(summary.groundtruth_start) << " .. "
        << FormatTimestamp(summary.groundtruth_end) << " s; " << summary.before_start
        << " images before it, " << summary.after_end << " after, " << summary.in_gap
        << " in gaps wider than " << options.max_gap
        << " s): are the bag and the file on the same clock?";
      Fail(in_bag, s.str());
    }
  });
  bag.close();
  return summary;
}

}  // namespace fdm
