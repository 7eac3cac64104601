#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of image_size.test.

Publishes the test bag's frames upscaled 4x (pixel replication; camera_info
K and P scaled to match) with fresh stamps and their transforms. The node on
the device model without ~downscale must refuse the camera with an error
that names the design point and the way out, and publish nothing; the node
with ~downscale 4 must publish depth at the bag's own size.
"""
import copy
import sys
import threading
import time
import unittest

import rospy
import rostest
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo, Image

from bag_frames import FramePublisher, WarningLog, read_frames

PKG = "fpga_depth_mapper"
FACTOR = 4
PERIOD = 0.3


def upscale(img, info):
    assert img.encoding == "mono8", img.encoding
    data = bytes(img.data)
    rows = []
    for y in range(img.height):
        row = data[y * img.step:y * img.step + img.width]
        wide = bytearray(img.width * FACTOR)
        for k in range(FACTOR):
            wide[k::FACTOR] = row
        rows.append(bytes(wide) * FACTOR)
    out = copy.deepcopy(img)
    out.height, out.width = img.height * FACTOR, img.width * FACTOR
    out.step = out.width
    out.data = b"".join(rows)
    inf = copy.deepcopy(info)
    inf.width, inf.height = out.width, out.height
    # Pixel k of the bag covers pixels FACTOR*k .. FACTOR*k+FACTOR-1 here.
    def scale(m, n):
        m = list(m)
        for i in (0, n + 1):  # fx, fy
            m[i] *= FACTOR
        m[2] = (m[2] + 0.5) * FACTOR - 0.5  # cx
        m[n + 2] = (m[n + 2] + 0.5) * FACTOR - 0.5  # cy
        return m
    inf.K = scale(inf.K, 3)
    inf.P = scale(inf.P, 4)
    return out, inf


class ImageSizeTest(unittest.TestCase):
    def test_design_point_and_downscale(self):
        rospy.init_node("image_size_check")
        bag_frames = read_frames(rospy.get_param("~bag"))[:14]
        self.assertGreaterEqual(len(bag_frames), 10)
        stamps = [f[0].header.stamp for f in bag_frames]
        frames = {f[0].header.stamp: f[0] for f in bag_frames}
        infos = {f[0].header.stamp: f[1] for f in bag_frames}
        poses = {f[0].header.stamp: f[2] for f in bag_frames}
        lock = threading.Lock()
        depth, depth_info = {"/mapping_full": [], "/mapping_down": []}, []
        log = WarningLog(["/mapping_full"], level=Log.ERROR)

        def on_depth(m, node):
            with lock:
                depth[node].append((m.width, m.height, m.encoding))

        def on_info(m):
            with lock:
                depth_info.append(m)

        for node in depth:
            rospy.Subscriber(node + "/depth", Image, on_depth, callback_args=node, queue_size=20)
        rospy.Subscriber("/mapping_down/camera_info", CameraInfo, on_info, queue_size=20)
        out = FramePublisher(Image, subscribers=2)
        for s in stamps:
            img, inf = upscale(frames[s], infos[s])
            out.publish(img, inf, copy.deepcopy(poses[s]), s - stamps[0])
            time.sleep(PERIOD)
        time.sleep(2.0)
        errors = log.since(0, "/mapping_full", "")
        with lock:
            self.assertTrue(errors, "mapping_full gave no error for a 1280x960 camera")
            text = errors[0][2]
            for part in ("1280x960", "752x480", "design point", "downscale:=2", "parallel"):
                self.assertIn(part, text)
            self.assertEqual(depth["/mapping_full"], [], "mapping_full published depth")
            self.assertGreaterEqual(len(depth["/mapping_down"]), 5, "mapping_down did not map")
            w, h = frames[stamps[0]].width, frames[stamps[0]].height
            self.assertEqual(depth["/mapping_down"][-1][:2], (w, h))
            self.assertTrue(depth_info)
            self.assertEqual((depth_info[-1].width, depth_info[-1].height), (w, h))
            self.assertAlmostEqual(depth_info[-1].K[0], infos[stamps[0]].K[0], places=6)
            self.assertAlmostEqual(depth_info[-1].K[2], infos[stamps[0]].K[2], places=6)


if __name__ == "__main__":
    rostest.rosrun(PKG, "image_size_check", ImageSizeTest, sys.argv)
