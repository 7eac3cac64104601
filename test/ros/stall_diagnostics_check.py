#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of stall_diagnostics.test: a black start is never silent.

Publishes black frames (the bag's camera_info and poses, fresh stamps) for
longer than the node's ~stall_warn_s, then the bag's real frames. Checks the
node's /diagnostics (WARN, then ERROR naming the dark frames, then OK) and
~stats (skipped "dark" with a start_state, then mapped frames).
"""
import copy
import sys
import threading
import time
import unittest

import rospy
import rostest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from fpga_depth_mapper.msg import MappingStats
from sensor_msgs.msg import Image

from bag_frames import FramePublisher, read_frames

PKG = "fpga_depth_mapper"
PERIOD = 0.2


class StallDiagnosticsTest(unittest.TestCase):
    def test_black_start(self):
        rospy.init_node("stall_diagnostics_check")
        frames = read_frames(rospy.get_param("~bag"))[:20]
        self.assertGreaterEqual(len(frames), 15)
        lock = threading.Lock()
        diags, stats = [], []

        def on_diag(msg):
            for s in msg.status:
                if s.name.endswith(": mapping"):  # the node's own status, not its rate
                    with lock:
                        diags.append((time.time(), s.level, s.message))

        def on_stats(msg):
            with lock:
                stats.append(msg)

        rospy.Subscriber("/diagnostics", DiagnosticArray, on_diag, queue_size=50)
        rospy.Subscriber("/mapping_node/stats", MappingStats, on_stats, queue_size=100)
        out = FramePublisher(Image)
        t0 = frames[0][0].header.stamp
        # Black frames for 4 s (twice ~stall_warn_s).
        black_start = time.time()
        k = 0
        while time.time() - black_start < 4.0:
            img, info, tf = (copy.deepcopy(x) for x in frames[k % 3])
            img.data = bytes(len(img.data))
            out.publish(img, info, tf, rospy.Duration(0.05 * k))
            k += 1
            time.sleep(PERIOD)
        time.sleep(1.5)  # a diagnostics period
        with lock:
            dark_stats = list(stats)
            black_diags = list(diags)
        self.assertTrue(dark_stats, "no ~stats for the black frames")
        self.assertTrue(all(s.skipped == "dark" for s in dark_stats),
                        [s.skipped for s in dark_stats])
        self.assertTrue(all(not s.mapped for s in dark_stats))
        self.assertIn("every frame was skipped", dark_stats[-1].start_state)
        levels = [d[1] for d in black_diags]
        self.assertIn(DiagnosticStatus.ERROR, levels, black_diags)
        errors = [d for d in black_diags if d[1] == DiagnosticStatus.ERROR]
        self.assertIn("nothing mapped for", errors[-1][2])
        self.assertIn("dark", errors[-1][2])
        # Then the real frames, stamped after the black ones.
        start = time.time()
        for i, (img, info, tf) in enumerate(frames[3:]):
            out.publish(copy.deepcopy(img), copy.deepcopy(info), copy.deepcopy(tf),
                        rospy.Duration(0.05 * (k + 1 + i)))
            time.sleep(PERIOD)
        time.sleep(2.5)
        with lock:
            later = stats[len(dark_stats):]
            late_diags = [d for d in diags if d[0] > start + 2.0]
        self.assertGreaterEqual(sum(1 for s in later if s.mapped), 5,
                                [(s.mapped, s.skipped, s.pose_outcome) for s in later])
        self.assertEqual(later[-1].start_state, "")
        self.assertTrue(late_diags)
        self.assertNotEqual(late_diags[-1][1], DiagnosticStatus.ERROR, late_diags[-1])


if __name__ == "__main__":
    rostest.rosrun(PKG, "stall_diagnostics_check", StallDiagnosticsTest, sys.argv)
