#!/usr/bin/env bash
# Builds the physics, evaluator and in-process chain test suites with AddressSanitizer and
# UndefinedBehaviorSanitizer and runs them. (The DDS process tests run in the main suite; the
# vendor libraries are not instrumented, so sanitizing them adds time and little coverage.)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_ASAN_BUILD_DIR:-$here/build-asan}"
targets=(test_linear road_tests test_vehicle test_occupant evaluator_tests test_chain)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUSRIDE_SANITIZE=ON \
  -DBUSRIDE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
passed=0
failed=0
for t in "${targets[@]}"; do
  exe="$(find "$build/tests" -type f -name "$t" -perm -u+x | head -n 1)"
  echo "== sanitized: $t"
  if (cd "$(dirname "$exe")" && "$exe" --gtest_brief=1); then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
  fi
done
# Counted per test executable.
echo "sanitized: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
