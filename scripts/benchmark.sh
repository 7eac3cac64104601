#!/usr/bin/env bash
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# The BENCHMARKS.md figures in one run. It renders what it needs, then runs
#   1. the sequence benchmark (benchmark_map_update --sequence) of a rendered
#      room sequence at 320x240, 640x480, 752x480 and 1280x720: per update
#      median, p95, p99 and max of parallel x1/x2/x4, dataflow and concurrent
#      (every 10th update, design-point sizes only), the workload counters'
#      cost (640x480) and the keyframe creation times; and of a rendered desk
#      sequence at 640x480, parallel x1/x2;
#   2. the real-time replay (scripts/replay_latency.py): a rendered 30 fps
#      640x480 bag replayed at rate 1.0 through launch/replay.launch at 2
#      threads with every output subscribed, with the default parameters (the
#      cycle simulation on its own idle-priority thread) and with
#      ~model_hardware_time off (no simulation): frames processed and mapped,
#      latency, the node's stage times from ~stats; with perf installed also
#      the node's page faults and CPU time of the second run (perf stat);
#   3. the tracker: offline_mapper --poses track and --poses refine (noisy
#      poses, render_dataset --pose-jitter 0.3,0.003) on a rendered 640x480
#      desk sequence at 1 and 2 threads, without the cycle simulation:
#      tracking time per frame (the whole step: keyframe reference, frame
#      pyramid, Levenberg-Marquardt), the map update and their sum per mapped
#      frame, median, p95 and p99, and whether the trajectory and the keyframes
#      are the same at 2 threads as at 1;
#   4. the node replay with tracking: a 150-frame 30 fps 640x480 room bag at
#      rate 1.0, 2 threads, no cycle simulation, pose_mode refine (noisy /tf)
#      and track (images only) with depth, camera_info, points and pose
#      subscribed (what a robot takes), track also with every output and with
#      only the pose (the node's upper bound: no image output built), and
#      track with ~queue_size 1 (every spike dropped) beside the defaults
#      (~queue_size 8, ~queue_max_age 0.25 s); per run the frame shares
#      (mapped of all, entered the map after the start, dropped) and the CPU
#      time per frame of each process;
#   5. the same track replay (depth, camera_info, points and pose) of a
#      150-frame 30 fps 1280x720 room bag.
# The output opens with one summary table (per size: update, keyframe
# creation and tracking median / p95 / p99, thread scaling, the node's share
# of frames at rate 1.0), then the tables of each item. Prints the markdown
# and writes it to OUT/benchmark.md (default OUT = $FDM_WS/benchmark). Run it
# on an idle machine: it measures wall time. About 8-12 minutes on 2 idle
# cores (the build and the first rendering not included).
#
# usage: scripts/benchmark.sh [OUT]
#   FDM_BENCH_FRAMES   frames per sequence of item 1 (default 60)
#   FDM_BENCH_SIZES    sizes of item 1 (default "320x240 640x480 752x480 1280x720"; empty: none)
#   FDM_BENCH_REPLAY   0 skips the replays (items 2, 4, 5; default 1)
#   FDM_BENCH_NODE_HD  0 skips item 5 (default 1)
#   FDM_BENCH_TRACKER  0 skips the offline tracker runs (default 1)
#   FDM_BENCH_BUILD    0 skips the build (default 1)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${1:-$FDM_WS/benchmark}"
frames="${FDM_BENCH_FRAMES:-60}"
sizes="${FDM_BENCH_SIZES-320x240 640x480 752x480 1280x720}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

if [ "${FDM_BENCH_BUILD:-1}" != "0" ]; then
  fdm_install_deps
  # replay_probe: replay_latency.py's C++ subscriber.
  fdm_build benchmark_map_update render_dataset tum_to_bag mapping_node offline_mapper \
    replay_probe
fi
bin="$FDM_WS/devel/lib/fpga_depth_mapper"
for b in benchmark_map_update render_dataset tum_to_bag mapping_node offline_mapper replay_probe; do
  [ -x "$bin/$b" ] || { fdm_log "error: $bin/$b is missing (build it or unset FDM_BENCH_BUILD)"; exit 1; }
