#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of pose_modes.test.

Replays frames of the rendered test bag on wall time with fresh stamps to
mapping_track (~pose_mode track, images only) and mapping_odom (~pose_mode
refine, nav_msgs/Odometry of the frame "body", camera extrinsic from tf).
Phases: no extrinsic yet; good frames (track publishes ~pose and tf, odom
maps); NaN odometry; odometry in other frames; blank frames (the tracker fails: lost, not mapped);
~reset of mapping_track (its two-view start begins again).
"""
import copy
import math
import sys
import threading
import time
import unittest

import rospy
import rostest
from fpga_depth_mapper.msg import Keyframe, MappingStats
from geometry_msgs.msg import PoseStamped, TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image
from std_srvs.srv import Trigger
from tf2_msgs.msg import TFMessage

from bag_frames import (WarningLog, pose_compose, pose_inverse, pose_of_transform, read_frames,
                        rotation_angle_deg)

PKG = "fpga_depth_mapper"
TRACK, ODOM = "/mapping_track", "/mapping_odom"
PERIOD = 0.25  # s between published frames (no drops on 2 cores)
# The camera's mounting on the body: optical axes (z forward, x right, y
# down) in a body frame of x forward, y left, z up, and an offset.
BODY_FROM_CAMERA = ((0.10, 0.02, -0.05), (-0.5, 0.5, -0.5, 0.5))


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.stats = {TRACK: [], ODOM: []}
        self.poses = []      # ~pose of mapping_track
        self.tf = []         # transforms on /tf (only mapping_track publishes here)
        self.keyframes = []  # ~keyframe of mapping_odom
        for node in self.stats:
            rospy.Subscriber(node + "/stats", MappingStats, self._on_stats, callback_args=node,
                             queue_size=100)
        rospy.Subscriber(TRACK + "/pose", PoseStamped, self._append, callback_args=self.poses,
                         queue_size=100)
        # mapping_track's tf (pose_modes.test remaps its /tf).
        rospy.Subscriber("/test/track_tf", TFMessage, self._on_tf, queue_size=100)
        rospy.Subscriber(ODOM + "/keyframe", Keyframe, self._append, callback_args=self.keyframes,
                         queue_size=100)

    def _on_stats(self, msg, node):
        with self.lock:
            self.stats[node].append((time.time(), msg))

    def _append(self, msg, store):
        with self.lock:
            store.append(msg)

    def _on_tf(self, msg):
        with self.lock:
            self.tf.extend(msg.transforms)

    def stats_since(self, t0, node):
        with self.lock:
            return [m for t, m in self.stats[node] if t >= t0]


class PoseModesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("pose_modes_check")
        cls.frames = read_frames(rospy.get_param("~bag"))
        assert len(cls.frames) >= 38, "%d usable frames" % len(cls.frames)
        cls.t0 = cls.frames[0][0].header.stamp
        cls.log = WarningLog([TRACK, ODOM])
        cls.rec = Recorder()
        cls.image_pub = rospy.Publisher("/test/image", Image, queue_size=10)
        cls.info_pub = rospy.Publisher("/test/camera_info", CameraInfo, queue_size=10)
        cls.odom_pub = rospy.Publisher("/test/odom", Odometry, queue_size=10)
        cls.static_pub = rospy.Publisher("/tf_static", TFMessage, queue_size=1, latch=True)
        deadline = time.time() + 30
        while time.time() < deadline and not rospy.is_shutdown():
            if cls.image_pub.get_num_connections() >= 2 and cls.odom_pub.get_num_connections() >= 1:
                break
            time.sleep(0.1)
        time.sleep(1.0)
        cls.base = rospy.Time.now()
        cls.stamps = {}  # published stamp -> bag frame index

    def publish(self, index, blank=False, odom_override=None):
        img, inf, t = self.frames[index]
        stamp = self.base + (img.header.stamp - self.t0)
        self.stamps[stamp] = index
        img = copy.deepcopy(img)
        inf = copy.deepcopy(inf)
        img.header.stamp = inf.header.stamp = stamp
        if blank:
            img.data = bytes([128]) * len(img.data)
        world_from_body = pose_compose(pose_of_transform(t), pose_inverse(BODY_FROM_CAMERA))
        o = Odometry()
        o.header.stamp = stamp
        o.header.frame_id = "world"
        o.child_frame_id = "body"
        p = o.pose.pose
        (p.position.x, p.position.y, p.position.z) = world_from_body[0]
        q = world_from_body[1]
        (p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w) = q
        o.pose.covariance = [float("nan")] * 36  # ignored, documented
        if odom_override:
            odom_override(o)
        self.odom_pub.publish(o)
        time.sleep(0.02)  # odometry before the image
        self.info_pub.publish(inf)
        self.image_pub.publish(img)
        time.sleep(PERIOD)

    def expect_warning(self, since, node, text, what):
        time.sleep(0.5)
        w = self.log.since(since, node, text)
        self.assertTrue(w, "%s: no warning containing '%s' after %s" % (node, text, what))
        self.assertLessEqual(len(w), 3, "%s: %d warnings for %s (not throttled)"
                             % (node, len(w), what))

    def gt_pose(self, stamp):
        return pose_of_transform(self.frames[self.stamps[stamp]][2])

    def test_pose_modes(self):
        # 1. No extrinsic yet: mapping_odom warns and maps nothing; track maps.
        since = time.time()
        for i in range(4):
            self.publish(i)
        self.expect_warning(since, ODOM, "no camera extrinsic", "a missing extrinsic")
        self.expect_warning(since, ODOM, "body -> camera_optical", "a missing extrinsic")
        self.assertFalse([s for s in self.rec.stats_since(since, ODOM) if s.mapped],
                         "mapping_odom mapped without the camera extrinsic")

        # 2. The extrinsic arrives; good frames.
        ext = TransformStamped()
        ext.header.stamp = rospy.Time.now()
        ext.header.frame_id = "body"
        ext.child_frame_id = "camera_optical"
        (ext.transform.translation.x, ext.transform.translation.y,
         ext.transform.translation.z) = BODY_FROM_CAMERA[0]
        (ext.transform.rotation.x, ext.transform.rotation.y, ext.transform.rotation.z,
         ext.transform.rotation.w) = BODY_FROM_CAMERA[1]
        ext_since = time.time()
        self.static_pub.publish(TFMessage([ext]))
        time.sleep(0.5)
        since = time.time()
        for i in range(4, 26):
            self.publish(i)
        time.sleep(1.0)

        # The extrinsic gives camera_optical a parent (body): mapping_track,
        # which publishes world -> camera_optical, names the second parent.
        self.expect_warning(ext_since, TRACK, "second parent", "a second parent of the camera")
        self.expect_warning(ext_since, TRACK, 'the parent "body"', "a second parent of the camera")
        track = self.rec.stats_since(0, TRACK)
        tracked = [s for s in track if s.pose_outcome == "tracked"]
        for node, stats in ((TRACK, track), (ODOM, self.rec.stats_since(since, ODOM))):
            outcomes = {}
            for s in stats:
                outcomes[s.pose_outcome] = outcomes.get(s.pose_outcome, 0) + 1
            print("POSE_MODES %s: %d frames, %d mapped, outcomes %s" % (
                node, len(stats), sum(1 for s in stats if s.mapped), sorted(outcomes.items())))
        # The two-view start (~init_mode's default): its frames are in
        # ~stats as "initializing", not mapped, without a pose; once it
        # succeeds (measured: 11 frames after the first, 14 tracked after
        # it) the first view is the map's origin.
        initializing = [s for s in track if s.pose_outcome == "initializing"]
        self.assertTrue(initializing, "track: no two-view start (init_mode random?)")
        self.assertFalse([s for s in initializing if s.mapped])
        self.assertEqual(len([s for s in track if s.pose_outcome == "two_view"]), 1)
        self.assertGreaterEqual(len(tracked), 10, "track: %d of %d frames tracked"
                                % (len(tracked), len(track)))
        for s in tracked:
            # (a frame that becomes the new keyframe is not a map update)
            self.assertTrue((s.mapped or s.new_keyframe) and s.tracking_ran and
                            s.tracking_status == "good")
            self.assertGreater(s.tracking_ms, 0)
            self.assertTrue(0 < s.tracking_usage <= 1, s.tracking_usage)
            self.assertTrue(math.isfinite(s.tracking_residual) and s.tracking_residual >= 0)
        with self.rec.lock:
            poses = list(self.rec.poses)
            tf = [t for t in self.rec.tf if t.child_frame_id == "camera_optical"]
        self.assertGreaterEqual(len(poses), len(tracked))
        self.assertGreaterEqual(len(tf), len(tracked))
        self.assertTrue(all(p.header.frame_id == "world" for p in poses))
        self.assertTrue(all(t.header.frame_id == "world" for t in tf))
        # A pose for the first view (at the origin) and none for the others
        # of the start.
        self.assertEqual(poses[0].header.stamp, initializing[0].header.stamp)
        origin = poses[0].pose.position
        self.assertEqual((origin.x, origin.y, origin.z), (0.0, 0.0, 0.0))
        posed = set(q.header.stamp for q in poses)
        self.assertFalse([s for s in initializing[1:] if s.header.stamp in posed],
                         "track: a pose published for a frame of the two-view start")
        # Its path points the way the camera went (scale is arbitrary):
        # ~pose is relative to the first frame, the map's origin.
        last = poses[-1]
        gt_rel = pose_compose(pose_inverse(self.gt_pose(poses[0].header.stamp)),
                              self.gt_pose(last.header.stamp))[0]
        p = last.pose.position
        tracked_rel = (p.x, p.y, p.z)
        dot = sum(a * b for a, b in zip(gt_rel, tracked_rel))
        norms = math.sqrt(sum(a * a for a in gt_rel)) * math.sqrt(sum(a * a for a in tracked_rel))
        self.assertGreater(dot / norms, 0.95, "track: path direction off (%s vs %s)"
                           % (tracked_rel, gt_rel))
        # The trajectory's shape: ~pose lives in the first frame's camera
        # frame (its origin and axes), so only the scale is free; the error
        # after the least-squares scale, against the ground truth's path.
        rel = [pose_compose(pose_inverse(self.gt_pose(poses[0].header.stamp)),
                            self.gt_pose(q.header.stamp))[0] for q in poses]
        est = [(q.pose.position.x, q.pose.position.y, q.pose.position.z) for q in poses]
        scale = (sum(sum(a * b for a, b in zip(e, g)) for e, g in zip(est, rel)) /
                 sum(sum(a * a for a in e) for e in est))
        errors = [math.sqrt(sum((scale * a - b) ** 2 for a, b in zip(e, g)))
                  for e, g in zip(est, rel)]
        rmse = math.sqrt(sum(x * x for x in errors) / len(errors))
        path = sum(math.sqrt(sum((a - b) ** 2 for a, b in zip(rel[i], rel[i - 1])))
                   for i in range(1, len(rel)))
        print("POSE_MODES track: %d poses, path %.4f m, error after the scale: rmse %.5f m "
              "(%.2f %% of the path), max %.5f m" % (len(poses), path, rmse, 100 * rmse / path,
                                                    max(errors)))
        # Measured: 1.26 % with the two-view start, 10.6 % with the random one.
        self.assertLess(rmse / path, 0.03, "track: trajectory %.2f %% of the path off after the "
                        "scale" % (100 * rmse / path))
        # tf carries the same pose as ~pose.
        same = [t for t in tf if t.header.stamp == last.header.stamp]
        self.assertTrue(same)
        self.assertAlmostEqual(same[0].transform.translation.x, p.x, places=9)

        odom = [s for s in self.rec.stats_since(since, ODOM) if s.mapped]
        self.assertGreaterEqual(len(odom), 15, "refine with odometry mapped %d frames" % len(odom))
        self.assertTrue(any(s.pose_outcome == "tracked" for s in odom))
        # Once aligned to the odometry, its keyframes sit at the bag's poses.
        with self.rec.lock:
            keyframe = self.rec.keyframes[-1]
        gt = self.gt_pose(keyframe.header.stamp)
        kp = keyframe.pose
        diff = pose_compose(pose_inverse(gt), ((kp.position.x, kp.position.y, kp.position.z),
                                               (kp.orientation.x, kp.orientation.y,
                                                kp.orientation.z, kp.orientation.w)))
        print("POSE_MODES odom: %d keyframes, the last (%d) %.5f m and %.3f deg off its "
              "ground-truth pose" % (len(self.rec.keyframes), keyframe.id,
                                     math.sqrt(sum(c * c for c in diff[0])),
                                     rotation_angle_deg(diff[1])))
        self.assertLess(math.sqrt(sum(c * c for c in diff[0])), 0.02,
                        "keyframe %d off its ground-truth position" % keyframe.id)
        self.assertLess(rotation_angle_deg(diff[1]), 1.0)

        # 3. NaN odometry: dropped with a warning and counted.
        def nan_odometry(o):
            o.pose.pose.position.y = float("nan")

        since = time.time()
        for i in range(26, 29):
            self.publish(i, odom_override=nan_odometry)
        self.expect_warning(since, ODOM, "invalid odometry", "NaN odometry")

        # 3b. Odometry in another world frame, or of another child frame:
        # dropped with a warning naming the expected parameter, counted.
        def other_world(o):
            o.header.frame_id = "map"

        def other_child(o):
            o.child_frame_id = "imu"

        since = time.time()
        for i, override in ((26, other_world), (27, other_world), (28, other_child)):
            self.publish(i, odom_override=override)
        self.expect_warning(since, ODOM, 'odometry in frame "map", expected ~world_frame',
                            "odometry in another world frame")
        self.expect_warning(since, ODOM, 'odometry of child_frame_id "imu", expected ~body_frame',
                            "odometry of another child frame")

        # 4. Blank frames: the tracker fails; counted as lost, not mapped.
        since = time.time()
        for i in range(29, 32):
            self.publish(i, blank=True)
        self.expect_warning(since, TRACK, "tracking lost", "blank frames")
        lost = [s for s in self.rec.stats_since(since, TRACK) if s.pose_outcome == "lost"]
        self.assertTrue(lost, "track: blank frames not lost")
        self.assertFalse(any(s.mapped for s in lost), "track: a lost frame was mapped")
        self.assertGreaterEqual(lost[-1].lost_frames, len(lost))
        # And both map again on good frames.
        since = time.time()
        for i in range(32, 36):
            self.publish(i)
        time.sleep(1.0)
        odom = self.rec.stats_since(since, ODOM)
        self.assertTrue([s for s in odom if s.mapped],
                        "mapping_odom did not resume after NaN odometry")
        self.assertEqual(odom[-1].rejected_poses, 6,
                         "the NaN and wrong-frame odometry messages not counted")

        # 5. ~reset: mapping_track's two-view start begins again.
        rospy.wait_for_service(TRACK + "/reset", timeout=10)
        self.assertTrue(rospy.ServiceProxy(TRACK + "/reset", Trigger)().success)
        since = time.time()
        for i in range(36, min(len(self.frames), 39)):
            self.publish(i)
        time.sleep(0.5)
        after = self.rec.stats_since(since, TRACK)
        self.assertGreaterEqual(len(after), 2)
        self.assertTrue(all(s.pose_outcome == "initializing" and not s.mapped for s in after),
                        "track after ~reset: %s" % [s.pose_outcome for s in after])


if __name__ == "__main__":
    rostest.rosrun(PKG, "pose_modes_check", PoseModesTest, sys.argv)
