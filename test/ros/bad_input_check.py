#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of bad_input.test.

Replays frames of the rendered test bag to mapping_tf (poses from tf2) and
mapping_pose (poses from a PoseStamped topic) on wall time with fresh
stamps, injecting one kind of bad input per phase. After every phase good
frames follow and both nodes must publish depth again; each bad input must
produce its warning on /rosout, throttled (a burst gives at most a couple).
"""
import copy
import math
import os
import shutil
import stat
import sys
import tempfile
import threading
import time
import unittest

import dynamic_reconfigure.client
import rospy
import rostest
from fpga_depth_mapper.srv import SaveMap
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage

from bag_frames import WarningLog, read_frames

PKG = "fpga_depth_mapper"
NODES = ("/mapping_tf", "/mapping_pose")
PERIOD = 0.25  # s between published frames (no drops on 2 cores)


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.log = WarningLog(NODES)
        self.info = WarningLog(NODES, level=Log.INFO)  # "map reset (...)"
        self.depth = {n: [] for n in NODES}  # wall times of ~depth
        for n in NODES:
            rospy.Subscriber(n + "/depth", Image, self._on_depth, callback_args=n, queue_size=50)

    def _on_depth(self, msg, node):
        with self.lock:
            self.depth[node].append(time.time())

    def warnings_since(self, t0, node, text):
        return self.log.since(t0, node, text)

    def resets_since(self, t0, node):
        return self.info.since(t0, node, "map reset")

    def depth_since(self, t0, node):
        with self.lock:
            return len([t for t in self.depth[node] if t >= t0])


class BadInputTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("bad_input_check")
        bag = rospy.get_param("~bag")
        cls.frames = read_frames(bag)
        assert len(cls.frames) >= 30, "bag %s has %d usable frames" % (bag, len(cls.frames))
        cls.t0 = cls.frames[0][0].header.stamp
        cls.rec = Recorder()
        cls.image_pub = rospy.Publisher("/test/image", Image, queue_size=10)
        cls.info_pub = rospy.Publisher("/test/camera_info", CameraInfo, queue_size=10)
        cls.pose_pub = rospy.Publisher("/test/pose", PoseStamped, queue_size=10)
        cls.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        # Wait until both nodes subscribe.
        deadline = time.time() + 30
        while time.time() < deadline and not rospy.is_shutdown():
            if (cls.image_pub.get_num_connections() >= 2 and cls.pose_pub.get_num_connections() >= 1
                    and cls.tf_pub.get_num_connections() >= 1):
                break
            time.sleep(0.1)
        time.sleep(1.0)
        cls.base = rospy.Time.now()
        cls.next = 0  # next bag frame
        cls.offset = 0.0  # s added to the stamps (the time jump moves it back)

    # -- publishing ---------------------------------------------------------
    def publish(self, index, image=None, info=None, tf=True, pose=True, pose_override=None,
                offset=None, send_info=True, info_shift=0.0):
        img, inf, t = self.frames[index % len(self.frames)]
        rel = (img.header.stamp - self.t0).to_sec() + (index // len(self.frames)) * 2.0
        stamp = self.base + rospy.Duration(rel + (self.offset if offset is None else offset))
        img = copy.deepcopy(image if image is not None else img)
        inf = copy.deepcopy(info if info is not None else inf)
        img.header.stamp = stamp
        inf.header.stamp = stamp + rospy.Duration(info_shift)
        if tf:
            tr = copy.deepcopy(t)
            tr.header.stamp = stamp
            self.tf_pub.publish(TFMessage([tr]))
        if pose:
            p = PoseStamped()
            p.header.stamp = stamp
            p.header.frame_id = t.header.frame_id
            p.pose.position.x = t.transform.translation.x
            p.pose.position.y = t.transform.translation.y
            p.pose.position.z = t.transform.translation.z
            p.pose.orientation = copy.deepcopy(t.transform.rotation)
            if pose_override:
                pose_override(p)
            self.pose_pub.publish(p)
        time.sleep(0.02)  # transform and pose before the image
        if send_info:
            self.info_pub.publish(inf)
        self.image_pub.publish(img)
        time.sleep(PERIOD)

    def good(self, n):
        for _ in range(n):
            self.publish(self.next)
            self.next += 1

    def expect_resumes(self, since, what):
        start = time.time()
        self.good(6)
        time.sleep(1.0)
        for node in NODES:
            self.assertGreaterEqual(self.rec.depth_since(start, node), 3,
                                    "%s: mapping did not resume after %s" % (node, what))

    def expect_warning(self, since, node, text, what, max_count=3):
        time.sleep(0.5)
        w = self.rec.warnings_since(since, node, text)
        self.assertTrue(w, "%s: no warning containing '%s' after %s" % (node, text, what))
        self.assertLessEqual(len(w), max_count,
                             "%s: %d warnings for one burst of %s (not throttled)"
                             % (node, len(w), what))

    # -- the test, phase by phase (one method: the phases build on each other)
    def test_bad_input(self):
        start = time.time()
        self.good(8)
        time.sleep(1.0)
        for node in NODES:
            self.assertGreaterEqual(self.rec.depth_since(start, node), 5, node + ": no depth")

        # Wrong encoding: a burst of five 32FC1 frames.
        since = time.time()
        for _ in range(5):
            img = copy.deepcopy(self.frames[self.next][0])
            img.encoding = "32FC1"
            img.step = img.width * 4
            img.data = bytes(img.step * img.height)
            self.publish(self.next, image=img)
            self.next += 1
        for node in NODES:
            self.expect_warning(since, node, "32FC1", "a wrong encoding")
        self.expect_resumes(since, "a wrong encoding")

        # Image size not matching camera_info.
        since = time.time()
        for _ in range(3):
            img = copy.deepcopy(self.frames[self.next][0])
            img.width //= 2
            img.height //= 2
            img.step = img.width
            img.data = bytes(img.width * img.height)
            self.publish(self.next, image=img)
            self.next += 1
        for node in NODES:
            self.expect_warning(since, node, "does not match camera_info", "a size mismatch")
        self.expect_resumes(since, "a size mismatch")

        # Missing transform / pose.
        since = time.time()
        for _ in range(3):
            self.publish(self.next, tf=False, pose=False)
            self.next += 1
        self.expect_warning(since, "/mapping_tf", "tf world -> camera_optical", "a missing tf")
        self.expect_warning(since, "/mapping_pose", "no valid pose", "a missing pose")
        self.expect_resumes(since, "a missing transform")

        # NaN pose and, after the throttle period, a non-unit quaternion.
        def nan_pose(p):
            p.pose.position.x = float("nan")

        def long_quaternion(p):
            q = p.pose.orientation
            q.x, q.y, q.z, q.w = 2 * q.x, 2 * q.y, 2 * q.z, 2 * q.w

        for fault, what in ((nan_pose, "a NaN pose"), (long_quaternion, "a non-unit quaternion")):
            time.sleep(2.5)  # past the throttle period of the previous warning
            since = time.time()
            for _ in range(3):
                self.publish(self.next, pose_override=fault, tf=True)
                self.next += 1
            self.expect_warning(since, "/mapping_pose", "invalid pose", what)
            self.expect_resumes(since, what)

        # One frame stamped 5 s back, then one 9 s ahead (within
        # ~max_stamp_ahead), each followed by normal frames: the clock did not
        # jump, so neither resets the map (issue 22); the first is dropped as
        # out of order with a warning.
        time.sleep(2.5)
        since = time.time()
        self.publish(self.next, offset=self.offset - 5.0)
        self.good(3)
        self.publish(self.next, offset=self.offset + 9.0)
        self.next += 1
        self.good(3)
        for node in NODES:
            self.expect_warning(since, node, "out of order", "a single stale stamp")
            self.assertFalse(self.rec.resets_since(since, node),
                             "%s: a single out-of-order stamp reset the map" % node)
        self.expect_resumes(since, "single out-of-order stamps")

        # Time jumps back (a restarted source on wall time): once three
        # consecutive frames agree, the map is reset and mapping resumes.
        time.sleep(2.5)
        since = time.time()
        self.offset -= 10.0
        self.next = 0
        self.good(3)
        for node in NODES:
            self.expect_warning(since, node, "time jumped back", "a jump back in time")
            self.assertTrue(self.rec.resets_since(since, node), node + ": no reset")
        self.expect_resumes(since, "a jump back in time")

        # A frame stamped an hour ahead, with a matching transform and pose:
        # refused with a warning; tf stays healthy and mapping goes on.
        since = time.time()
        self.publish(self.next, offset=self.offset + 3600.0)
        self.next += 1
        for node in NODES:
            self.expect_warning(since, node, "ahead of the clock", "a stamp an hour ahead")
        self.expect_resumes(since, "a stamp an hour ahead")

        # No camera_info, then camera_info with other stamps, behind and ahead
        # of the images: a warning each, naming the offset and the way out.
        # Mis-stamped camera_info still maps every frame (with the latest
        # camera_info stamped before the image); camera_info stamped ahead
        # used to stall message_filters' exact-time synchronizer (it kept the
        # future camera_infos and evicted every current image until the
        # images passed those stamps) and with it the mapping, for good.
        for what, kwargs, text, maps in (
                ("a missing camera_info", {"send_info": False}, "no camera_info", False),
                ("camera_info stamped behind", {"info_shift": -0.37}, "0.370000 s behind", True),
                ("camera_info stamped ahead", {"info_shift": 0.37},
                 "0.370000 s ahead of the last image", True)):
            since = time.time()
            for _ in range(14):  # 3.5 s, beyond ~camera_info_timeout (2 s)
                self.publish(self.next, **kwargs)
                self.next += 1
            for node in NODES:
                self.expect_warning(since, node, text, what)
                if maps:
                    self.assertGreaterEqual(self.rec.depth_since(since, node), 8,
                                            "%s: frames with %s were not mapped" % (node, what))
            self.expect_resumes(since, what)

        # ~save_map onto a fifo or a folder: refused, the target kept (it was
        # replaced by a regular file; /dev/full the same way).
        tmp = tempfile.mkdtemp()
        try:
            fifo = os.path.join(tmp, "fifo.ply")
            os.mkfifo(fifo)
            save = rospy.ServiceProxy("/mapping_tf/save_map", SaveMap)
            for target in (fifo, tmp):
                reply = save(target)
                self.assertFalse(reply.success, "save_map onto %s succeeded" % target)
                self.assertIn("not a regular file", reply.message)
            self.assertTrue(stat.S_ISFIFO(os.stat(fifo).st_mode), "the fifo was replaced")
            self.assertTrue(save(os.path.join(tmp, "map.ply")).success)
        finally:
            shutil.rmtree(tmp)

        # dynamic_reconfigure: a NaN is refused and the values in use are
        # what the server reports as current (it reported the NaN).
        client = dynamic_reconfigure.client.Client("/mapping_tf", timeout=10)
        before = client.get_configuration(timeout=10)["max_var"]
        reply = client.update_configuration({"max_var": float("nan")})
        self.assertFalse(math.isnan(reply["max_var"]), "the refused NaN is shown as current")
        self.assertEqual(reply["max_var"], before)

        # Both nodes are still alive and mapping.
        for node in NODES:
            self.assertFalse(self.rec.warnings_since(0, node, "frame dropped: "),
                             node + ": an unexpected exception was caught")


if __name__ == "__main__":
    rostest.rosrun(PKG, "bad_input_check", BadInputTest, sys.argv)
