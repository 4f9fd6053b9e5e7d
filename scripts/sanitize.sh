#!/usr/bin/env bash
# Builds the stage chain, an exported FMU's model (test_fmu_slave), the physics (the FE body's
# CalculiX decks, matrix parsing and direct solution included), evaluator and in-process chain
# test suites, the parsing of batched DDS samples and of raw CDR bytes (test_cdr_reader)
# (several steps and seats per sample), the grant logic, the CPU placement and the stepping on
# DDS receive threads (listener_stepper, in one process) with AddressSanitizer and
# UndefinedBehaviorSanitizer and runs them. (The DDS process tests run in the main suite; the
# vendor libraries are not instrumented, so sanitizing them adds time and little coverage.)
# Then it replays the fuzz corpus (tests/fuzz/corpus: the seeds and every crasher scripts/fuzz.sh
# found) through each parser's fuzz target, built here with gcc and the same sanitizers.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_ASAN_BUILD_DIR:-$here/build-asan}"
targets=(test_linear road_tests test_vehicle test_fe_body test_occupant evaluator_tests test_chain
  test_seat_samples test_runtime_logic test_cpu_affinity test_listener_stepper test_stage_chain
  test_fmu_slave test_cdr_reader)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DBUSRIDE_SANITIZE=ON \
  -DBUSRIDE_BUILD_BENCHMARKS=OFF >/dev/null
fuzz_targets=(fuzz_acceleration_csv fuzz_config_text fuzz_config_json fuzz_sensor_stream
  fuzz_model_description fuzz_run_setup)
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}" "${fuzz_targets[@]}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
passed=0
failed=0
for t in "${targets[@]}"; do
  exe="$(find "$build/tests" -type f -name "$t" -perm -u+x | head -n 1)"
  echo "== sanitized: $t"
  options="$ASAN_OPTIONS"
  # Fast DDS 2.9 itself deletes an RTPSWriter member with a mismatched size (~RTPSWriter, seen by
  # ASan's sized delete): not our code, and the only finding there; everything else stays on.
  [[ $t == test_listener_stepper ]] && options="$options:new_delete_type_mismatch=0"
  if (cd "$(dirname "$exe")" && ASAN_OPTIONS="$options" "$exe" --gtest_brief=1); then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
  fi
done
for t in "${fuzz_targets[@]}"; do
  echo "== sanitized corpus replay: $t"
  if BUSRIDE_CONFIG_DIR="$here/configs" "$build/tests/fuzz/$t" "$here/tests/fuzz/corpus/$t" \
      2>"$build/$t.replay.log"; then
    passed=$((passed + 1))
  else
    tail -n 40 "$build/$t.replay.log"
    failed=$((failed + 1))
  fi
done
# Counted per test executable.
echo "sanitized: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
