#!/usr/bin/env bash
# Installs the Debian 12 packages mrtmp needs, and nothing else: `run` what building and
# running it takes, `test` (the default) that and what the tests, the sanitizer and
# fuzzing builds and the benchmarks take. Idempotent: when every package is already
# installed it installs nothing and says so.
# Usage: deploy/install-deps.sh [run|test] [--list]   (--list prints the names and exits)
set -euo pipefail

tier=test
list=false
for a in "$@"; do
  case "$a" in
    run|test) tier=$a ;;
    --list) list=true ;;
    *) echo "usage: $0 [run|test] [--list]" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain
  cmake g++ ninja-build pkg-config
  # Fast DDS 2.9 and its code generator (fastddsgen is a Java program)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  # maths, physics, planning, collision, robot description
  libeigen3-dev libsimbody-dev libompl-dev libfcl-dev libccd-dev
  liburdfdom-dev liburdfdom-headers-dev libtinyxml2-dev
  # OMPL's CMake config hard-codes these Boost libraries
  libboost-filesystem-dev libboost-system-dev libboost-serialization-dev
  # configuration, command line, logging, JSON
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  # network namespaces (deploy/run-isolated.sh: unshare, ip)
  iproute2 util-linux
)
if [[ $tier == test ]]; then
  packages+=(
    # unit tests; clang with libFuzzer and the sanitizer runtimes (deploy/fuzz.sh)
    libgtest-dev libgmock-dev clang-14 libclang-rt-14-dev
    # urdfdom's check_urdf (a test of the Panda description)
    liburdfdom-tools
    # the fault suite: processes, and packet loss between its namespace hosts (nft)
    procps nftables
    # systemd-analyze, which checks the units `mrtmp deploy units` writes
    systemd
    # the replay viewer's page is tested in a real browser (tests/system/viewer_test.cpp)
    chromium
  )
fi
# The replay viewer is bundled from npm (three.js, esbuild) at build time: Debian's nodejs
# and npm, unless an npm is already there (a nodejs from elsewhere that brings its own).
if ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi

if $list; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages ($tier) are installed; nothing to do"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: not root and no sudo; install as root: apt-get install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
