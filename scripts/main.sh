#!/usr/bin/env bash
# Sets up (packages + build) and runs the main job on the shipped default configuration.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_BUILD_DIR:-$here/build}"
"$here/scripts/setup.sh" "$build"
source "$here/scripts/dds-env.sh"
out="${1:-$here/results/default}"
mkdir -p "$out"
"$build/orchestrator/busride" simulate --preset county29 --road sine-bump --speed-kmh 20 \
  --seats front_passenger,row3 --duration-s 5 --rate-hz 1000 --out "$out/timeseries.csv"
echo "results written to $out"
