#!/usr/bin/env bash
# Installs every Debian 12 package busride needs, then configures and builds it.
# Idempotent; run as root (or with sudo). Usage: scripts/setup.sh [build-dir]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates
  libeigen3-dev libsundials-dev libprotobuf-dev protobuf-compiler
  libcli11-dev libspdlog-dev libfmt-dev libzip-dev libtinyxml2-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libsuitesparse-dev  # UMFPACK: the direct solution of CalculiX's matrices (issue 15)
  clang  # scripts/fuzz.sh: libFuzzer and its sanitizers
  libfastrtps-dev fastddsgen fastdds-tools default-jre-headless
  cyclonedds-dev cyclonedds-tools
  gnuplot-nox iproute2 procps socat nftables libssl-dev
  slurm-wlm munge python3-yaml
  calculix-ccx
  chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
# Two cores, 24 GiB: two jobs fit comfortably.
cmake --build "$build" -j "$(nproc)"
