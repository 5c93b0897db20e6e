#!/usr/bin/env bash
# A single-node Slurm cluster on this machine for trying `hrisim sweep --slurm` (docs/SWEEP.md):
# munged, slurmctld and slurmd on localhost, one partition `debug` with every core.
#   sudo bash scripts/slurm_single_node.sh start    # install (Debian: slurm-wlm, munge), configure, start
#   sudo bash scripts/slurm_single_node.sh status   # sinfo
#   sudo bash scripts/slurm_single_node.sh stop     # stop the daemons (the configuration stays)
# Needs root. It writes /etc/slurm/slurm.conf (refusing to replace one it did not write) and keeps
# its state, spool and logs in /var/lib/hrisim-slurm/.
set -euo pipefail

STATE=/var/lib/hrisim-slurm
CONF=/etc/slurm/slurm.conf
MARK="# written by hrisim scripts/slurm_single_node.sh"

need_root() {
  if [ "$(id -u)" != 0 ]; then
    echo "slurm_single_node.sh: run as root (it installs packages and starts daemons)" >&2
    exit 2
  fi
}

install_packages() {
  if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge
  fi
}

write_config() {
  if [ -f "$CONF" ] && ! grep -qF "$MARK" "$CONF"; then
    echo "slurm_single_node.sh: $CONF exists and was not written by this script; not replacing it" >&2
    exit 2
  fi
  local host cpus memory
  host=$(hostname -s)
  cpus=$(nproc)
  memory=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
  mkdir -p /etc/slurm "$STATE/state" "$STATE/spool" "$STATE/log"
  cat >"$CONF" <<EOF
$MARK
ClusterName=hrisim-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/state
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MaxArraySize=10001
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start_munge() {
  if pgrep -x munged >/dev/null; then return; fi
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown -R munge:munge /run/munge /var/log/munge /var/lib/munge /etc/munge 2>/dev/null || true
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
    chown munge:munge /etc/munge/munge.key
    chmod 400 /etc/munge/munge.key
  fi
  if id munge >/dev/null 2>&1; then
    runuser -u munge -- munged
  else
    munged --force
  fi
  munge -n | unmunge >/dev/null
}

start() {
  need_root
  install_packages
  write_config
  start_munge
  pgrep -x slurmctld >/dev/null || slurmctld -f "$CONF"
  pgrep -x slurmd >/dev/null || slurmd -f "$CONF"
  # The node registers within a few seconds.
  for _ in $(seq 1 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
      sinfo
      return 0
    fi
    sleep 1
  done
  echo "slurm_single_node.sh: the node did not come up; logs in $STATE/log/" >&2
  sinfo || true
  tail -n 20 "$STATE/log/slurmctld.log" "$STATE/log/slurmd.log" >&2 || true
  exit 1
}

stop() {
  need_root
  for daemon in slurmd slurmctld; do
    if [ -f "$STATE/$daemon.pid" ]; then
      kill "$(cat "$STATE/$daemon.pid")" 2>/dev/null || true
      rm -f "$STATE/$daemon.pid"
    fi
  done
  if [ -f /run/munge/munged.pid ]; then
    kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
  fi
  # The daemons take a few seconds to end.
  for _ in $(seq 1 20); do
    pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null || pgrep -x munged >/dev/null ||
      break
    sleep 0.5
  done
  if pgrep -x slurmctld >/dev/null || pgrep -x slurmd >/dev/null || pgrep -x munged >/dev/null; then
    echo "slurm_single_node.sh: a daemon is still running after 10 s" >&2
    exit 1
  fi
  echo "slurm_single_node.sh: stopped"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) sinfo ;;
  *)
    echo "usage: $0 start|stop|status" >&2
    exit 2
    ;;
esac
