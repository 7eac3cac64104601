// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// rostest checker of replay.test: collects what mapping_node (emulation),
// mapping_device (device-model backend) and depth_image_proc's
// point_cloud_xyz publish while the rendered bag plays, then checks
// counts, message contents, accuracy against the bag's ground-truth depth
// and that both backends produced identical depth.
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <cv_bridge/cv_bridge.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/image_encodings.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_msgs/TFMessage.h>

#include "fpga_depth_mapper/Keyframe.h"
#include "fpga_depth_mapper/MappingStats.h"
#include "lib/depth_evaluation.h"

namespace {

struct NodeOutputs {
  std::vector<sensor_msgs::ImageConstPtr> depth;
  std::vector<sensor_msgs::CameraInfoConstPtr> info;
  std::vector<sensor_msgs::ImageConstPtr> variance;
  std::vector<sensor_msgs::ImageConstPtr> color;
  std::vector<sensor_msgs::PointCloud2ConstPtr> points;
  std::vector<fpga_depth_mapper::KeyframeConstPtr> keyframes;
  std::vector<fpga_depth_mapper::MappingStatsConstPtr> stats;
};

struct Collected {
  std::mutex mutex;
  NodeOutputs emulation, device;
  std::vector<sensor_msgs::PointCloud2ConstPtr> xyz;
  std::vector<tf2_msgs::TFMessageConstPtr> tf_static;
  // From the bag.
  std::vector<ros::Time> frame_stamps;
  std::map<ros::Time, cv::Mat> gt_depth;
  std::string bag;
};
Collected g;

template <typename T>
void Subscribe(ros::NodeHandle& nh, std::vector<ros::Subscriber>* subs, const std::string& topic,
               std::vector<boost::shared_ptr<const T>>* out) {
  subs->push_back(nh.subscribe<T>(topic, 100, [out](const boost::shared_ptr<const T>& m) {
    std::lock_guard<std::mutex> lock(g.mutex);
    out->push_back(m);
  }));
}

void SubscribeNode(ros::NodeHandle& nh, std::vector<ros::Subscriber>* subs,
                   const std::string& node, NodeOutputs* out) {
  Subscribe(nh, subs, node + "/depth", &out->depth);
  Subscribe(nh, subs, node + "/camera_info", &out->info);
  Subscribe(nh, subs, node + "/depth_variance", &out->variance);
  Subscribe(nh, subs, node + "/depth_color", &out->color);
  Subscribe(nh, subs, node + "/points", &out->points);
  Subscribe(nh, subs, node + "/keyframe", &out->keyframes);
  Subscribe(nh, subs, node + "/stats", &out->stats);
}

void ReadBag(const std::string& file) {
  rosbag::Bag bag(file, rosbag::bagmode::Read);
  rosbag::View view(bag);
  for (const rosbag::MessageInstance& m : view) {
    if (m.getTopic() == "/camera/image_raw") {
      g.frame_stamps.push_back(m.instantiate<sensor_msgs::Image>()->header.stamp);
    } else if (m.getTopic() == "/camera/depth_gt") {
      auto d = m.instantiate<sensor_msgs::Image>();
      g.gt_depth[d->header.stamp] = cv_bridge::toCvCopy(d)->image;
    }
  }
}

// Last depth image per keyframe stamp: the keyframe's latest state.
std::map<ros::Time, cv::Mat> LastDepthPerKeyframe(const NodeOutputs& out) {
  std::map<ros::Time, cv::Mat> last;
  for (const auto& d : out.depth) last[d->header.stamp] = cv_bridge::toCvShare(d)->image;
  return last;
}

size_t UniqueFrames(const NodeOutputs& out) {
  std::set<ros::Time> stamps;
  for (const auto& s : out.stats) stamps.insert(s->header.stamp);
  return stamps.size();
}

TEST(Replay, DepthArrivesForNearlyEveryFrame) {
  const size_t frames = g.frame_stamps.size();
  ASSERT_GE(frames, 20u) << g.bag;
  EXPECT_GE(UniqueFrames(g.emulation), frames * 9 / 10) << "stats of processed frames";
  EXPECT_GE(g.emulation.depth.size(), frames * 9 / 10);
  EXPECT_GE(g.emulation.info.size(), g.emulation.depth.size() * 9 / 10);
  const std::set<ros::Time> bag_stamps(g.frame_stamps.begin(), g.frame_stamps.end());
  for (const auto& d : g.emulation.depth) {
    ASSERT_EQ(d->encoding, sensor_msgs::image_encodings::TYPE_32FC1);
    ASSERT_EQ(d->width, 320u);
    ASSERT_EQ(d->height, 240u);
    ASSERT_EQ(d->header.frame_id, "camera_optical");
    ASSERT_TRUE(bag_stamps.count(d->header.stamp)) << "depth stamp is not a keyframe image's";
  }
  for (const auto& i : g.emulation.info) {
    ASSERT_EQ(i->width, 320u);
    ASSERT_GT(i->K[0], 0);
    ASSERT_EQ(i->D.size(), 5u);
    for (double d : i->D) ASSERT_EQ(d, 0.0);
  }
  ASSERT_FALSE(g.emulation.variance.empty());
  EXPECT_EQ(g.emulation.variance.back()->encoding, sensor_msgs::image_encodings::TYPE_32FC1);
  ASSERT_FALSE(g.emulation.color.empty());
  EXPECT_EQ(g.emulation.color.back()->encoding, sensor_msgs::image_encodings::BGR8);
}

TEST(Replay, DepthAccuracyAgainstGroundTruth) {
  const auto last = LastDepthPerKeyframe(g.emulation);
  ASSERT_FALSE(last.empty());
  fdm::DepthErrorAccumulator pooled;
  for (const auto& [stamp, depth] : last) {
    auto gt = g.gt_depth.find(stamp);
    ASSERT_NE(gt, g.gt_depth.end()) << "no GT depth at keyframe stamp " << stamp;
    pooled.Add(depth, gt->second);
  }
  const fdm::DepthErrorStats s = pooled.Stats();
  std::printf("[replay_check] %zu keyframes: density %.3f, median rel. error %.4f, "
              "within 5%% %.3f, within 10%% %.3f\n",
              last.size(), s.density, s.median_rel_error, s.within5, s.within10);
  EXPECT_GT(s.density, 0.05);
  EXPECT_GE(s.within10, 0.95);
  EXPECT_LE(s.median_rel_error, 0.005);
}

TEST(Replay, PointsAreWellFormed) {
  ASSERT_FALSE(g.emulation.points.empty());
  const auto& cloud = *g.emulation.points.back();
  EXPECT_EQ(cloud.header.frame_id, "world");
  ASSERT_EQ(cloud.fields.size(), 5u);
  const char* names[] = {"x", "y", "z", "intensity", "variance"};
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(cloud.fields[i].name, names[i]);
    EXPECT_EQ(cloud.fields[i].datatype, sensor_msgs::PointField::FLOAT32);
  }
  EXPECT_GT(cloud.width * cloud.height, 500u);
  EXPECT_EQ(cloud.data.size(), static_cast<size_t>(cloud.row_step) * cloud.height);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), v(cloud, "variance"),
      in(cloud, "intensity");
  for (; x != x.end(); ++x, ++v, ++in) {
    ASSERT_TRUE(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]));
    ASSERT_GT(*v, 0.0f);
    ASSERT_GE(*in, 0.0f);
    ASSERT_LE(*in, 255.0f);
  }
}

