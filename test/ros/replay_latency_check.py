#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of replay_latency.test: the benchmark's measurement
(scripts/replay_latency.py and its C++ subscriber replay_probe).

  - replay_probe alone, on rostest's master, records every image that
    rosbag play publishes with the bag's header stamp, size and the MD5 of
    the bytes after the header's seq (replay_latency's --digest), and ends
    cleanly on SIGTERM with its file complete;
  - replay_latency.py on the test bag (track, depth + points + pose) ends
    with its tables, every image received, frame figures that add up, the
    node's CPU time, and --digest / --trajectory files that agree with its
    "Outputs received" line and the bag's stamps.
No timing figure is checked (the machine may be loaded).
"""
import hashlib
import os
import re
import signal
import subprocess
import sys
import tempfile
import time
import unittest

import rosbag
import roslib.packages
import rospkg
import rospy
import rostest

PKG = "fpga_depth_mapper"
IMAGE_TOPIC = "/camera/image_raw"


def bag_images(path):
    """[(header stamp ns, serialized bytes)] of the bag's images, in order."""
    out = []
    with rosbag.Bag(path) as bag:
        for _t, raw, _s in bag.read_messages(topics=[IMAGE_TOPIC], raw=True):
            data = bytes(raw[1])
            secs = int.from_bytes(data[4:8], "little")
            nsecs = int.from_bytes(data[8:12], "little")
            out.append((secs * 1000000000 + nsecs, data))
    return out


def table_rows(text, first_header):
    """The data rows (cells) of the markdown table whose header starts with first_header."""
    lines = text.splitlines()
    for i, line in enumerate(lines):
        if line.startswith(first_header):
            rows = []
            for row in lines[i + 2:]:
                if not row.startswith("|"):
                    break
                rows.append([c.strip() for c in row.strip("|").split("|")])
            return rows
    return []


class ReplayLatencyTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("replay_latency_check")
        cls.bag = rospy.get_param("~bag")
        cls.images = bag_images(cls.bag)
        assert len(cls.images) >= 30, "%d images in %s" % (len(cls.images), cls.bag)
        cls.tmp = tempfile.mkdtemp(prefix="replay_latency_check_")

    def test_probe_records_the_bags_bytes(self):
        probe = roslib.packages.find_node(PKG, "replay_probe")
        self.assertTrue(probe, "replay_probe not built")
        out = os.path.join(self.tmp, "probe.tsv")
        proc = subprocess.Popen([probe[0], "--out", out, "--node", "/replay_latency_check_none",
                                 "--image", IMAGE_TOPIC, "--outputs", "none", "--digest"])
        try:
            deadline = time.time() + 20
            while not (os.path.exists(out) and "\nready\n" in open(out).read()):
                self.assertIsNone(proc.poll(), "replay_probe ended before it was ready")
                self.assertLess(time.time(), deadline, "replay_probe not ready")
                time.sleep(0.05)
            subprocess.check_call(["rosbag", "play", "--quiet", "--wait-for-subscribers",
                                   "--topics", IMAGE_TOPIC, "--bags", self.bag])
            # Every image recorded (the probe flushes once a second).
            deadline = time.time() + 30
            while open(out).read().count("\nimage\t") < len(self.images):
                self.assertLess(time.time(), deadline, "the probe did not record every image")
                time.sleep(0.2)
        finally:
            if proc.poll() is None:
                proc.send_signal(signal.SIGTERM)
        self.assertEqual(proc.wait(timeout=30), 0, "replay_probe's exit code on SIGTERM")
        lines = open(out).read().splitlines()
        self.assertTrue(lines[-1].startswith("end\t"), "no end line: %r" % lines[-1:])
        fields = [l.split("\t")[2:] for l in lines if l.startswith("fields\timage\t")][0]
        records = [dict(zip(fields, l.split("\t")[1:])) for l in lines if l.startswith("image\t")]
        self.assertEqual(len(records), len(self.images))
        for (stamp, data), r in zip(self.images, records):
            self.assertEqual(int(r["stamp_ns"]), stamp)
            self.assertEqual(int(r["bytes"]), len(data))
            self.assertEqual(r["md5"], hashlib.md5(data[4:]).hexdigest(), "stamp %d" % stamp)

    def test_replay_latency_tables_and_files(self):
        script = os.path.join(rospkg.RosPack().get_path(PKG), "scripts", "replay_latency.py")
        md, digest, trajectory = (os.path.join(self.tmp, n) for n in ("r.md", "d.txt", "t.txt"))
        # Queue longer than the bag, half rate: the figures must add up
        # whatever the load (frames still queued at the end are "dropped").
        cmd = [sys.executable, script, "--bag", self.bag, "--threads", "2", "--rate", "0.5",
               "--delay", "3", "--pose-mode", "track", "--outputs", "depth,points,pose",
               "--param", "model_hardware_time=false", "--param", "queue_size=64",
               "--param", "two_view_pixel_sigma=0.5", "--label", "check",
               "--markdown", md, "--digest", digest, "--trajectory", trajectory]
        run = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             universal_newlines=True, timeout=150)
        self.assertEqual(run.returncode, 0, run.stdout[-3000:])
        text = open(md).read()
        stamps = {s for s, _ in self.images}
        n = len(self.images)

        first = table_rows(text, "| run | frames in bag | images received")
        self.assertEqual(len(first), 1, text)
        self.assertEqual(first[0][1].split()[0], str(n))
        self.assertEqual(first[0][2], str(n), "images the probe received")
        processed, mapped = int(first[0][3]), int(first[0][4])
        self.assertGreater(mapped, 0, text)

        shares = table_rows(text, "| run | frames in bag | dropped")
        self.assertEqual(len(shares), 1, text)
        row = shares[0]
        dropped = int(row[2].split()[0])
        start_frames = int(row[3].split("/")[0])
        after, processed_after, entered = int(row[4]), int(row[5]), int(row[8])
        self.assertEqual(dropped, n - processed)
        self.assertEqual(start_frames + after, n)
        self.assertGreater(start_frames, 0, "track's two-view start")
        self.assertLessEqual(entered, processed_after)
        self.assertEqual(row[9], "%.1f %%" % (100.0 * mapped / n))
        self.assertEqual(row[10], "%.1f %%" % (100.0 * entered / after))

        cpu = {r[1]: float(r[2]) for r in table_rows(text, "| run | CPU time")}
        for name in ("mapping_node", "replay_probe", "rosbag play"):
            self.assertIn(name, cpu, text)
        self.assertGreater(cpu["mapping_node"], 0.0)

        received = dict((t, int(c)) for t, c in re.findall(r"(/mapping_node/\w+) (\d+)",
                                                           text.split("Outputs received:")[1]))
        self.assertEqual(set(received), {"/mapping_node/depth", "/mapping_node/points",
                                         "/mapping_node/pose"}, text)
        counts = {}
        for line in open(digest):
            topic, stamp, md5 = line.split()
            counts[topic] = counts.get(topic, 0) + 1
            self.assertIn(int(stamp), stamps, line)
            self.assertRegex(md5, r"^[0-9a-f]{32}$")
        self.assertEqual(counts, received)

        poses = [l.split() for l in open(trajectory) if not l.startswith("#")]
        self.assertEqual(len(poses), received["/mapping_node/pose"])
        for p in poses:
            self.assertIn(round(float(p[0]) * 1e6), {round(s / 1e3) for s in stamps}, p)
            self.assertAlmostEqual(sum(float(v) ** 2 for v in p[4:8]), 1.0, places=5)


if __name__ == "__main__":
    rostest.rosrun(PKG, "replay_latency_check", ReplayLatencyTest, sys.argv)
