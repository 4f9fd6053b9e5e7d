#!/usr/bin/env bash
# The README's picture of `busride run --monitor`: a real real-time run (county29, ISO 8608 road
# at 60 km/h, front passenger and row 3, 20 s at 1x real time, --rt-priority 50 so that the browser on
# the same cores does not take its steps) with the monitor on loopback, and
# headless Chromium's screenshot of the live page 10 s into it, written to docs/monitor.png.
#
#   scripts/monitor-screenshot.sh [OUT.png]
#
# BUSRIDE: the busride executable (default: build/orchestrator/busride, else busride on PATH).
# Needs chromium and python3 (the DevTools protocol on a pipe; the page keeps its event stream
# open, so Chromium's --screenshot alone would wait for the run's end).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$here/docs/monitor.png}"
busride="${BUSRIDE:-$here/build/orchestrator/busride}"
[ -x "$busride" ] || busride="$(command -v busride)" || {
  echo "monitor-screenshot: no busride (build it, or set BUSRIDE)" >&2
  exit 2
}
command -v chromium >/dev/null || { echo "monitor-screenshot: chromium is not installed" >&2; exit 2; }
source "$here/scripts/dds-env.sh"

work="$(mktemp -d)"
run_pid=""
cleanup() {
  if [ -n "$run_pid" ] && kill -0 "$run_pid" 2>/dev/null; then
    kill "$run_pid" 2>/dev/null || true
    wait "$run_pid" 2>/dev/null || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

"$busride" run --preset county29 --road iso8608 --speed-kmh 60 --seats front_passenger,row3 \
  --duration-s 20 --realtime --rt-priority 50 --monitor 127.0.0.1:0 --monitor-linger-s 5 --out "$work/run" \
  >"$work/run.log" 2>&1 &
run_pid=$!
url=""
for _ in $(seq 200); do
  url="$(grep -o 'monitor: http://127.0.0.1:[0-9]*/' "$work/run.log" | head -1 | cut -d' ' -f2)" || true
  [ -n "$url" ] && break
  kill -0 "$run_pid" 2>/dev/null || { cat "$work/run.log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$url" ] || { echo "monitor-screenshot: the run never named its monitor" >&2; exit 1; }

python3 - "$url" "$out" "$work/profile" <<'PY'
import json, os, subprocess, sys, time, base64

url, out, profile = sys.argv[1], sys.argv[2], sys.argv[3]
to_r, to_w = os.pipe()
from_r, from_w = os.pipe()

def fds():
    os.dup2(to_r, 3)
    os.dup2(from_w, 4)

browser = subprocess.Popen(
    ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
     "--disable-component-update", "--disable-sync", "--no-first-run", "--disable-dev-shm-usage",
     "--hide-scrollbars", "--window-size=1240,1400", "--user-data-dir=" + profile, "--remote-debugging-pipe", "about:blank"],
    pass_fds=(3, 4), preexec_fn=fds, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
os.close(to_r)
os.close(from_w)
buffer, last = b"", 0

def call(method, params=None, session=None, timeout=30):
    global buffer, last
    last += 1
    message = {"id": last, "method": method, "params": params or {}}
    if session:
        message["sessionId"] = session
    os.write(to_w, json.dumps(message).encode() + b"\0")
    deadline = time.time() + timeout
    while True:
        while b"\0" not in buffer:
            if time.time() > deadline:
                raise SystemExit("monitor-screenshot: no answer to " + method)
            chunk = os.read(from_r, 1 << 20)
            if not chunk:
                raise SystemExit("monitor-screenshot: chromium closed its pipe")
            buffer += chunk
        text, buffer = buffer.split(b"\0", 1)
        reply = json.loads(text)
        if reply.get("id") == last:
            if "error" in reply:
                raise SystemExit(method + ": " + json.dumps(reply["error"]))
            return reply.get("result", {})

try:
    target = call("Target.createTarget", {"url": url})["targetId"]
    session = call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
    # 10 s into the run: the plots hold 10 s of floor and body, the ratings have settled.
    for _ in range(300):
        step = call("Runtime.evaluate", {"expression":
            "(e => e ? Number(e.textContent) : -1)(document.getElementById('plotted-step'))",
            "returnByValue": True}, session)["result"].get("value", -1)
        if step >= 10000:
            break
        time.sleep(0.1)
    status = call("Runtime.evaluate", {"expression":
        "document.getElementById('status').textContent", "returnByValue": True},
        session)["result"].get("value")
    if status != "running":
        raise SystemExit("monitor-screenshot: the run is '%s', not running, at the shot" % status)
    # A loaded machine may take a while to paint a page that redraws 20 times a second.
    shot = call("Page.captureScreenshot", {"format": "png"}, session, timeout=120)["data"]
    with open(out, "wb") as f:
        f.write(base64.b64decode(shot))
    print("monitor-screenshot: %s at step %d of the run" % (out, step))
finally:
    try:
        call("Browser.close", timeout=5)
    except BaseException:
        pass
    browser.wait(timeout=10)
PY
wait "$run_pid"
run_pid=""