TEST(Replay, KeyframesAreWellFormed) {
  ASSERT_FALSE(g.emulation.keyframes.empty());
  std::set<uint32_t> stats_ids;
  for (const auto& s : g.emulation.stats) stats_ids.insert(s->keyframe_id);
  for (const auto& k : g.emulation.keyframes) {
    ASSERT_EQ(k->width, 320u);
    ASSERT_EQ(k->height, 240u);
    ASSERT_EQ(k->inverse_depth.size(), 320u * 240u);
    ASSERT_EQ(k->inverse_depth_variance.size(), 320u * 240u);
    ASSERT_EQ(k->world_frame, "world");
    ASSERT_GT(k->fx, 0.0f);
    const auto& q = k->pose.orientation;
    ASSERT_NEAR(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w, 1.0, 1e-6);
    ASSERT_TRUE(stats_ids.count(k->id)) << "keyframe id " << k->id << " never in ~stats";
    uint32_t valid = 0;
    for (size_t i = 0; i < k->inverse_depth.size(); ++i) {
      const bool a = std::isfinite(k->inverse_depth[i]);
      ASSERT_EQ(a, std::isfinite(k->inverse_depth_variance[i]));
      valid += a ? 1 : 0;
    }
    ASSERT_EQ(valid, k->valid_points);
  }
  EXPECT_GT(g.emulation.keyframes.back()->valid_points, 1000u);
}

