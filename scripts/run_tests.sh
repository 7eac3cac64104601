#!/usr/bin/env bash
# Installs what is needed, builds the package and runs every test: gtest
# unit tests per layer, rostest checks, the HLS C-simulation testbench with
# g++ (also cross-compiled for armhf and arm64 and run under qemu),
# catkin_lint, the documents' check (scripts/check_docs.py), the sanitizer and fuzzing checks (scripts/run_sanitizers.sh;
# FDM_SANITIZERS=0 skips them) and a short soak of the node
# (scripts/soak_test.sh; FDM_SOAK_MINUTES, 0 skips it). Works from any directory. Exit code != 0 if
# any fails.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
start=$(date +%s)
fdm_install_deps
fdm_check_localhost
# The tests run on this machine only: ROS nodes announce themselves as
# localhost, so a host name that does not resolve (no 127.0.1.1 entry) does
# not matter. rostest starts its own master.
export ROS_HOSTNAME=localhost
unset ROS_IP ROS_MASTER_URI || true
fdm_build
fdm_build tests
fdm_source_ws

fdm_log "catkin_lint"
catkin_lint --strict -W2 "$FDM_WS/src/fpga_depth_mapper"

rm -rf "$FDM_WS/build/test_results"
fdm_log "running tests (log: $FDM_WS/test.log)"
set +e
(cd "$FDM_WS" && catkin_make run_tests -j1 > "$FDM_WS/test.log" 2>&1)
# The golden vectors on the boards' CPUs (armhf, arm64) under qemu; a
# failure shows in the JUnit results below.
bash "$FDM_REPO/scripts/cross_check_arm.sh" "$FDM_WS/cross" >> "$FDM_WS/test.log" 2>&1
cross_rc=$?
mkdir -p "$FDM_WS/build/test_results/fpga_depth_mapper"
cp "$FDM_WS"/cross/results/*.xml "$FDM_WS/build/test_results/fpga_depth_mapper/" 2>/dev/null
# The documents against the code: every node parameter in the README's
# table, every relative link resolving (a JUnit result below).
python3 "$FDM_REPO/scripts/check_docs.py" \
  --junit "$FDM_WS/build/test_results/fpga_depth_mapper/docs_check.xml" >> "$FDM_WS/test.log" 2>&1
# ASan + UBSan and TSan builds of the tests without ROS, libFuzzer targets;
# each check is a JUnit result below.
san_rc=0
if [ "${FDM_SANITIZERS:-1}" != "0" ]; then
  fdm_log "sanitizers and fuzzing (log: $FDM_WS/sanitize/logs/)"
  bash "$FDM_REPO/scripts/run_sanitizers.sh" "$FDM_WS/build/test_results/fpga_depth_mapper" \
    >> "$FDM_WS/test.log" 2>&1
  san_rc=$?
fi
# A short soak of the node (the 30-minute one: scripts/soak_test.sh).
if [ "${FDM_SOAK_MINUTES:-2}" != "0" ]; then
  fdm_log "soak test, ${FDM_SOAK_MINUTES:-2} min (report: $FDM_WS/soak/report.txt)"
  bash "$FDM_REPO/scripts/soak_test.sh" --minutes "${FDM_SOAK_MINUTES:-2}" \
    --junit "$FDM_WS/build/test_results/fpga_depth_mapper/soak.xml" >> "$FDM_WS/test.log" 2>&1
fi
set -e
grep -E "^\[ *(RUN|OK|FAILED|SKIPPED|PASSED) *\]|^\[Testcase|^\[ROSTEST\]|FAILURE|tests? (passed|failed)" \
  "$FDM_WS/test.log" | grep -vE "^\[ RUN" | tail -n 400 || true

results=$(catkin_test_results --verbose "$FDM_WS/build/test_results" 2>&1) && rc=0 || rc=$?
echo "$results" | tail -n 60
summary=$(echo "$results" | grep -E "^Summary:" | tail -n1)
total=$(echo "$summary" | sed -E 's/Summary: ([0-9]+) tests.*/\1/')
errors=$(echo "$summary" | sed -E 's/.* ([0-9]+) errors.*/\1/')
failures=$(echo "$summary" | sed -E 's/.* ([0-9]+) failures.*/\1/')
skipped=$(echo "$summary" | sed -E 's/.* ([0-9]+) skipped.*/\1/')
if [ -z "$summary" ] || [ "${total:-0}" -eq 0 ]; then
  fdm_log "no test results found"
  exit 1
fi
failed=$((errors + failures))
if [ "$san_rc" -ne 0 ] && [ "$failed" -eq 0 ]; then
  fdm_log "sanitizer checks failed (see $FDM_WS/test.log)"
  failed=1
  rc=1
fi
if [ "$cross_rc" -ne 0 ]; then
  fdm_log "ARM cross check failed (see $FDM_WS/test.log)"
  failed=$((failed + 1))
  rc=1
fi
passed=$((total - failed - skipped))
echo "wall time: $(( $(date +%s) - start )) s"
echo "$passed passed, $failed failed, $skipped skipped"
exit $rc
