#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, self-contained in one directory, for testing
# `auvlab experiment --backend slurm` against a real Slurm (Debian's slurm-wlm 22.05 and munge).
#
#   scripts/slurm-local.sh start DIR   # prints `export SLURM_CONF=DIR/slurm.conf`; waits for the node
#   scripts/slurm-local.sh stop DIR    # stops every daemon and job step it started; leaves nothing running
#
# Everything lives in DIR: its own munge key, socket and munged; its own slurm.conf (this host's name
# and CPUs, reached at 127.0.0.1, proctrack/linuxproc, task/none, no accounting database), state,
# spool, logs and free ports.
# Nothing in /etc is read or changed, so a cluster here never touches a real one. The daemons run as
# the calling user (SlurmUser = SlurmdUser = that user): jobs run as that user, which is all a test needs.
set -euo pipefail

usage() {
  echo "usage: $0 start|stop DIR" >&2
  exit 2
}
[ $# -eq 2 ] || usage
cmd=$1
DIR=$(mkdir -p "$2" && cd "$2" && pwd)
export SLURM_CONF="$DIR/slurm.conf"

free_port() {
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

start() {
  for tool in munged mungekey slurmctld slurmd sinfo; do
    command -v "$tool" >/dev/null || PATH="$PATH:/usr/sbin"
    command -v "$tool" >/dev/null || { echo "slurm-local: $tool not found (scripts/install-deps.sh installs it)" >&2; exit 2; }
  done
  local host user cpus mem
  host=$(hostname -s)
  user=$(id -un)
  cpus=$(nproc)
  mem=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 9 / 10))
  [ -f "$DIR/slurmctld.pid" ] && stop >/dev/null  # a cluster left behind here by an earlier run
  mkdir -p "$DIR"/{munge,state,spool,log}
  chmod 700 "$DIR/munge"
  [ -f "$DIR/munge/munge.key" ] || mungekey --create --keyfile="$DIR/munge/munge.key" >/dev/null
  munged --force --socket="$DIR/munge/socket" --key-file="$DIR/munge/munge.key" \
    --pid-file="$DIR/munge/munged.pid" --log-file="$DIR/log/munged.log" --seed-file="$DIR/munge/seed"
  cat >"$SLURM_CONF" <<EOF
# Written by scripts/slurm-local.sh: a one-node cluster for tests, nothing shared with /etc/slurm.
ClusterName=auvlab-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$(free_port)
SlurmdPort=$(free_port)
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$DIR/munge/socket
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
ReturnToService=2
# Schedule every second (the default 60 s leaves CPUs idle between array tasks); a signalled task has KillWait
# seconds to checkpoint before SIGKILL.
KillWait=30
SchedulerParameters=sched_interval=1
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
  slurmctld -i
  slurmd
  for _ in $(seq 1 60); do
    if grep -qE '^(idle|mix|alloc)' < <(sinfo -h -o %t 2>/dev/null); then
      echo "export SLURM_CONF=$SLURM_CONF"
      return 0
    fi
    sleep 0.5
  done
  echo "slurm-local: the node did not come up within 30 s; see $DIR/log/" >&2
  stop
  exit 1
}

# Stops the daemons by the PIDs they wrote, then any job step left behind (slurmstepd and the jobs it
# ran, which `scontrol shutdown` leaves), then munged.
stop() {
  scontrol shutdown >/dev/null 2>&1 || true
  for f in slurmctld slurmd; do
    [ -f "$DIR/$f.pid" ] && kill "$(cat "$DIR/$f.pid")" 2>/dev/null || true
  done
  sleep 1
  pkill -KILL -f "slurmstepd.*$DIR" 2>/dev/null || true
  for pid in $(pgrep slurmstepd || true); do
    if grep -qx "SLURM_CONF=$SLURM_CONF" < <(tr '\0' '\n' 2>/dev/null <"/proc/$pid/environ"); then
      pkill -KILL -s "$(ps -o sid= -p "$pid" | tr -d ' ')" 2>/dev/null || true
      kill -KILL "$pid" 2>/dev/null || true
    fi
  done
  for f in slurmctld slurmd; do
    [ -f "$DIR/$f.pid" ] && kill -KILL "$(cat "$DIR/$f.pid")" 2>/dev/null || true
  done
  [ -f "$DIR/munge/munged.pid" ] && kill "$(cat "$DIR/munge/munged.pid")" 2>/dev/null || true
  # Nothing may be left running: say so (and fail) if a daemon survived.
  sleep 0.5
  local left=""
  for f in slurmctld.pid slurmd.pid munge/munged.pid; do
    if [ -f "$DIR/$f" ] && kill -0 "$(cat "$DIR/$f")" 2>/dev/null &&
      ! grep -q '^State:.*Z' "/proc/$(cat "$DIR/$f")/status" 2>/dev/null; then
      left="$left $f:$(cat "$DIR/$f")"
    fi
  done
  rm -f "$DIR/slurmctld.pid" "$DIR/slurmd.pid" "$DIR/munge/munged.pid"
  if [ -n "$left" ]; then
    echo "slurm-local: still running after stop:$left" >&2
    return 1
  fi
  return 0
}

case $cmd in
  start) start ;;
  stop) stop ;;
  *) usage ;;
esac
