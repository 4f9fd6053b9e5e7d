#!/usr/bin/env bash
# Runs a real-time busride command under a kernel trace and shows what every CPU did around each
# overrun (docs/realtime-stalls.md, section 7):
#   scripts/trace-overruns.sh OUT.txt busride run ... --realtime --rt-priority 50 ...
# The orchestrator marks each overrun in the trace (BUSRIDE_TRACE_MARKER) with its grant time,
# deadline and completion on CLOCK_MONOTONIC, which is the trace's clock here ("mono"); then
# scripts/overrun-windows.py OUT.txt prints, per overrun, every CPU's scheduler switches,
# wake-ups, interrupts and softirqs from the grant to the completion. Needs root and tracefs.
# A trace instance of its own: the global buffer (and anyone else's use of it) is left alone.
set -euo pipefail
[ $# -ge 2 ] || {
  echo "usage: $0 OUT.txt COMMAND [ARGS...]" >&2
  exit 2
}
out=$1
shift
# Every DDS participant of the command on loopback (docs/dds.md#the-network-rule).
source "$(dirname "${BASH_SOURCE[0]}")/dds-env.sh"
tracefs=/sys/kernel/tracing
[ -d "$tracefs/instances" ] || {
  echo "$0: no tracefs at $tracefs (mount -t tracefs nodev $tracefs)" >&2
  exit 2
}
inst=$tracefs/instances/busride-overruns-$$
mkdir "$inst"
trap 'echo 0 > "$inst/tracing_on" 2>/dev/null || true; rmdir "$inst" 2>/dev/null || true' EXIT
echo mono >"$inst/trace_clock"
echo 1 >"$inst/options/record-tgid"  # which process each thread belongs to
echo "${BUSRIDE_TRACE_KB:-65536}" >"$inst/buffer_size_kb"  # per CPU
for e in sched/sched_switch sched/sched_wakeup sched/sched_migrate_task \
  irq/irq_handler_entry irq/irq_handler_exit irq/softirq_entry irq/softirq_exit \
  irq_vectors/local_timer_entry irq_vectors/local_timer_exit \
  irq_vectors/reschedule_entry irq_vectors/reschedule_exit \
  irq_vectors/call_function_single_entry irq_vectors/call_function_single_exit; do
  [ -e "$inst/events/$e/enable" ] && echo 1 >"$inst/events/$e/enable"
done
echo 1 >"$inst/tracing_on"
rc=0
BUSRIDE_TRACE_MARKER="$inst/trace_marker" "$@" || rc=$?
echo 0 >"$inst/tracing_on"
cat "$inst/trace" >"$out"
echo "$0: $(grep -c 'busride overrun' "$out" || true) overruns marked, trace in $out" >&2
exit "$rc"
