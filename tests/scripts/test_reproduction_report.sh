#!/usr/bin/env bash
# docs/reproduction.md is what scripts/reproduction.sh makes of the current busride: regenerate it
# into a temporary folder and compare (numbers to their fourth significant figure:
# compare_report.py). Usage: test_reproduction_report.sh BUSRIDE SOURCE_DIR
set -euo pipefail
busride=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
bash "$src/scripts/reproduction.sh" --busride "$busride" --out "$tmp/reproduction.md"
if ! python3 "$(dirname "$0")/compare_report.py" "$src/docs/reproduction.md" "$tmp/reproduction.md"; then
  echo "docs/reproduction.md is stale: run scripts/reproduction.sh and commit the result" >&2
  exit 1
fi
echo "docs/reproduction.md is current ($(grep -c '^| ' "$src/docs/reproduction.md") table lines)"