// config/mapping.rviz frames its view on <node>/first_keyframe: on
// /tf_static, in the world frame, at the first keyframe's pose.
TEST(Replay, TheViewFrameIsTheFirstKeyframe) {
  ASSERT_FALSE(g.emulation.keyframes.empty());
  const fpga_depth_mapper::Keyframe* first = nullptr;
  for (const auto& k : g.emulation.keyframes) {
    if (!first || k->id < first->id) first = k.get();
  }
  const geometry_msgs::TransformStamped* view = nullptr;
  for (const auto& m : g.tf_static) {
    for (const auto& t : m->transforms) {
      if (t.child_frame_id == "mapping_node/first_keyframe") view = &t;
    }
  }
  ASSERT_NE(view, nullptr) << "no mapping_node/first_keyframe on /tf_static ("
                           << g.tf_static.size() << " messages)";
  EXPECT_EQ(view->header.frame_id, "world");
  EXPECT_NEAR(view->transform.translation.x, first->pose.position.x, 1e-9);
  EXPECT_NEAR(view->transform.translation.y, first->pose.position.y, 1e-9);
  EXPECT_NEAR(view->transform.translation.z, first->pose.position.z, 1e-9);
  EXPECT_NEAR(std::abs(view->transform.rotation.x * first->pose.orientation.x +
                       view->transform.rotation.y * first->pose.orientation.y +
                       view->transform.rotation.z * first->pose.orientation.z +
                       view->transform.rotation.w * first->pose.orientation.w),
              1.0, 1e-9);
}

TEST(Replay, StatsAreWellFormed) {
  ASSERT_FALSE(g.emulation.stats.empty());
  size_t mapped = 0;
  for (const auto& s : g.emulation.stats) {
    ASSERT_FALSE(s->backend.empty());
    ASSERT_TRUE(std::isfinite(s->latency_ms));
    // ROS (sim) time: /clock advances in steps (100 Hz wall at play rate
    // 0.2: 2 ms) and arrives on its own connection, so "now" may trail the
    // stamp: by a few ms, by more when the player is descheduled on a loaded
    // machine (-12.7 ms seen at a load average of 12). Not wildly: 0.5 s
    // of wall time at this rate.
    ASSERT_GE(s->latency_ms, -100.0f);
    if (s->mapped) {
      ++mapped;
      ASSERT_GT(s->update_ms, 0.0f);
      ASSERT_GT(s->points_scanned, 0u);
    }
  }
  EXPECT_GE(mapped, g.emulation.stats.size() / 2);
  EXPECT_GT(g.emulation.stats.back()->valid_points, 1000u);
  EXPECT_EQ(g.emulation.stats.back()->fallbacks, 0u);
}