done
start=$(date +%s)
md="$out/benchmark.md"
{
  echo "## Per update (rendered room sequence, $frames frames, poses given)"
  echo
} > "$md"
machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
load_start="$(cut -d' ' -f1-3 /proc/loadavg)"
commit="$(git -C "$FDM_REPO" rev-parse --short HEAD)$(git -C "$FDM_REPO" diff --quiet HEAD -- 2>/dev/null || echo ' (with uncommitted changes)')"

for size in $sizes; do
  w="${size%x*}"; h="${size#*x}"
  seq="$out/room_${size}"
  if [ ! -f "$seq/rgb.txt" ]; then
    fdm_log "rendering room ${size}, $frames frames"
    rm -rf "$seq"
    "$bin/render_dataset" --scene room --frames "$frames" --width "$w" --height "$h" \
      --threads "$(nproc)" --out "$seq" > "$out/render_${size}.log" 2>&1
  fi
  counters=()
  if [ "$size" = "640x480" ]; then counters=(--counters); fi
  fdm_log "sequence benchmark ${size}"
  "$bin/benchmark_map_update" --sequence --dataset "$seq" --frames "$frames" \
    --threads-list 1,2,4 --modes parallel,dataflow,concurrent --slow-every 10 "${counters[@]}" \
    --label "$size" --markdown "$out/sequence_${size}.md" 2> "$out/sequence_${size}.log"
  cat "$out/sequence_${size}.md" >> "$md"
  echo >> "$md"
done

# The desk at 640x480 beside the room (the other scene of the comparison
# with LSD-SLAM's DepthMap): parallel x1 and x2 only.
if [ -n "$sizes" ]; then
  dseq="$out/desk_640x480"
  if [ ! -f "$dseq/rgb.txt" ]; then
    fdm_log "rendering desk 640x480, $frames frames"
    rm -rf "$dseq"
    "$bin/render_dataset" --scene desk --frames "$frames" --threads "$(nproc)" --out "$dseq" \
      > "$out/render_desk_seq.log" 2>&1
  fi
  fdm_log "sequence benchmark desk 640x480"
  "$bin/benchmark_map_update" --sequence --dataset "$dseq" --frames "$frames" \
    --threads-list 1,2 --modes parallel --label "640x480 desk" \
    --markdown "$out/sequence_desk_640x480.md" 2> "$out/sequence_desk_640x480.log" > /dev/null
  { echo "Desk:"; echo; cat "$out/sequence_desk_640x480.md"; echo; } >> "$md"
fi

# render_bag BAG WIDTH HEIGHT FRAMES [tum_to_bag options]: a rendered 30 fps
# room sequence as a bag (once; stamps from 1700000000 s: ROS time 0 is "no
# time"), the sequence itself removed.
render_bag() {
  local bag=$1 w=$2 h=$3 n=$4
  shift 4
  [ -f "$bag" ] && return 0
  local seq="${bag%.bag}_seq" log="${bag%.bag}_render.log"
  fdm_log "rendering $(basename "$bag") (room ${w}x${h}, $n frames, 30 fps)"
  rm -rf "$seq"
  "$bin/render_dataset" --scene room --frames "$n" --fps 30 --start-time 1700000000 \
    --width "$w" --height "$h" --threads "$(nproc)" --out "$seq" > "$log" 2>&1
  "$bin/tum_to_bag" --dataset "$seq" --out "$bag" "$@" >> "$log" 2>&1
  rm -rf "$seq"
}

