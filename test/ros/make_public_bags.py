#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Writes bags in the exact formats of the public TUM RGB-D and EuRoC MAV
recordings from the shared excerpts (../shared/data/tum_fr3_teddy and
../shared/data/euroc_mh05), for public_bag_*.test:

  OUT/tum_fr3_teddy.bag  as rgbd_dataset_freiburg3_*.bag: /camera/rgb/image_color
      (rgb8, frame_id "/openni_rgb_optical_frame"), /camera/rgb/camera_info
      (the OpenNI driver's default 525 / 525 / 319.5 / 239.5, no distortion:
      not the calibration), /tf of type tf/tfMessage: "/world" -> "/kinect"
      (motion capture) and "/kinect" -> "/openni_rgb_optical_frame", every
      frame id with its leading slash, as those bags carry them.
  OUT/euroc_mh05.bag     as MH_05_difficult.bag: /cam0/image_raw (mono8,
      frame_id "cam0", raw, distorted), no camera_info, no /tf.
  OUT/euroc_mh05_gt.bag  euroc_mh05.bag with the ground truth added by
      add_poses_to_bag (--euroc state_groundtruth_estimate0 rows,
      --sensor-yaml cam0/sensor.yaml), as the README tells a user.

usage: make_public_bags.py TUM_TO_BAG ADD_POSES_TO_BAG DATA_DIR OUT_DIR
Exits 0 with a message and writes nothing if DATA_DIR lacks the excerpts.
"""
import os
import shutil
import subprocess
import sys
import tempfile

import rosbag
from sensor_msgs.msg import CameraInfo
from tf2_msgs.msg import TFMessage

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bag_frames import pose_compose, pose_inverse  # noqa: E402

TUM_FRAMES = (0, 60)     # rgb.txt rows [first, last) of the excerpt: 2 s at 30 Hz
EUROC_FRAMES = (60, 120)  # after the lift-off: 3 s at 20 Hz
TUM_IMAGE, TUM_INFO = "/camera/rgb/image_color", "/camera/rgb/camera_info"
TUM_CAMERA, TUM_KINECT, TUM_WORLD = "/openni_rgb_optical_frame", "/kinect", "/world"
EUROC_IMAGE, EUROC_FRAME = "/cam0/image_raw", "cam0"
# The optical frame on the Kinect's mocap marker frame (x forward, y left,
# z up): a made-up mounting, the chain is what matters.
KINECT_FROM_CAMERA = ((0.0, -0.02, -0.06), (-0.5, 0.5, -0.5, 0.5))


class TfMessage(TFMessage):
    """The ROS 1 tf/tfMessage of the TUM bags: tf2_msgs/TFMessage's
    definition and MD5 under the old type name."""
    _type = "tf/tfMessage"


def subset(src, dst, rows):
    """A TUM-layout folder with rgb.txt rows [rows[0], rows[1]) of src."""
    os.makedirs(dst)
    with open(os.path.join(src, "rgb.txt")) as f:
        entries = [line for line in f if line.strip() and not line.startswith("#")]
    with open(os.path.join(dst, "rgb.txt"), "w") as f:
        f.writelines(entries[rows[0]:rows[1]])
    for name in ("groundtruth.txt", "camera.txt"):
        shutil.copy(os.path.join(src, name), dst)
    os.symlink(os.path.join(src, "rgb"), os.path.join(dst, "rgb"))


def run(*args):
    subprocess.run(list(args), check=True, stdout=subprocess.DEVNULL)


def openni_default_info(header, width, height):
    info = CameraInfo()
    info.header = header
    info.width, info.height = width, height
    info.distortion_model = "plumb_bob"
    info.D = [0.0] * 5
    info.K = [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]
    info.R = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
    info.P = [525.0, 0.0, 319.5, 0.0, 0.0, 525.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


def tum_style(src_bag, out_bag):
    with rosbag.Bag(src_bag) as src, rosbag.Bag(out_bag, "w") as out:
        for topic, msg, t in src.read_messages():
            if topic == TUM_IMAGE:
                mono = bytes(msg.data)
                rgb = bytearray(3 * len(mono))
                rgb[0::3] = mono
                rgb[1::3] = mono
                rgb[2::3] = mono
                msg.encoding, msg.step, msg.data = "rgb8", 3 * msg.width, bytes(rgb)
                msg.header.frame_id = TUM_CAMERA
                out.write(topic, msg, t)
            elif topic == TUM_INFO:
                msg.header.frame_id = TUM_CAMERA
                out.write(topic, openni_default_info(msg.header, msg.width, msg.height), t)
            elif topic == "/tf":
                tf = TfMessage()
                for c in msg.transforms:  # world -> camera: split at the Kinect
                    tr, r = c.transform.translation, c.transform.rotation
                    world_from_camera = ((tr.x, tr.y, tr.z), (r.x, r.y, r.z, r.w))
                    world_from_kinect = pose_compose(world_from_camera,
                                                     pose_inverse(KINECT_FROM_CAMERA))
                    for parent, child, pose in ((TUM_WORLD, TUM_KINECT, world_from_kinect),
                                                (TUM_KINECT, TUM_CAMERA, KINECT_FROM_CAMERA)):
                        m = type(c)()
                        m.header.stamp = c.header.stamp
                        m.header.frame_id, m.child_frame_id = parent, child
                        (m.transform.translation.x, m.transform.translation.y,
                         m.transform.translation.z) = pose[0]
                        (m.transform.rotation.x, m.transform.rotation.y,
                         m.transform.rotation.z, m.transform.rotation.w) = pose[1]
                        tf.transforms.append(m)
                out.write("/tf", tf, t)


def euroc_style(src_bag, out_bag):
    with rosbag.Bag(src_bag) as src, rosbag.Bag(out_bag, "w") as out:
        for topic, msg, t in src.read_messages(topics=[EUROC_IMAGE]):
            msg.header.frame_id = EUROC_FRAME
            out.write(topic, msg, t)


def main():
    if len(sys.argv) != 5:
        print(__doc__, file=sys.stderr)
        return 2
    to_bag, add_poses, data, out = sys.argv[1:]
    tum_dir, euroc_dir = os.path.join(data, "tum_fr3_teddy"), os.path.join(data, "euroc_mh05")
    if not (os.path.isdir(tum_dir) and os.path.isdir(euroc_dir)):
        print("make_public_bags.py: %s has no tum_fr3_teddy / euroc_mh05: no bags written "
              "(the public_bag tests skip)" % data)
        return 0
    os.makedirs(out, exist_ok=True)
    tmp = tempfile.mkdtemp()
    try:
        subset(tum_dir, os.path.join(tmp, "tum"), TUM_FRAMES)
        run(to_bag, "--dataset", os.path.join(tmp, "tum"), "--out", os.path.join(tmp, "tum.bag"),
            "--no-depth", "--image-topic", TUM_IMAGE, "--camera-info-topic", TUM_INFO)
        tum_style(os.path.join(tmp, "tum.bag"), os.path.join(tmp, "tum_style.bag"))
        subset(euroc_dir, os.path.join(tmp, "euroc"), EUROC_FRAMES)
        run(to_bag, "--dataset", os.path.join(tmp, "euroc"), "--out",
            os.path.join(tmp, "euroc.bag"), "--no-depth", "--no-poses",
            "--image-topic", EUROC_IMAGE)
        euroc_style(os.path.join(tmp, "euroc.bag"), os.path.join(tmp, "euroc_style.bag"))
        meta = os.path.join(euroc_dir, "source_meta")
        run(add_poses, "--bag", os.path.join(tmp, "euroc_style.bag"),
            "--out", os.path.join(tmp, "euroc_gt.bag"), "--image-topic", EUROC_IMAGE,
            "--euroc", os.path.join(meta, "state_groundtruth_estimate0_subset.csv"),
            "--sensor-yaml", os.path.join(meta, "cam0_sensor.yaml"))
        for name, target in (("tum_style.bag", "tum_fr3_teddy.bag"),
                             ("euroc_style.bag", "euroc_mh05.bag"),
                             ("euroc_gt.bag", "euroc_mh05_gt.bag")):
            shutil.move(os.path.join(tmp, name), os.path.join(out, target))
    finally:
        shutil.rmtree(tmp)
    print("make_public_bags.py: wrote tum_fr3_teddy.bag, euroc_mh05.bag, euroc_mh05_gt.bag "
          "in %s" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
