# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Helpers of the rostest checkers (test/ros/*_check.py): the frames of the
rendered test bag, a /rosout warning log and the pose arithmetic of the
checkers (pure Python: numpy is not a dependency)."""
import math
import threading
import time

import rosbag
import rospy
from rosgraph_msgs.msg import Log
from sensor_msgs.msg import CameraInfo
from tf2_msgs.msg import TFMessage


def read_frames(bag, image_topic="/camera/image_raw", camera_info_topic="/camera/camera_info"):
    """The frames of a tum_to_bag bag that have an image, a camera_info and a
    /tf transform of the same stamp: a list of (image, camera_info,
    TransformStamped) in stamp order. The image is a sensor_msgs/Image or,
    for <image>/compressed, a sensor_msgs/CompressedImage."""
    images, infos, poses = {}, {}, {}
    with rosbag.Bag(bag) as b:
        for topic, msg, _ in b.read_messages(topics=[image_topic, camera_info_topic, "/tf"]):
            if topic == image_topic:
                images[msg.header.stamp] = msg
            elif topic == camera_info_topic:
                infos[msg.header.stamp] = msg
            else:
                for t in msg.transforms:
                    poses[t.header.stamp] = t
    return [(images[s], infos[s], poses[s]) for s in sorted(images) if s in infos and s in poses]


class FramePublisher:
    """Publishes frames (image, camera_info, TransformStamped) to a node under
    test on wall time: the image on `image_topic` (of `image_type`), the
    camera_info on `info_topic`, the transform on /tf first. Waits until
    `subscribers` nodes have subscribed to the image; stamps are then
    `base` (the time it started) + an offset."""

    def __init__(self, image_type, image_topic="/test/image", info_topic="/test/camera_info",
                 subscribers=1, timeout=30.0):
        self.image_pub = rospy.Publisher(image_topic, image_type, queue_size=5)
        self.info_pub = rospy.Publisher(info_topic, CameraInfo, queue_size=5)
        self.tf_pub = rospy.Publisher("/tf", TFMessage, queue_size=10)
        deadline = time.time() + timeout
        while time.time() < deadline and self.image_pub.get_num_connections() < subscribers:
            time.sleep(0.1)
        time.sleep(1.0)
        self.base = rospy.Time.now()

    def publish(self, image, info, transform, offset):
        """Stamps the three messages (modified in place) base + offset
        (rospy.Duration) and publishes them, the transform 20 ms ahead."""
        stamp = self.base + offset
        image.header.stamp = info.header.stamp = transform.header.stamp = stamp
        self.tf_pub.publish(TFMessage([transform]))
        time.sleep(0.02)
        self.info_pub.publish(info)
        self.image_pub.publish(image)


class WarningLog:
    """Warnings (and errors) of the given nodes on /rosout, with wall times."""

    def __init__(self, nodes, level=Log.WARN):
        self.lock = threading.Lock()
        self.nodes = set(nodes)
        self.level = level
        self.entries = []  # (wall time, node, text)
        rospy.Subscriber("/rosout", Log, self._on_log, queue_size=500)

    def _on_log(self, msg):
        if msg.level >= self.level and msg.name in self.nodes:
            with self.lock:
                self.entries.append((time.time(), msg.name, msg.msg))

    def since(self, t0, node, text):
        with self.lock:
            return [e for e in self.entries if e[0] >= t0 and e[1] == node and text in e[2]]


# Poses as (translation (x, y, z), quaternion (x, y, z, w)).
def quat_multiply(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quat_rotate(q, v):
    x, y, z, _ = quat_multiply(quat_multiply(q, (v[0], v[1], v[2], 0.0)),
                               (-q[0], -q[1], -q[2], q[3]))
    return (x, y, z)


def pose_inverse(p):
    t, q = p
    qi = (-q[0], -q[1], -q[2], q[3])
    ti = quat_rotate(qi, t)
    return ((-ti[0], -ti[1], -ti[2]), qi)


def pose_compose(a, b):
    """a * b: b's pose expressed through a."""
    rt = quat_rotate(a[1], b[0])
    return ((a[0][0] + rt[0], a[0][1] + rt[1], a[0][2] + rt[2]), quat_multiply(a[1], b[1]))


def pose_of_transform(t):
    tr, r = t.transform.translation, t.transform.rotation
    return ((tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w))


def rotation_angle_deg(q):
    return math.degrees(2.0 * math.acos(min(1.0, abs(q[3]) / math.sqrt(sum(c * c for c in q)))))