// The cycle simulation runs off the mapping thread (HardwareModelWorker):
// ~stats carry the latest figure with the stamp of the update it belongs
// to, a frame the node mapped before; with ~model_hardware_time false none.
TEST(Replay, ModelledHardwareTimeAppearsOnlyWhenEnabled) {
  ASSERT_FALSE(g.emulation.stats.empty());
  std::set<ros::Time> mapped;
  size_t with_figure = 0;
  for (const auto& s : g.emulation.stats) {
    if (s->mapped) mapped.insert(s->header.stamp);
    if (s->modelled_hw_ms <= 0) continue;
    ++with_figure;
    ASSERT_TRUE(std::isfinite(s->modelled_hw_ms));
    // 320x240 at 100 MHz: the slow path alone is 76800 points x 5 cycles.
    ASSERT_GT(s->modelled_hw_ms, 3.0f);
    ASSERT_TRUE(mapped.count(s->modelled_hw_stamp))
        << "frame " << s->header.stamp << ": modelled_hw_stamp " << s->modelled_hw_stamp
        << " is not a frame mapped so far";
    ASSERT_LE(s->modelled_hw_stamp, s->header.stamp);
  }
  EXPECT_GT(with_figure, 0u) << "no ~stats carried a modelled hardware time";
  EXPECT_GT(g.emulation.stats.back()->modelled_updates, 0u);
  ASSERT_FALSE(g.device.stats.empty());
  for (const auto& s : g.device.stats) {
    ASSERT_EQ(s->modelled_hw_ms, 0.0f) << "model_hardware_time false, frame " << s->header.stamp;
    ASSERT_EQ(s->modelled_updates, 0u);
  }
}

TEST(Replay, PointCloudXyzConsumesDepthAndCameraInfo) {
  ASSERT_FALSE(g.xyz.empty()) << "depth_image_proc/point_cloud_xyz published nothing";
  const auto& cloud = *g.xyz.back();
  EXPECT_EQ(cloud.width, 320u);
  EXPECT_EQ(cloud.height, 240u);
  // Its finite points are exactly the depth image's known pixels.
  const sensor_msgs::ImageConstPtr* depth = nullptr;
  for (const auto& d : g.emulation.depth) {
    if (d->header.stamp == cloud.header.stamp) depth = &d;
  }
  ASSERT_NE(depth, nullptr);
  sensor_msgs::PointCloud2ConstIterator<float> z(cloud, "z");
  size_t finite = 0;
  for (; z != z.end(); ++z) finite += std::isfinite(*z) ? 1 : 0;
  const cv::Mat d = cv_bridge::toCvShare(*depth)->image;
  size_t known = 0;
  for (int i = 0; i < d.rows * d.cols; ++i) known += std::isfinite(d.ptr<float>()[i]) ? 1 : 0;
  EXPECT_GT(known, 0u);
  // The last xyz cloud may belong to an earlier depth image of the same keyframe.
  EXPECT_NEAR(static_cast<double>(finite), static_cast<double>(known), 0.2 * known);
}

