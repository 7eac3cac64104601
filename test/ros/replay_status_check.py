#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""rostest checker of replay_status.test: scripts/replay.sh (replay.launch
through roslaunch, which always exits 0) ends with the replay's outcome.

Runs the command a user runs, each on its own master (a free port):
  - the test bag: exit 0, "replay: mapped ..."
  - the same bag with every image black (a lens cap): nothing can be mapped,
    exit 1, "replay: nothing mapped ... dark"
  - backend:=fpga without a board: the node exits 2 at start, and so does
    the command
"""
import os
import socket
import subprocess
import sys
import tempfile
import unittest

import rosbag
import rospy
import rostest

PKG = "fpga_depth_mapper"


def free_port():
    with socket.socket() as s:
        s.bind(("localhost", 0))
        return s.getsockname()[1]


def write_black_bag(src, dst):
    """src with every sensor_msgs/Image's pixels set to 0."""
    with rosbag.Bag(src) as inb, rosbag.Bag(dst, "w") as outb:
        for topic, msg, t in inb.read_messages():
            if msg._type == "sensor_msgs/Image":
                msg.data = bytes(len(msg.data))
            outb.write(topic, msg, t)


def replay(*args):
    """(exit code, output) of `rosrun fpga_depth_mapper replay.sh args`."""
    env = dict(os.environ)
    env["ROS_MASTER_URI"] = "http://localhost:%d" % free_port()
    env["ROS_HOSTNAME"] = "localhost"
    p = subprocess.run(["rosrun", PKG, "replay.sh"] + list(args) + ["threads:=1"],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, env=env,
                       timeout=150, universal_newlines=True)
    return p.returncode, p.stdout


class ReplayStatusTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.bag = [a for a in rospy.myargv()[1:] if a.endswith(".bag")][0]
        cls.tmp = tempfile.mkdtemp(prefix="fdm_replay_status.")
        cls.black = os.path.join(cls.tmp, "black.bag")
        write_black_bag(cls.bag, cls.black)

    def test_a_mapped_bag_exits_zero(self):
        rc, out = replay("bag:=" + self.bag)
        print(out[-3000:])
        self.assertEqual(rc, 0, out[-3000:])
        self.assertIn("replay: mapped", out)

    def test_a_bag_that_maps_nothing_exits_one(self):
        rc, out = replay("bag:=" + self.black)
        print(out[-3000:])
        self.assertEqual(rc, 1, out[-3000:])
        self.assertIn("replay: nothing mapped", out)
        self.assertIn("dark", out)

    def test_the_node_s_exit_code_when_it_stops(self):
        rc, out = replay("bag:=" + self.bag, "backend:=fpga")
        print(out[-3000:])
        self.assertEqual(rc, 2, out[-3000:])
        self.assertIn("mapping_node exited with status 2", out)

    def test_rosrun_crawls_no_file_system_loop(self):
        # The workspace inside the repo linked back to it: rosrun's `find -L`
        # printed "find: File system loop detected" on every call.
        for cmd in (["rospack", "find", PKG], ["rosrun", PKG, "replay.sh", "--help"],
                    ["rosrun", PKG, "offline_mapper", "--help"]):
            p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               timeout=60, universal_newlines=True)
            self.assertEqual(p.returncode, 0, "%s: %s" % (cmd, p.stderr))
            self.assertNotIn("File system loop", p.stderr, cmd)
            self.assertNotIn("find:", p.stderr, cmd)

    def test_rviz_fixed_frame_follows_world_frame(self):
        # rviz:=true with world_frame:=/map: rviz's fixed frame is map (the
        # slash dropped, as the node drops it), not the config's world.
        def rviz_args(*args):
            p = subprocess.run(["roslaunch", "--args", "rviz", PKG, "replay.launch",
                                "bag:=/tmp/none.bag", "rviz:=true"] + list(args),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=60,
                               universal_newlines=True)
            self.assertEqual(p.returncode, 0, p.stderr)
            return p.stdout
        self.assertIn(" -f map ", rviz_args("world_frame:=/map"))
        self.assertNotIn(" -f ", rviz_args())


if __name__ == "__main__":
    rostest.rosrun(PKG, "replay_status_check", ReplayStatusTest, sys.argv)
