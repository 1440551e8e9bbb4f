#!/usr/bin/env bash
# Installs the Debian 12 packages that mrtmp's build, tests and tools need, and nothing else.
# Idempotent: when every package is already installed it installs nothing and says so.
# Usage: deploy/install-deps.sh [--list]   (--list prints the package names and exits)
set -euo pipefail

packages=(
  # toolchain
  cmake g++ ninja-build pkg-config
  # Fast DDS 2.9 and its code generator (fastddsgen is a Java program)
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools default-jre-headless
  # maths, physics, planning, collision, robot description
  libeigen3-dev libsimbody-dev libompl-dev libfcl-dev libccd-dev
  liburdfdom-dev liburdfdom-headers-dev liburdfdom-tools
  # OMPL's CMake config hard-codes these Boost libraries
  libboost-filesystem-dev libboost-system-dev libboost-serialization-dev
  # configuration, command line, logging, JSON
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev
  # tests and benchmarks; clang with libFuzzer and the sanitizer runtimes (deploy/fuzz.sh)
  libgtest-dev libgmock-dev libbenchmark-dev clang-14 libclang-rt-14-dev
  # network namespaces for the multi-process tests (ip, unshare); packet loss between the
  # fault suite's namespace hosts (nft)
  iproute2 util-linux procps nftables
  # systemd-analyze, which checks the units `mrtmp deploy units` writes
  systemd
  # the replay viewer's page is tested in a real browser (tests/system/viewer_test.cpp)
  chromium
)
# The replay viewer is bundled from npm (three.js, esbuild) at build time: Debian's nodejs
# and npm, unless an npm is already there (a nodejs from elsewhere that brings its own).
if ! command -v npm >/dev/null; then
  packages+=(nodejs npm)
fi

if [[ "${1:-}" == "--list" ]]; then
  printf '%s\n' "${packages[@]}"
  exit 0
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "installed" ]] || missing+=("$p")
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages are installed; nothing to do"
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
