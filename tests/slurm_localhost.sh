#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A Slurm cluster of one node on this machine for tests/sweep_test (SweepSlurm): its own munged,
# slurmctld and slurmd, with their key, sockets, ports, state and logs under DIR, so that nothing
# of a real Slurm on the machine is touched. Debian 12: slurm-wlm and munge (tools/bootstrap.sh).
#   tests/slurm_localhost.sh start DIR   start them, write DIR/state: "up", or why not
#   tests/slurm_localhost.sh stop DIR    stop the daemons started from DIR (by their pid files)
# The clients (sbatch, squeue) find the cluster through SLURM_CONF=DIR/slurm.conf.
set -uo pipefail

what="${1:-}"
dir="${2:-}"
[ -n "$dir" ] || { echo "usage: $0 start|stop DIR" >&2; exit 2; }
mkdir -p "$dir"
dir="$(cd "$dir" && pwd)"

stop() {
  for daemon in slurmd slurmctld munged; do
    local pidfile="$dir/$daemon.pid"
    [ -f "$pidfile" ] || continue
    local pid
    pid="$(cat "$pidfile" 2>/dev/null)"
    # only our daemon: the pid's command line names this folder
    if [ -n "$pid" ] && tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -q -- "$dir"; then
      kill "$pid" 2>/dev/null || sudo -n kill "$pid" 2>/dev/null
      for _ in $(seq 50); do [ -d "/proc/$pid" ] || break; sleep 0.1; done
    fi
    rm -f "$pidfile" 2>/dev/null || sudo -n rm -f "$pidfile" 2>/dev/null
  done
  rm -f "$dir/state"  # stopped: the test must not take it for up
}

# the reason Slurm is not up, for the test to print when it skips
down() {
  stop
  echo "$1" >"$dir/state"
  echo "slurm_localhost: not started: $1" >&2
  exit 0
}

case "$what" in
  stop) stop; exit 0 ;;
  start) ;;
  *) echo "usage: $0 start|stop DIR" >&2; exit 2 ;;
esac

stop
rm -f "$dir/state"
for tool in munged mungekey slurmctld slurmd sbatch squeue sinfo scontrol; do
  command -v "$tool" >/dev/null 2>&1 || PATH="$PATH:/usr/sbin"
  command -v "$tool" >/dev/null 2>&1 || down "$tool not installed (Debian: apt-get install slurm-wlm munge)"
done
# slurmd runs each job as its user, so the daemons need root: ours, or sudo without a password (CI)
as_root=""
if [ "$(id -u)" -ne 0 ]; then
  sudo -n true 2>/dev/null || down "slurmd needs root to run jobs as their user: run the tests as root or with passwordless sudo"
  as_root="sudo -n"
fi
[ ${#dir} -lt 80 ] || down "the socket path $dir/munge.socket is too long for a Unix socket"

host="$(hostname -s)"
cpus="$(nproc)"
mem_mb="$(awk '/MemTotal/ {print int($2 / 1024 / 2)}' /proc/meminfo)"
# ports of our own, away from Slurm's 6817/6818, chosen per folder so two builds do not meet
port=$((7000 + $(echo -n "$dir" | cksum | cut -d' ' -f1) % 2000 * 2))

rm -rf "$dir/state.ctld" "$dir/spool" "$dir/munge" 2>/dev/null || sudo -n rm -rf "$dir/state.ctld" "$dir/spool" "$dir/munge"
mkdir -p "$dir/state.ctld" "$dir/spool" "$dir/munge"
chmod 700 "$dir/munge"
mungekey --create --keyfile="$dir/munge/munge.key" --force >/dev/null 2>&1 ||
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1 count=128 status=none
chmod 600 "$dir/munge/munge.key"
$as_root munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge.socket" --pid-file="$dir/munged.pid" \
       --log-file="$dir/munged.log" --seed-file="$dir/munge/seed" >"$dir/munged.out" 2>&1 ||
  down "munged did not start: $(tail -1 "$dir/munged.out")"

cat >"$dir/slurm.conf" <<EOF
# written by tests/slurm_localhost.sh
ClusterName=bp2dtest
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state.ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$dir/slurm.conf"

$as_root slurmctld -f "$SLURM_CONF" -i >"$dir/slurmctld.out" 2>&1 || down "slurmctld did not start: $(tail -1 "$dir/slurmctld.out")"
$as_root slurmd -f "$SLURM_CONF" >"$dir/slurmd.out" 2>&1 || down "slurmd did not start: $(tail -1 "$dir/slurmd.out")"

# the node idle, then one job through it
state=""
for _ in $(seq 60); do
  state="$(sinfo -h -n "$host" -o %T 2>/dev/null | head -1)"
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || down "the node did not come up (sinfo: '${state}'; see $dir/slurmctld.log, $dir/slurmd.log)"
probe="$dir/probe.out"
rm -f "$probe"
timeout 60 sbatch --wait --quiet --output="$probe" --wrap="echo probe" >/dev/null 2>&1 ||
  down "a probe job did not run (see $dir/slurmctld.log, $dir/slurmd.log)"
grep -q probe "$probe" 2>/dev/null || down "the probe job wrote no output"
echo up >"$dir/state"
echo "slurm_localhost: up on $host (SLURM_CONF=$SLURM_CONF)" >&2
