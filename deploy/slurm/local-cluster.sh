#!/usr/bin/env bash
# local-cluster.sh - install, start and stop a one-node Slurm cluster on this machine.
#
# For CI and local testing only: it lets the real `sbatch --array` / `--dependency` path run on a
# single Debian/Ubuntu machine, as root, without systemd. It is NOT for a real cluster, which has
# its own admins, accounts, accounting database and slurm.conf; never run it on one.
#
# Usage:
#   deploy/slurm/local-cluster.sh start   # idempotent: install if needed, configure, start, wait for idle
#   deploy/slurm/local-cluster.sh stop    # stop slurmd, slurmctld and munged (quiet if not running)
#   deploy/slurm/local-cluster.sh status  # print sinfo
#
# Jobs run as root on this same machine, so any local directory is "shared" between tasks.
# Environment: SLURM_LOCAL_WAIT (seconds to wait for the node, default 60),
#              SLURM_LOCAL_MEM_MB (RealMemory, default 2000).
set -euo pipefail

readonly CONF_DIR=/etc/slurm
readonly CONF=$CONF_DIR/slurm.conf
readonly STATE_DIR=/var/spool/slurmctld
readonly SPOOL_DIR=/var/spool/slurmd
readonly LOG_DIR=/var/log/slurm
readonly RUN_DIR=/run/slurm
readonly MUNGE_KEY=/etc/munge/munge.key
readonly WAIT_SECS=${SLURM_LOCAL_WAIT:-60}
readonly MEM_MB=${SLURM_LOCAL_MEM_MB:-2000}

log() { printf 'local-cluster: %s\n' "$*" >&2; }
die() { log "ERROR: $*"; exit 1; }
running() { pgrep -x "$1" >/dev/null 2>&1; }

need_root() {
  [[ $(id -u) -eq 0 ]] || die "must run as root"
}

install_packages() {
  if command -v sbatch >/dev/null 2>&1 && command -v slurmctld >/dev/null 2>&1 \
      && command -v slurmd >/dev/null 2>&1 && command -v munged >/dev/null 2>&1; then
    return 0
  fi
  log "installing slurmctld slurmd slurm-client munge (apt)"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurmctld slurmd slurm-client munge >/dev/null
}

start_munge() {
  install -d -o munge -g munge -m 0700 /etc/munge /var/lib/munge /var/log/munge
  install -d -o munge -g munge -m 0755 /run/munge
  if [[ ! -s $MUNGE_KEY ]]; then
    log "writing munge key"
    (umask 077; dd if=/dev/urandom of="$MUNGE_KEY" bs=1024 count=1 status=none)
  fi
  chown munge:munge "$MUNGE_KEY"
  chmod 0400 "$MUNGE_KEY"
  if ! running munged; then
    log "starting munged"
    su -s /bin/sh munge -c /usr/sbin/munged
  fi
  local i
  for ((i = 0; i < 20; i++)); do
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
      return 0
    fi
    sleep 0.5
  done
  die "munge does not work (munge -n | unmunge failed); see /var/log/munge/munged.log"
}

write_conf() {
  local host cpus tmp
  host=$(hostname -s)
  cpus=$(nproc)
  install -d -m 0755 "$CONF_DIR" "$STATE_DIR" "$SPOOL_DIR" "$LOG_DIR" "$RUN_DIR"
  tmp=$(mktemp)
  cat >"$tmp" <<CONF
# Written by deploy/slurm/local-cluster.sh - one-node cluster for CI and local testing only.
ClusterName=localci
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=${STATE_DIR}
SlurmdSpoolDir=${SPOOL_DIR}
SlurmctldPidFile=${RUN_DIR}/slurmctld.pid
SlurmdPidFile=${RUN_DIR}/slurmd.pid
SlurmctldLogFile=${LOG_DIR}/slurmctld.log
SlurmdLogFile=${LOG_DIR}/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
# Cancel a job whose dependency can never be met (e.g. afterok on a failed array) instead of
# leaving it pending forever, so a CI step waiting on it ends.
DependencyParameters=kill_invalid_depend
ReturnToService=2
MpiDefault=none
MaxArraySize=10001
NodeName=${host} NodeAddr=127.0.0.1 CPUs=${cpus} RealMemory=${MEM_MB} State=UNKNOWN
PartitionName=main Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF
  if [[ -f $CONF ]] && cmp -s "$tmp" "$CONF"; then
    rm -f "$tmp"
    return 1  # unchanged
  fi
  log "writing $CONF (node $host, $cpus CPUs, ${MEM_MB} MB)"
  install -m 0644 "$tmp" "$CONF"
  rm -f "$tmp"
  return 0
}

stop_daemon() {
  local name=$1 pidfile=${2:-} pid i
  if [[ -n $pidfile && -s $pidfile ]]; then
    pid=$(<"$pidfile")
    if [[ $pid =~ ^[0-9]+$ ]] && kill -0 "$pid" 2>/dev/null; then
      kill "$pid" 2>/dev/null || true
    fi
  fi
  pkill -x "$name" 2>/dev/null || true
  for ((i = 0; i < 40; i++)); do
    running "$name" || { [[ -n $pidfile ]] && rm -f "$pidfile"; return 0; }
    sleep 0.25
  done
  log "$name did not stop in 10 s; sending SIGKILL"
  pkill -KILL -x "$name" 2>/dev/null || true
  [[ -n $pidfile ]] && rm -f "$pidfile"
  return 0
}

show_logs() {
  local f
  for f in "$LOG_DIR/slurmctld.log" "$LOG_DIR/slurmd.log"; do
    [[ -f $f ]] || continue
    printf -- '--- tail %s ---\n' "$f" >&2
    tail -n 25 "$f" >&2
  done
}

wait_idle() {
  local host state i
  host=$(hostname -s)
  for ((i = 0; i < WAIT_SECS; i++)); do
    state=$(sinfo -h -n "$host" -o %t 2>/dev/null | head -n 1 || true)
    case $state in
      idle | mix | alloc | comp)
        log "node $host is $state (after ${i} s)"
        return 0 ;;
      down | drain | drng | fail)
        # Left over from an earlier run (e.g. a killed slurmd); ReturnToService=2 usually clears it.
        scontrol update NodeName="$host" State=RESUME >/dev/null 2>&1 || true ;;
    esac
    sleep 1
  done
  log "node $host not ready after ${WAIT_SECS} s (last state: '${state:-none}')"
  sinfo >&2 || true
  show_logs
  die "Slurm did not come up"
}

cmd_start() {
  need_root
  install_packages
  start_munge
  if write_conf && { running slurmctld || running slurmd; }; then
    log "slurm.conf changed; restarting slurm daemons"
    stop_daemon slurmd "$RUN_DIR/slurmd.pid"
    stop_daemon slurmctld "$RUN_DIR/slurmctld.pid"
  fi
  if ! running slurmctld; then
    log "starting slurmctld"
    slurmctld || { show_logs; die "slurmctld failed to start"; }
  fi
  if ! running slurmd; then
    log "starting slurmd"
    slurmd || { show_logs; die "slurmd failed to start"; }
  fi
  wait_idle
}

cmd_stop() {
  need_root
  stop_daemon slurmd "$RUN_DIR/slurmd.pid"
  stop_daemon slurmctld "$RUN_DIR/slurmctld.pid"
  stop_daemon munged
  log "stopped"
}

case ${1:-} in
  start) cmd_start ;;
  stop) cmd_stop ;;
  status) sinfo ;;
  *) printf 'usage: %s start|stop|status\n' "${0##*/}" >&2; exit 2 ;;
esac
