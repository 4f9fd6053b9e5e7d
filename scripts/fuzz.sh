#!/usr/bin/env bash
# Fuzzes the parsers a user or a device feeds (tests/fuzz: acceleration CSV, text and JSON
# configs, sensor stream lines, an FMU's modelDescription.xml) with libFuzzer under ASan + UBSan.
# Builds them with clang in their own build folder, then runs each target for a set time on a
# working copy of its committed corpus (tests/fuzz/corpus/<target>); new inputs stay in the
# working copy (merge the interesting ones into the corpus with -merge=1 if you want them kept).
# A crasher is written to <build>/findings/<target>/ and the script exits non-zero; commit it to
# tests/fuzz/corpus/<target>/ with the fix so that CI replays it.
#
# Usage: scripts/fuzz.sh [-t SECONDS_EACH] [-j JOBS] [TARGET...]
#   -t  seconds per target (default 60)     env BUSRIDE_FUZZ_BUILD_DIR: build folder
#   -j  libFuzzer worker processes per target (-fork=N; default 1)
# Each run's libFuzzer output is appended to <build>/<target>.log (execs, exec/s, coverage).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${BUSRIDE_FUZZ_BUILD_DIR:-$here/build-fuzz}"
seconds=60
jobs=1
while getopts "t:j:h" opt; do
  case "$opt" in
    t) seconds="$OPTARG" ;;
    j) jobs="$OPTARG" ;;
    *) sed -n "2,15p" "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
all=(fuzz_acceleration_csv fuzz_config_text fuzz_config_json fuzz_sensor_stream fuzz_model_description
  fuzz_run_setup)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=("${all[@]}")

command -v clang++ >/dev/null || {
  echo "fuzz.sh: clang++ is missing (scripts/setup.sh installs the clang package)" >&2
  exit 2
}
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "${launcher[@]}" \
  -DBUSRIDE_FUZZ=ON -DBUSRIDE_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export BUSRIDE_CONFIG_DIR="$here/configs"
status=0
cd "$build"
for t in "${targets[@]}"; do
  exe="$(find "$build/tests/fuzz" -maxdepth 1 -type f -name "$t" -perm -u+x)"
  work="$build/corpus/$t"
  findings="$build/findings/$t"
  mkdir -p "$work" "$findings"
  cp "$here/tests/fuzz/corpus/$t"/* "$work"/  # the committed seeds, as committed
  dict=()
  for name in "$t" "${t%_*}"; do
    [ -f "$here/tests/fuzz/$name.dict" ] && dict=(-dict="$here/tests/fuzz/$name.dict") && break
  done
  echo "== fuzzing $t for ${seconds} s"
  # -timeout: an input that takes longer than 10 s is a hang; -rss_limit_mb: one that needs more
  # than 2 GB is a finding (a size field trusted too far); -max_len stays under a pipe's buffer.
  parallel=()
  [ "$jobs" -gt 1 ] && parallel=(-fork="$jobs")
  echo "=== $(date -u +%FT%TZ) $t ${seconds} s" >>"$build/$t.log"
  set +e
  "$exe" "$work" -max_total_time="$seconds" "${parallel[@]}" \
    -timeout=10 -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 \
    -artifact_prefix="$findings/" "${dict[@]}" 2>&1 | tee -a "$build/$t.log" | grep -E \
    "^#[0-9]+ +(DONE|INITED)|stat::|ERROR|SUMMARY|finding|Test unit written"
  rc="${PIPESTATUS[0]}"
  set -e
  if compgen -G "$findings/*" >/dev/null; then
    echo "fuzz.sh: $t found: $(ls "$findings")" >&2
    status=1
  elif [ "$rc" -ne 0 ]; then
    echo "fuzz.sh: $t: libFuzzer exited $rc without a finding; see $build/$t.log" >&2
    tail -n 5 "$build/$t.log" >&2
    status=1
  fi
done
exit "$status"
