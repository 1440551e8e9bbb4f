#!/bin/sh
# The installed tree works: `cmake --install` into a fresh prefix gives the four roles in
# bin/ (no benches, no test tools), `mrtmp --version` is the project's version, the
# default scenario runs from the prefix (its data under share/mrtmp), and a program of
# another project builds against find_package(mrtmp) and runs.
# Usage: install_test.sh BUILD_DIR SOURCE_DIR WORK_DIR VERSION (inside deploy/run-isolated.sh).
set -eu
build=$1 src=$2 work=$3 version=$4
rm -rf "$work"
mkdir -p "$work"
prefix=$work/prefix
cmake --install "$build" --prefix "$prefix" > "$work/install.log"

got=$(ls "$prefix/bin" | tr '\n' ' ')
if [ "$got" != "mrtmp mrtmp-agent mrtmp-allocator mrtmp-world " ]; then
  echo "install_test: $prefix/bin holds [$got], expected the four roles only" >&2
  exit 1
fi
for f in domains/clutter.yaml robots/panda.urdf robots/panda.srdf robots/panda.yaml qos/mrtmp.xml qos/topics.xml; do
  [ -f "$prefix/share/mrtmp/$f" ] || { echo "install_test: share/mrtmp/$f is missing" >&2; exit 1; }
done
v=$("$prefix/bin/mrtmp" --version)
[ "$v" = "mrtmp $version" ] || { echo "install_test: --version says '$v', expected 'mrtmp $version'" >&2; exit 1; }

# The default scenario, from elsewhere, with nothing pointing back at the source tree.
(cd "$work" && env -u MRTMP_DATA_DIR -u MRTMP_QOS_PROFILE -u MRTMP_TOPIC_QOS \
   "$prefix/bin/mrtmp" run --run-dir "$work/run" > "$work/run.log" 2>&1) || {
  echo "install_test: mrtmp run from the prefix failed:" >&2
  tail -20 "$work/run.log" >&2
  exit 1
}
grep -q "run succeeded" "$work/run.log"

cmake -S "$src/tests/install/consumer" -B "$work/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" > "$work/consumer-configure.log"
cmake --build "$work/consumer" > "$work/consumer-build.log" || {
  tail -30 "$work/consumer-build.log" >&2
  exit 1
}
MRTMP_DATA_DIR="$prefix/share/mrtmp" "$work/consumer/consumer"
echo "install_test: ok"
