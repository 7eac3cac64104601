// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#include "lib/bag_conversion.h"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <geometry_msgs/TransformStamped.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <opencv2/imgcodecs.hpp>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/image_encodings.h>
#include <tf2_msgs/TFMessage.h>

#include "cli.h"
#include "fpga_depth_mapper/dataset.h"
#include "fpga_depth_mapper/pose.h"

namespace fdm {

namespace {

[[noreturn]] void Fail(const std::string& where, const std::string& what) {
  throw BagConversionError(where + ": " + what);
}

std::string StripSlash(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

std::string StampText(const ros::Time& t) { return FormatTimestamp(t.toSec()); }

rosbag::compression::CompressionType ParseCompression(const std::string& name) {
  if (name == "none") return rosbag::compression::Uncompressed;
  if (name == "lz4") return rosbag::compression::LZ4;
  if (name == "bz2") return rosbag::compression::BZ2;
  throw BagOptionError("unknown compression '" + name + "' (expected none, lz4 or bz2)");
}

/// rosbag refuses record times below ros::TIME_MIN (0 s + 1 ns); a dataset
/// stamp of exactly 0 is recorded 1 ns later (the header keeps 0).
ros::Time RecordTime(const ros::Time& stamp) { return std::max(stamp, ros::TIME_MIN); }

}  // namespace

void AddTopicFlags(CLI::App& app, BagTopics* topics) {
  app.add_option("--frame-id", topics->frame_id, "camera optical frame")->type_name("F");
  app.add_option("--world-frame", topics->world_frame, "world frame")->type_name("W");
  app.add_option("--image-topic", topics->image, "image topic")->type_name("T");
  app.add_option("--camera-info-topic", topics->camera_info, "camera_info topic")->type_name("T");
  app.add_option("--depth-topic", topics->depth, "ground-truth depth topic")->type_name("T");
  app.add_option("--tf-topic", topics->tf, "tf topic")->type_name("T");
}

// ---- camera_info ---------------------------------------------------------

sensor_msgs::CameraInfo ToCameraInfo(const PinholeCamera& c) {
  c.Validate();
  sensor_msgs::CameraInfo info;
  info.width = static_cast<uint32_t>(c.width);
  info.height = static_cast<uint32_t>(c.height);
  info.distortion_model = "plumb_bob";
  const auto d = c.distortion.AsArray();
  info.D.assign(d.begin(), d.end());
  info.K = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx, 0, c.cx, 0, 0, c.fy, c.cy, 0, 0, 0, 1, 0};
  return info;
}

PinholeCamera FromCameraInfo(const sensor_msgs::CameraInfo& info) {
  const std::string where = "camera_info";
  PinholeCamera c;
  c.width = static_cast<int>(info.width);
  c.height = static_cast<int>(info.height);
  c.fx = info.K[0];
  c.cx = info.K[2];
  c.fy = info.K[4];
  c.cy = info.K[5];
  if (info.K[1] != 0 || info.K[3] != 0 || info.K[6] != 0 || info.K[7] != 0 || info.K[8] != 1) {
    std::ostringstream s;
    s << "K must be [fx 0 cx; 0 fy cy; 0 0 1], got [";
    for (size_t i = 0; i < 9; ++i) s << (i ? " " : "") << info.K[i];
    Fail(where, s.str() + "]");
  }
  const bool no_distortion =
      info.D.empty() || std::all_of(info.D.begin(), info.D.end(), [](double v) { return v == 0; });
  if (!no_distortion) {
    if (info.distortion_model != "plumb_bob") {
      Fail(where, "distortion model '" + info.distortion_model +
                      "' is not supported (only plumb_bob: k1 k2 p1 p2 k3)");
    }
    if (info.D.size() != 4 && info.D.size() != 5) {
      Fail(where, "plumb_bob needs 4 or 5 coefficients, got " + std::to_string(info.D.size()));
    }
    c.distortion.k1 = info.D[0];
    c.distortion.k2 = info.D[1];
    c.distortion.p1 = info.D[2];
    c.distortion.p2 = info.D[3];
    if (info.D.size() == 5) c.distortion.k3 = info.D[4];
  }
  try {
    c.Validate();
  } catch (const std::invalid_argument& e) {
    Fail(where, e.what());
  }
  return c;
}

// ---- TUM -> bag ----------------------------------------------------------

void ValidateBagCompression(const std::string& name) { ParseCompression(name); }

void ValidateBagImageFormat(const std::string& name) {
  if (name != "raw" && name != "jpeg" && name != "png") {
    throw BagOptionError("image format '" + name + "': expected raw, jpeg or png");
  }
}

namespace {

ConversionSummary WriteTumBag(const TumDataset& dataset, rosbag::Bag& bag,
                              const TumToBagOptions& options);

}  // namespace

void WriteBagAtomically(const std::string& bag_file, const std::string& compression,
                        const std::function<void(rosbag::Bag&)>& write) {
  const rosbag::compression::CompressionType type = ParseCompression(compression);
  // The bag is written under a temporary name and renamed when complete: a
  // failure (full disk, bad frame) leaves no valid-looking partial bag.
  const std::string temp = bag_file + ".tmp-" + std::to_string(::getpid());
  // rosbag's destructor closes the bag, and close() throws again on a full
  // disk, which would terminate the process: after a failed close the Bag
  // is left open (its temporary file removed) until the process ends.
  auto* bag = new rosbag::Bag;
  const auto discard = [&] {
    ::unlink(temp.c_str());
    try {
      bag->close();
      delete bag;
    } catch (const std::exception&) {
      // Deliberately not deleted (see above).
    }
  };
  try {
    try {
      bag->open(temp, rosbag::bagmode::Write);
      bag->setCompression(type);
    } catch (const rosbag::BagException& e) {
      Fail(bag_file, std::string("cannot open for writing: ") + e.what());
    }
    write(*bag);
    bag->close();
  } catch (const rosbag::BagException& e) {
    discard();
    Fail(bag_file, std::string("write failed: ") + e.what());
  } catch (...) {
    discard();
    throw;
  }
  delete bag;
  if (::rename(temp.c_str(), bag_file.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(temp.c_str());
    Fail(bag_file, "cannot rename the temporary bag into place: " + why);
  }
}

void OpenBagForReading(rosbag::Bag& bag, const std::string& bag_file) {
  try {
    bag.open(bag_file, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    Fail(bag_file, std::string("cannot open bag: ") + e.what());
  }
}

std::map<std::string, std::string> BagTopicTypes(const rosbag::Bag& bag) {
  std::map<std::string, std::string> types;
  rosbag::View all(bag);
  for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
  return types;
}

geometry_msgs::TransformStamped ToTransformStamped(const Pose& child_to_parent,
                                                   const ros::Time& stamp,
                                                   const std::string& parent,
                                                   const std::string& child) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const Eigen::Vector3d p = child_to_parent.translation();
  Eigen::Quaterniond q(child_to_parent.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();
  t.transform.translation.x = p.x();
  t.transform.translation.y = p.y();
  t.transform.translation.z = p.z();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  t.transform.rotation.w = q.w();
  return t;
}

ConversionSummary ConvertTumToBag(const std::string& dataset_dir, const std::string& bag_file,
                                  const TumToBagOptions& options) {
  ValidateBagCompression(options.compression);
  ValidateBagImageFormat(options.image_format);
  if (options.jpeg_quality < 1 || options.jpeg_quality > 100) {
    throw BagOptionError("jpeg quality " + std::to_string(options.jpeg_quality) +
                         ": expected 1..100");
  }
  DatasetOptions dataset_options;
  dataset_options.association_tolerance = options.association_tolerance;
  dataset_options.undistort = false;  // raw images; camera_info carries D
  const TumDataset dataset(dataset_dir, dataset_options);
  ConversionSummary summary;
  WriteBagAtomically(bag_file, options.compression,
                     [&](rosbag::Bag& bag) { summary = WriteTumBag(dataset, bag, options); });
  return summary;
}

namespace {

ConversionSummary WriteTumBag(const TumDataset& dataset, rosbag::Bag& bag,
                              const TumToBagOptions& options) {
  const PinholeCamera& camera = dataset.input_camera();
  const BagTopics& topics = options.topics;
  ConversionSummary summary;
  summary.skipped_no_pose = dataset.frames_without_pose();
  sensor_msgs::CameraInfo info = ToCameraInfo(camera);
  const auto& frames = dataset.frames();
  for (size_t i = 0; i < frames.size(); ++i) {
    const DatasetFrame& f = frames[i];
    std_msgs::Header header;
    header.seq = static_cast<uint32_t>(i);
    header.frame_id = topics.frame_id;
    try {
      header.stamp = ros::Time(f.timestamp);
    } catch (const std::exception& e) {
      Fail(f.image_path,
           "timestamp " + FormatTimestamp(f.timestamp) + " cannot be a ROS time: " + e.what());
    }
    const ros::Time record = RecordTime(header.stamp);

    const cv::Mat grey = dataset.LoadImage(i);
    if (options.image_format == "raw") {
      bag.write(topics.image, record, *cv_bridge::CvImage(header, "mono8", grey).toImageMsg());
    } else {
      sensor_msgs::CompressedImage c;
      c.header = header;
      c.format = "mono8; " + options.image_format + " compressed mono8";
      std::vector<int> params;
      if (options.image_format == "jpeg") params = {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality};
      if (!cv::imencode(options.image_format == "jpeg" ? ".jpg" : ".png", grey, c.data, params)) {
        Fail(f.image_path, "OpenCV cannot encode it as " + options.image_format);
      }
      bag.write(topics.image + "/compressed", record, c);
    }

    info.header = header;
    bag.write(topics.camera_info, record, info);

    if (options.write_poses) {
      tf2_msgs::TFMessage tf;
      tf.transforms.push_back(ToTransformStamped(f.camera_to_world, header.stamp,
                                                 topics.world_frame, topics.frame_id));
      tf.transforms.back().header.seq = header.seq;
      bag.write(topics.tf, record, tf);
    }

    if (options.write_depth && !f.depth_path.empty()) {
      const cv::Mat depth = dataset.LoadDepth(i);
      bag.write(topics.depth, record,
                *cv_bridge::CvImage(header, sensor_msgs::image_encodings::TYPE_32FC1, depth)
                     .toImageMsg());
      ++summary.depth_frames;
    }
    ++summary.frames;
    if (options.progress) options.progress(i + 1, frames.size());
  }
  return summary;
}

}  // namespace

// ---- bag -> TUM ----------------------------------------------------------

namespace {

struct PendingFrame {
  cv::Mat image;  ///< CV_8UC1
  cv::Mat depth;  ///< CV_32FC1 metres
  ros::Time stamp;
};

class TumFromBag {
 public:
  TumFromBag(const std::string& bag_file, const std::string& out_dir,
             const BagToTumOptions& options, const PinholeCamera& camera,
             std::map<uint64_t, Pose> poses, bool has_depth, size_t total_images)
      : bag_file_(bag_file),
        out_dir_(out_dir),
        options_(options),
        camera_(camera),
        poses_(std::move(poses)),
        has_depth_(has_depth),
        total_images_(total_images) {}

  void AddImage(const sensor_msgs::Image& msg) {
    cv::Mat grey = ToGrey(msg);
    CheckSize(grey, msg, options_.topics.image);
    ++images_seen_;
    Insert(msg.header.stamp).image = grey;
    MaybeFlush(msg.header.stamp);
    if (options_.progress) options_.progress(images_seen_, total_images_);
  }

  void AddDepth(const sensor_msgs::Image& msg) {
    cv::Mat depth = ToMetres(msg);
    CheckSize(depth, msg, options_.topics.depth);
    Insert(msg.header.stamp).depth = depth;
    MaybeFlush(msg.header.stamp);
  }

  ConversionSummary Finish() {
    while (!pending_.empty()) FlushOldest();
    if (summary_.frames == 0) {
      Fail(bag_file_, "none of the " + std::to_string(images_seen_) + " images on " +
                          options_.topics.image + " has a pose on " + options_.topics.tf + " (" +
                          options_.topics.world_frame + " -> " + options_.topics.frame_id +
                          ") at its stamp");
    }
    writer_->Close();
    return summary_;
  }

 private:
  PendingFrame& Insert(const ros::Time& stamp) {
    PendingFrame& p = pending_[stamp.toNSec()];
    p.stamp = stamp;
    return p;
  }

  /// A frame is written once it is complete (image, and depth if the bag has
  /// depth); frames older than a complete one are written as they are. At most
  /// kMaxPending frames wait (depth missing for an image, or vice versa).
  void MaybeFlush(const ros::Time& stamp) {
    const PendingFrame& p = pending_.at(stamp.toNSec());
    if (!p.image.empty() && (!has_depth_ || !p.depth.empty())) {
      while (!pending_.empty() && pending_.begin()->first <= stamp.toNSec()) FlushOldest();
    }
    while (pending_.size() > kMaxPending) FlushOldest();
  }

  void FlushOldest() {
    const PendingFrame p = std::move(pending_.begin()->second);
    const uint64_t ns = pending_.begin()->first;
    pending_.erase(pending_.begin());
    if (p.image.empty() || (any_written_ && ns <= last_written_ns_)) {
      ++summary_.skipped_other;  // depth without image, or a stamp out of order
      return;
    }
    const Pose* pose = LookupPose(ns);
    if (!pose) {
      ++summary_.skipped_no_pose;
      return;
    }
    cv::Mat depth = p.depth;
    if (!depth.empty()) {
      for (int y = 0; y < depth.rows; ++y) {
        float* d = depth.ptr<float>(y);
        for (int x = 0; x < depth.cols; ++x) {
          if (d[x] > kTumMaxDepth || d[x] < 0) {
            d[x] = std::numeric_limits<float>::quiet_NaN();
            ++summary_.depth_pixels_dropped;
          }
        }
      }
      ++summary_.depth_frames;
    }
    if (!writer_) {
      writer_ = std::make_unique<TumWriter>(out_dir_, camera_,
                                            "converted by bag_to_tum from " + bag_file_);
    }
    writer_->AddFrame(p.stamp.toSec(), p.image, *pose, depth);
    ++summary_.frames;
    any_written_ = true;
    last_written_ns_ = ns;
  }

  const Pose* LookupPose(uint64_t ns) const {
    auto it = poses_.lower_bound(ns);
    const Pose* best = nullptr;
    double best_dt = options_.pose_tolerance;
    auto consider = [&](std::map<uint64_t, Pose>::const_iterator c) {
      const double dt = std::abs(static_cast<double>(c->first) - static_cast<double>(ns)) * 1e-9;
      if (c->first == ns || dt <= best_dt) {
        best_dt = c->first == ns ? -1.0 : dt;
        best = &c->second;
      }
    };
    if (it != poses_.end()) consider(it);
    if (it != poses_.begin()) consider(std::prev(it));
    return best;
  }

  cv::Mat ToGrey(const sensor_msgs::Image& msg) const {
    namespace enc = sensor_msgs::image_encodings;
    try {
      if (msg.encoding == enc::MONO8 || msg.encoding == enc::TYPE_8UC1) {
        return cv_bridge::toCvCopy(msg)->image;
      }
      return cv_bridge::toCvCopy(msg, enc::MONO8)->image;
    } catch (const cv_bridge::Exception& e) {
      Fail(bag_file_, options_.topics.image + " at " + StampText(msg.header.stamp) +
                          ": cannot convert encoding '" + msg.encoding + "' to mono8: " + e.what());
    }
  }

  cv::Mat ToMetres(const sensor_msgs::Image& msg) const {
    namespace enc = sensor_msgs::image_encodings;
    cv::Mat depth;
    try {
      if (msg.encoding == enc::TYPE_32FC1) {
        depth = cv_bridge::toCvCopy(msg)->image;
      } else if (msg.encoding == enc::TYPE_16UC1 || msg.encoding == enc::MONO16) {
        const cv::Mat mm = cv_bridge::toCvCopy(msg)->image;
        mm.convertTo(depth, CV_32FC1, 1e-3);
        depth.setTo(std::numeric_limits<float>::quiet_NaN(), mm == 0);
      } else {
        Fail(bag_file_, options_.topics.depth + " at " + StampText(msg.header.stamp) +
                            ": depth encoding '" + msg.encoding +
                            "' is not supported (32FC1 metres or 16UC1 millimetres)");
      }
    } catch (const cv_bridge::Exception& e) {
      Fail(bag_file_,
           options_.topics.depth + " at " + StampText(msg.header.stamp) + ": " + e.what());
    }
    return depth;
  }

  void CheckSize(const cv::Mat& m, const sensor_msgs::Image& msg, const std::string& topic) const {
    if (m.cols != camera_.width || m.rows != camera_.height) {
      Fail(bag_file_, topic + " at " + StampText(msg.header.stamp) + ": image is " +
                          std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                          " but camera_info says " + std::to_string(camera_.width) + "x" +
                          std::to_string(camera_.height));
    }
  }

  static constexpr size_t kMaxPending = 64;
  std::string bag_file_, out_dir_;
  const BagToTumOptions& options_;
  PinholeCamera camera_;
  std::map<uint64_t, Pose> poses_;
  bool has_depth_;
  size_t total_images_, images_seen_ = 0;
  std::map<uint64_t, PendingFrame> pending_;
  std::unique_ptr<TumWriter> writer_;
  ConversionSummary summary_;
  bool any_written_ = false;
  uint64_t last_written_ns_ = 0;
};

bool SameCamera(const PinholeCamera& a, const PinholeCamera& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.distortion.AsArray() == b.distortion.AsArray();
}

}  // namespace

ConversionSummary ConvertBagToTum(const std::string& bag_file, const std::string& out_dir,
                                  const BagToTumOptions& options) {
  const BagTopics& topics = options.topics;
  rosbag::Bag bag;
  OpenBagForReading(bag, bag_file);
  const std::map<std::string, std::string> types = BagTopicTypes(bag);
  auto listing = [&] {
    std::string s;
    for (const auto& [topic, type] : types)
      s += (s.empty() ? "" : ", ") + topic + " [" + type + "]";
    return s.empty() ? std::string("none") : s;
  };
  auto require = [&](const std::string& topic, const std::string& type, const char* what) {
    auto it = types.find(topic);
    if (it == types.end()) {
      Fail(bag_file, std::string("no ") + what + " topic " + topic + " (" + type +
                         "); topics in the bag: " + listing());
    }
    if (it->second != type) {
      Fail(bag_file, std::string(what) + " topic " + topic + " has type " + it->second +
                         ", expected " + type);
    }
  };
  require(topics.image, "sensor_msgs/Image", "image");
  require(topics.camera_info, "sensor_msgs/CameraInfo", "camera_info");
  require(topics.tf, "tf2_msgs/TFMessage", "tf");
  const bool has_depth = options.read_depth && types.count(topics.depth) > 0;
  if (has_depth) require(topics.depth, "sensor_msgs/Image", "depth");

  // Pass 1: camera and poses (small messages).
  const std::string world = StripSlash(topics.world_frame);
  const std::string child = StripSlash(topics.frame_id);
  std::unique_ptr<PinholeCamera> camera;
  std::map<uint64_t, Pose> poses;
  std::set<std::string> seen_pairs;
  {
    rosbag::View view(bag,
                      rosbag::TopicQuery(std::vector<std::string>{topics.camera_info, topics.tf}));
    for (const rosbag::MessageInstance& m : view) {
      if (m.getTopic() == topics.camera_info) {
        const auto info = m.instantiate<sensor_msgs::CameraInfo>();
        if (!info) continue;
        PinholeCamera c;
        try {
          c = FromCameraInfo(*info);
        } catch (const BagConversionError& e) {
          Fail(bag_file,
               topics.camera_info + " at " + StampText(info->header.stamp) + ": " + e.what());
        }
        if (!camera) {
          camera = std::make_unique<PinholeCamera>(c);
        } else if (!SameCamera(*camera, c)) {
          Fail(bag_file, topics.camera_info + " at " + StampText(info->header.stamp) +
                             ": camera changes from " + camera->ToString() + " to " + c.ToString() +
                             "; a TUM folder holds one camera");
        }
        continue;
      }
      const auto tf = m.instantiate<tf2_msgs::TFMessage>();
      if (!tf) continue;
      for (const geometry_msgs::TransformStamped& t : tf->transforms) {
        const std::string parent = StripSlash(t.header.frame_id);
        const std::string frame = StripSlash(t.child_frame_id);
        if (parent != world || frame != child) {
          if (seen_pairs.size() < 20) seen_pairs.insert(parent + " -> " + frame);
          continue;
        }
        const auto& tr = t.transform.translation;
        const auto& q = t.transform.rotation;
        try {
          poses[t.header.stamp.toNSec()] =
              PoseFromTranslationQuaternion(tr.x, tr.y, tr.z, q.x, q.y, q.z, q.w);
        } catch (const std::invalid_argument& e) {
          Fail(bag_file, topics.tf + " " + world + " -> " + child + " at " +
                             StampText(t.header.stamp) + ": " + e.what());
        }
      }
    }
  }
  if (!camera) Fail(bag_file, "camera_info topic " + topics.camera_info + " has no messages");
  if (poses.empty()) {
    std::string pairs;
    for (const std::string& p : seen_pairs) pairs += (pairs.empty() ? "" : ", ") + p;
    Fail(bag_file, "no transform " + world + " -> " + child + " on " + topics.tf +
                       " (only a direct transform is looked up); transforms seen: " +
                       (pairs.empty() ? std::string("none") : pairs));
  }

  // Pass 2: images and depth, in record order.
  size_t total_images = 0;
  {
    rosbag::View images(bag, rosbag::TopicQuery(topics.image));
    total_images = images.size();
  }
  TumFromBag writer(bag_file, out_dir, options, *camera, std::move(poses), has_depth, total_images);
  std::vector<std::string> wanted = {topics.image};
  if (has_depth) wanted.push_back(topics.depth);
  rosbag::View view(bag, rosbag::TopicQuery(wanted));
  for (const rosbag::MessageInstance& m : view) {
    const auto msg = m.instantiate<sensor_msgs::Image>();
    if (!msg) continue;
    if (m.getTopic() == topics.image) {
      writer.AddImage(*msg);
    } else {
      writer.AddDepth(*msg);
    }
  }
  ConversionSummary summary = writer.Finish();
  bag.close();
  return summary;
}

}  // namespace fdm
