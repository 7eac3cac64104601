#!/usr/bin/env bash
# Sanitizer and fuzzing checks of the layers without ROS (kernel, core,
# driver), built with clang outside catkin from test/sanitize/CMakeLists.txt:
#   1. AddressSanitizer + UndefinedBehaviorSanitizer: the unit tests of
#      test/kernel, test/core and test/driver (FDM_ASAN_FILTER narrows them);
#   2. libFuzzer: every test/fuzz/fuzz_*.cpp target, first over its
#      committed seeds and regression inputs (test/fuzz/corpus/<target>/),
#      then fuzzing for FDM_FUZZ_SECONDS (default 30) per target;
#   3. ThreadSanitizer: the threaded tests (concurrent and parallel
#      emulation, device model, FPGA backend with its interrupt thread, the
#      node's worker / ~save_map / ~reset threads on the core:
#      core_mapping_worker_test; keyframe creation's warp and filters on
#      the pool: core_depth_propagation_test).
# Any sanitizer report, failed test or fuzz finding fails. Writes one JUnit
# file per check into $1 (default $FDM_WS/sanitize/results); exit code != 0
# on any failure. New fuzz inputs go to $FDM_WS/sanitize/corpus, never into
# the repository; a crashing input is kept there as crash-*.
source "$(dirname "${BASH_SOURCE[0]}")/common.sh"
results="${1:-$FDM_WS/sanitize/results}"
root="$FDM_WS/sanitize"
fuzz_seconds="${FDM_FUZZ_SECONDS:-30}"
mkdir -p "$results"
rm -f "$results"/sanitize-*.xml

export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1"

# A JUnit file with one test case; a failure carries the log's tail.
junit() {  # name, seconds, log file or "" (pass)
  local name="$1" secs="$2" log="$3" file="$results/sanitize-$1.xml"
  {
    echo '<?xml version="1.0" encoding="UTF-8"?>'
    if [ -z "$log" ]; then
      echo "<testsuite name=\"sanitize\" tests=\"1\" failures=\"0\" errors=\"0\" time=\"$secs\">"
      echo "  <testcase classname=\"sanitize\" name=\"$name\" time=\"$secs\"/>"
    else
      echo "<testsuite name=\"sanitize\" tests=\"1\" failures=\"1\" errors=\"0\" time=\"$secs\">"
      echo "  <testcase classname=\"sanitize\" name=\"$name\" time=\"$secs\"><failure message=\"see log\"><![CDATA["
      tail -n 60 "$log" | sed 's/]]>/]] >/g'
      echo "]]></failure></testcase>"
    fi
    echo "</testsuite>"
  } > "$file"
}

rc=0
check() {  # name, command...: runs it, records the result
  local name="$1"; shift
  local log="$root/logs/$name.log" t0 secs
  mkdir -p "$root/logs"
  t0=$(date +%s)
  if "$@" > "$log" 2>&1; then
    secs=$(( $(date +%s) - t0 ))
    junit "$name" "$secs" ""
    fdm_log "sanitize: $name ok (${secs} s)"
  else
    secs=$(( $(date +%s) - t0 ))
    junit "$name" "$secs" "$log"
    fdm_log "sanitize: $name FAILED (${secs} s, log: $log)"
    tail -n 30 "$log" >&2
    rc=1
  fi
}

configure_build() {  # kind (address|thread), extra cmake args...
  local kind="$1"; shift
  local dir="$root/build-$kind"
  mkdir -p "$dir"
  fdm_log "sanitize: building the $kind build in $dir"
  (cd "$dir" && CXX=clang++ cmake -DFDM_SANITIZE="$kind" "$@" "$FDM_REPO/test/sanitize" \
      > "$dir/cmake.log" 2>&1 && cmake --build . -- -j"$FDM_JOBS" > "$dir/build.log" 2>&1) || {
    tail -n 60 "$dir/build.log" "$dir/cmake.log" >&2 2>/dev/null
    junit "build-$kind" 0 "$dir/build.log"
    rc=1
    return 1
  }
}

# 1 + 2: ASan + UBSan unit tests and the fuzzers.
if configure_build address -DFDM_ROS_DEVEL_INCLUDE="$FDM_WS/devel/include"; then
  dir="$root/build-address"
  for t in "$dir"/kernel_*_test "$dir"/core_*_test "$dir"/driver_*_test; do
    [ -x "$t" ] || continue
    name="asan-$(basename "$t")"
    # The real-data test reads ../shared/data (skips without it) and is the
    # slowest; FDM_ASAN_FILTER (a gtest filter) may narrow every test.
    check "$name" "$t" --gtest_filter="${FDM_ASAN_FILTER:-*}"
  done
  for f in "$dir"/fuzz_*; do
    [ -x "$f" ] || continue
    target=$(basename "$f")
    seeds="$FDM_REPO/test/fuzz/corpus/$target"
    work="$root/corpus/$target"
    mkdir -p "$work"
    # Every committed input (seeds and the regression inputs of fixed
    # findings) once, then fuzzing from them.
    check "fuzz-$target-regressions" "$f" -runs=0 "$seeds"
    check "fuzz-$target" "$f" -max_total_time="$fuzz_seconds" -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$work/" -print_final_stats=1 "$work" "$seeds"
  done
fi

# 3: ThreadSanitizer on the threaded parts.
tsan_tests="kernel_concurrent_dataflow_test;core_thread_pool_test;core_emulation_bitexact_test;core_emulation_backend_test;core_mapping_worker_test;core_depth_mapper_test;core_depth_propagation_test;driver_device_model_test;driver_fpga_backend_test;driver_core_identification_test"
if configure_build thread -DFDM_TSAN_TESTS="$tsan_tests"; then
  dir="$root/build-thread"
  for t in ${tsan_tests//;/ }; do
    [ -x "$dir/$t" ] || { junit "tsan-$t" 0 /dev/null; rc=1; continue; }
    check "tsan-$t" "$dir/$t"
  done
fi
exit $rc