if [ "${FDM_BENCH_REPLAY:-1}" != "0" ]; then
  bag="$out/room_640x480_60.bag"
  render_bag "$bag" 640 480 60
  # shellcheck disable=SC1091
  set +u; source "$FDM_WS/devel/setup.bash"; set -u
  {
    echo "## Real-time replay (room 640x480, 60 frames at 30 fps, rate 1.0, 2 threads, all outputs subscribed)"
    echo
  } >> "$md"
  fdm_log "replay, default parameters"
  python3 "$FDM_REPO/scripts/replay_latency.py" --bag "$bag" --threads 2 --rate 1.0 \
    --label "defaults" --markdown "$out/replay_default.md" > "$out/replay_default.log" 2>&1 \
    || { fdm_log "replay failed: $out/replay_default.log"; tail -20 "$out/replay_default.log" >&2; }
  fdm_log "replay, ~model_hardware_time false"
  # perf stat (software counters only) around the node: page faults and CPU time.
  prefix=()
  rm -f "$out/replay_nomodel.perfstat"
  if command -v perf > /dev/null 2>&1; then
    prefix=(--launch-prefix "perf stat -e page-faults,task-clock -o $out/replay_nomodel.perfstat")
  fi
  python3 "$FDM_REPO/scripts/replay_latency.py" --bag "$bag" --threads 2 --rate 1.0 \
    --param model_hardware_time=false --label "model_hardware_time false" "${prefix[@]}" \
    --markdown "$out/replay_nomodel.md" > "$out/replay_nomodel.log" 2>&1 \
    || { fdm_log "replay failed: $out/replay_nomodel.log"; tail -20 "$out/replay_nomodel.log" >&2; }
  if [ -f "$out/replay_nomodel.perfstat" ]; then
    {
      echo "perf stat of the node in the run above (start-up included):"
      echo
      grep -E "page-faults|task-clock|seconds (user|sys)" "$out/replay_nomodel.perfstat" \
        | sed -E 's/^ +/    /'
      echo
    } >> "$out/replay_nomodel.md"
  fi
  for f in "$out/replay_default.md" "$out/replay_nomodel.md"; do
    [ -f "$f" ] && { cat "$f"; echo; } >> "$md"
  done
fi

if [ "${FDM_BENCH_TRACKER:-1}" != "0" ]; then
  # 40 frames of the desk (0.65 deg per frame, depths 0.5-2 m) with mocap-like
  # noisy poses; the images are exact, so track (which ignores the poses)
  # runs on the same data set.
  desk="$out/desk_640x480_noisy"
  if [ ! -f "$desk/rgb.txt" ]; then
    fdm_log "rendering desk 640x480, 40 frames, noisy poses"
    rm -rf "$desk"
    "$bin/render_dataset" --scene desk --frames 40 --pose-jitter 0.3,0.003 \
      --threads "$(nproc)" --out "$desk" > "$out/render_desk.log" 2>&1
  fi
  for poses in track refine; do
    for t in 1 2; do
      fdm_log "offline_mapper --poses $poses --threads $t"
      "$bin/offline_mapper" --dataset "$desk" --out "$out/tracker_${poses}_$t" --poses "$poses" \
        --threads "$t" --no-hardware-model --no-preview --quiet --force \
        > "$out/tracker_${poses}_$t.log" 2>&1 \
        || { fdm_log "offline_mapper failed: $out/tracker_${poses}_$t.log"; tail -5 "$out/tracker_${poses}_$t.log" >&2; }
    done
  done
  python3 - "$out" >> "$md" <<'PY'
import csv, filecmp, math, os, sys
out = sys.argv[1]
def pct(v, q):
    v = sorted(v)
    return v[max(1, min(len(v), int(math.ceil(q * len(v))))) - 1] if v else float("nan")
def same(a, b, name):
    pa, pb = os.path.join(a, name), os.path.join(b, name)
    return os.path.exists(pa) and os.path.exists(pb) and filecmp.cmp(pa, pb, shallow=False)
print("## Tracker (desk 640x480, 40 frames, offline_mapper --no-hardware-model)\n")
print("Per mapped frame from stats.csv: `tracking_ms` (the whole tracking step: the keyframe's "
      "reference, the frame pyramid, Levenberg-Marquardt on levels 4..1) and `update_ms` (the map "
      "update); track ignores the poses, refine starts from the noisy ones "
      "(`--pose-jitter 0.3,0.003`).\n")
print("| poses | threads | mapped frames | tracked / fell back / lost | tracking median ms | tracking p95 ms "
      "| tracking p99 ms | update median ms | tracking + update median ms | tracking + update p95 ms "
      "| same as 1 thread |")
