#!/usr/bin/env bash
# Installs what is missing, configures and builds mrtmp, then runs the main job or the tests.
#
#   deploy/build.sh run [mrtmp run options]   build, then `mrtmp run` (default scenario)
#   deploy/build.sh test [ctest options]      build, then the whole test suite
#   deploy/build.sh build                     only build (tests included)
#
# `run` installs and builds only what running needs (no test frameworks, clang or
# browser; the tests stay out of a new build directory, and one that has them keeps
# them); the others install and build everything.
#
# Environment: BUILD_DIR (default build), BUILD_TYPE (default Release),
# MRTMP_SANITIZE (address|undefined|thread, default none), JOBS (default nproc),
# UNITY (default ON: a unity build, each target's sources compiled in batches of 8, which
# takes about a fifth less time from scratch; OFF rebuilds less after a one-file edit).
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
top=$(dirname "$here")
action=${1:-build}
[[ $# -gt 0 ]] && shift

build_dir=${BUILD_DIR:-$top/build}
jobs=${JOBS:-$(nproc)}

tests=(-DMRTMP_BUILD_TESTS=ON)
if [[ $action == run ]]; then
  "$here/install-deps.sh" run
  tests=()
  [[ -f "$build_dir/CMakeCache.txt" ]] || tests=(-DMRTMP_BUILD_TESTS=OFF)
else
  "$here/install-deps.sh" test
fi

cmake -S "$top" -B "$build_dir" -G Ninja \
  -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" \
  -DMRTMP_SANITIZE="${MRTMP_SANITIZE:-}" -DCMAKE_UNITY_BUILD="${UNITY:-ON}" \
  "${tests[@]}"
cmake --build "$build_dir" -j "$jobs"

case "$action" in
  build) ;;
  run)
    exec "$build_dir/bin/mrtmp" run "$@"
    ;;
  test)
    # The sanitizer builds, for the tests labelled sanitizer-build: the libFuzzer build
    # (clang, ASan+UBSan: bounded fuzzing, the unit tests sanitized) and the roles built
    # with ThreadSanitizer. They compile at the lowest CPU priority while the other tests
    # run (those leave a core idle much of the time), and their tests run after them.
    log=$build_dir/sanitizer-builds.log
    (
      export FUZZ_BUILD_DIR="$build_dir/fuzz" TSAN_BUILD_DIR="$build_dir/tsan" JOBS="$jobs"
      nice -n 19 "$here/fuzz.sh" build && nice -n 19 "$here/tsan.sh" build
    ) >"$log" 2>&1 &
    builds=$!
    # Tests that start DDS participants wrap themselves in a private network namespace
    # (deploy/run-isolated.sh); each picks its own DDS domain, so they may run in parallel.
    status=0
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE sanitizer-build "$@" ||
      status=$?
    if ! wait "$builds"; then
      tail -n 60 "$log" >&2
      echo "build.sh: the sanitizer builds failed (log $log)" >&2
      exit 1
    fi
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -L sanitizer-build "$@" ||
      status=$?
    exit "$status"
    ;;
  *)
    echo "usage: $0 run|test|build [options]" >&2
    exit 2
    ;;
esac
