#!/usr/bin/env python3
"""What every CPU did around each overrun of a traced real-time run (scripts/trace-overruns.sh).

usage: overrun-windows.py TRACE.txt [--detail] [--before-us N] [--max N]

For each "busride overrun" marker (the orchestrator's grant time, deadline and completion, ns
on CLOCK_MONOTONIC, the trace's clock), from N µs before the grant (default 1000) to the
completion: per CPU the time each task ran (comm/pid, kernel priority: 0-98 are SCHED_FIFO
99-N, 120 is SCHED_OTHER), the time in interrupts and softirqs, the longest time a woken
real-time thread waited to run (and what ran before it), and the longest stretch without
any trace event while a task ran (on a paravirtualised guest: a candidate for the host taking
the vCPU away, which the guest cannot see otherwise). With --detail, every event of the window.
Bursts (consecutive steps) are shown once, at their first step.
"""
import re
import sys
from collections import defaultdict

LINE = re.compile(
    r"^\s*(?P<comm>.*?)-(?P<pid>\d+)\s+(?:\(\s*(?P<tgid>[\d-]+)\)\s+)?\[(?P<cpu>\d+)\]\s+"
    r"(?P<flags>\S+)\s+"
    r"(?P<ts>\d+\.\d+): (?P<ev>\w+): (?P<rest>.*)$")
SWITCH = re.compile(
    r"prev_comm=(?P<pc>.*?) prev_pid=(?P<pp>\d+) prev_prio=(?P<ppr>\d+) prev_state=(?P<ps>\S+) "
    r"==> next_comm=(?P<nc>.*?) next_pid=(?P<np>\d+) next_prio=(?P<npr>\d+)")
WAKE = re.compile(r"comm=(?P<c>.*?) pid=(?P<p>\d+) prio=(?P<pr>\d+) target_cpu=(?P<t>\d+)")
TGID = {}  # thread -> process, where the trace recorded it (record-tgid)


def who(comm, pid):
    """comm/pid, with [process] when the thread is not its process's main thread."""
    tgid = TGID.get(int(pid))
    return f"{comm}[{tgid}]/{pid}" if tgid and tgid != int(pid) else f"{comm}/{pid}"


MARK = re.compile(r"busride overrun step (\d+) granted (\d+) due (\d+) done (\d+)")


def parse(path):
    events = []
    marks = []
    with open(path, errors="replace") as f:
        for line in f:
            m = LINE.match(line)
            if not m:
                continue
            ts = int(round(float(m["ts"]) * 1e9))
            ev = m["ev"]
            if ev == "tracing_mark_write":
                mm = MARK.search(m["rest"])
                if mm:
                    marks.append(tuple(int(x) for x in mm.groups()))
                continue
            if m["tgid"] and m["tgid"].isdigit():
                TGID[int(m["pid"])] = int(m["tgid"])
            events.append((ts, int(m["cpu"]), ev, m["rest"], m["comm"], int(m["pid"])))
    events.sort(key=lambda e: e[0])
    return events, marks


def bursts(marks):
    out = []
    for k, g, d, n in marks:
        if out and k == out[-1][0] + out[-1][4]:
            out[-1][4] += 1
            out[-1][3] = max(out[-1][3], n)
            continue
        out.append([k, g, d, n, 1])
    return out


def window(events, lo, hi):
    import bisect
    keys = [e[0] for e in events]
    return events[bisect.bisect_left(keys, lo):bisect.bisect_right(keys, hi)], \
        events[:bisect.bisect_left(keys, lo)]