print("|---|---:|---:|---|---:|---:|---:|---:|---:|---:|---|")
for poses in ("track", "refine"):
    for t in (1, 2):
        d = os.path.join(out, "tracker_%s_%d" % (poses, t))
        try:
            rows = list(csv.DictReader(open(os.path.join(d, "stats.csv"))))
        except OSError:
            print("| %s | %d | (failed) | | | | | | | | |" % (poses, t))
            continue
        tr = [float(r["tracking_ms"]) for r in rows if r["tracking_ms"]]
        up = [float(r["update_ms"]) for r in rows]
        both = [float(r["update_ms"]) + float(r["tracking_ms"] or 0) for r in rows]
        summary = open(os.path.join(out, "tracker_%s_%d.log" % (poses, t))).read()
        def field(name):
            for tok in summary.split():
                if tok.startswith(name + "="):
                    return tok.split("=", 1)[1]
            return "?"
        if t == 1:
            ident = "(reference)"
        else:
            ref = os.path.join(out, "tracker_%s_1" % poses)
            ok = same(ref, d, "trajectory.txt") and same(ref, d, "keyframes.txt") and \
                same(ref, d, "map.ply")
            ident = "yes (trajectory, keyframes, map)" if ok else "**no**"
        print("| %s | %d | %d | %s / %s / %s | %.2f | %.2f | %.2f | %.1f | %.1f | %.1f | %s |" % (
            poses, t, len(rows), field("tracked"), field("refine_fell_back"), field("lost"),
            pct(tr, 0.5), pct(tr, 0.95), pct(tr, 0.99), pct(up, 0.5), pct(both, 0.5),
            pct(both, 0.95), ident))
print()
PY
fi

if [ "${FDM_BENCH_REPLAY:-1}" != "0" ]; then
  # 150 frames (5 s) so that the start (the first keyframe's wide searches,
  # ~120 ms updates) does not dominate; noisy poses for refine, none for track.
  seq150="$out/room_640x480_150"
  if [ ! -f "$out/room_640x480_150_images.bag" ]; then
    fdm_log "rendering the tracking replay bags (room 640x480, 150 frames, 30 fps, noisy poses)"
    rm -rf "$seq150"
    "$bin/render_dataset" --scene room --frames 150 --fps 30 --start-time 1700000000 \
      --pose-jitter 0.3,0.003 --threads "$(nproc)" --out "$seq150" > "$out/render_replay150.log" 2>&1
    "$bin/tum_to_bag" --dataset "$seq150" --out "$out/room_640x480_150_noisy.bag" \
      >> "$out/render_replay150.log" 2>&1
    "$bin/tum_to_bag" --dataset "$seq150" --out "$out/room_640x480_150_images.bag" --no-poses \
      >> "$out/render_replay150.log" 2>&1
    rm -rf "$seq150"
  fi
  {
    echo "## Real-time replay with tracking (room 640x480, 150 frames at 30 fps, rate 1.0, 2 threads, ~model_hardware_time false)"
    echo
  } >> "$md"
  robot=depth,camera_info,points,pose
  # The node's defaults (~queue_size 8, ~queue_max_age 0.25 s: a keyframe
  # spike is carried, a backlog older than 0.25 s is dropped), and
  # ~queue_size 1 (the newest frame wins) to compare.
  for run in "refine|room_640x480_150_noisy.bag|$robot|refine, depth+points+pose||1.0" \
             "track|room_640x480_150_images.bag|$robot|track, depth+points+pose||1.0" \
             "track|room_640x480_150_images.bag|all|track, all outputs||1.0" \
             "track|room_640x480_150_images.bag|pose|track, pose only (upper bound)||1.0" \
             "track|room_640x480_150_images.bag|$robot|track, depth+points+pose, queue 1|1|1.0"; do
    IFS='|' read -r mode rbag outputs label queue rate <<< "$run"
    f="$out/replay_${mode}_${outputs%%,*}_q${queue:-default}_r${rate}.md"
    fdm_log "replay, pose_mode $mode, outputs $outputs, queue_size ${queue:-default}, rate $rate"
    queue_param=()
    [ -n "$queue" ] && queue_param=(--param queue_size="$queue")
    python3 "$FDM_REPO/scripts/replay_latency.py" --bag "$out/$rbag" --threads 2 --rate "$rate" \
      --pose-mode "$mode" --outputs "$outputs" --param model_hardware_time=false \
      "${queue_param[@]}" --label "$label" --markdown "$f" > "${f%.md}.log" 2>&1 \
      || { fdm_log "replay failed: ${f%.md}.log"; tail -20 "${f%.md}.log" >&2; }
    [ -f "$f" ] && { cat "$f"; echo; } >> "$md"
  done
