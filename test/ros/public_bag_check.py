#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of public_bag_*.test: replay.launch, with the README's
command for a TUM RGB-D or a EuRoC bag (make_public_bags.py), maps it in
~pose_mode given, refine or track.

Checks that the node maps (a share of the bag's frames, ~stats.mapped), that
no frame is rejected for its frame ids (the leading slash) and, against the
ground truth of ~truth_bag's /tf (the chain to the camera frame, slashes
dropped): given and refine keyframes at the given poses (within 1 mm /
~max_keyframe_error m), track's ~pose after a scale (the ratio of all
pairwise distances, as rotation and offset do not change them) within
~max_track_error of the path. Prints the figures.
"""
import math
import os
import sys
import threading
import time
import unittest

import rosbag
import rospy
import rostest
from fpga_depth_mapper.msg import Keyframe, MappingStats
from geometry_msgs.msg import PoseStamped
from rosgraph_msgs.msg import Log

sys.path.insert(0, __file__.rsplit("/", 1)[0])
from bag_frames import pose_compose  # noqa: E402

PKG = "fpga_depth_mapper"
NODE = "/mapping_node"


def strip(frame):
    return frame[1:] if frame.startswith("/") else frame


def truth_poses(bag_file, camera, world="world"):
    """{stamp (ns): ((t), (q))} world -> camera from the bag's /tf: the
    transforms of each message chained (frame ids without slashes)."""
    poses = {}
    with rosbag.Bag(bag_file) as bag:
        for _, msg, _ in bag.read_messages(topics=["/tf"]):
            parent_of = {}
            for t in msg.transforms:
                tr, r = t.transform.translation, t.transform.rotation
                parent_of[strip(t.child_frame_id)] = (
                    strip(t.header.frame_id), ((tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w)),
                    t.header.stamp.to_nsec())
            frame, pose, stamp = camera, ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)), None
            while frame in parent_of and frame != world:
                parent, link, stamp = parent_of[frame]
                pose = pose_compose(link, pose)
                frame = parent
            if frame == world and stamp is not None:
                poses[stamp] = pose
    return poses


def image_stamps(bag_file, topic):
    with rosbag.Bag(bag_file) as bag:
        return [m.header.stamp.to_nsec() for _, m, _ in bag.read_messages(topics=[topic])]


def distance(a, b):
    return math.sqrt(sum((x - y) ** 2 for x, y in zip(a, b)))


class PublicBagTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("public_bag_check")
        cls.mode = rospy.get_param("~pose_mode")
        cls.stamps = image_stamps(rospy.get_param("~bag"), rospy.get_param("~image_topic"))
        cls.truth = truth_poses(rospy.get_param("~truth_bag"), rospy.get_param("~camera_frame"))
        cls.lock = threading.Lock()
        cls.stats, cls.keyframes, cls.poses, cls.log = [], {}, [], []
        cls.keyframe_log = []
        rospy.Subscriber(NODE + "/stats", MappingStats, cls.on_stats, queue_size=500)
        rospy.Subscriber(NODE + "/keyframe", Keyframe, cls.on_keyframe, queue_size=50)
        rospy.Subscriber(NODE + "/pose", PoseStamped, cls.on_pose, queue_size=500)
        rospy.Subscriber("/rosout_agg", Log, cls.on_log, queue_size=1000)
        # Until the stats of the last image, or 20 s without new stats once
        # some came (the bag is kept alive; wall time).
        last = cls.stamps[-1]
        deadline = time.time() + rospy.get_param("~timeout", 150)
        last_count, last_change = 0, time.time()
        while time.time() < deadline and not rospy.is_shutdown():
            with cls.lock:
                n = len(cls.stats)
                done = any(s.header.stamp.to_nsec() >= last for s in cls.stats)
            if done:
                time.sleep(1.0)  # the last keyframe message
                break
            if n != last_count:
                last_count, last_change = n, time.time()
            elif n > 0 and time.time() - last_change > 20:
                break
            time.sleep(0.2)

    @classmethod
    def on_stats(cls, msg):
        with cls.lock:
            cls.stats.append(msg)

    @classmethod
    def on_keyframe(cls, msg):
        with cls.lock:
            cls.keyframes[msg.id] = msg
            # With the number of frames tracked or refined when it came.
            cls.keyframe_log.append((msg, sum(1 for s in cls.stats if s.pose_outcome in
                                              ("tracked", "refine_fell_back", "given"))))

    @classmethod
    def on_pose(cls, msg):
        with cls.lock:
            cls.poses.append(msg)

    @classmethod
    def on_log(cls, msg):
        if msg.name == NODE:
            with cls.lock:
                cls.log.append(msg.msg)

    def nearest_truth(self, stamp_ns):
        best = min(self.truth, key=lambda s: abs(s - stamp_ns))
        self.assertLess(abs(best - stamp_ns), 5e6, "no ground truth near %d" % stamp_ns)
        return self.truth[best]

    def test_maps(self):
        with self.lock:
            stats, keyframes, poses, log = (list(self.stats), dict(self.keyframes),
                                            list(self.poses), list(self.log))
            keyframe_log = list(self.keyframe_log)
        out = os.environ.get("FDM_PUBLIC_BAG_TRAJECTORY")
        if out:  # for evaluate_trajectory: ~pose (track) or the keyframes (given, refine)
            with open(out, "w") as f:
                rows = ([(p.header.stamp, p.pose) for p in poses] if poses else
                        sorted(((k.header.stamp, k.pose) for k in keyframes.values()),
                               key=lambda r: r[0]))
                for stamp, p in rows:
                    f.write("%.9f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n" % (
                        stamp.to_sec(), p.position.x, p.position.y, p.position.z,
                        p.orientation.x, p.orientation.y, p.orientation.z, p.orientation.w))
        frames = len(self.stamps)
        mapped = sum(1 for s in stats if s.mapped)
        outcomes = {}
        for s in stats:
            outcomes[s.pose_outcome] = outcomes.get(s.pose_outcome, 0) + 1
        rejected = stats[-1].rejected_frames if stats else 0
        print("%s: %d frames in the bag, %d with ~stats, %d mapped, %d keyframes, %d rejected, "
              "outcomes %s" % (self.mode, frames, len(stats), mapped, len(keyframes), rejected,
                               outcomes))
        self.assertTrue(stats, "no ~stats at all; node log:\n" + "\n".join(log[-20:]))
        slash = [m for m in log if "cannot start with a '/'" in m or "leading slash" in m
                 and "no pose" in m]
        self.assertFalse(slash, "frames refused for their frame ids:\n" + "\n".join(slash[:5]))
        share = rospy.get_param("~min_mapped_share")
        self.assertGreaterEqual(mapped, share * frames,
                                "%d of %d frames mapped (at least %.0f %% expected); node log:\n%s"
                                % (mapped, frames, 100 * share, "\n".join(log[-20:])))

        if self.mode in ("given", "refine"):
            bound = rospy.get_param("~max_keyframe_error")
            errors = []
            # Every keyframe message, each in ~world_frame (refine used to
            # publish those before its alignment in the tracker's frame).
            checked = [k for k, _ in keyframe_log]
            print("%s: %d keyframe messages" % (self.mode, len(checked)))
            for k in checked:
                p = k.pose.position
                truth = self.nearest_truth(k.header.stamp.to_nsec())
                errors.append(distance((p.x, p.y, p.z), truth[0]))
            self.assertTrue(errors, "no keyframe received")
            print("%s: keyframe positions against the ground truth: max %.4f m, mean %.4f m over "
                  "%d keyframes" % (self.mode, max(errors), sum(errors) / len(errors),
                                    len(errors)))
            self.assertLessEqual(max(errors), bound)
        else:
            self.assertGreaterEqual(len(poses), share * frames, "%d tracked poses" % len(poses))
            est = [(p.pose.position.x, p.pose.position.y, p.pose.position.z) for p in poses]
            gt = [self.nearest_truth(p.header.stamp.to_nsec())[0] for p in poses]
            pairs = [(i, j) for i in range(len(est)) for j in range(i + 1, len(est))]
            de = [distance(est[i], est[j]) for i, j in pairs]
            dg = [distance(gt[i], gt[j]) for i, j in pairs]
            scale = sum(a * b for a, b in zip(de, dg)) / max(1e-12, sum(a * a for a in de))
            rmse = math.sqrt(sum((scale * a - b) ** 2 for a, b in zip(de, dg)) / len(pairs))
            path = sum(distance(gt[i], gt[i + 1]) for i in range(len(gt) - 1))
            print("track: %d poses, scale %.4f, pairwise-distance RMSE %.4f m = %.2f %% of the "
                  "%.3f m path" % (len(poses), scale, rmse, 100 * rmse / path, path))
            self.assertLessEqual(rmse / path, rospy.get_param("~max_track_error"))


if __name__ == "__main__":
    rostest.rosrun(PKG, "public_bag_check", PublicBagTest, sys.argv)
