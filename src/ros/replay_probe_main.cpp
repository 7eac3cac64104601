// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// replay_probe: the measuring end of scripts/replay_latency.py. A C++
// subscriber, as a robot's consumers are (depth_image_proc, rviz), so that
// the measurement costs the machine what a real consumer costs and not what
// a Python listener does (rospy took 60-80 % of a core for depth and points
// at 30 fps, BENCHMARKS.md item 4).
//
// Subscribes without deserialization (topic_tools::ShapeShifter) to the
// image topic and to the node's outputs (every topic under --node as it
// appears on the master, or those of --outputs), takes ~stats typed
// (fpga_depth_mapper/MappingStats) and, with --pose, ~pose typed
// (geometry_msgs/PoseStamped, for the TUM trajectory). Writes one
// tab-separated line per received message to --out (format below), flushed
// every second and at the end; SIGINT and SIGTERM end it cleanly: the spinner
// is stopped, the file flushed and closed with an "end" line, exit code 0.
//
// File: "#" comment lines; "fields KIND NAME..." lines name the columns of
// each kind of record; "ready" once subscribed; then records in arrival
// order (one spinner thread); "end" last. wall is CLOCK_MONOTONIC in seconds
// (Python's time.monotonic), stamp_ns the header stamp read from the
// serialized bytes (seq, secs, nsecs: the first field of every message with
// a std_msgs/Header), md5 (with --digest) the MD5 of the serialized bytes
// after the header's seq (the publisher's counter), "-" without.
//
// usage: replay_probe --out FILE [--node /mapping_node] [--image /camera/image_raw]
//                     [--outputs all|none|NAME,...] [--digest] [--pose]
#include <malloc.h>
#include <openssl/evp.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <iostream>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <topic_tools/shape_shifter.h>

#include "fpga_depth_mapper/MappingStats.h"

namespace {

// The only state a signal handler may touch (async-signal-safe).
volatile std::sig_atomic_t g_stop_requested = 0;

void OnStopSignal(int) { g_stop_requested = 1; }

struct ProbeOptions {
  std::string out;
  std::string node = "/mapping_node";
  std::string image = "/camera/image_raw";
  std::string outputs = "all";  // all | none | comma-separated names under node
  bool digest = false;
  bool pose = false;

  // The full topic names of --outputs; empty with "all" (every topic under
  // node) and "none".
  std::set<std::string> WantedTopics() const {
    std::set<std::string> wanted;
    if (outputs == "all" || outputs == "none") return wanted;
    std::stringstream s(outputs);
    std::string name;
    while (std::getline(s, name, ',')) {
      const size_t b = name.find_first_not_of(" \t");
      if (b == std::string::npos) continue;
      name = name.substr(b, name.find_last_not_of(" \t") - b + 1);
      wanted.insert(node + "/" + name);
    }
    if (wanted.empty()) throw std::invalid_argument("--outputs '" + outputs + "' names no topic");
    return wanted;
  }
};

double MonotonicSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The header stamp (ns) of serialized bytes whose first field is a
// std_msgs/Header: uint32 seq, uint32 secs, uint32 nsecs, little endian.
uint64_t HeaderStampNs(const uint8_t* data, size_t size) {
  if (size < 12) return 0;
  uint32_t secs = 0, nsecs = 0;
  std::memcpy(&secs, data + 4, 4);
  std::memcpy(&nsecs, data + 8, 4);
  return static_cast<uint64_t>(secs) * 1000000000ull + nsecs;
}

std::string Md5Hex(const uint8_t* data, size_t size) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_Digest(data, size, md, &len, EVP_md5(), nullptr) != 1) {
    throw std::runtime_error("EVP_Digest(md5) failed");
  }
  static const char kHex[] = "0123456789abcdef";
  std::string hex(2 * len, '0');
  for (unsigned int i = 0; i < len; ++i) {
    hex[2 * i] = kHex[md[i] >> 4];
    hex[2 * i + 1] = kHex[md[i] & 15];
  }
  return hex;
}