fi

if [ "${FDM_BENCH_REPLAY:-1}" != "0" ] && [ "${FDM_BENCH_NODE_HD:-1}" != "0" ]; then
  # Item 5: the same 150-frame track replay at 1280x720.
  hd_bag="$out/room_1280x720_150_images.bag"
  render_bag "$hd_bag" 1280 720 150 --no-poses
  {
    echo "## Real-time replay with tracking (room 1280x720, 150 frames at 30 fps, rate 1.0, 2 threads, ~model_hardware_time false)"
    echo
  } >> "$md"
  f="$out/replay_hd_track.md"
  fdm_log "replay 1280x720, pose_mode track, outputs depth,camera_info,points,pose"
  python3 "$FDM_REPO/scripts/replay_latency.py" --bag "$hd_bag" --threads 2 --rate 1.0 \
    --pose-mode track --outputs depth,camera_info,points,pose --param model_hardware_time=false \
    --label "1280x720 track, depth+points+pose" --markdown "$f" > "${f%.md}.log" 2>&1 \
    || { fdm_log "replay failed: ${f%.md}.log"; tail -20 "${f%.md}.log" >&2; }
  [ -f "$f" ] && { cat "$f"; echo; } >> "$md"
fi

# Item 6: the cycle simulation's CPU against the map update's, offline at one
# thread (offline_mapper runs the simulation inline after every update): the
# median process CPU time per mapped frame with the simulation and without.
sim_seq="$out/room_640x480"
if [ -n "$sizes" ] && [ -f "$sim_seq/rgb.txt" ]; then
  fdm_log "cycle simulation cost (offline_mapper, room 640x480, 1 thread, with and without)"
  for model in on off; do
    flag=(); [ "$model" = off ] && flag=(--no-hardware-model)
    "$bin/offline_mapper" \
      --dataset "$sim_seq" --out "$out/simcost_$model" --threads 1 "${flag[@]}" --no-preview \
      --quiet --force > "$out/simcost_$model.log" 2>&1 \
      || fdm_log "offline_mapper failed: $out/simcost_$model.log"
  done
fi

# The summary table, put at the top of the output.
summary="$out/summary.md"
python3 - "$out" "$machine" "$load_start" "$commit" "$frames" $sizes > "$summary" <<'PY'
import csv, math, os, re, sys
out, machine, load, commit, frames = sys.argv[1:6]
sizes = sys.argv[6:]
def pct(v, q):
    v = sorted(v)
    return v[max(1, min(len(v), int(math.ceil(q * len(v))))) - 1] if v else float("nan")
def read(name):
    try:
        return open(os.path.join(out, name)).read()
    except OSError:
        return ""
def frame_row(name):
    # The frame table of a replay: mapped of all, entered the map of the
    # frames after the start, dropped of all.
    for line in read(name).splitlines():
        cells = [c.strip() for c in line.split("|")]
        if len(cells) == 14 and cells[10].endswith("%") and cells[11].endswith("%"):
            return cells[10], cells[11], cells[12]
    return None
def node(name):
    r = frame_row(name)
    return "%s / %s / %s" % r if r else "-"
tracking = "-"
try:
    rows = list(csv.DictReader(open(os.path.join(out, "tracker_track_2", "stats.csv"))))
    tr = [float(r["tracking_ms"]) for r in rows if r["tracking_ms"]]
    if tr:
        tracking = "%.1f / %.1f / %.1f" % (pct(tr, 0.5), pct(tr, 0.95), pct(tr, 0.99))
except (OSError, KeyError, ValueError):
    pass
print("# Benchmarks at a glance\n")
print("Machine: %s; load average at the start: %s; commit %s." % (machine, load, commit))
print()
print("Update and keyframe creation: the rendered room sequence at each size and the desk at "
      "640x480 (%s frames, poses given, "
      "benchmark_map_update --sequence, parallel emulation; keyframe creation = finalize + "
      "propagation + filters of every keyframe after the first, 2 threads). Tracking: the "
      "rendered 640x480 desk, offline_mapper --poses track, 2 threads. Node: the 150-frame "
      "30 fps room bag at rate 1.0, 2 threads, pose_mode track, depth + camera_info + points + "
      "pose subscribed, ~model_hardware_time false. Percentiles are nearest rank." % frames)
