#!/usr/bin/env bash
# The multi-process tests with every role built with ThreadSanitizer.
#
#   deploy/tsan.sh build   configure and build mrtmp, mrtmp-world, mrtmp-allocator and
#                          mrtmp-agent with -fsanitize=thread into $TSAN_BUILD_DIR
#   deploy/tsan.sh run     run the multi-process system tests and fault scenarios of the
#                          normal build ($BUILD_DIR) against those roles, then check the
#                          reports (deploy/tsan-check.awk)
#
# Debian's Fast DDS is not instrumented: TSan cannot see its atomics and some of its
# locking, and reports races and mutex misuse inside its threads. So the processes run
# with exitcode=0 and their reports are sorted afterwards: a report with a frame of our own
# sources in an access or lock stack (not only where a thread or a block was created) fails
# the run; the others are counted and their summaries listed. Logs: $TSAN_BUILD_DIR/logs.
# `run` uses the roles as `build` left them: build again after a change.
# Environment: TSAN_BUILD_DIR (default build/tsan), BUILD_DIR (default build), JOBS.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
tsan_dir=${TSAN_BUILD_DIR:-$top/build/tsan}
build_dir=${BUILD_DIR:-$top/build}
roles=(mrtmp mrtmp-world mrtmp-allocator mrtmp-agent)
targets=("${roles[@]}" mrtmp-tsan-canary)
# Multi-process tests whose roles run threads of their own against each other: roles
# started by hand, a target added at run time, the world's command handling, a stop by
# signal, an agent whose allocator goes away; and recoveries: a restarted agent, a restarted
# world. Their waits and run limits are scaled by $time_scale (the instrumented roles run
# 2 to 5 times slower), and so are the fault scenarios' detection limits (--slack).
tests=(
  HandStartedTest.RolesInSeparateProcessesCompleteTheRun
  LauncherTest.SigintStopsEveryRoleAndLeavesNoProcess
  PickTest.ATargetAddedDuringTheRunGetsANewRoundAndIsPicked
  WorldProcessTest.ExecutesValidCommandsAndRejectsTheRest
  BadInputTest.AgentGivesUpWhenTheAllocatorIsGone
)
scenarios=agent-kill-restart,world-kill
time_scale=3

build() {
  mkdir -p "$tsan_dir"
  # -O1 and a unity build: this build only has to run the tests, and quickly.
  cmake -S "$top" -B "$tsan_dir" -G Ninja -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 \
    -DCMAKE_UNITY_BUILD=ON -DMRTMP_SANITIZE=thread -DMRTMP_BUILD_TESTS=OFF -DMRTMP_BUILD_VIEWER=OFF \
    >"$tsan_dir/configure.log" 2>&1 || { cat "$tsan_dir/configure.log" >&2; exit 1; }
  cmake --build "$tsan_dir" -j "${JOBS:-$(nproc)}" --target "${targets[@]}"
}

run() {
  for exe in "${targets[@]}"; do
    [[ -x "$tsan_dir/bin/$exe" ]] || {
      echo "tsan: $tsan_dir/bin/$exe is not built; run deploy/tsan.sh build" >&2
      exit 77
    }
  done
  for exe in system_test mrtmp-fault; do
    [[ -x "$build_dir/bin/$exe" ]] || { echo "tsan: $build_dir/bin/$exe is not built" >&2; exit 77; }
  done
  local logs=$tsan_dir/logs failed=0
  rm -rf "$logs"
  mkdir -p "$logs"
  # The check must catch races of ours: the canary has two, one between its own threads
  # and one in a DDS listener (a thread Fast DDS made).
  mkdir -p "$logs/canary"
  TSAN_OPTIONS="log_path=$logs/canary/tsan exitcode=0" "$here/run-isolated.sh" \
    "$tsan_dir/bin/mrtmp-tsan-canary" >"$logs/canary.out" 2>&1 || true
  local status=0
  awk -v ours="$top/" -f "$here/tsan-check.awk" "$logs"/canary/tsan.* >"$logs/canary.log" 2>&1 ||
    status=$?
  if [[ $status != 1 ]] || ! grep -q "between_threads" "$logs/canary.log" ||
    ! grep -q "in_listener" "$logs/canary.log"; then
    cat "$logs/canary.out" "$logs/canary.log" >&2
    echo "tsan: the canary's two races were not both found (check status $status): the check is broken" >&2
    return 1
  fi
  echo "tsan: the canary's two races are found"
  export TSAN_OPTIONS="log_path=$logs/tsan exitcode=0 halt_on_error=0 second_deadlock_stack=1"
  local filter
  filter=$(IFS=:; echo "${tests[*]}")
  echo "tsan: ${#tests[@]} system tests against the roles in $tsan_dir/bin"
  # The instrumented roles run 2 to 5 times slower, and slower still beside other tests:
  # the tests' waits and run limits are scaled (tests/system/test_support.h, TimeScale).
  if ! MRTMP_TEST_TIME_SCALE=$time_scale MRTMP_TEST_BIN_DIR=$tsan_dir/bin \
    "$here/run-isolated.sh" "$build_dir/bin/system_test" \
    --gtest_filter="$filter" --gtest_brief=1 >"$logs/system_test.log" 2>&1; then
    tail -n 40 "$logs/system_test.log" >&2
    echo "tsan: system tests FAILED (log $logs/system_test.log)" >&2
    failed=1
  elif ! grep -q "PASSED  \] ${#tests[@]} tests" "$logs/system_test.log"; then
    echo "tsan: not all ${#tests[@]} system tests ran (renamed?) (log $logs/system_test.log)" >&2
    failed=1
  fi
  echo "tsan: fault scenarios $scenarios"
  if ! "$here/run-isolated.sh" "$build_dir/bin/mrtmp-fault" --mrtmp "$tsan_dir/bin/mrtmp" \
    --timeout $((150 * time_scale)) --slack $time_scale \
    --scenarios "$scenarios" --out "$logs/fault" >"$logs/fault.log" 2>&1; then
    grep -v "^run | .* |     #" "$logs/fault.log" | tail -n 60 >&2
    echo "tsan: fault scenarios FAILED (log $logs/fault.log)" >&2
    failed=1
  fi
  local reports=("$logs"/tsan.*)
  [[ -e ${reports[0]} ]] || reports=()
  echo "tsan: ${#reports[@]} processes wrote reports"
  if ! awk -v ours="$top/" -f "$here/tsan-check.awk" /dev/null "${reports[@]}"; then failed=1; fi
  return $failed
}

case "${1:-}" in
  build) build ;;
  run) run ;;
  *)
    echo "usage: $0 build | run" >&2
    exit 2
    ;;
esac
