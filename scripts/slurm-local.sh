#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `latnav experiment sweep --backend slurm`
# without a real cluster, and for its test: munge, slurmctld and slurmd on localhost, with a
# config, key, state and logs of their own in FOLDER and free ports (nothing in /etc is touched).
#
#   bash scripts/slurm-local.sh start FOLDER   # prints: export SLURM_CONF=FOLDER/slurm.conf
#   export SLURM_CONF=FOLDER/slurm.conf; latnav experiment sweep spec.yaml --backend slurm --wait
#   bash scripts/slurm-local.sh stop FOLDER
#
# Needs root (slurmd starts jobs as their user) and Debian's slurm-wlm and munge. Exit 77, saying
# why, when the cluster cannot be started here; 1 on other errors.
set -euo pipefail
cmd=${1:-}
work=${2:-}
[ -n "$cmd" ] && [ -n "$work" ] || { echo "usage: $0 start|stop FOLDER" >&2; exit 1; }

stop() {
  local pidfile
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -f "$pidfile" ] && kill "$(cat "$pidfile")" 2>/dev/null || true
  done
  sleep 1
  for pidfile in "$work/slurmd.pid" "$work/slurmctld.pid" "$work/munge/munged.pid"; do
    [ -f "$pidfile" ] && kill -9 "$(cat "$pidfile")" 2>/dev/null || true
    rm -f "$pidfile"
  done
}
if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "usage: $0 start|stop FOLDER" >&2; exit 1; }

cannot() { echo "slurm-local: cannot start a cluster here: $*" >&2; stop; exit 77; }
for b in munged slurmctld slurmd sbatch squeue sinfo; do
  command -v "$b" >/dev/null 2>&1 || cannot "$b not found (Debian packages slurm-wlm and munge)"
done
[ "$(id -u)" = 0 ] || cannot "slurmd must run as root to start jobs, and this runs as $(id -un)"

# Free ports: none listening there now.
free_port() {
  local p
  for _ in $(seq 100); do
    p=$((20000 + RANDOM % 30000))
    (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null || { echo "$p"; return; }
  done
  echo "slurm-local: no free port found" >&2
  exit 1
}
ctld_port=$(free_port)
d_port=$(free_port)
[ "$ctld_port" != "$d_port" ] || d_port=$((ctld_port + 1))

mkdir -p "$work"
work=$(cd "$work" && pwd)
chmod 755 "$work"
mkdir -p "$work/munge" "$work/state" "$work/spool" "$work/log"
chmod 700 "$work/munge"
[ -f "$work/munge/munge.key" ] || { head -c 1024 /dev/urandom > "$work/munge/munge.key"; chmod 400 "$work/munge/munge.key"; }
munged -f --socket="$work/munge/sock" --key-file="$work/munge/munge.key" --log-file="$work/log/munged.log" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" ||
  cannot "munged did not start: $(tail -n 3 "$work/log/munged.log" 2>/dev/null)"

host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 3 / 4 ))
# batch_sched_delay=0 and a 0.1 s scheduling interval: an array task starts within about a second
# of a CPU coming free (Slurm's defaults batch starts every 3 s).
cat > "$work/slurm.conf" <<EOF
ClusterName=latnavlocal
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
PartitionName=latnavlocal Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$work/slurm.conf"
slurmctld -c -f "$SLURM_CONF" || cannot "slurmctld did not start: $(tail -n 3 "$work/log/slurmctld.log" 2>/dev/null)"
slurmd -f "$SLURM_CONF" || cannot "slurmd did not start: $(tail -n 3 "$work/log/slurmd.log" 2>/dev/null)"
state=
for _ in $(seq 60); do
  state=$(sinfo -h -o %t 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || cannot "the node did not come up (sinfo: '$state'): $(tail -n 3 "$work/log/slurmctld.log")"
echo "slurm-local: node $host idle ($cpus CPUs, partition latnavlocal, controller port $ctld_port)" >&2
echo "export SLURM_CONF=$work/slurm.conf"
