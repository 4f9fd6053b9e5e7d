#!/usr/bin/env bash
# Installs the Debian 12 packages busride needs, configures and builds it, and installs the
# `busride` command (cmake --install: /usr/local/bin/busride and its configs under
# /usr/local/share/busride). Idempotent; run as root (or with sudo).
#
#   scripts/setup.sh [build-dir] [target]
#
# target: all (default: every test and benchmark too, and the packages the tests use) or one
# CMake target, e.g. busride (that target and what it needs; the packages to build and run it).
# BUSRIDE_PREFIX overrides the install prefix; BUSRIDE_PREFIX=none skips the install.
# BUSRIDE_PHASE_TIMES=FILE: append each phase's seconds there ("packages N", "build N").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
target="${2:-all}"
prefix="${BUSRIDE_PREFIX:-/usr/local}"

# To build busride and run every command of it.
packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libsundials-dev libprotobuf-dev protobuf-compiler
  libcli11-dev libspdlog-dev libfmt-dev libzip-dev libtinyxml2-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev  # configured always: one build folder for both jobs
  libnlopt-cxx-dev  # busride optimize and calibrate (issue 28)
  libsuitesparse-dev  # UMFPACK: the direct solution of CalculiX's matrices (issue 15)
  libfastrtps-dev fastddsgen fastdds-tools default-jre-headless
  cyclonedds-dev cyclonedds-tools
  gnuplot-nox iproute2 procps libssl-dev
  calculix-ccx
  libcpp-httplib-dev libjs-chart.js  # --monitor: its HTTP server, and the page's plots (issue 29)
)
# Only the tests and scripts/fuzz.sh use these.
test_packages=(
  clang  # scripts/fuzz.sh: libFuzzer and its sanitizers
  socat nftables  # serial-device and lossy-network tests
  rt-tests  # cyclictest: the machine's wake-up latency beside bench_realtime's probe
  slurm-wlm munge python3-yaml  # tests/deploy
  chromium  # the report and monitor tests render their pages in it
  python3  # scripts/reproduction.sh and the reproduction_report test (standard library only)
)
[ "$target" = all ] && packages+=("${test_packages[@]}")
phase_start=$SECONDS
phase_done() {
  [ -z "${BUSRIDE_PHASE_TIMES:-}" ] || echo "$1 $((SECONDS - phase_start))" >>"$BUSRIDE_PHASE_TIMES"
  phase_start=$SECONDS
}
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
sudo_cmd=()
[ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
if ((${#missing[@]})); then
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

phase_done packages

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
# Two cores, 24 GiB: two jobs fit comfortably.
cmake --build "$build" -j "$(nproc)" --target "$target"
if [ "$prefix" != none ]; then
  "${sudo_cmd[@]}" cmake --install "$build" --prefix "$prefix"
fi
phase_done build
