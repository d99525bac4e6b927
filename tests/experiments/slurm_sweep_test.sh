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
command -v python3 >/dev/null 2>&1 || skip "python3 not found"
command -v scancel >/dev/null 2>&1 || skip "scancel not found (Debian package slurm-wlm)"
root=$(cd "$(dirname "$0")/../.." && pwd)

work=$(mktemp -d /tmp/latnav-slurm.XXXXXX)
cleanup() {
  bash "$root/scripts/slurm-local.sh" stop "$work/cluster"
  if [ "${KEEP:-0}" = 1 ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap cleanup EXIT
set +e
conf=$(bash "$root/scripts/slurm-local.sh" start "$work/cluster" 2> "$work/cluster-start.txt")
rc=$?
set -e
cat "$work/cluster-start.txt"
[ "$rc" = 77 ] && skip "$(cat "$work/cluster-start.txt")"
[ "$rc" = 0 ] || { echo "FAIL: scripts/slurm-local.sh start: exit $rc"; exit 1; }
eval "$conf"
cpus=$(nproc)

cat > "$work/spec.yaml" <<EOF
suite: paper
quick: true
seeds: [1, 2]
behaviours: [covert, zod]
axes:
  iterations: [5]
slurm: {partition: latnavlocal, time: "00:30:00", mem: 1G, cpus_per_task: 1}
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
slurm: {partition: latnavlocal, time: "00:30:00", mem: 1G}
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
