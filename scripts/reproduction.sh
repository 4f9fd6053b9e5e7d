#!/usr/bin/env bash
# The source study beside busride (issue 31): runs configs/studies/source-reproduction.textproto
# in process, the figures its text quotes and the calibrations of its open inputs, and writes
# docs/reproduction.md. Usage: scripts/reproduction.sh [--out FILE] [--work DIR] [--busride EXE]
# (defaults: docs/reproduction.md; a temporary folder; build/orchestrator/busride if built,
# else busride on the PATH). Python 3 standard library only.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
out="$root/docs/reproduction.md"
work=""
exe=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --busride) exe="$2"; shift 2 ;;
    -h|--help) sed -n '2,6p' "$0"; exit 0 ;;
    *) echo "reproduction.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [ -z "$exe" ]; then
  if [ -x "$root/build/orchestrator/busride" ]; then exe="$root/build/orchestrator/busride"
  elif command -v busride >/dev/null; then exe=$(command -v busride)
  else echo "reproduction.sh: no busride (build it, or give --busride EXE)" >&2; exit 2; fi
fi
args=(--busride "$exe" --root "$root" --out "$out")
[ -n "$work" ] && args+=(--work "$work")
exec python3 "$root/scripts/reproduction.py" "${args[@]}"
