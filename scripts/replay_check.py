#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""The verdict of a replay (launch/replay.launch): did the node map the bag?

Watches the node's ~stats (fpga_depth_mapper/MappingStats) while the bag
plays on simulated time. When the clock has come to the bag's last message
(within 1 s) and neither it moved nor ~stats arrived for ~settle_s (wall
time: the player has ended, the node has mapped its last frames), it
prints one line and exits:

  0  the map has points: "replay: mapped M of N frames, K keyframes, P valid
     points in the last keyframe"
  1  nothing was mapped ("replay: nothing mapped: N frames reached the
     mapper, none gave the map a point (last start_state: ...)"), or no
     frame reached the mapper at all, or the replay stopped before the bag's
     end (the node died, Ctrl-C)

replay.launch starts it with required="true", so its exit ends the launch.
roslaunch itself always exits 0: scripts/replay.sh runs the launch and
returns this verdict (from ~status_file) or the node's own non-zero exit.

Parameters: ~bag (the bag played), ~node (/mapping_node), ~status_file
("": none; else the exit code and the line are written there),
~settle_s (3).
"""
import os
import sys
import threading
import time

import rosbag
import rospy
from fpga_depth_mapper.msg import MappingStats


class Verdict:
    def __init__(self):
        self.lock = threading.Lock()
        self.frames = 0
        self.mapped = 0
        self.keyframes = 0
        self.points = 0
        self.best_points = 0
        self.start_state = ""
        self.skipped = {}
        self.last_wall = None

    def on_stats(self, msg):
        with self.lock:
            self.frames += 1
            self.mapped += int(msg.mapped)
            self.keyframes += int(msg.new_keyframe)
            self.points = msg.valid_points
            self.best_points = max(self.best_points, msg.valid_points)
            if msg.start_state:
                self.start_state = msg.start_state
            if msg.skipped:
                self.skipped[msg.skipped] = self.skipped.get(msg.skipped, 0) + 1
            self.last_wall = time.monotonic()

    def judge(self, finished):
        """(exit code, line)."""
        with self.lock:
            if not finished:
                return 1, ("replay: stopped before the end of the bag (the node died or the "
                           "launch was interrupted): %d frames reached the mapper, %d mapped"
                           % (self.frames, self.mapped))
            if self.frames == 0:
                return 1, ("replay: nothing mapped: no frame reached the mapper (no ~stats "
                           "from the node: check the image, camera_info and pose topics and "
                           "the node's warnings)")
            if self.mapped == 0 or self.best_points == 0:
                why = []
                if self.skipped:
                    why.append("skipped: " + ", ".join(
                        "%d %s" % (n, k) for k, n in sorted(self.skipped.items())))
                if self.start_state:
                    why.append("last start_state: " + self.start_state)
                return 1, ("replay: nothing mapped: %d frames reached the mapper, none gave "
                           "the map a point%s" % (self.frames,
                                                  " (" + "; ".join(why) + ")" if why else ""))
            return 0, ("replay: mapped %d of %d frames, %d keyframes, %d valid points in the "
                       "last keyframe" % (self.mapped, self.frames, self.keyframes,
                                          self.points))


def write_status(path, code, line):
    if not path:
        return
    tmp = "%s.tmp-%d" % (path, os.getpid())
    with open(tmp, "w") as f:
        f.write("%d\n%s\n" % (code, line))
    os.replace(tmp, path)


def main():
    rospy.init_node("replay_check", disable_signals=False)
    bag_file = rospy.get_param("~bag")
    node = rospy.get_param("~node", "/mapping_node")
    status_file = rospy.get_param("~status_file", "")
    settle_s = float(rospy.get_param("~settle_s", 3.0))
    try:
        with rosbag.Bag(bag_file) as bag:
            end = rospy.Time.from_sec(bag.get_end_time())
    except Exception as e:  # rosbag raises several kinds for an unreadable bag
        line = "replay: cannot read the bag %s: %s" % (bag_file, e)
        rospy.logerr(line)
        write_status(status_file, 1, line)
        return 1

    verdict = Verdict()
    rospy.Subscriber(node + "/stats", MappingStats, verdict.on_stats, queue_size=100)
    finished = False
    # The end: the clock (rosbag play's) within a second of the bag's last
    # message and standing still, and no ~stats, for settle_s.
    near_end = end - rospy.Duration(1.0)
    last_clock, clock_moved = None, time.monotonic()
    reached_end = False
    try:
        while not rospy.is_shutdown():
            now = rospy.Time.now()
            if now != last_clock:
                last_clock, clock_moved = now, time.monotonic()
            if not now.is_zero() and now >= near_end:
                reached_end = True
                with verdict.lock:
                    last = verdict.last_wall
                quiet_since = max(clock_moved, last or 0.0)
                if time.monotonic() - quiet_since >= settle_s:
                    finished = True
                    break
            time.sleep(0.1)
    except rospy.ROSInterruptException:
        pass
    # Interrupted after the bag's end (keep_alive, Ctrl-C): judged on what
    # was mapped.
    code, line = verdict.judge(finished or reached_end)
    (rospy.loginfo if code == 0 else rospy.logerr)(line)
    print(line, file=sys.stderr if code else sys.stdout, flush=True)
    write_status(status_file, code, line)
    return code


if __name__ == "__main__":
    sys.exit(main())
