#!/usr/bin/env bash
# The Slurm path of deploy/slurm/, for real: a one-node cluster (munged, slurmctld, slurmd) on
# 127.0.0.1, the default study submitted through deploy/slurm/submit.sh as an array of 4 with
# its dependent merge, and the merged results.csv compared byte for byte with an unsharded sweep.
#
#   test_slurm_sweep.sh BUSRIDE SOURCE_DIR [EXECUTOR]
#
# The array tasks use EXECUTOR (default: the product's, i.e. DDS processes on the loopback
# profiles); the reference runs in process, so the comparison also holds DDS to the in-process
# chain.
#
# Everything runs in private network, UTS and PID namespaces: the namespace has only `lo`
# (slurmctld listens on the wildcard address, which there means loopback alone), the node gets
# a host name of its own, and when this script ends the kernel ends whatever it left. Before
# that, the EXIT trap stops each daemon by the pid it started. Exit 77 (CTest SKIP) when the
# machine cannot run it (not root, no Slurm or munge, no namespaces: a chroot or a container);
# under CI=true that is a failure instead.
set -euo pipefail

busride="$(realpath "${1:?usage: test_slurm_sweep.sh BUSRIDE SOURCE_DIR [EXECUTOR]}")"
src="$(realpath "${2:?usage: test_slurm_sweep.sh BUSRIDE SOURCE_DIR [EXECUTOR]}")"
executor="${3:-}"
shards=4

fail() { echo "FAIL: $*" >&2; exit 1; }
skip() {
  if [ "${CI:-}" = true ]; then
    echo "FAIL: $* (CI must run this test: as root where namespaces can be made, with" \
      "scripts/setup.sh's slurm-wlm and munge)" >&2
    exit 1
  fi
  echo "SKIP: $*" >&2
  exit 77
}

if [ -z "${BUSRIDE_SLURM_TEST_INNER:-}" ]; then
  [ "$(id -u)" -eq 0 ] || skip "needs root (slurmd, namespaces)"
  for tool in munged slurmctld slurmd sbatch scontrol scancel unshare ip; do
    command -v "$tool" >/dev/null || skip "no '$tool' (Debian packages slurm-wlm, munge, util-linux, iproute2)"
  done
  [ -x "$busride" ] || fail "no busride executable at $busride"
  # Tried for real: in a chroot or a container without the capability, unshare fails (e.g.
  # "cannot change root filesystem propagation: Invalid argument").
  said=$(unshare --net --uts --pid --mount --mount-proc --fork --kill-child -- true 2>&1) ||
    skip "cannot make the test's namespaces here: ${said:-unshare failed}"
  # The temporary folder belongs to this outer shell, so that it goes even when the namespace
  # is killed. --kill-child: if unshare dies, the namespace's init dies, and with it everything.
  tmp="$(mktemp -d /tmp/busride-slurm.XXXXXX)"
  ns=""
  outer_cleanup() {
    local rc=$? init
    set +e
    if [ -n "$ns" ] && kill -0 "$ns" 2>/dev/null; then
      # unshare ignores TERM while it waits: ask the namespace's init to clean up (up to 60 s),
      # then kill unshare, which kills the namespace.
      init=$(cat "/proc/$ns/task/$ns/children" 2>/dev/null)
      [ -n "$init" ] && kill -TERM $init 2>/dev/null
      for _ in $(seq 600); do kill -0 "$ns" 2>/dev/null || break; sleep 0.1; done
      kill -KILL "$ns" 2>/dev/null
      wait "$ns" 2>/dev/null
    fi
    rm -rf "$tmp"
    exit "$rc"
  }
  trap outer_cleanup EXIT
  trap 'exit 130' INT TERM
  BUSRIDE_SLURM_TEST_INNER="$tmp" unshare --net --uts --pid --mount --mount-proc --fork --kill-child -- \
    bash "${BASH_SOURCE[0]}" "$busride" "$src" ${executor:+"$executor"} &
  ns=$!
  rc=0
  wait "$ns" || rc=$?
  ns=""
  exit "$rc"
fi

# ---- inside the namespaces (this shell is their pid 1) ----
node="busride-slurm"
tmp="$BUSRIDE_SLURM_TEST_INNER"
hostname "$node"
# Slurm resolves the node's own name; this mount namespace's /etc/hosts names it (only here).
printf '127.0.0.1 localhost %s\n' "$node" >"$tmp/hosts"
mount --bind "$tmp/hosts" /etc/hosts
ip link set lo up
# glibc's getaddrinfo(AI_ADDRCONFIG), which Slurm uses, returns no IPv4 address on a host whose
# only IPv4 address is 127.0.0.1; a second loopback address (still lo, still 127/8) fixes that.
ip addr add 127.0.0.2/8 dev lo
others=$(ip -o link show | awk -F': ' '$2 != "lo" {print $2}')
[ -z "$others" ] || fail "the test namespace has interfaces besides lo: $others"

