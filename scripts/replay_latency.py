#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Real-time figure of the node: replays a bag through launch/replay.launch
with every output of the node subscribed and measures

  - which of the bag's frames the node processed, mapped and took into its
    map (the second table; definitions below);
  - the latency from the image to the frame's outputs: wall time from the
    probe receiving the image to it receiving the frame's MappingStats
    (published after depth, points, keyframe of that frame), mean, p99, max;
    beside it the node's own latency_ms (image stamp to publication, in the
    replay's simulated time, 10 ms clock granularity);
  - the CPU time per frame of each process (utime + stime from
    /proc/PID/stat over the replay: the node, the probe, rosbag play, the
    launch's other processes, this script) and of the whole machine
    (/proc/stat), so that the cores can be attributed.

The subscriber is replay_probe (src/ros/replay_probe_main.cpp), a C++ node
that takes the image and the outputs without deserializing them
(topic_tools::ShapeShifter), as a robot's C++ consumers do: a Python
listener took 60-80 % of a core for depth and points at 30 fps and the node
mapped fewer frames for it. It writes one line per message to a file that
this script reads at the end; rospy is not used.

Frame figures (a frame is a stamp of the bag's image topic):
  processed    a MappingStats for the stamp: the frame reached the mapper;
  dropped      frames in bag - processed: dropped by the node's queue
               (~queue_size; its dropped_frames counter beside it) or still
               queued when the bag ended;
  start        the monocular start: frames up to the last one with
               pose_outcome initializing or two_view (the two-view start
               before the first keyframe, not a throughput loss);
  mapped       MappingStats.mapped: a map update ran on the frame;
  keyframe     MappingStats.new_keyframe: the frame became a keyframe
               (processed, not mapped: its map is the propagated one);
  entered the map  mapped or keyframe.
Shares: mapped of all frames (the ">= 95 % mapped" target as worded: with
the start and the keyframes it cannot reach 100 % even with no drops),
entered the map of the frames after the start, dropped of all frames.

--outputs LIST subscribes only to those outputs of the node (names under
/mapping_node, e.g. depth,camera_info,points,pose) instead of every one: the
node builds no message nobody subscribes to, so this is the figure for a
robot that takes depth, points and pose and not the debug images.
--pose-mode refine|track runs the node with that ~pose_mode (replay.launch
pose_mode); a further table then gives the tracker's time per tracked frame
from ~stats, the pose outcomes and the frames the node's queue dropped.

Standard library, rosbag and rosgraph only (no numpy). Needs a sourced
workspace (devel/setup.bash) with mapping_node and replay_probe built.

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
import math
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time

import rosbag
import rosgraph
import roslib.packages
import rospkg

NODE = "/mapping_node"
IMAGE_TOPIC = "/camera/image_raw"
CLK_TCK = os.sysconf("SC_CLK_TCK")
SAMPLE_PERIOD = 0.1  # s between CPU time samples


def header_stamp(raw):
    """Stamp (ns) of a serialized message whose first field is a std_msgs/Header."""
    secs = int.from_bytes(raw[4:8], "little")
    nsecs = int.from_bytes(raw[8:12], "little")
    return secs * 1000000000 + nsecs


def stamp_to_sec(ns):
    """rospy's Time.to_sec() of a stamp in ns (the trajectory's first column)."""
    return float(ns // 1000000000) + float(ns % 1000000000) / 1e9


def percentile(values, q):
    """Nearest-rank percentile, q in (0, 1]."""
    v = sorted(values)
    rank = max(1, min(len(v), int(math.ceil(q * len(v)))))
    return v[rank - 1]


def proc_stat(pid):
    """(comm, parent pid, utime + stime in s) of a process, None if it is gone."""
    try:
        with open("/proc/%d/stat" % pid) as f:
            text = f.read()
    except OSError:
        return None
    comm = text[text.index("(") + 1:text.rindex(")")]
    rest = text[text.rindex(")") + 2:].split()  # rest[n - 3] is field n of proc(5)
    return comm, int(rest[1]), (int(rest[11]) + int(rest[12])) / CLK_TCK


def machine_busy():
    """CPU seconds of the whole machine that were not idle (/proc/stat)."""
    with open("/proc/stat") as f:
        v = [int(x) for x in f.readline().split()[1:]]
    # user nice system idle iowait irq softirq steal (guest is part of user)
    return (v[0] + v[1] + v[2] + v[5] + v[6] + (v[7] if len(v) > 7 else 0)) / CLK_TCK


class CpuSampler:
    """Samples the CPU time of roslaunch and its descendants (roslaunch
    puts each node in a session of its own), the probe, this script and the
    machine every SAMPLE_PERIOD."""

    def __init__(self, launch_pid, probe_pid):
        self.fixed = {probe_pid: "replay_probe", os.getpid(): "replay_latency.py"}
        self.members = {launch_pid: "roslaunch"}  # pid -> comm of the launch's processes
        self.next_scan = 0.0
        self.samples = []      # (monotonic s, machine busy s, {pid: cpu s})

    def _scan(self):
        parent = {}
        for entry in os.listdir("/proc"):
            if entry.isdigit():
                st = proc_stat(int(entry))
                if st:
                    parent[int(entry)] = (st[1], st[0])
        grown = True
        while grown:
            grown = False
            for pid, (ppid, comm) in parent.items():
                if pid not in self.members and ppid in self.members:
                    self.members[pid] = comm
                    grown = True
        for pid in self.members:  # the name after exec (a fresh fork is still "roslaunch")
            if pid in parent:
                self.members[pid] = parent[pid][1]

    def sample(self):
        now = time.monotonic()
        if now >= self.next_scan:  # new processes of the launch (the node starts late)
            self._scan()
            self.next_scan = now + 1.0
        cpu = {}
        for pid in list(self.members) + list(self.fixed):
            st = proc_stat(pid)
            if st:
                cpu[pid] = st[2]
        self.samples.append((now, machine_busy(), cpu))

    def name(self, pid):
        if pid in self.fixed:
            return self.fixed[pid]
        comm = self.members.get(pid, "?")
        return {"mapping_node": "mapping_node", "play": "rosbag play"}.get(
            comm, "launch: roslaunch, rosmaster, rosout")

    def window(self, t0, t1):
        """CPU seconds per process name and of the machine from the last
        sample at or before t0 to the first at or after t1 (a process that
        ended before: its last sample)."""
        if not self.samples:
            return None
        first = [s for s in self.samples if s[0] <= t0]
        start = first[-1] if first else self.samples[0]
        later = [s for s in self.samples if s[0] >= t1]
        end = later[0] if later else self.samples[-1]
        ends = {}
        for s in self.samples:
            if start[0] <= s[0] <= end[0]:
                ends.update(s[2])
        per = {}
        for pid, cpu_end in ends.items():
            name = self.name(pid)
            per[name] = per.get(name, 0.0) + cpu_end - start[2].get(pid, 0.0)
        return end[0] - start[0], end[1] - start[1], per


def read_records(path):
    """The probe's file: records per kind as dicts, and whether it ended cleanly."""
    fields, records, ended = {}, {}, False
    with open(path) as f:
        for line in f:
            cols = line.rstrip("\n").split("\t")
            if not cols[0] or cols[0].startswith("#") or cols[0] == "ready":
                continue
            if cols[0] == "fields":
                fields[cols[1]] = cols[2:]
            elif cols[0] == "end":
                ended = True
            elif cols[0] in fields and len(cols) == len(fields[cols[0]]) + 1:
                records.setdefault(cols[0], []).append(dict(zip(fields[cols[0]], cols[1:])))
            else:
                raise ValueError("replay_latency: bad line in %s: %r" % (path, line))
    return records, ended


def bag_image_stamps(path):
    """Header stamps (ns) of the bag's image messages, and the topic's rate."""
    bag = rosbag.Bag(path)
    try:
        info = bag.get_type_and_topic_info().topics.get(IMAGE_TOPIC)
        stamps = [header_stamp(raw[1]) for _t, raw, _s in
                  bag.read_messages(topics=[IMAGE_TOPIC], raw=True)]
    finally:
        bag.close()
    return stamps, (info.frequency if info and info.frequency else float("nan"))


def find_probe():
    found = roslib.packages.find_node("fpga_depth_mapper", "replay_probe")
    if not found:
        sys.exit("replay_latency: replay_probe not found (build it: catkin_make replay_probe, "
                 "and source devel/setup.bash)")
    return found[0]


def stop(proc, sig, timeout):
    """Signals a process group we started and waits; SIGKILL after timeout."""
    if proc.poll() is None:
        try:
            os.killpg(proc.pid, sig)
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
        except ProcessLookupError:
            pass
    return proc.returncode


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
    outputs = "all" if args.outputs == "all" else ",".join(
        n.strip() for n in args.outputs.split(",") if n.strip())
    if not outputs:
        sys.exit("replay_latency: --outputs '%s' names no output" % args.outputs)

    # A master of our own on a free port: never a roscore already running.
    with socket.socket() as sock:
        sock.bind(("localhost", 0))
        port = sock.getsockname()[1]
    os.environ["ROS_MASTER_URI"] = "http://localhost:%d" % port

    with open("/proc/loadavg") as f:
        load_at_start = " ".join(f.read().split()[:3])
    bag_stamps, fps = bag_image_stamps(args.bag)
    bag_images = len(bag_stamps)
    if bag_images == 0:
        sys.exit("replay_latency: %s has no %s messages" % (args.bag, IMAGE_TOPIC))
    probe_exe = find_probe()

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
           "backend:=emulation", "params:=" + params, "pose_mode:=" + args.pose_mode,
           "check:=false"]
    if args.launch_prefix:
        cmd.append("launch_prefix:=" + args.launch_prefix)
    logdir = tempfile.gettempdir()
    log = open(os.path.join(logdir, "replay_latency_roslaunch.log"), "w")
    probe_log = open(os.path.join(logdir, "replay_latency_probe.log"), "w")
    records_file = tempfile.NamedTemporaryFile("w", prefix="replay_probe_", suffix=".tsv",
                                               delete=False)
    records_file.close()
    launch = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    probe = None
    probe_rc = None
    try:
        deadline = time.monotonic() + 30
        while not rosgraph.is_master_online():
            if launch.poll() is not None or time.monotonic() > deadline:
                sys.exit("replay_latency: roslaunch did not bring up a master (log: %s)" % log.name)
            time.sleep(0.1)
        probe_cmd = [probe_exe, "--out", records_file.name, "--node", NODE, "--image", IMAGE_TOPIC,
                     "--outputs", outputs]
        if args.digest:
            probe_cmd.append("--digest")
        if args.trajectory:
            probe_cmd.append("--pose")
        probe = subprocess.Popen(probe_cmd, stdout=probe_log, stderr=subprocess.STDOUT,
                                 start_new_session=True)
        # Subscribed before the bag plays (it starts --delay s after the node).
        deadline = time.monotonic() + 20
        while True:
            with open(records_file.name) as f:
                if "\nready\n" in f.read():
                    break
            if probe.poll() is not None or time.monotonic() > deadline:
                sys.exit("replay_latency: replay_probe did not start (log: %s)" % probe_log.name)
            time.sleep(0.05)
        sampler = CpuSampler(launch.pid, probe.pid)
        # The launch ends with the bag (rosbag play is required).
        while launch.poll() is None:
            sampler.sample()
            time.sleep(SAMPLE_PERIOD)
    finally:
        stop(launch, signal.SIGINT, 30)
        if probe is not None:
            probe_rc = stop(probe, signal.SIGINT, 30)
        log.close()
        probe_log.close()
        if tmp is not None:
            os.unlink(tmp.name)

    records, ended = read_records(records_file.name)
    if probe_rc != 0 or not ended:
        sys.exit("replay_latency: replay_probe failed (exit code %s, %s; log: %s, records: %s)" % (
            probe_rc, "file complete" if ended else "file incomplete", probe_log.name,
            records_file.name))
    os.unlink(records_file.name)

    images = {}  # stamp -> wall time the image arrived
    for r in records.get("image", []):
        images.setdefault(int(r["stamp_ns"]), float(r["wall"]))
    stats = {}   # stamp -> the frame's first MappingStats
    stages = []  # every MappingStats
    for r in records.get("stats", []):
        row = {k: (v if k == "pose_outcome" else float(v)) for k, v in r.items()}
        stats.setdefault(int(r["stamp_ns"]), row)
        stages.append(row)
    outputs_count = {}
    outputs_bytes = {}
    digests = []  # (topic, stamp ns, md5) in arrival order
    for r in records.get("output", []):
        outputs_count[r["topic"]] = outputs_count.get(r["topic"], 0) + 1
        outputs_bytes[r["topic"]] = outputs_bytes.get(r["topic"], 0) + int(r["bytes"])
        if r["md5"] != "-":
            digests.append((r["topic"], int(r["stamp_ns"]), r["md5"]))
    poses = ["%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f" % (
        (stamp_to_sec(int(r["stamp_ns"])),) + tuple(float(r[k]) for k in (
            "tx", "ty", "tz", "qx", "qy", "qz", "qw"))) for r in records.get("pose", [])]
    modelled = (int(stages[-1]["modelled_updates"]), int(stages[-1]["unmodelled_updates"]),
                sum(1 for r in stages if r["modelled_hw_ms"] > 0)) if stages else (0, 0, 0)
    tracking_ms = [r["tracking_ms"] for r in stages if r["tracking_ran"]]
    outcomes = {}
    for r in stages:
        outcomes[r["pose_outcome"]] = outcomes.get(r["pose_outcome"], 0) + 1
    dropped = int(max((r["dropped_frames"] for r in stages), default=0))

    processed = len(stats)
    mapped = sum(1 for v in stats.values() if v["mapped"])
    lat = [(stats[s]["wall"] - images[s]) * 1e3 for s in stats if s in images]
    node_lat = [v["latency_ms"] for v in stats.values()]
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

    # What happened to each frame of the bag (definitions in the docstring).
    start_stamps = [s for s, v in stats.items() if v["pose_outcome"] in ("initializing", "two_view")]
    start_end = max(start_stamps) if start_stamps else None
    after = [s for s in bag_stamps if start_end is None or s > start_end]
    after_set = set(after)
    keyframes = sum(1 for v in stats.values() if v["new_keyframe"] and not v["mapped"])
    entered_after = sum(1 for s, v in stats.items()
                        if s in after_set and (v["mapped"] or v["new_keyframe"]))
    processed_after = sum(1 for s in stats if s in after_set)
    not_processed = bag_images - sum(1 for s in bag_stamps if s in stats)
    pct = lambda n, d: "%.1f %%" % (100.0 * n / d) if d else "-"
    lines += ["", "| run | frames in bag | dropped (of them by the node's queue) "
              "| start: frames / initializing / two_view | frames after the start "
              "| processed after the start | mapped | keyframe, not mapped "
              "| entered the map after the start | **mapped of all** "
              "| **entered the map of the frames after the start** | **dropped of all** |",
              "|---|---:|---|---|---:|---:|---:|---:|---:|---:|---:|---:|",
              "| %s | %d | %d (%d) | %d / %d / %d | %d | %d | %d | %d | %d | %s | %s | %s |" % (
                  label, bag_images, not_processed, dropped, bag_images - len(after),
                  outcomes.get("initializing", 0), outcomes.get("two_view", 0), len(after),
                  processed_after, mapped, keyframes, entered_after, pct(mapped, bag_images),
                  pct(entered_after, len(after)), pct(not_processed, bag_images))]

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
        sums = [r["input_ms"] + r["pose_ms"] + r["frame_ms"] + r["output_ms"] for r in stages]
        for k, label_k in ((0, "mean"), (1, "p99")):
            lines.append("| %s | %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f |" % (
                label, label_k, col("input_ms", stages)[k], col("pose_ms", stages)[k],
                col("frame_ms", stages)[k], col("update_ms", mapped_rows)[k],
                col("output_ms", stages)[k],
                (sum(sums) / len(sums)) if k == 0 else percentile(sums, 0.99),
                col("publish_ms", stages)[k]))

    # CPU time from the first image received to the last message received.
    walls = [float(r["wall"]) for kind in records.values() for r in kind]
    first_image = min(images.values()) if images else (min(walls) if walls else 0.0)
    cpu = sampler.window(first_image, max(walls) if walls else first_image)
    if cpu:
        seconds, busy, per = cpu
        ncpu = os.cpu_count() or 1
        lines += ["", "| run | CPU time (utime + stime, %.1f s from the first image to the last "
                  "message) | CPU s | ms per frame of the bag | share of one core |" % seconds,
                  "|---|---|---:|---:|---:|"]
        order = ["mapping_node", "replay_probe", "rosbag play",
                 "launch: roslaunch, rosmaster, rosout", "replay_latency.py"]
        for name in order + sorted(set(per) - set(order)):
            if name in per:
                lines.append("| %s | %s | %.2f | %.1f | %s |" % (
                    label, name, per[name], 1e3 * per[name] / bag_images, pct(per[name], seconds)))
        lines.append("| %s | machine, all processes (/proc/stat, %d cores) | %.2f | %.1f | %s |" % (
            label, ncpu, busy, 1e3 * busy / bag_images, pct(busy, seconds)))
        other = busy - sum(per.values())
        lines.append("| %s | of it other processes (not this replay's) | %.2f | %.1f | %s |" % (
            label, other, 1e3 * other / bag_images, pct(other, seconds)))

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
        "%s %d (%.1f MB)" % (t, n, outputs_bytes[t] / 1e6) for t, n in sorted(outputs_count.items()))
    text += "; images %d (%.1f MB).\n" % (
        len(records.get("image", [])), sum(int(r["bytes"]) for r in records.get("image", [])) / 1e6)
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
            for topic, stamp, md5 in digests:  # arrival order
                f.write("%s %d %s\n" % (topic, stamp, md5))
    if not stats:
        sys.exit("replay_latency: no MappingStats received (roslaunch log: %s)" % log.name)


if __name__ == "__main__":
    main()
