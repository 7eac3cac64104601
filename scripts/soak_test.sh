#!/usr/bin/env bash
# Soak test of mapping_node: replays a rendered bag in a loop on simulated
# time through the node (device-model backend: the emulation behind the
# driver, with a fault injected into every K-th update) for N minutes and
# reports updates, fallbacks, drops, RSS at the start / 5 minutes / end
# (flat within 10 % after the warm-up) and the published depth against the
# bag's ground truth (test/ros/soak_monitor.py).
#
# usage: soak_test.sh [--minutes N (30)] [--fault-every K (50)] [--fault F (garbage)]
#                     [--bag FILE (the rostests' bag)] [--report FILE] [--junit FILE]
# Needs the workspace built (scripts/run_tests.sh or fdm_build tests).
# Exit code 0 if the report says ok.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
minutes=30 every=50 fault=garbage bag="" report="" junit=""
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --fault-every) every="$2"; shift 2 ;;
    --fault) fault="$2"; shift 2 ;;
    --bag) bag="$2"; shift 2 ;;
    --report) report="$2"; shift 2 ;;
    --junit) junit="$2"; shift 2 ;;
    -h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "soak_test.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
bag="${bag:-$FDM_WS/build/fpga_depth_mapper/test_ros/room_320x240.bag}"
report="${report:-$FDM_WS/soak/report.txt}"
if [ ! -f "$bag" ]; then
  echo "soak_test.sh: no bag $bag (build the tests first, or give --bag)" >&2
  exit 2
fi
mkdir -p "$(dirname "$report")" "$FDM_WS/soak"
rm -f "$report"
fdm_source_ws
export ROS_HOSTNAME=localhost
unset ROS_IP ROS_MASTER_URI || true
export ROS_LOG_DIR="$FDM_WS/soak/log"
start=$(date +%s)
fdm_log "soak: $minutes min, fault '$fault' every $every updates, bag $bag"
# A private master on a free port, so that a soak never meets another graph.
port=$(( 20000 + RANDOM % 20000 ))
export ROS_MASTER_URI="http://localhost:$port"
timeout $(( ${minutes%.*} * 60 + 300 )) roslaunch -p "$port" "$FDM_REPO/test/ros/soak.launch" \
  bag:="$bag" minutes:="$minutes" fault:="$fault" fault_every:="$every" report:="$report" \
  > "$FDM_WS/soak/roslaunch.log" 2>&1 || true
secs=$(( $(date +%s) - start ))
result="FAIL: no report (see $FDM_WS/soak/roslaunch.log)"
if [ -f "$report" ]; then
  cat "$report"
  result=$(sed -n 's/^result=//p' "$report")
fi
if [ -n "$junit" ]; then
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    if [ "$result" = "ok" ]; then
      echo "<testsuite name=\"soak\" tests=\"1\" failures=\"0\" errors=\"0\" time=\"$secs\"><testcase classname=\"soak\" name=\"soak_${minutes}min\" time=\"$secs\"/></testsuite>"
    else
      echo "<testsuite name=\"soak\" tests=\"1\" failures=\"1\" errors=\"0\" time=\"$secs\"><testcase classname=\"soak\" name=\"soak_${minutes}min\" time=\"$secs\"><failure message=\"$(echo "$result" | tr -d '<>&\"')\"/></testcase></testsuite>"
    fi
  } > "$junit"
fi
if [ "$result" = "ok" ]; then
  fdm_log "soak: ok ($secs s)"
  exit 0
fi
fdm_log "soak: $result"
tail -n 40 "$FDM_WS/soak/roslaunch.log" >&2
exit 1
