#!/bin/sh
# `deploy/build.sh run` needs no test tools: install-deps.sh's run tier names no test
# framework, compiler for fuzzing or browser, and a build configured without tests finds
# no GoogleTest and has no test executables.
# Usage: run_tier_test.sh SOURCE_DIR WORK_DIR
set -eu
src=$1 work=$2
run=$("$src/deploy/install-deps.sh" run --list)
for p in libgtest-dev libgmock-dev clang-14 libclang-rt-14-dev chromium liburdfdom-tools nftables; do
  if printf '%s\n' "$run" | grep -qx "$p"; then
    echo "run_tier_test: the run tier installs $p" >&2
    exit 1
  fi
  "$src/deploy/install-deps.sh" test --list | grep -qx "$p" || {
    echo "run_tier_test: the test tier lacks $p" >&2
    exit 1
  }
done
rm -rf "$work"
cmake -S "$src" -B "$work" -G Ninja -DMRTMP_BUILD_TESTS=OFF > "$work.log" 2>&1 || {
  tail -20 "$work.log" >&2
  exit 1
}
if grep -q "^GTest_DIR:PATH=/" "$work/CMakeCache.txt"; then
  echo "run_tier_test: a build without tests looked for GoogleTest" >&2
  exit 1
fi
targets=$(ninja -C "$work" -t targets all)
for t in common_test motion_test system_test mrtmp-fault mrtmp-bench-mbm; do
  if printf '%s\n' "$targets" | grep -q "^bin/$t:"; then
    echo "run_tier_test: a build without tests has $t" >&2
    exit 1
  fi
done
printf '%s\n' "$targets" | grep -q "^bin/mrtmp-agent:" || { echo "run_tier_test: no mrtmp-agent" >&2; exit 1; }
echo "run_tier_test: ok"
