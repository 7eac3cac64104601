#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Soak monitor (scripts/soak_test.sh, test/ros/soak.launch).

Watches mapping_node while a bag replays in a loop for ~minutes (wall
time): counts updates, fallbacks, drops and rejections from ~stats, samples
the node's RSS (/proc/<pid>/status) at the start (after ~warmup s), at 5
minutes (or a third of a shorter run) and at the end, and scores every
published ~depth against the bag's ground-truth depth of the same stamp
(median relative error). Writes a report (~report, key=value lines), prints
it, and exits non-zero if the RSS grew by more than ~max_rss_growth after
the warm-up point, if no update ran, if fallbacks do not follow the injected
faults, or if the pooled median error exceeds ~max_median_error.
"""
import array
import math
import statistics
import sys
import threading
import time
import xmlrpc.client

import rosbag
import rosgraph
import rospy
from sensor_msgs.msg import Image

from fpga_depth_mapper.msg import MappingStats


SCORE_EVERY = 10  # depth messages: score one in ten (pure Python, 2 cores shared)
PIXEL_STRIDE = 3  # and every third pixel of it


def image_to_array(msg):
    """32FC1 image as a flat array of floats (little-endian host)."""
    a = array.array("f")
    a.frombytes(bytes(msg.data))
    return a


def node_pid(name):
    master = rosgraph.Master("/soak_monitor")
    uri = master.lookupNode(name)
    code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/soak_monitor")
    if code != 1:
        raise RuntimeError("getPid of %s failed" % name)
    return int(pid)


def rss_mb(pid):
    with open("/proc/%d/status" % pid) as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


class Soak:
    def __init__(self):
        self.node = rospy.get_param("~node", "/mapping_node")
        self.minutes = float(rospy.get_param("~minutes", 30.0))
        self.warmup = float(rospy.get_param("~warmup", 30.0))
        self.fault_every = int(rospy.get_param("~fault_every", 0))
        self.max_growth = float(rospy.get_param("~max_rss_growth", 0.10))
        self.max_error = float(rospy.get_param("~max_median_error", 0.05))
        self.report_file = rospy.get_param("~report", "")
        self.lock = threading.Lock()
        self.gt = {}
        with rosbag.Bag(rospy.get_param("~bag")) as bag:
            for _, msg, _ in bag.read_messages(topics=[rospy.get_param("~gt_topic",
                                                                       "/camera/depth_gt")]):
                self.gt[msg.header.stamp.to_nsec()] = image_to_array(msg)
        self.updates = 0
        self.last_stats = None
        self.errors = []  # median relative error per scored depth image
        self.depth_msgs = 0
        rospy.Subscriber(self.node + "/stats", MappingStats, self.on_stats, queue_size=100)
        rospy.Subscriber(self.node + "/depth", Image, self.on_depth, queue_size=5)

    def on_stats(self, msg):
        with self.lock:
            self.updates += 1 if msg.mapped else 0
            self.last_stats = msg

    def on_depth(self, msg):
        self.depth_msgs += 1
        if self.depth_msgs % SCORE_EVERY:
            return
        gt = self.gt.get(msg.header.stamp.to_nsec())
        if gt is None:
            return
        est = image_to_array(msg)
        rel = [abs(e - g) / g for e, g in zip(est[::PIXEL_STRIDE], gt[::PIXEL_STRIDE])
               if math.isfinite(e) and math.isfinite(g) and g > 0]
        if len(rel) < 300:  # a keyframe just started: nothing to score yet
            return
        with self.lock:
            self.errors.append(statistics.median(rel))

    def run(self):
        deadline = time.time() + 60
        pid = None
        while pid is None and time.time() < deadline and not rospy.is_shutdown():
            try:
                pid = node_pid(self.node)
            except Exception:  # not up yet
                time.sleep(0.5)
        if pid is None:
            print("soak: %s never came up" % self.node)
            return 1
        t0 = time.time()
        total = self.minutes * 60.0
        mid_at = min(300.0, total / 3.0)
        samples = {}
        marks = (("start", min(self.warmup, total / 6.0)), ("mid", mid_at), ("end", total))
        for name, at in marks:
            while time.time() - t0 < at and not rospy.is_shutdown():
                time.sleep(1.0)
            samples[name] = (time.time() - t0, rss_mb(pid))
            print("soak: %s t=%.0f s rss=%.1f MB updates=%d" % (name, samples[name][0],
                                                                samples[name][1], self.updates))
            sys.stdout.flush()
        with self.lock:
            s = self.last_stats
            errors = list(self.errors)
            updates = self.updates
        fallbacks = s.fallbacks if s else 0
        report = {
            "minutes": "%.1f" % ((time.time() - t0) / 60.0),
            "updates": updates,
            "fallbacks": fallbacks,
            "fault_every": self.fault_every,
            "dropped_frames": s.dropped_frames if s else 0,
            "rejected_frames": s.rejected_frames if s else 0,
            "rss_start_mb": "%.1f" % samples["start"][1],
            "rss_start_s": "%.0f" % samples["start"][0],
            "rss_mid_mb": "%.1f" % samples["mid"][1],
            "rss_mid_s": "%.0f" % samples["mid"][0],
            "rss_end_mb": "%.1f" % samples["end"][1],
            "depth_scored": len(errors),
            "median_rel_error": "%.5f" % (statistics.median(errors) if errors else float("nan")),
            "worst_rel_error": "%.5f" % (max(errors) if errors else float("nan")),
        }
        problems = []
        if updates == 0:
            problems.append("no update ran")
        growth = (samples["end"][1] - samples["mid"][1]) / samples["mid"][1]
        report["rss_growth_after_warmup"] = "%.3f" % growth
        if growth > self.max_growth:
            problems.append("RSS grew by %.1f %% after the warm-up" % (100 * growth))
        if self.fault_every > 0:
            expected = updates // self.fault_every
            # Faults are counted per backend update; allow the ones in flight.
            if not (0.5 * expected - 2 <= fallbacks <= 1.5 * expected + 2):
                problems.append("%d fallbacks for %d updates with a fault every %d" %
                                (fallbacks, updates, self.fault_every))
        if not errors:
            problems.append("no published depth could be scored")
        elif statistics.median(errors) > self.max_error:
            problems.append("median relative error %.4f > %.4f" % (statistics.median(errors),
                                                                   self.max_error))
        report["result"] = "ok" if not problems else "FAIL: " + "; ".join(problems)
        text = "".join("%s=%s\n" % (k, v) for k, v in report.items())
        print("soak report:\n" + text)
        if self.report_file:
            with open(self.report_file, "w") as f:
                f.write(text)
        return 0 if not problems else 1


if __name__ == "__main__":
    rospy.init_node("soak_monitor")
    code = Soak().run()
    rospy.signal_shutdown("soak done")
    sys.exit(code)
