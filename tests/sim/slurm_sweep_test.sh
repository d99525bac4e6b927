#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (munge, slurmctld, slurmd; localhost only, a config this
# test writes, its own ports and folders), then:
#  1. a 4-cell sweep of the reduced suite (seeds 1, 2 x covert, zod) with --backend slurm --wait and
#     the same sweep with --backend local: the merged numbers (every cell's report, the pooled tables,
#     the statistics) are equal;
#  2. a cell killed (scancel -s KILL) while it runs leaves no result that collect takes as finished;
#     submitting the sweep again runs that cell alone and it then finishes.
# Skips (exit 77, saying why) where Slurm cannot be started: its programs missing, not root.
# Usage: slurm_sweep_test.sh LATNAV_BINARY
set -euo pipefail
latnav=${1:-${LATNAV_BIN:-}}
[ -x "$latnav" ] || { echo "usage: $0 LATNAV_BINARY"; exit 2; }
skip() { echo "SKIP: $*"; exit 77; }
for b in munged slurmctld slurmd sbatch squeue scancel sinfo python3; do
  command -v "$b" >/dev/null 2>&1 || skip "$b not found (Debian packages slurm-wlm and munge; .ci/run installs them)"
done
[ "$(id -u)" = 0 ] || skip "slurmd must run as root to start jobs, and this test runs as $(id -un)"

work=$(mktemp -d /tmp/latnav-slurm.XXXXXX)
chmod 755 "$work"
cleanup() {
  set +e
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null
  done
  sleep 1
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -f "$pidfile" ] && kill -9 "$(cat "$pidfile")" 2>/dev/null
  done
  if [ "${KEEP:-0}" = 1 ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT

# Free ports: none listening there now.
free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 30000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
  echo "no free port" >&2; exit 1
}
ctld_port=$(free_port)
d_port=$(free_port)
[ "$ctld_port" != "$d_port" ] || d_port=$((ctld_port + 1))

mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log"
chmod 700 "$work/munge"
head -c 1024 /dev/urandom > "$work/munge/munge.key"
chmod 400 "$work/munge/munge.key"
munged -f --socket="$work/munge/sock" --key-file="$work/munge/munge.key" --log-file="$work/log/munged.log" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" ||
  skip "munged did not start: $(tail -n 3 "$work/log/munged.log" 2>/dev/null)"

host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 / 2 ))
cat > "$work/slurm.conf" <<EOF
ClusterName=latnavtest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/sock
CredType=cred/munge
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=100000
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SwitchType=switch/none
MinJobAge=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=latnavtest Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
slurmctld -c -f "$SLURM_CONF" || skip "slurmctld did not start: $(tail -n 3 "$work/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || skip "slurmd did not start: $(tail -n 3 "$work/log/slurmd.log" 2>/dev/null)"
for _ in $(seq 60); do
  state=$(sinfo -h -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || skip "the node did not come up (sinfo: '$state'): $(tail -n 3 "$work/log/slurmctld.log")"
echo "slurm: node $host idle ($cpus CPUs), controller port $ctld_port"

cat > "$work/spec.yaml" <<EOF
suite: paper
quick: true
seeds: [1, 2]
behaviours: [covert, zod]
axes:
  iterations: [5]
slurm: {partition: latnavtest, time: "00:30:00", mem: 1G, cpus_per_task: 1}
EOF

# 1. The same cells through Slurm and through local worker processes.
"$latnav" experiment sweep "$work/spec.yaml" --backend slurm --wait --out "$work/slurm-run" > "$work/slurm-run.txt"
"$latnav" experiment sweep "$work/spec.yaml" --backend local --jobs "$cpus" --out "$work/local-run" > "$work/local-run.txt"
grep -q "collected 4 finished cells (0 failed, 0 pending)" "$work/slurm-run.txt" || {
  cat "$work/slurm-run.txt"; tail -n 20 "$work"/slurm-run/logs/*.log; echo "FAIL: the Slurm sweep did not finish its 4 cells"; exit 1; }
python3 - "$work/slurm-run" "$work/local-run" <<'EOF'
import json, os, sys
def strip(v):  # times differ from run to run; everything else must be equal
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if k not in ("seconds", "cell_seconds", "started_unix", "finished_unix", "spec")}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
a, b = sys.argv[1], sys.argv[2]
ra, rb = (strip(json.load(open(os.path.join(d, "results.json")))) for d in (a, b))
if ra != rb:
    print("FAIL: merged results differ between the Slurm and the local backend"); sys.exit(1)
cells = sorted(os.listdir(os.path.join(a, "cells")))
assert len(cells) == 4, cells
for c in cells:
    ca, cb = (strip(json.load(open(os.path.join(d, "cells", c, "result.json")))) for d in (a, b))
    if ca != cb:
        print("FAIL: cell", c, "differs between the backends"); sys.exit(1)
gaps = [e["gap"]["mean"] for e in ra["variants"][0]["experiments"]]
print("equal: 4 cells, merged results; gaps", gaps)
EOF

# 2. A cell killed while it runs: no finished result, and a resubmission runs it again.
cat > "$work/kill.yaml" <<EOF
suite: paper
quick: true
seeds: [3]
behaviours: [covert]
axes:
  iterations: [5]
slurm: {partition: latnavtest, time: "00:30:00", mem: 1G}
EOF
"$latnav" experiment sweep "$work/kill.yaml" --backend slurm --out "$work/kill-run" > "$work/kill-submit.txt"
job=$(tail -n 1 "$work/kill-run/slurm/jobs.txt")
for _ in $(seq 240); do
  # Running and past its start: the cell's report folder exists.
  [ -d "$work/kill-run/cells/v0-covert-s3/report" ] && break
  sleep 0.25
done
[ -d "$work/kill-run/cells/v0-covert-s3/report" ] || { echo "FAIL: the cell never started"; exit 1; }
sleep 2
scancel -s KILL "$job"
for _ in $(seq 120); do
  [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
  sleep 0.5
done
[ ! -e "$work/kill-run/cells/v0-covert-s3/result.json" ] || { echo "FAIL: a killed cell left result.json"; exit 1; }
set +e
"$latnav" experiment collect "$work/kill-run" > "$work/kill-collect.txt" 2>&1
rc=$?
set -e
[ "$rc" = 2 ] && grep -q "no finished cell to collect (1 pending" "$work/kill-collect.txt" || {
  cat "$work/kill-collect.txt"; echo "FAIL: collect after the kill: exit $rc, expected 2 and 1 pending"; exit 1; }
"$latnav" experiment sweep "$work/kill.yaml" --backend slurm --wait --out "$work/kill-run" > "$work/kill-rerun.txt" 2> "$work/kill-rerun.err"
grep -q "0 finished already, 1 to run" "$work/kill-rerun.err" || { cat "$work/kill-rerun.err"; echo "FAIL: the rerun did not resubmit the killed cell"; exit 1; }
grep -q "collected 1 finished cells (0 failed, 0 pending)" "$work/kill-rerun.txt" || {
  cat "$work/kill-rerun.txt"; echo "FAIL: the resubmitted cell did not finish"; exit 1; }
echo "killed cell: no result after the kill; finished after resubmission"
echo "PASS"
