#!/usr/bin/env bash
# Runs every benchmark (figures only, no pass/fail). DDS benchmarks use the loopback profiles.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_BUILD_DIR:-$here/build}"
source "$here/scripts/dds-env.sh"
for b in "$build"/tests/benchmarks/bench_*; do
  [ -x "$b" ] || continue
  echo "== $(basename "$b")"
  "$b" "$@"
done
