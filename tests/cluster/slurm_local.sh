#!/usr/bin/env bash
# A single-node Slurm on localhost for make check-cluster (docs/pipeline.md,
# "Slurm, tested").  Needs root.  `slurm_local.sh start` installs Debian's
# slurm-wlm and munge when missing (apt-get update first), writes a one-node
# slurm.conf under $STATE (default /tmp/dustrim-slurm) and starts munged,
# slurmctld and slurmd there, recording their pids; `slurm_local.sh stop`
# ends exactly the processes it started (by those pids).  The daemons read
# the config through SLURM_CONF, so /etc/slurm is not touched.
set -euo pipefail
STATE=${DUSTRIM_SLURM_STATE:-/tmp/dustrim-slurm}
cmd=${1:-start}
export SLURM_CONF=$STATE/slurm.conf

stop() {
  for d in slurmd slurmctld munged; do
    f=$STATE/$d.pid
    [ -f "$f" ] || continue
    p=$(cat "$f")
    if [ -n "$p" ] && kill -0 "$p" 2> /dev/null; then kill "$p"; fi
    for _ in $(seq 50); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    rm -f "$f"
  done
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$(id -u)" = 0 ] || { echo "slurm_local.sh: needs root (apt-get, munged, slurmd)" >&2; exit 2; }
if ! command -v slurmctld > /dev/null || ! command -v munged > /dev/null; then
  echo "slurm_local.sh: installing slurm-wlm and munge (apt-get)"
  apt-get update -q > "$STATE.apt.log" 2>&1 || { echo "apt-get update failed: $STATE.apt.log" >&2; exit 1; }
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >> "$STATE.apt.log" 2>&1 \
    || { echo "apt-get install failed: $STATE.apt.log" >&2; exit 1; }
fi
stop
mkdir -p "$STATE"/{spool,ctld,munge,log}
node=$(hostname -s)
cpus=$(nproc)
mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
cat > "$SLURM_CONF" <<CONF
# single-node Slurm for dustrim's make check-cluster (tests/cluster/slurm_local.sh)
ClusterName=dustrim
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CryptoType=crypto/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
MaxArraySize=4097
KillWait=5
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
# munge: a key of our own, a socket of our own
[ -f "$STATE/munge/munge.key" ] || { dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 2> /dev/null; chmod 400 "$STATE/munge/munge.key"; }
mkdir -p /run/munge
munged --force --key-file="$STATE/munge/munge.key" --pid-file="$STATE/munged.pid" \
  --log-file="$STATE/log/munged.log" --seed-file="$STATE/munge/seed" 2>> "$STATE/log/munged.err"
slurmctld 2>> "$STATE/log/slurmctld.err"
slurmd -N "$node" 2>> "$STATE/log/slurmd.err"
for _ in $(seq 100); do
  if sinfo -h -o '%t' 2> /dev/null | grep -qE '^(idle|mix|alloc)'; then echo "slurm_local.sh: node $node up ($cpus CPUs)"; exit 0; fi
  sleep 0.2
done
echo "slurm_local.sh: the node did not come up; logs in $STATE/log" >&2
sinfo >&2 || true
exit 1
