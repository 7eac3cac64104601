#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of compressed_input.test: JPEG CompressedImage frames of
tum_to_bag's bag are mapped; malformed compressed data is refused with a
warning and mapping resumes."""
import copy
import sys
import threading
import time
import unittest

import rospy
import rostest
from fpga_depth_mapper.msg import MappingStats
from sensor_msgs.msg import CompressedImage

from bag_frames import FramePublisher, WarningLog, read_frames

PKG = "fpga_depth_mapper"
NODE = "/mapping_compressed"
PERIOD = 0.2


class CompressedInputTest(unittest.TestCase):
    def test_compressed_input(self):
        rospy.init_node("compressed_input_check")
        frames = read_frames(rospy.get_param("~bag"), image_topic="/camera/image_raw/compressed")
        self.assertGreaterEqual(len(frames), 30)
        self.assertIn("jpeg", frames[0][0].format)
        lock = threading.Lock()
        stats = []

        def on_stats(m):
            with lock:
                stats.append((time.time(), m))

        log = WarningLog([NODE])
        rospy.Subscriber(NODE + "/stats", MappingStats, on_stats, queue_size=50)
        out = FramePublisher(CompressedImage, image_topic="/test/image/compressed")
        t0 = frames[0][0].header.stamp

        def publish(index, data=None):
            img, inf, tr = (copy.deepcopy(m) for m in frames[index])
            if data is not None:
                img.data = data
            out.publish(img, inf, tr, img.header.stamp - t0)
            time.sleep(PERIOD)

        def mapped_since(t):
            with lock:
                return [m for w, m in stats if w >= t and m.mapped]

        start = time.time()
        for i in range(12):
            publish(i)
        time.sleep(1.0)
        mapped = mapped_since(start)
        self.assertGreaterEqual(len(mapped), 8, "%d of 12 JPEG frames mapped" % len(mapped))
        self.assertGreater(mapped[-1].valid_points, 5000)

        # Malformed data: a truncated JPEG, then bytes that are no image.
        n = 12
        for what, make, text in (
                ("a truncated JPEG", lambda d: d[:len(d) // 2], "truncated JPEG"),
                ("bytes that are no image", lambda d: bytes(range(256)) * 8, "bad signature")):
            time.sleep(2.5)  # past the throttle period of the previous warning
            since = time.time()
            for _ in range(3):
                publish(n, data=make(bytes(frames[n][0].data)))
                n += 1
            time.sleep(0.5)
            w = log.since(since, NODE, text)
            self.assertTrue(w, "no warning containing '%s' after %s" % (text, what))
            self.assertLessEqual(len(w), 2, "%d warnings for %s (not throttled)" % (len(w), what))
            self.assertFalse(mapped_since(since), "%s was mapped" % what)
            since = time.time()
            for _ in range(4):
                publish(n)
                n += 1
            time.sleep(1.0)
            self.assertTrue(mapped_since(since), "mapping did not resume after " + what)
        self.assertFalse(log.since(0, NODE, "frame dropped: "), "an unexpected exception")


if __name__ == "__main__":
    rostest.rosrun(PKG, "compressed_input_check", CompressedInputTest, sys.argv)