print()
print("| size | update x2 median / p95 / p99 ms | p99 / median | update x1 median ms "
      "| 1 -> 2 threads (paired per update) | keyframe creation median / p95 / p99 ms (keyframes) "
      "| tracking median / p95 / p99 ms | node: mapped of all / entered the map after the start / dropped |")
print("|---|---|---:|---:|---:|---|---|---|")
for size in sizes + ["desk_640x480"]:
    text = read("sequence_%s.md" % size)
    m2 = re.search(r"\| parallel x2 \| \d+ \| ([\d.]+) \| ([\d.]+) \| ([\d.]+) \|", text)
    m1 = re.search(r"\| parallel x1 \| \d+ \| ([\d.]+) \|", text)
    scal = re.search(r"parallel x1 / parallel x2 = ([\d.]+)x", text)
    kf = re.search(r"Keyframe creation .*: (\d+) keyframes, median ([\d.]+) ms, p95 ([\d.]+) ms, "
                   r"p99 ([\d.]+) ms", text)
    if not m2:
        continue
    med, p95, p99 = (float(g) for g in m2.groups())
    node_cell = {"640x480": node("replay_track_depth_qdefault_r1.0.md"),
                 "1280x720": node("replay_hd_track.md")}.get(size, "-")
    print("| %s | %.1f / %.1f / %.1f | %.1fx | %s | %s | %s | %s | %s |" % (
        "640x480 desk" if size == "desk_640x480" else size + (" room" if size == "640x480" else ""),
        med, p95, p99, p99 / med, m1.group(1) if m1 else "-",
        scal.group(1) + "x" if scal else "-",
        "%s / %s / %s (%s)" % (kf.group(2), kf.group(3), kf.group(4), kf.group(1)) if kf else "-",
        tracking if size == "640x480" else "-", node_cell))
print()
lsd = []
for name, scene, ref in (("sequence_640x480.md", "room", 13.5), ("sequence_desk_640x480.md", "desk", 11.0)):
    text = read(name)
    m2 = re.search(r"\| parallel x2 \| \d+ \| ([\d.]+) \|", text)
    m1 = re.search(r"\| parallel x1 \| \d+ \| ([\d.]+) \|", text)
    if m2 and m1:
        lsd.append("%s x2 %.2fx, x1 %.2fx of its %.1f ms" % (
            scene, float(m2.group(1)) / ref, float(m1.group(1)) / ref, ref))
if lsd:
    print("Median update against LSD-SLAM's DepthMap on the same rendered scenes at 640x480 (13.5 ms "
          "room, 11.0 ms desk, its median at 2 threads, measured side by side on this machine; not "
          "re-run by this script): %s." % "; ".join(lsd))
    print()
r = frame_row("replay_default.md")
if r:
    print("The node with the cycle simulation on (its default, 60-frame 640x480 bag, every output "
          "subscribed): %s of all frames mapped, %s dropped." % (r[0], r[2]))
    print()
try:
    cpu = {}
    for model in ("on", "off"):
        m = re.search(r"median_update_cpu_ms=([\d.]+)", read("simcost_%s.log" % model))
        cpu[model] = float(m.group(1))
    print("Cycle simulation (offline_mapper, room 640x480, 1 thread; process CPU time per mapped "
          "frame, median): %.1f ms with it, %.1f ms without: the simulation costs %.2fx the "
          "update's CPU." % (cpu["on"], cpu["off"], (cpu["on"] - cpu["off"]) / cpu["off"]))
    print()
except (AttributeError, KeyError, ValueError, ZeroDivisionError):
    pass
PY

echo "Total benchmark time: $(( $(date +%s) - start )) s." >> "$md"
{ cat "$summary"; echo; cat "$md"; } > "$md.tmp" && mv "$md.tmp" "$md"
cat "$md"
fdm_log "tables written to $md"