def summarize(events, before, lo, hi, detail):
    ncpu = 1 + max((e[1] for e in events + before[-1000:]), default=0)
    # Who was on each CPU at lo: the last switch before it.
    current = {}
    for ts, cpu, ev, rest, comm, pid in reversed(before[-200000:]):
        if ev == "sched_switch" and cpu not in current:
            s = SWITCH.search(rest)
            current[cpu] = (s["nc"], int(s["np"]), int(s["npr"]))
        if len(current) == ncpu:
            break
    ran = [defaultdict(int) for _ in range(ncpu)]
    irq = [defaultdict(int) for _ in range(ncpu)]
    since = {c: lo for c in range(ncpu)}
    last_event = {c: lo for c in range(ncpu)}
    gap = {c: (0, lo) for c in range(ncpu)}
    open_irq = {}
    lines = []
    waking = {}  # a real-time thread woken and not yet running: pid -> wake-up time
    worst_wait = (0, None)  # (wake-up to running, description)
    for ts, cpu, ev, rest, comm, pid in events:
        quiet = ts - last_event[cpu]
        if quiet > gap[cpu][0] and current.get(cpu, ("?", 0, 0))[1] != 0:
            gap[cpu] = (quiet, last_event[cpu])
        last_event[cpu] = ts
        rel = (ts - lo) / 1e3
        if ev == "sched_switch":
            s = SWITCH.search(rest)
            running = current.get(cpu, (s["pc"], int(s["pp"]), int(s["ppr"])))
            ran[cpu][running] += ts - since[cpu]
            woke = waking.pop(int(s["np"]), None)
            if woke is not None and ts - woke > worst_wait[0]:
                worst_wait = (ts - woke, f"{who(s['nc'], s['np'])} on cpu{cpu} after "
                              f"{who(s['pc'], s['pp'])}({s['ppr']})")
            since[cpu] = ts
            current[cpu] = (s["nc"], int(s["np"]), int(s["npr"]))
            if detail:
                lines.append(f"  {rel:9.1f} cpu{cpu} switch {who(s['pc'], s['pp'])}({s['ppr']},"
                             f"{s['ps']}) -> {who(s['nc'], s['np'])}({s['npr']})")
        elif ev in ("sched_wakeup", "sched_migrate_task"):
            w = WAKE.search(rest)
            if ev == "sched_wakeup" and w and int(w["pr"]) < 100:
                waking[int(w["p"])] = ts
            if detail:
                lines.append(f"  {rel:9.1f} cpu{cpu} {ev[6:]} {rest}" if not w else
                             f"  {rel:9.1f} cpu{cpu} {ev[6:]} {who(w['c'], w['p'])}({w['pr']})"
                             f" on cpu{w['t']} by {who(comm, pid)}")
        elif ev.endswith("_entry"):
            name = ev[:-6]
            if ev == "irq_handler_entry":
                name = "irq " + rest.split("name=")[-1]
            elif ev == "softirq_entry":
                name = "softirq " + rest.split("action=")[-1].strip("]")
            open_irq[(cpu, ev[:-6])] = (ts, name)
        elif ev.endswith("_exit"):
            key = (cpu, ev[:-5])
            if key in open_irq:
                t0, name = open_irq.pop(key)
                irq[cpu][name] += ts - t0
                if detail and ts - t0 > 20000:
                    lines.append(f"  {(t0 - lo) / 1e3:9.1f} cpu{cpu} {name} {(ts - t0) / 1e3:.1f} us")
    for cpu in range(ncpu):
        if cpu in current:
            ran[cpu][current[cpu]] += hi - since[cpu]
            quiet = hi - last_event[cpu]
            if quiet > gap[cpu][0] and current[cpu][1] != 0:
                gap[cpu] = (quiet, last_event[cpu])
    return ran, irq, gap, lines, worst_wait


def main():
    args = sys.argv[1:]
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    path = args[0]
    detail = "--detail" in args
    before_us = int(args[args.index("--before-us") + 1]) if "--before-us" in args else 1000
    most = int(args[args.index("--max") + 1]) if "--max" in args else 50
    events, marks = parse(path)
    print(f"{len(marks)} overruns in {len(bursts(marks))} bursts, {len(events)} events")
    for k, g, d, n, steps in bursts(marks)[:most]:
        lo, hi = g - before_us * 1000, n
        win, before = window(events, lo, hi)
        print(f"\nstep {k} ({steps} steps): granted {(g - (d - 1_000_000)) / 1e3:+.1f} us after its "
              f"time, done {(n - g) / 1e3:.1f} us after the grant, {(n - d) / 1e3:.1f} us late; "
              f"window from {before_us} us before the grant (times below from there)")
        ran, irq, gap, lines, worst_wait = summarize(win, before, lo, hi, detail)
        for cpu in range(len(ran)):
            tasks = sorted(ran[cpu].items(), key=lambda x: -x[1])
            text = ", ".join(f"{who(c, p)}({pr}) {t / 1e3:.0f}" for (c, p, pr), t in tasks
                             if t > 5000)
            irqs = ", ".join(f"{nm} {t / 1e3:.0f}" for nm, t in sorted(irq[cpu].items(),
                                                                        key=lambda x: -x[1])
                             if t > 5000)
            print(f"  cpu{cpu} ran: {text}")
            if irqs:
                print(f"  cpu{cpu} irq: {irqs}")
            print(f"  cpu{cpu} longest quiet while busy: {gap[cpu][0] / 1e3:.0f} us from "
                  f"{(gap[cpu][1] - lo) / 1e3:.0f}")
        if worst_wait[1]:
            print(f"  longest wake-up to running of a real-time thread: {worst_wait[0] / 1e3:.0f} us,"
                  f" {worst_wait[1]}")
        for line in lines:
            print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