// Records to the file; every callback runs on the one spinner thread, the
// main thread only flushes (stdio locks the FILE).
class Probe {
 public:
  Probe(const ProbeOptions& options, ros::NodeHandle& nh)
      : options_(options), wanted_(options.WantedTopics()), nh_(nh) {
    file_ = std::fopen(options_.out.c_str(), "w");
    if (!file_) throw std::runtime_error("cannot write " + options_.out + ": " + std::strerror(errno));
    std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
    std::fprintf(file_,
                 "# replay_probe: image %s, node %s, outputs %s, digest %d, pose %d\n"
                 "fields\timage\tstamp_ns\twall\tbytes\tmd5\n"
                 "fields\toutput\ttopic\tstamp_ns\twall\tbytes\tmd5\n"
                 "fields\tstats\tstamp_ns\twall\tmapped\tnew_keyframe\tpose_outcome\tlatency_ms"
                 "\tinput_ms\tpose_ms\tframe_ms\tupdate_ms\toutput_ms\tpublish_ms\tmodelled_hw_ms"
                 "\tmodelled_updates\tunmodelled_updates\ttracking_ran\ttracking_ms\tdropped_frames\n"
                 "fields\tpose\tstamp_ns\twall\ttx\tty\ttz\tqx\tqy\tqz\tqw\n",
                 options_.image.c_str(), options_.node.c_str(), options_.outputs.c_str(),
                 options_.digest ? 1 : 0, options_.pose ? 1 : 0);
    const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
    subscribers_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
        options_.image, 100,
        boost::function<void(const topic_tools::ShapeShifter::ConstPtr&)>(
            [this](const topic_tools::ShapeShifter::ConstPtr& m) { OnRaw(*m, "image", ""); }),
        ros::VoidConstPtr(), hints));
    subscribed_.insert(options_.image);
    if (!options_.node.empty()) {
      const std::string stats = options_.node + "/stats";
      subscribers_.push_back(nh_.subscribe(stats, 100, &Probe::OnStats, this, hints));
      subscribed_.insert(stats);
      // With --pose and pose not among the outputs, a typed subscriber of
      // its own (an output pose is recorded from its raw bytes, below).
      const std::string pose = options_.node + "/pose";
      if (options_.pose && !Wanted(pose)) {
        subscribers_.push_back(nh_.subscribe(pose, 100, &Probe::OnPose, this, hints));
        subscribed_.insert(pose);
      }
    }
    std::fprintf(file_, "ready\n");
    std::fflush(file_);
  }

  ~Probe() {
    if (file_) std::fclose(file_);
  }

  // Subscribes to the node's outputs that appeared on the master since the
  // last call (main thread; roscpp's subscribe is thread-safe).
  void Discover() {
    if (options_.node.empty() || options_.outputs == "none") return;
    ros::master::V_TopicInfo topics;
    if (!ros::master::getTopics(topics)) return;  // master going down at the end
    const std::string prefix = options_.node + "/";
    for (const ros::master::TopicInfo& t : topics) {
      if (t.name.compare(0, prefix.size(), prefix) != 0 || subscribed_.count(t.name)) continue;
      if (!Wanted(t.name)) continue;
      subscribed_.insert(t.name);
      const std::string topic = t.name;
      const bool pose = options_.pose && topic == prefix + "pose";
      subscribers_.push_back(nh_.subscribe<topic_tools::ShapeShifter>(
          topic, 10,
          boost::function<void(const topic_tools::ShapeShifter::ConstPtr&)>(
              [this, topic, pose](const topic_tools::ShapeShifter::ConstPtr& m) {
                OnRaw(*m, "output", topic);
                if (pose) OnPose(m->instantiate<geometry_msgs::PoseStamped>());
              }),
          ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay()));
    }
  }

  void Flush() { std::fflush(file_); }

  // After the spinner has stopped: no callback runs any more.
  void Finish() {
    for (ros::Subscriber& s : subscribers_) s.shutdown();
    std::fprintf(file_, "end\t%llu\n", static_cast<unsigned long long>(records_));
    if (std::fclose(file_) != 0) {
      file_ = nullptr;
      throw std::runtime_error("cannot write " + options_.out + ": " + std::strerror(errno));
    }
    file_ = nullptr;
  }

 private:
  bool Wanted(const std::string& topic) const {
    if (options_.outputs == "none") return false;
    return wanted_.empty() || wanted_.count(topic) > 0;
  }

  void OnRaw(const topic_tools::ShapeShifter& m, const char* kind, const std::string& topic) {
    const double wall = MonotonicSeconds();
    const uint32_t size = m.size();
    buffer_.resize(size);
    ros::serialization::OStream stream(buffer_.data(), size);
    m.write(stream);
    const uint64_t stamp = HeaderStampNs(buffer_.data(), size);
    const std::string md5 =
        options_.digest && size >= 12 ? Md5Hex(buffer_.data() + 4, size - 4) : std::string("-");
    if (topic.empty()) {
      std::fprintf(file_, "%s\t%llu\t%.6f\t%u\t%s\n", kind, static_cast<unsigned long long>(stamp),
                   wall, size, md5.c_str());
    } else {
      std::fprintf(file_, "%s\t%s\t%llu\t%.6f\t%u\t%s\n", kind, topic.c_str(),
                   static_cast<unsigned long long>(stamp), wall, size, md5.c_str());
    }
    ++records_;
  }

  void OnStats(const fpga_depth_mapper::MappingStats::ConstPtr& m) {
    const double wall = MonotonicSeconds();
    std::fprintf(file_,
                 "stats\t%llu\t%.6f\t%d\t%d\t%s\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g\t%.9g"
                 "\t%llu\t%llu\t%d\t%.9g\t%llu\n",
                 static_cast<unsigned long long>(m->header.stamp.toNSec()), wall, m->mapped ? 1 : 0,
                 m->new_keyframe ? 1 : 0, m->pose_outcome.empty() ? "-" : m->pose_outcome.c_str(),
                 m->latency_ms, m->input_ms, m->pose_ms, m->frame_ms, m->update_ms, m->output_ms,
                 m->publish_ms, m->modelled_hw_ms, static_cast<unsigned long long>(m->modelled_updates),
                 static_cast<unsigned long long>(m->unmodelled_updates), m->tracking_ran ? 1 : 0,
                 m->tracking_ms, static_cast<unsigned long long>(m->dropped_frames));
    ++records_;
  }

  void OnPose(const geometry_msgs::PoseStamped::ConstPtr& m) {
    if (!m) return;
    const double wall = MonotonicSeconds();
    const auto& p = m->pose.position;
    const auto& q = m->pose.orientation;
    std::fprintf(file_, "pose\t%llu\t%.6f\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\t%.17g\n",
                 static_cast<unsigned long long>(m->header.stamp.toNSec()), wall, p.x, p.y, p.z,
                 q.x, q.y, q.z, q.w);
    ++records_;
  }

  const ProbeOptions options_;
  const std::set<std::string> wanted_;
  ros::NodeHandle& nh_;
  std::FILE* file_ = nullptr;
  std::vector<ros::Subscriber> subscribers_;
  std::set<std::string> subscribed_;  // main thread only
  std::vector<uint8_t> buffer_;       // spinner thread only: one message's bytes
  uint64_t records_ = 0;              // spinner thread, read after it stopped
};

}  // namespace

