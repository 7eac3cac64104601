#!/usr/bin/env bash
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
#
# Replays a bag into mapping_node (launch/replay.launch) and ends with its
# outcome, which roslaunch itself does not give (it always exits 0):
#
#   rosrun fpga_depth_mapper replay.sh bag:=/path/seq.bag [replay.launch args]
#
# Exit status:
#   0      the node mapped the bag (the map has points)
#   1      nothing was mapped, or the replay stopped before the bag's end
#          (replay.launch's checker, scripts/replay_check.py, says why)
#   N > 1  the node's own exit code when it stopped (2: a bad parameter)
#   130    interrupted (Ctrl-C)
# Needs a sourced workspace (roslaunch on PATH). Every argument is passed to
# replay.launch; keep_alive:=true waits for Ctrl-C after the bag as before.
set -uo pipefail

if ! command -v roslaunch > /dev/null; then
  echo "replay.sh: roslaunch not found: source the workspace's devel/setup.bash" >&2
  exit 2
fi
for a in "$@"; do
  case "$a" in
    status_file:=*) echo "replay.sh: status_file is set by this script" >&2; exit 2 ;;
    check:=false|check:=False|check:=0) echo "replay.sh: check:=false gives no verdict to return" >&2; exit 2 ;;
    -h|--help) sed -n '4,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
  esac
done

dir="$(mktemp -d "${TMPDIR:-/tmp}/fdm_replay.XXXXXX")"
trap 'rm -rf "$dir"' EXIT
status="$dir/status"
log="$dir/roslaunch.log"

interrupted=0
trap 'interrupted=1' INT
# tee -i: Ctrl-C reaches roslaunch (which shuts the nodes down) but not tee.
roslaunch fpga_depth_mapper replay.launch status_file:="$status" "$@" 2>&1 | tee -i "$log"
launch_rc=${PIPESTATUS[0]}
trap - INT

# roslaunch: "process has died [pid 123, exit code 2, cmd .../mapping_node image:=..."
node_rc="$(sed -n 's/.*process has died \[pid [0-9]*, exit code \(-\{0,1\}[0-9]*\), cmd [^ ]*\/mapping_node .*/\1/p' "$log" | tail -n 1)"
if [ -n "$node_rc" ] && [ "$node_rc" != 0 ]; then
  if [ "$node_rc" -lt 0 ]; then node_rc=$((128 - node_rc)); fi  # killed by signal -N
  echo "replay.sh: mapping_node exited with status $node_rc" >&2
  exit "$node_rc"
fi
if [ "$interrupted" = 1 ]; then
  exit 130
fi
if [ -s "$status" ]; then
  exit "$(head -n 1 "$status")"
fi
if [ "$launch_rc" != 0 ]; then
  exit "$launch_rc"
fi
echo "replay.sh: the launch ended without a verdict of replay_check (it did not start: see the output above)" >&2
exit 1
