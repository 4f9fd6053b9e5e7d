#!/usr/bin/env bash
# Sets up (packages + build) and runs the main job: the default study (configs/studies/
# default.textproto) as a parallel sweep into results/default, then prints where the report is.
# Usage: scripts/main.sh [out-dir] [extra busride sweep options...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_BUILD_DIR:-$here/build}"
"$here/scripts/setup.sh" "$build"
# Loopback-only DDS profiles for every component process (the network rule).
source "$here/scripts/dds-env.sh"
out="${1:-$here/results/default}"
shift || true
mkdir -p "$out"
# Resumable: rerunning after an interruption skips the scenarios already finished.
"$build/orchestrator/busride" sweep "$here/configs/studies/default.textproto" --out "$out" "$@"
echo "report: $out/report.html"
echo "results: $out/results.csv, $out/summary.json"
