#!/usr/bin/env bash
# Sets up (packages, a build of every target, the install of busride) and runs the whole test
# suite. Every DDS process the tests start uses the loopback-only profiles in configs/dds/
# (exported below as the vendors' defaults).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_BUILD_DIR:-$here/build}"
"$here/scripts/setup.sh" "$build" all
source "$here/scripts/dds-env.sh"
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 600