int main(int argc, char** argv) {
  // Each message is a fresh buffer of megabytes in roscpp (and one more in
  // ShapeShifter): glibc would map and unmap each one and fault its pages
  // in again. Keep them in the heap for reuse (as mapping_node does).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  ros::init(argc, argv, "replay_probe",
            ros::init_options::AnonymousName | ros::init_options::NoSigintHandler);
  ProbeOptions options;
  CLI::App app{"replay_probe: records the image topic and a node's outputs (replay_latency.py)"};
  app.add_option("--out", options.out, "file of the records")->required();
  app.add_option("--node", options.node, "the node's name: its outputs are NODE/NAME");
  app.add_option("--image", options.image, "the image topic the node maps");
  app.add_option("--outputs", options.outputs,
                 "outputs besides stats: all, none or comma-separated names under NODE");
  app.add_flag("--digest", options.digest, "MD5 of each message's bytes after the header's seq");
  app.add_flag("--pose", options.pose, "record NODE/pose (PoseStamped) for a trajectory");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::ParseError& e) {
    // CLI11's own exit code (e.g. 106) and message named no flag: exit 2,
    // naming the unknown argument first (the likelier mistake).
    const std::vector<std::string> unknown = app.remaining();
    std::cerr << "replay_probe: "
              << (unknown.empty() ? std::string(e.what())
                                  : "unknown argument '" + unknown.front() + "'")
              << "\n" << app.help();
    return 2;
  }

  std::signal(SIGINT, OnStopSignal);
  std::signal(SIGTERM, OnStopSignal);
  // getTopics retries for ever by default: when the master is gone (the
  // launch has ended) it would hold the main loop and the stop request.
  ros::master::setRetryTimeout(ros::WallDuration(1.0));
  try {
    ros::NodeHandle nh;
    Probe probe(options, nh);
    ros::AsyncSpinner spinner(1);
    spinner.start();
    auto next_flush = std::chrono::steady_clock::now();
    auto next_discover = next_flush;
    while (!g_stop_requested && ros::ok()) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_discover) {
        probe.Discover();
        next_discover = now + std::chrono::milliseconds(200);
      }
      if (now >= next_flush) {
        probe.Flush();
        next_flush = now + std::chrono::seconds(1);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    spinner.stop();  // joins: no callback from here on
    probe.Finish();
  } catch (const std::exception& e) {
    // On stderr as well: after a SIGTERM, rosconsole may no longer print.
    std::fprintf(stderr, "replay_probe: %s\n", e.what());
    ROS_FATAL("replay_probe: %s", e.what());
    return 1;
  }
  ros::shutdown();
  return 0;
}
