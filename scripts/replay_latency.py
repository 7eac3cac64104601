#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Real-time figure of the node: replays a bag through launch/replay.launch
with every output of the node subscribed and measures

  - the share of the bag's frames the node mapped (a MappingStats message
    with mapped = true for the frame's stamp; the first frame of a sequence
    and the frames that become keyframes are processed but not "mapped") and
    the share it processed at all (any MappingStats for the stamp; the rest
    were dropped by the node's queue, ~queue_size);
  - the latency from the image to the frame's outputs: wall time from this
    listener receiving the image to it receiving the frame's MappingStats
    (published after depth, points, keyframe of that frame), mean, p99, max;
    beside it the node's own latency_ms (image stamp to publication, in the
    replay's simulated time, 10 ms clock granularity).

--outputs LIST subscribes only to those outputs of the node (names under
/mapping_node, e.g. depth,camera_info,points,pose) instead of every one: the
node builds no message nobody subscribes to, so this is the figure for a
robot that takes depth, points and pose and not the debug images.
--pose-mode refine|track runs the node with that ~pose_mode (replay.launch
pose_mode); a third table then gives the tracker's time per tracked frame
from ~stats, the pose outcomes and the frames the node's queue dropped.

Standard library, rospy and rosbag only (no numpy). Needs a sourced
workspace (devel/setup.bash) for the fpga_depth_mapper messages.

usage: replay_latency.py --bag BAG [--threads 2] [--rate 1.0]
                         [--pose-mode given|refine|track] [--outputs LIST]
                         [--param NAME=VALUE ...] [--launch-prefix CMD]
                         [--label TEXT] [--markdown FILE] [--digest FILE]
                         [--trajectory FILE]

--digest FILE writes one line per received output message: topic, header
stamp (ns) and the MD5 of its serialized bytes after the header's seq (the
publisher's counter): two builds' outputs for the same frames compare with
`join` on the first two columns.
"""
import argparse
import hashlib
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

import rosbag
import rosgraph
import rospkg
import rospy
from rospy.msg import AnyMsg

NODE = "/mapping_node"
IMAGE_TOPIC = "/camera/image_raw"


def header_stamp(raw):
    """Stamp of a serialized message whose first field is a std_msgs/Header."""
    _seq, secs, nsecs = struct.unpack_from("<III", raw, 0)
    return secs * 1000000000 + nsecs


def percentile(values, q):
    """Nearest-rank percentile, q in (0, 1]."""
    v = sorted(values)
    rank = max(1, min(len(v), int(math.ceil(q * len(v)))))
    return v[rank - 1]


class Listener:
    def __init__(self):
        self.lock = threading.Lock()
        self.image_wall = {}    # stamp -> wall time the image arrived
        self.stats_wall = {}    # stamp -> (wall time, mapped, node latency ms)
        self.stages = []        # per MappingStats: the node's stage times (ms)
        self.modelled = (0, 0, 0)  # last (modelled_updates, unmodelled_updates, frames with a figure)
        self.tracking_ms = []   # per MappingStats with tracking_ran
        self.outcomes = {}      # pose_outcome -> count
        self.dropped = 0        # last dropped_frames (the node's queue)
        self.output_counts = {}
        self.subscribers = []
        self.digests = None     # [(topic, stamp ns, md5)] with --digest

    def on_image(self, msg):
        now = time.monotonic()
        with self.lock:
            self.image_wall.setdefault(header_stamp(msg._buff), now)

    def on_stats(self, msg):
        now = time.monotonic()
        stamp = msg.header.stamp.to_nsec()
        with self.lock:
            self.stats_wall.setdefault(stamp, (now, bool(msg.mapped), float(msg.latency_ms)))
            # output_ms: 0 from a node before the publishing thread (none then).
            self.stages.append({"input": msg.input_ms, "pose": msg.pose_ms,
                                "mapper": msg.frame_ms, "update": msg.update_ms,
                                "output": getattr(msg, "output_ms", 0.0),
                                "publish": msg.publish_ms, "mapped": bool(msg.mapped)})
            self.modelled = (msg.modelled_updates, msg.unmodelled_updates,
                             self.modelled[2] + (1 if msg.modelled_hw_ms > 0 else 0))
            if msg.tracking_ran:
                self.tracking_ms.append(float(msg.tracking_ms))
            self.outcomes[msg.pose_outcome] = self.outcomes.get(msg.pose_outcome, 0) + 1
            self.dropped = max(self.dropped, int(msg.dropped_frames))

    def on_output(self, topic):
        def callback(msg):
            digest = None
            if self.digests is not None and len(msg._buff) >= 12:
                digest = (topic, header_stamp(msg._buff), hashlib.md5(msg._buff[4:]).hexdigest())
            with self.lock:
                self.output_counts[topic] = self.output_counts.get(topic, 0) + 1
                if digest:
                    self.digests.append(digest)
        return callback


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--bag", required=True)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--rate", type=float, default=1.0)
    ap.add_argument("--delay", type=float, default=5.0,
                    help="s between the node's start and the bag's first message")
    ap.add_argument("--param", action="append", default=[],
                    help="extra ~parameter of the node, NAME=VALUE (YAML value)")
    ap.add_argument("--launch-prefix", default="",
                    help="prefix of the node's command (replay.launch launch_prefix), e.g. "
                         "'perf record -g -o FILE' to profile the node on the replay")
    ap.add_argument("--pose-mode", default="given", choices=("given", "refine", "track"),
                    help="the node's ~pose_mode (replay.launch pose_mode)")
    ap.add_argument("--outputs", default="all",
                    help="outputs to subscribe to besides stats, comma-separated names under "
                         "%s (e.g. depth,camera_info,points,pose), or all" % NODE)
    ap.add_argument("--label", default="")
    ap.add_argument("--markdown", default="")
    ap.add_argument("--trajectory", default="",
                    help="file for the node's ~pose (track) in TUM format, one line per pose "
                         "(evaluate_trajectory takes it)")
    ap.add_argument("--digest", default="",
                    help="file for the MD5 of every output message (topic, stamp, md5)")
    args = ap.parse_args()

    # A master of our own on a free port: never another session's roscore.
    with socket.socket() as sock:
        sock.bind(("localhost", 0))
        port = sock.getsockname()[1]
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port

    with open("/proc/loadavg") as f:
        load_at_start = " ".join(f.read().split()[:3])
    bag = rosbag.Bag(args.bag)
    bag_images = bag.get_message_count(topic_filters=[IMAGE_TOPIC])
    info = bag.get_type_and_topic_info().topics.get(IMAGE_TOPIC)
    bag.close()
    if bag_images == 0:
        sys.exit("replay_latency: %s has no %s messages" % (args.bag, IMAGE_TOPIC))
    fps = info.frequency if info and info.frequency else float("nan")

    package = rospkg.RosPack().get_path("fpga_depth_mapper")
    params = os.path.join(package, "config", "mapping.yaml")
    tmp = None
    if args.param:
        tmp = tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False)
        with open(params) as f:
            tmp.write(f.read() + "\n")
        for p in args.param:
            name, _, value = p.partition("=")
            if not name or not value:
                sys.exit("replay_latency: --param needs NAME=VALUE, got '%s'" % p)
            tmp.write("%s: %s\n" % (name, value))
        tmp.close()
        params = tmp.name

    cmd = ["roslaunch", "-p", str(port), "fpga_depth_mapper", "replay.launch", "bag:=" + os.path.abspath(args.bag),
           "threads:=%d" % args.threads, "rate:=%g" % args.rate, "delay:=%g" % args.delay,
           "backend:=emulation", "params:=" + params, "pose_mode:=" + args.pose_mode]
    if args.launch_prefix:
        cmd.append("launch_prefix:=" + args.launch_prefix)
    log = open(os.path.join(tempfile.gettempdir(), "replay_latency_roslaunch.log"), "w")
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    listener = Listener()
    if args.digest:
        listener.digests = []
    try:
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if launch.poll() is not None or time.monotonic() > deadline:
                sys.exit("replay_latency: roslaunch did not bring up a master (log: %s)" % log.name)
            time.sleep(0.1)
        from fpga_depth_mapper.msg import MappingStats  # needs the sourced workspace
        rospy.init_node("replay_latency", anonymous=True, disable_signals=True)
        listener.subscribers.append(
            rospy.Subscriber(IMAGE_TOPIC, AnyMsg, listener.on_image, tcp_nodelay=True,
                             queue_size=100))
        listener.subscribers.append(
            rospy.Subscriber(NODE + "/stats", MappingStats, listener.on_stats, tcp_nodelay=True,
                             queue_size=100))
        poses = []
        if args.trajectory:
            from geometry_msgs.msg import PoseStamped

            def on_pose(msg):
                p, q = msg.pose.position, msg.pose.orientation
                with listener.lock:
                    poses.append("%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % (
                        msg.header.stamp.to_sec(), p.x, p.y, p.z, q.x, q.y, q.z, q.w))
            listener.subscribers.append(
                rospy.Subscriber(NODE + "/pose", PoseStamped, on_pose, tcp_nodelay=True,
                                 queue_size=100))
        # Every other output of the node (or those of --outputs), as it
        # appears (AnyMsg: no deserialization here, but the node serializes
        # and sends each one).
        subscribed = {NODE + "/stats"}
        wanted = None if args.outputs == "all" else {
            NODE + "/" + name.strip() for name in args.outputs.split(",") if name.strip()}
        while launch.poll() is None:
            try:
                topics = rospy.get_published_topics(NODE)
            except Exception:  # master going down at the end
                topics = []
            for topic, _type in topics:
                if topic not in subscribed and (wanted is None or topic in wanted):
                    subscribed.add(topic)
                    listener.subscribers.append(
                        rospy.Subscriber(topic, AnyMsg, listener.on_output(topic),
                                         tcp_nodelay=True, queue_size=10))
            time.sleep(0.2)
    finally:
        if launch.poll() is None:
            os.killpg(launch.pid, signal.SIGINT)
            launch.wait(timeout=30)
        log.close()
        if tmp is not None:
            os.unlink(tmp.name)

    with listener.lock:
        images = dict(listener.image_wall)
        stats = dict(listener.stats_wall)
        outputs = dict(listener.output_counts)
        stages = list(listener.stages)
        modelled = listener.modelled
        tracking_ms = list(listener.tracking_ms)
        outcomes = dict(listener.outcomes)
        dropped = listener.dropped
    processed = len(stats)
    mapped = sum(1 for v in stats.values() if v[1])
    lat = [(stats[s][0] - images[s]) * 1e3 for s in stats if s in images]
    node_lat = [v[2] for v in stats.values()]
    label = args.label or os.path.basename(args.bag)
    lines = [
        "| run | frames in bag | images received | processed | mapped | mapped share "
        "| latency mean ms | latency p99 ms | latency max ms | node latency_ms mean / p99 |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---|",
    ]
    if lat:
        lines.append(
            "| %s | %d (%.0f fps, rate %g, %d threads) | %d | %d | %d | %.1f %% | %.1f | %.1f | %.1f "
            "| %.1f / %.1f |" % (
                label, bag_images, fps, args.rate, args.threads, len(images), processed, mapped,
                100.0 * mapped / bag_images, sum(lat) / len(lat), percentile(lat, 0.99), max(lat),
                sum(node_lat) / len(node_lat), percentile(node_lat, 0.99)))
    else:
        lines.append("| %s | %d | %d | %d | %d | %.1f %% | - | - | - | - |" % (
            label, bag_images, len(images), processed, mapped, 100.0 * mapped / bag_images))
    # The node's own stage times (~stats, wall time): the mapping thread's
    # (input, pose, mapper, output: handing the frame's images to the
    # publishing thread) and the publishing thread's (publish).
    lines += ["", "| run | node stage (ms, wall, ~stats) | input | pose | mapper (frame_ms) "
              "| of it map update (mapped frames) | output | mapping thread sum "
              "| publish (publishing thread) |",
              "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    if stages:
        def col(name, rows):
            v = [r[name] for r in rows]
            return (sum(v) / len(v), percentile(v, 0.99)) if v else (float("nan"), float("nan"))
        mapped_rows = [r for r in stages if r["mapped"]]
        sums = [r["input"] + r["pose"] + r["mapper"] + r["output"] for r in stages]
        for k, label_k in ((0, "mean"), (1, "p99")):
            lines.append("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |" % (
                label, label_k, col("input", stages)[k], col("pose", stages)[k],
                col("mapper", stages)[k], col("update", mapped_rows)[k],
                col("output", stages)[k],
                (sum(sums) / len(sums)) if k == 0 else percentile(sums, 0.99),
                col("publish", stages)[k]))
    text = "\n".join(lines) + "\n\nCycle simulation (off the mapping thread): %d updates simulated, " \
        "%d skipped; %d of the %d MappingStats carry a modelled time.\n" % (
            modelled[0], modelled[1], modelled[2], len(stages))
    if args.pose_mode != "given":
        # The tracker's time per tracked frame (part of frame_ms above) and
        # what happened to the poses of the frames that reached the mapper.
        # first: LSD-SLAM's random start; initializing / two_view: the
        # two-view start's frames (not mapped) and its second view.
        text += "\n| run | pose_mode | frames tracked | tracking ms mean | tracking ms p99 " \
            "| tracked | refine fell back | lost | first | initializing / two_view " \
            "| dropped by the node's queue |\n" \
            "|---|---|---:|---:|---:|---:|---:|---:|---:|---|---:|\n"
        start = "%d / %d" % (outcomes.get("initializing", 0), outcomes.get("two_view", 0))
        if tracking_ms:
            text += "| %s | %s | %d | %.1f | %.1f | %d | %d | %d | %d | %s | %d |\n" % (
                label, args.pose_mode, len(tracking_ms), sum(tracking_ms) / len(tracking_ms),
                percentile(tracking_ms, 0.99), outcomes.get("tracked", 0),
                outcomes.get("refine_fell_back", 0), outcomes.get("lost", 0),
                outcomes.get("first", 0), start, dropped)
        else:
            text += "| %s | %s | 0 | - | - | - | - | - | - | %s | %d |\n" % (
                label, args.pose_mode, start, dropped)
    text += "\nLoad average at the start of this replay: %s.\n" % load_at_start
    text += "\nOutputs received: " + ", ".join(
        "%s %d" % (t, n) for t, n in sorted(outputs.items())) + "\n"
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    if args.trajectory:
        with open(args.trajectory, "w") as f:
            f.write("# timestamp tx ty tz qx qy qz qw (the node's ~pose)\n")
            for line in sorted(poses, key=lambda l: float(l.split()[0])):
                f.write(line + "\n")
    if args.digest:
        with open(args.digest, "w") as f:
            for topic, stamp, md5 in listener.digests:  # arrival order
                f.write("%s %d %s\n" % (topic, stamp, md5))
    if not stats:
        sys.exit("replay_latency: no MappingStats received (roslaunch log: %s)" % log.name)


if __name__ == "__main__":
    main()