// Also: the cycle simulation on (emulation) or off (device model) changes no output.
TEST(Replay, DeviceModelGivesTheSameDepthAsEmulation) {
  ASSERT_FALSE(g.device.stats.empty()) << "mapping_device published no stats";
  ASSERT_FALSE(g.emulation.stats.empty());
  EXPECT_EQ(g.device.stats.back()->dropped_frames, 0u) << "drops make the comparison moot";
  EXPECT_EQ(g.emulation.stats.back()->dropped_frames, 0u) << "drops make the comparison moot";
  EXPECT_EQ(g.device.stats.back()->fallbacks, 0u);
  // Both processed the same frames (identical per-frame stats), so the n-th
  // depth image of a keyframe must be bitwise identical (NaN included).
  std::map<ros::Time, std::vector<sensor_msgs::ImageConstPtr>> emu, dev;
  for (const auto& d : g.emulation.depth) emu[d->header.stamp].push_back(d);
  for (const auto& d : g.device.depth) dev[d->header.stamp].push_back(d);
  ASSERT_EQ(emu.size(), dev.size()) << "different keyframes";
  size_t compared = 0;
  for (const auto& [stamp, list] : emu) {
    auto other = dev.find(stamp);
    ASSERT_NE(other, dev.end()) << "keyframe " << stamp << " only in the emulation";
    const size_t n = std::min(list.size(), other->second.size());
    EXPECT_GE(n + 1, std::max(list.size(), other->second.size()))
        << "keyframe " << stamp << ": " << list.size() << " vs " << other->second.size()
        << " depth images";
    for (size_t i = 0; i < n; ++i) {
      const sensor_msgs::Image& a = *list[i];
      const sensor_msgs::Image& b = *other->second[i];
      ASSERT_EQ(a.data.size(), b.data.size());
      ASSERT_TRUE(a.data == b.data) << "depth image " << i << " of keyframe " << stamp
                                    << " differs (of " << list.size() << " / "
                                    << other->second.size() << ")";
      ++compared;
    }
  }
  EXPECT_GE(compared, g.frame_stamps.size() * 9 / 10);
  // Same per-frame statistics, over the frames both received (rosbag play
  // may exit before its last message reached every subscriber).
  std::map<ros::Time, fpga_depth_mapper::MappingStatsConstPtr> dev_stats;
  for (const auto& s : g.device.stats) dev_stats[s->header.stamp] = s;
  size_t common = 0;
  for (const auto& a : g.emulation.stats) {
    auto it = dev_stats.find(a->header.stamp);
    if (it == dev_stats.end()) continue;
    const auto& b = *it->second;
    ++common;
    ASSERT_EQ(a->valid_points, b.valid_points) << "frame " << a->header.stamp;
    ASSERT_EQ(a->points_scanned, b.points_scanned) << "frame " << a->header.stamp;
    ASSERT_EQ(a->scan_steps, b.scan_steps) << "frame " << a->header.stamp;
    ASSERT_EQ(a->new_keyframe, b.new_keyframe) << "frame " << a->header.stamp;
  }
  EXPECT_GE(common, g.frame_stamps.size() * 9 / 10);
  bool device_backend = false;
  for (const auto& s : g.device.stats) device_backend |= s->backend.find("device") != std::string::npos;
  EXPECT_TRUE(device_backend) << "mapping_device's stats never name the device model";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "replay_check");
  ros::NodeHandle nh, pnh("~");
  if (!pnh.getParam("bag", g.bag)) {
    std::fprintf(stderr, "replay_check: ~bag not set\n");
    return 1;
  }
  ReadBag(g.bag);
  double timeout = 90;
  pnh.param("timeout", timeout, timeout);

  std::vector<ros::Subscriber> subs;
  SubscribeNode(nh, &subs, "/mapping_node", &g.emulation);
  SubscribeNode(nh, &subs, "/mapping_device", &g.device);
  Subscribe(nh, &subs, "/point_cloud_xyz/points", &g.xyz);
  Subscribe(nh, &subs, "/tf_static", &g.tf_static);

  ros::AsyncSpinner spinner(2);
  spinner.start();
  // Until both mappers have reported every frame, or went quiet after the bag.
  const ros::WallTime start = ros::WallTime::now();
  size_t last_count = 0;
  ros::WallTime last_change = start;
  while (ros::ok() && (ros::WallTime::now() - start).toSec() < timeout) {
    ros::WallDuration(0.2).sleep();
    std::lock_guard<std::mutex> lock(g.mutex);
    const size_t n = g.emulation.stats.size() + g.device.stats.size();
    if (n != last_count) {
      last_count = n;
      last_change = ros::WallTime::now();
    }
    if (g.emulation.stats.size() >= g.frame_stamps.size() &&
        g.device.stats.size() >= g.frame_stamps.size()) {
      break;
    }
    if (n > 0 && (ros::WallTime::now() - last_change).toSec() > 8.0) break;
  }
  ros::WallDuration(0.5).sleep();  // the last depth / xyz messages
  spinner.stop();
  std::printf("[replay_check] bag %zu frames; emulation: %zu stats, %zu depth, %zu points, "
              "%zu keyframe msgs; device-model: %zu stats, %zu depth; point_cloud_xyz: %zu\n",
              g.frame_stamps.size(), g.emulation.stats.size(), g.emulation.depth.size(),
              g.emulation.points.size(), g.emulation.keyframes.size(), g.device.stats.size(),
              g.device.depth.size(), g.xyz.size());
  return RUN_ALL_TESTS();
}
