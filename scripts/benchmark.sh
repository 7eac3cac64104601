#!/usr/bin/env bash
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# The BENCHMARKS.md figures in one run: renders what it needs, then
#   1. the sequence benchmark (benchmark_map_update --sequence) of a rendered
#      room sequence at 320x240, 640x480, 752x480 and 1280x720: per update
#      median, p95, p99 and max of parallel x1/x2/x4, dataflow and concurrent
#      (every 10th update, design-point sizes only), the workload counters'
#      cost (640x480) and the keyframe creation times;
#   2. the real-time replay (scripts/replay_latency.py): a rendered 30 fps
#      640x480 bag replayed at rate 1.0 through launch/replay.launch at 2
#      threads with every output subscribed, with the default parameters (the
#      cycle simulation on its own idle-priority thread) and with
#      ~model_hardware_time off (no simulation): frames processed and mapped,
#      latency, the node's stage times from ~stats; with perf installed also
#      the node's page faults and CPU time of the second run (perf stat);
#   3. the tracker (issue 11): offline_mapper --poses track and --poses refine
#      (noisy poses, render_dataset --pose-jitter 0.3,0.003) on a rendered
#      640x480 desk sequence at 1 and 2 threads, without the cycle simulation:
#      tracking time per frame (the whole step: keyframe reference, frame
#      pyramid, Levenberg-Marquardt), the map update and their sum per mapped
#      frame, median and p95, and whether the trajectory and the keyframes are
#      the same at 2 threads as at 1;
#   4. the node replay with tracking: a 150-frame 30 fps 640x480 room bag at
#      rate 1.0, 2 threads, no cycle simulation, pose_mode refine (noisy /tf)
#      and track (images only) with depth, camera_info, points and pose
#      subscribed (what a robot takes), track also with every output and with
#      only the pose (the node's upper bound: no image output built), and
#      track with ~queue_size 1 (the newest frame only, every spike dropped)
#      beside the defaults (~queue_size 8, ~queue_max_age 0.25 s);
#      per run the frame shares (mapped of all, entered the map after the
#      start, dropped) and the CPU time per frame of each process.
# Prints the markdown tables and writes them to OUT/benchmark.md (default
# OUT = $FDM_WS/benchmark). Run it on an idle machine: it measures wall time.
# About 5-8 minutes on 2 idle cores (the build, if needed, not included).
#
# usage: scripts/benchmark.sh [OUT]
#   FDM_BENCH_FRAMES  frames per sequence (default 30)
#   FDM_BENCH_SIZES   sizes (default "320x240 640x480 752x480 1280x720"; empty: none)
#   FDM_BENCH_REPLAY  0 skips the replays (default 1)
#   FDM_BENCH_TRACKER 0 skips the offline tracker runs (default 1)
#   FDM_BENCH_BUILD   0 skips the build (default 1)
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
out="${1:-$FDM_WS/benchmark}"
frames="${FDM_BENCH_FRAMES:-30}"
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
  echo "# benchmark.sh, $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo
  echo "Machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')," \
       "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg); commit $(git -C "$FDM_REPO" rev-parse --short HEAD)."
  echo
  echo "## Per update (rendered room sequence, $frames frames, poses given)"
  echo
} > "$md"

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

if [ "${FDM_BENCH_REPLAY:-1}" != "0" ]; then
  # 60 frames at 30 fps, 640x480, stamps from 1700000000 s (ROS time 0 is "no time").
  bag="$out/room_640x480_60.bag"
  if [ ! -f "$bag" ]; then
    fdm_log "rendering the replay bag (room 640x480, 60 frames, 30 fps)"
    tmp="$out/replay_seq"
    rm -rf "$tmp"
    "$bin/render_dataset" --scene room --frames 60 --fps 30 --start-time 1700000000 \
      --threads "$(nproc)" --out "$tmp" > "$out/render_replay.log" 2>&1
    "$bin/tum_to_bag" --dataset "$tmp" --out "$bag" >> "$out/render_replay.log" 2>&1
  fi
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
print("## Tracker (issue 11: desk 640x480, 40 frames, offline_mapper --no-hardware-model)\n")
print("Per mapped frame from stats.csv: `tracking_ms` (the whole tracking step: the keyframe's "
      "reference, the frame pyramid, Levenberg-Marquardt on levels 4..1) and `update_ms` (the map "
      "update); track ignores the poses, refine starts from the noisy ones "
      "(`--pose-jitter 0.3,0.003`).\n")
print("| poses | threads | mapped frames | tracked / fell back / lost | tracking median ms | tracking p95 ms "
      "| update median ms | tracking + update median ms | tracking + update p95 ms | same as 1 thread |")
print("|---|---:|---:|---|---:|---:|---:|---:|---:|---|")
for poses in ("track", "refine"):
    for t in (1, 2):
        d = os.path.join(out, "tracker_%s_%d" % (poses, t))
        try:
            rows = list(csv.DictReader(open(os.path.join(d, "stats.csv"))))
        except OSError:
            print("| %s | %d | (failed) | | | | | | | |" % (poses, t))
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
        print("| %s | %d | %d | %s / %s / %s | %.2f | %.2f | %.1f | %.1f | %.1f | %s |" % (
            poses, t, len(rows), field("tracked"), field("refine_fell_back"), field("lost"),
            pct(tr, 0.5), pct(tr, 0.95), pct(up, 0.5), pct(both, 0.5), pct(both, 0.95), ident))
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

# Issue 9's figures from the per-update tables above (BENCHMARKS.md "Issue 9
# targets"): parallel x2 against the issue's LSD-SLAM reference, p99 / median,
# keyframe creation, the paired 1 -> 2 thread ratio, the counters' cost, and
# time against pixel count (x2 medians relative to the smallest size).
if [ -n "$sizes" ]; then
  python3 - "$out" $sizes >> "$md" <<'PY'
import re, sys
out, sizes = sys.argv[1], sys.argv[2:]
lsd_ms = 16.3  # issue 9: LSD-SLAM's median update, room-like 640x480, 2 threads
rows, base = [], None
print("## Issue 9 figures (from the tables above)\n")
print("| size | x2 median ms | vs LSD-SLAM 16.3 ms | p99 / median | 1 -> 2 threads (paired) "
      "| keyframe creation ms | pixels vs smallest | x2 time vs smallest | counters |")
print("|---|---:|---:|---:|---:|---:|---:|---:|---|")
for size in sizes:
    try:
        text = open(f"{out}/sequence_{size}.md").read()
    except OSError:
        continue
    w, h = (int(v) for v in size.split("x"))
    m = re.search(r"\| parallel x2 \| \d+ \| ([\d.]+) \| [\d.]+ \| ([\d.]+) \|", text)
    if not m:
        continue
    med, p99 = float(m.group(1)), float(m.group(2))
    scal = re.search(r"parallel x1 / parallel x2 = ([\d.]+)x", text)
    kf = re.search(r"Keyframe creation .*median ([\d.]+) ms", text)
    cnt = re.search(r"= [\d.]+ \(([+-][\d.]+ %)\)", text)
    if base is None:
        base = (w * h, med)
    print(f"| {size} | {med:.1f} | {med / lsd_ms:.2f}x | {p99 / med:.1f}x | "
          f"{scal.group(1) + 'x' if scal else '-'} | {kf.group(1) if kf else '-'} | "
          f"{w * h / base[0]:.2f}x | {med / base[1]:.2f}x | {cnt.group(1) if cnt else '-'} |")
print()
PY
fi

echo "Total benchmark time: $(( $(date +%s) - start )) s." >> "$md"
cat "$md"
fdm_log "tables written to $md"
