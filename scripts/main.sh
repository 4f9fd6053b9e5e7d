#!/usr/bin/env bash
# Sets up (packages, a build of busride and what it needs, its install) and runs the main job:
# the default study (configs/studies/default.textproto) as a parallel sweep into
# results/default. Ends with the time of each phase, then one line each naming results.csv,
# summary.json and report.html (the sweep's own).
# Usage: scripts/main.sh [out-dir] [extra busride sweep options...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_BUILD_DIR:-$here/build}"
times="$(mktemp)"
trap 'rm -f "$times"' EXIT
BUSRIDE_PHASE_TIMES="$times" "$here/scripts/setup.sh" "$build" busride
# Loopback-only DDS profiles for every component process (the network rule).
source "$here/scripts/dds-env.sh"
out="${1:-$here/results/default}"
shift || true
mkdir -p "$out"
# Resumable: rerunning after an interruption skips the scenarios already finished. Progress goes
# to standard error as it runs; the sweep's closing lines (standard output) come last, after the
# phase times.
study_start=$SECONDS
rc=0
sweep_out="$("$build/orchestrator/busride" sweep "$here/configs/studies/default.textproto" --out "$out" "$@")" || rc=$?
echo "study $((SECONDS - study_start))" >>"$times"
echo "time: $(awk '{printf "%s%s %d s", (NR > 1 ? ", " : ""), $1, $2; t += $2} END {printf ", total %d s", t}' "$times")"
[ -z "$sweep_out" ] || printf '%s\n' "$sweep_out"
exit "$rc"
