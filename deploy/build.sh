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
# MRTMP_SANITIZE (address|undefined|thread, default none), JOBS (default nproc).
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
  -DMRTMP_SANITIZE="${MRTMP_SANITIZE:-}" \
  "${tests[@]}"
cmake --build "$build_dir" -j "$jobs"

case "$action" in
  build) ;;
  run)
    exec "$build_dir/bin/mrtmp" run "$@"
    ;;
  test)
    # The libFuzzer build (clang, ASan+UBSan) for the bounded fuzzing test fuzz_bounded.
    FUZZ_BUILD_DIR="$build_dir/fuzz" JOBS="$jobs" "$here/fuzz.sh" build
    # The roles built with ThreadSanitizer, for the test tsan_multiprocess.
    TSAN_BUILD_DIR="$build_dir/tsan" JOBS="$jobs" "$here/tsan.sh" build
    # Tests that start DDS participants wrap themselves in a private network namespace
    # (deploy/run-isolated.sh); each picks its own DDS domain, so they may run in parallel.
    exec ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" "$@"
    ;;
  *)
    echo "usage: $0 run|test|build [options]" >&2
    exit 2
    ;;
esac