pids=()  # daemons in start order; stopped in reverse
cleanup() {
  local rc=$?
  set +e
  # Jobs first, so that no job step outlives its slurmd (up to 20 s).
  if [ -n "${ctld:-}" ] && kill -0 "$ctld" 2>/dev/null; then
    scancel --quiet --full --user=root 2>/dev/null
    for _ in $(seq 40); do
      [ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 0.5
    done
  fi
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill -TERM "${pids[i]}" 2>/dev/null
  done
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    # A daemon that ignores TERM for 20 s is killed.
    for _ in $(seq 200); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${pids[i]}" 2>/dev/null
    wait "${pids[i]}" 2>/dev/null
  done
  if ((rc != 0)); then
    for f in "$tmp"/*.log "$tmp"/out/logs/*.out; do
      [ -f "$f" ] && { echo "---- ${f#$tmp/}"; tail -n 40 "$f"; }
    done >&2
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# Waits hold no verdict on speed: they end when a daemon dies, or (a hang) after `limit` s.
limit=800
check_alive() {
  local p
  for p in "${pids[@]}"; do
    kill -0 "$p" 2>/dev/null || fail "$(tr '\0' ' ' </proc/"$p"/cmdline 2>/dev/null || echo "daemon $p") exited; see its log below"
  done
  ((SECONDS < limit)) || fail "still waiting after $limit s: $1"
}

# Port numbers: offsets 230/231 of a DDS domain's block of 250 (7400 + 250 d), which no
# participant uses; the namespace's loopback is ours alone anyway.
port_ctld=27630
port_slurmd=27631

# munge: its own key, socket, pid and log files.
dd if=/dev/urandom of="$tmp/munge.key" bs=1024 count=1 status=none
chmod 0400 "$tmp/munge.key"
munged --foreground --force --socket="$tmp/munge.sock" --key-file="$tmp/munge.key" \
  --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munged.seed" \
  --origin=127.0.0.1 2>>"$tmp/munged.log" &
pids+=($!)

mkdir -p "$tmp/state" "$tmp/spool"
cpus=$(nproc)
cat >"$tmp/slurm.conf" <<CONF
ClusterName=busride-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port_ctld
SlurmdPort=$port_slurmd
CommunicationParameters=NoInAddrAny
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge.sock
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
MailProg=/bin/true
NodeName=$node NodeAddr=127.0.0.1 NodeHostname=$node CPUs=$cpus RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"

# Wait for munged's socket (it is ready once the socket exists).
until [ -S "$tmp/munge.sock" ]; do check_alive "munged's socket"; sleep 0.1; done

slurmctld -D -i -f "$SLURM_CONF" >>"$tmp/slurmctld.out.log" 2>&1 &
ctld=$!
pids+=("$ctld")
slurmd -D -N "$node" -f "$SLURM_CONF" >>"$tmp/slurmd.out.log" 2>&1 &
pids+=($!)

# The node is usable once slurmctld reports it idle.
state=""
until [ "$state" = State=IDLE ]; do
  check_alive "node $node idle (${state:-no answer})"
  sleep 0.2
  state=$(timeout 10 scontrol show node "$node" -o 2>/dev/null | grep -o 'State=[^ ]*' || true)
done

# What the cluster listens on: 127.0.0.1, or the wildcard of a namespace that has only lo.
ss -Hltn | awk '{print "listening: " $4}'

# Submit, then compute the unsharded reference while the array runs.
out="$tmp/out"
submitted=$(BUSRIDE="$busride" BUSRIDE_ROOT="$src" "$src/deploy/slurm/submit.sh" \
  --shards "$shards" --out "$out" -- ${executor:+--executor "$executor"} --no-report)
echo "$submitted"
array=$(awk '$1 == "array" {print $2}' <<<"$submitted")
merge=$(awk '$1 == "merge" {print $2}' <<<"$submitted")
[ -n "$array" ] && [ -n "$merge" ] || fail "submit.sh printed no job ids"

"$busride" sweep --executor in-process --workers 1 --no-report --progress none \
  --out "$tmp/unsharded" >"$tmp/unsharded.log" 2>&1

# Wait until the merge job has ended (it is cancelled if an array task fails).
job_state() { timeout 10 scontrol show job "$1" -o 2>/dev/null | grep -o 'JobState=[^ ]*' | head -n 1 | cut -d= -f2; }
while :; do
  s=$(job_state "$merge")
  case "$s" in
    PENDING | RUNNING | CONFIGURING | COMPLETING | "") check_alive "merge job $merge (${s:-no answer})"; sleep 1 ;;
    *) break ;;
  esac
done
echo "merge job $merge: $s"
scontrol show job "$array" -o |
  sed -E 's/.* ArrayTaskId=([^ ]*) .* JobState=([^ ]*) .* ExitCode=([^ ]*) .*/array task \1: \2, exit \3/'

tasks_done=$(scontrol show job "$array" -o | grep -c 'JobState=COMPLETED.*ExitCode=0:0' || true)
[ "$tasks_done" -eq "$shards" ] || fail "$tasks_done of $shards array tasks completed"
[ "$s" = COMPLETED ] || fail "merge job ended $s"
for i in $(seq "$shards"); do
  [ -f "$out/shard-$i/results.csv" ] || fail "shard $i wrote no results.csv"
  grep -q "busride sweep shard $i/$shards" "$out/logs/shard-"*.out ||
    fail "no task ran shard $i/$shards"
done
# The product's default executor is dds (on warm pools): DDS processes ran inside the Slurm tasks.
grep -Eq "executor ${executor:-dds}( \(pool\))?," "$out/logs/shard-1.out" || fail "shard 1 did not run with executor ${executor:-dds}"

# Each shard holds a part only; together, the unsharded run byte for byte.
rows=$(($(wc -l <"$tmp/unsharded/results.csv") - 1))
for i in $(seq "$shards"); do
  part=$(($(wc -l <"$out/shard-$i/results.csv") - 1))
  ((part > 0 && part < rows)) || fail "shard $i has $part of $rows rows"
done
cmp "$tmp/unsharded/results.csv" "$out/merged/results.csv" ||
  fail "merged results.csv differs from the unsharded one"
echo "PASS: $shards Slurm array tasks + merge == unsharded sweep ($rows result rows, executor ${executor:-default})"
