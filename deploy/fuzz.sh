#!/usr/bin/env bash
# The fuzz targets of tests/fuzz under libFuzzer (clang, with ASan and UBSan).
#
#   deploy/fuzz.sh build            configure and build them into $FUZZ_BUILD_DIR
#   deploy/fuzz.sh run [SECONDS [TARGET...]]
#                                   fuzz each target (default all: scene, domain, messages)
#                                   SECONDS (default 60), starting from the committed
#                                   corpus; new inputs go to a scratch directory
#   deploy/fuzz.sh merge [SECONDS]  fuzz, then add the inputs that reach new code to
#                                   tests/fuzz/corpus (to commit)
#   deploy/fuzz.sh unit [TEST...]   run the unit tests built there (default all the
#                                   DDS-free ones: common_test, task_test, allocator_test,
#                                   world_test with Simbody, motion_test with OMPL and FCL,
#                                   agents_test) under ASan+UBSan
#
# A crash, a sanitizer report, a leak, an input slower than 10 s or one that needs more
# than 2 GiB fails `run` with the offending input saved under $FUZZ_BUILD_DIR/artifacts;
# reproduce it with `$FUZZ_BUILD_DIR/bin/mrtmp-fuzz-<target> <file>`. A fixed crasher goes
# into the corpus, so that every build's fuzz_corpus_<target> test replays it.
# Environment: FUZZ_BUILD_DIR (default build/fuzz), JOBS (default nproc).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
build_dir=${FUZZ_BUILD_DIR:-$top/build/fuzz}
targets=(scene domain messages)
unit_tests=(common_test task_test allocator_test world_test motion_test agents_test)
action=${1:-run}
seconds=${2:-60}
# Named targets (run) or unit tests (unit) instead of all of them.
if [[ $action == unit && $# -gt 1 ]]; then
  unit_tests=("${@:2}")
elif [[ $action == run && $# -gt 2 ]]; then
  targets=("${@:3}")
fi

build() {
  mkdir -p "$build_dir"
  # -O1, line tables only and a unity build: the sanitizers' usual level, reports still
  # name file and line, and the build takes far less time than -O2 -g.
  CC=clang-14 CXX=clang++-14 cmake -S "$top" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=None \
    -DCMAKE_CXX_FLAGS="-O1" -DCMAKE_UNITY_BUILD=ON \
    -DMRTMP_FUZZ=ON -DMRTMP_BUILD_TESTS=ON -DMRTMP_BUILD_VIEWER=OFF >"$build_dir/configure.log" 2>&1 ||
    { cat "$build_dir/configure.log" >&2; exit 1; }
  cmake --build "$build_dir" -j "${JOBS:-$(nproc)}" --target "${targets[@]/#/mrtmp-fuzz-}" \
    "${unit_tests[@]}"
}

unit() {
  local failed=0
  for t in "${unit_tests[@]}"; do
    [[ -x "$build_dir/bin/$t" ]] || {
      echo "fuzz: $build_dir/bin/$t is not built; run deploy/fuzz.sh build" >&2
      exit 77
    }
  done
  for t in "${unit_tests[@]}"; do
    # One gtest shard of several (GTEST_SHARD_INDEX) logs apart from the others.
    local log=$build_dir/$t${GTEST_SHARD_INDEX:+-shard$GTEST_SHARD_INDEX}.log
    # Any sanitizer report fails the test binary (UBSan does not recover in this build).
    if ASAN_OPTIONS=detect_leaks=1 "$build_dir/bin/$t" --gtest_brief=1 >"$log" 2>&1; then
      echo "sanitized $t: $(grep -Eo '[0-9]+ tests? from [0-9]+ test suites? ran' "$log")"
    else
      tail -n 60 "$log" >&2
      echo "sanitized $t FAILED (log $log)" >&2
      failed=1
    fi
  done
  return $failed
}

run() {
  local merge=$1 failed=0
  for t in "${targets[@]}"; do
    [[ -x "$build_dir/bin/mrtmp-fuzz-$t" ]] || {
      echo "fuzz: $build_dir/bin/mrtmp-fuzz-$t is not built; run deploy/fuzz.sh build" >&2
      exit 77
    }
  done
  mkdir -p "$build_dir/artifacts"
  for t in "${targets[@]}"; do
    local corpus=$top/tests/fuzz/corpus/$t scratch
    scratch=$(mktemp -d)
    echo "fuzz: $t for ${seconds} s from $(find "$corpus" -type f | wc -l) corpus inputs"
    if ! "$build_dir/bin/mrtmp-fuzz-$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$build_dir/artifacts/$t-" "$scratch" "$corpus" \
      >"$build_dir/fuzz-$t.log" 2>&1; then
      tail -n 60 "$build_dir/fuzz-$t.log" >&2
      echo "fuzz: $t FAILED; the input is in $build_dir/artifacts/ (log $build_dir/fuzz-$t.log)" >&2
      failed=1
    else
      grep -E "^stat::(number_of_executed_units|new_units_added)" "$build_dir/fuzz-$t.log" |
        tr '\n' ' ' || true
      echo
      if [[ $merge == 1 ]]; then
        if "$build_dir/bin/mrtmp-fuzz-$t" -merge=1 "$corpus" "$scratch" >>"$build_dir/fuzz-$t.log" 2>&1; then
          echo "fuzz: $t corpus now $(find "$corpus" -type f | wc -l) inputs"
        else
          echo "fuzz: merging $t's new inputs failed (log $build_dir/fuzz-$t.log)" >&2
          failed=1
        fi
      fi
    fi
    rm -rf "$scratch"
  done
  return $failed
}

case "$action" in
  build) build ;;
  run) run 0 ;;
  merge) run 1 ;;
  unit) unit ;;
  *)
    echo "usage: $0 build | run [SECONDS [TARGET...]] | merge [SECONDS] | unit [TEST...]" >&2
    exit 2
    ;;
esac
