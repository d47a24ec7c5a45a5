#!/usr/bin/env bash
# A real single-node SLURM cluster on this machine, to test the workflow's SLURM profile
# (profiles/slurm) against slurmctld/slurmd. Debian or Ubuntu, as root.
#
#   bash tools/local-slurm.sh install      # apt-get install slurmctld slurmd slurm-client munge
#   bash tools/local-slurm.sh start DIR    # munged, slurmctld, slurmd; everything under DIR
#   bash tools/local-slurm.sh status DIR   # are they running, and the node's state
#   bash tools/local-slurm.sh stop DIR     # cancel the cluster's jobs, stop the daemons
#
# DIR (created if needed) holds the munge key and socket, slurm.conf, the daemons' state,
# spool, pid and log files. DIR must be reachable by the users `munge` and `slurm`
# (e.g. /tmp/slurmdev, not a 0700 directory of root), and short: the munge socket path
# must fit in a Unix socket name. slurm.conf is symlinked to /etc/slurm/slurm.conf:
# the SLURM plugin's job steps ignore SLURM_CONF, so the default path must be the
# cluster's. Hence only one such cluster runs at a time: `start` refuses when another
# DIR's cluster (or a slurm daemon it did not start) is running, and does nothing but
# check when DIR's cluster already runs. `stop` removes the symlink only if it points
# into DIR. Node: NodeName=localhost with CPUs=`nproc`, RealMemory = total MB - 1024;
# partition `debug`; no slurmdbd (so no sacct: use `slurm-status-command: squeue`).
set -euo pipefail

PROG="local-slurm"
ETC_CONF=/etc/slurm/slurm.conf
PACKAGES=(slurmctld slurmd slurm-client munge)
NODE=localhost
WAIT_S=60 # how long to wait for a daemon, the node or a job

say() { printf '[%s] %s\n' "$PROG" "$*"; }
die() {
  printf '[%s] ERROR: %s\n' "$PROG" "$*" >&2
  exit 1
}
usage() {
  sed -n '2,8p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//' >&2
  exit 2
}

need_root() { [ "$(id -u)" = 0 ] || die "must run as root (it installs packages and starts daemons)"; }

need_cmds() {
  local c missing=()
  for c in "$@"; do command -v "$c" >/dev/null 2>&1 || missing+=("$c"); done
  [ ${#missing[@]} = 0 ] || die "missing commands: ${missing[*]} (run: bash $0 install)"
}

# The cluster's directory as an absolute path (it need not exist yet).
cluster_dir() {
  [ -n "${1:-}" ] || die "no DIR given"
  realpath -m -- "$1"
}

# PIDs of the running processes whose command name is exactly $1.
procs_named() {
  local f comm
  for f in /proc/[0-9]*/comm; do
    comm=$(cat "$f" 2>/dev/null) || continue
    [ "$comm" = "$1" ] && basename "$(dirname "$f")"
  done
  return 0
}

# The PID in pid file $1 if that process is alive and named $2; nothing otherwise.
live_pid() {
  local pid
  [ -s "$1" ] || return 0
  pid=$(tr -dc '0-9' <"$1")
  [ -n "$pid" ] || return 0
  if [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ]; then echo "$pid"; fi
  return 0
}

# Daemons of the cluster in DIR $1: "name pidfile" lines.
daemons() {
  printf '%s %s\n' munged "$1/munge/munged.pid" slurmctld "$1/run/slurmctld.pid" \
    slurmd "$1/run/slurmd-$NODE.pid"
}

# How many of DIR $1's daemons are alive (0-3).
running_count() {
  local name pidfile n=0
  while read -r name pidfile; do
    [ -z "$(live_pid "$pidfile" "$name")" ] || n=$((n + 1))
  done < <(daemons "$1")
  echo "$n"
}

show_log() {
  if [ -s "$1" ]; then
    printf '[%s] --- last lines of %s ---\n' "$PROG" "$1" >&2
    tail -n 20 "$1" >&2
  fi
}

# Wait until pid file $2 names a live process called $1; log file $3 for errors.
wait_daemon() {
  local i pid
  for ((i = 0; i < WAIT_S * 5; i++)); do
    pid=$(live_pid "$2" "$1")
    if [ -n "$pid" ]; then
      say "$1 is running (pid $pid)"
      return 0
    fi
    sleep 0.2
  done
  show_log "$3"
  die "$1 did not start within ${WAIT_S}s (no live process in $2)"
}

# -- install -------------------------------------------------------------------------

cmd_install() {
  need_root
  command -v apt-get >/dev/null 2>&1 || die "apt-get not found: this script needs Debian or Ubuntu"
  local p missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' ||
      missing+=("$p")
  done
  if [ ${#missing[@]} = 0 ]; then
    say "already installed: ${PACKAGES[*]}"
    return 0
  fi
  local out
  say "installing ${missing[*]} (apt-get install --no-install-recommends)"
  if out=$(DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${PACKAGES[@]}" 2>&1); then
    say "installed ${PACKAGES[*]}"
    return 0
  fi
  say "the first attempt failed ($(tail -n 1 <<<"$out")); running apt-get update"
  if ! out=$(DEBIAN_FRONTEND=noninteractive apt-get update 2>&1); then
    printf '%s\n' "$out" | tail -n 20 >&2
    die "apt-get update failed"
  fi
  if ! out=$(DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${PACKAGES[@]}" 2>&1); then
    printf '%s\n' "$out" | tail -n 20 >&2
    die "apt-get could not install ${PACKAGES[*]}"
  fi
  say "installed ${PACKAGES[*]}"
}

# -- start ---------------------------------------------------------------------------

write_conf() {
  local dir=$1 cpus mem
  cpus=$(nproc)
  mem=$(awk '/^MemTotal:/ {print int($2 / 1024) - 1024}' /proc/meminfo)
  [ "$mem" -gt 512 ] || die "too little memory for a node: $((mem + 1024)) MB in total"
  cat >"$dir/slurm.conf" <<EOF
# Written by tools/local-slurm.sh: a single-node cluster for tests. Do not edit.
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=slurm
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket.2
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool/slurmd-%n
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd-%n.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd-%n.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
DefMemPerCPU=500
ReturnToService=2
# finished jobs stay visible to squeue this long (the plugin's status checks need it)
MinJobAge=300
MpiDefault=none
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
  say "wrote $dir/slurm.conf (node $NODE: CPUs=$cpus, RealMemory=${mem} MB, partition debug)"
}

start_munge() {
  local dir=$1 mdir=$1/munge
  local key=$mdir/munge.key sock=$mdir/munge.socket.2
  install -d -o munge -g munge -m 0755 "$mdir"
  if [ ! -s "$key" ]; then
    dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
    say "made a munge key: $key"
  fi
  chown munge:munge "$key"
  chmod 0400 "$key"
  rm -f "$sock" "$sock.lock"
  say "starting munged (socket $sock)"
  runuser -u munge -- /usr/sbin/munged --key-file="$key" --socket="$sock" \
    --pid-file="$mdir/munged.pid" --log-file="$mdir/munged.log" \
    --seed-file="$mdir/munged.seed" ||
    {
      show_log "$mdir/munged.log"
      die "munged failed to start"
    }
  wait_daemon munged "$mdir/munged.pid" "$mdir/munged.log"
  if ! timeout -k 2 10 munge -S "$sock" -n | timeout -k 2 10 unmunge -S "$sock" >/dev/null; then
    show_log "$mdir/munged.log"
    die "munge does not work: 'munge -n | unmunge' failed on $sock"
  fi
  say "munge works (munge -n | unmunge)"
}

link_conf() {
  local dir=$1
  mkdir -p "$(dirname "$ETC_CONF")"
  ln -sfn "$dir/slurm.conf" "$ETC_CONF"
  say "linked $ETC_CONF -> $dir/slurm.conf"
}

wait_idle() {
  local i state last="" resumed=0
  for ((i = 0; i < WAIT_S; i++)); do
    state=$(timeout -k 2 10 sinfo -h -o %t 2>/dev/null | head -n 1) || state=""
    if [ "$state" != "$last" ]; then
      say "node $NODE is '${state:-unknown}'"
      last=$state
    fi
    case $state in
      idle | mix | alloc) return 0 ;;
      down* | drain* | drng*)
        if [ $resumed = 0 ] && [ "$i" -ge 5 ]; then
          say "resuming node $NODE"
          timeout -k 2 10 scontrol update nodename="$NODE" state=resume || true
          resumed=1
        fi
        ;;
    esac
    sleep 1
  done
  show_log "$1/log/slurmd-$NODE.log"
  show_log "$1/log/slurmctld.log"
  die "node $NODE did not become idle within ${WAIT_S}s (sinfo says '${state:-nothing}')"
}

check_srun() {
  local out
  if ! out=$(timeout -k 5 "$WAIT_S" srun -N 1 -n 1 --mem=100 hostname 2>&1); then
    printf '%s\n' "$out" >&2
    show_log "$1/log/slurmd-$NODE.log"
    die "'srun hostname' failed: the cluster does not run jobs"
  fi
  say "srun hostname: $out"
}

cmd_start() {
  need_root
  need_cmds munged munge unmunge slurmctld slurmd sinfo srun scontrol squeue scancel runuser
  local dir
  dir=$(cluster_dir "${1:-}")
  local sock=$dir/munge/munge.socket.2
  [ ${#sock} -lt 100 ] || die "DIR is too long for a Unix socket path ($sock): choose a shorter one"

  # One cluster at a time: /etc/slurm/slurm.conf is shared.
  if [ -L "$ETC_CONF" ]; then
    local target other
    target=$(readlink "$ETC_CONF")
    other=$(dirname "$target")
    if [ "$other" != "$dir" ]; then
      if [ "$(running_count "$other")" != 0 ]; then
        die "a local cluster from $other is already running ($ETC_CONF -> $target);" \
          "stop it first: bash $0 stop $other"
      fi
      say "removing a stale link $ETC_CONF -> $target (no cluster runs there)"
      rm -f "$ETC_CONF"
    fi
  elif [ -e "$ETC_CONF" ]; then
    die "$ETC_CONF is a regular file (a real SLURM installation?): not replacing it"
  fi

  local n
  n=$(running_count "$dir")
  if [ "$n" = 3 ]; then
    say "the cluster of $dir is already running; checking it"
    export SLURM_CONF=$dir/slurm.conf
    wait_idle "$dir"
    check_srun "$dir"
    say "cluster ready (partition debug, node $NODE)"
    return 0
  elif [ "$n" != 0 ]; then
    say "only $n of the 3 daemons of $dir are running: stopping them to start afresh"
    cmd_stop "$dir"
  fi

  local d pids
  for d in slurmctld slurmd; do
    pids=$(procs_named "$d" | tr '\n' ' ')
    [ -z "$pids" ] || die "a $d that this script did not start from $dir is running" \
      "(pid ${pids% }): stop it first"
  done

  mkdir -p "$dir"
  local u
  for u in munge slurm; do
    runuser -u "$u" -- test -x "$dir" ||
      die "user $u cannot reach $dir (a parent directory is private?): choose a DIR" \
        "under a world-readable directory, e.g. /tmp/slurmdev"
  done
  chmod 0755 "$dir"
  install -d -o slurm -g slurm -m 0755 "$dir/state" "$dir/run" "$dir/log" "$dir/spool"

  start_munge "$dir"
  write_conf "$dir"
  link_conf "$dir"
  export SLURM_CONF=$dir/slurm.conf

  say "starting slurmctld"
  slurmctld -f "$dir/slurm.conf" || {
    show_log "$dir/log/slurmctld.log"
    die "slurmctld failed to start"
  }
  wait_daemon slurmctld "$dir/run/slurmctld.pid" "$dir/log/slurmctld.log"
  say "starting slurmd -N $NODE"
  slurmd -f "$dir/slurm.conf" -N "$NODE" || {
    show_log "$dir/log/slurmd-$NODE.log"
    die "slurmd failed to start"
  }
  wait_daemon slurmd "$dir/run/slurmd-$NODE.pid" "$dir/log/slurmd-$NODE.log"
  wait_idle "$dir"
  check_srun "$dir"
  say "cluster ready (partition debug, node $NODE); stop it with: bash $0 stop $dir"
}

# -- status --------------------------------------------------------------------------

cmd_status() {
  local dir name pidfile pid
  dir=$(cluster_dir "${1:-}")
  while read -r name pidfile; do
    pid=$(live_pid "$pidfile" "$name")
    if [ -n "$pid" ]; then say "$name: running (pid $pid)"; else say "$name: not running"; fi
  done < <(daemons "$dir")
  if [ -L "$ETC_CONF" ]; then say "$ETC_CONF -> $(readlink "$ETC_CONF")"; fi
  if [ "$(running_count "$dir")" = 3 ]; then
    SLURM_CONF=$dir/slurm.conf timeout -k 2 10 sinfo || true
    SLURM_CONF=$dir/slurm.conf timeout -k 2 10 squeue || true
  fi
}

# -- stop ----------------------------------------------------------------------------

cancel_jobs() {
  local dir=$1 ids i
  export SLURM_CONF=$dir/slurm.conf
  ids=$(timeout -k 2 10 squeue -h -t PD,R,CG,S -o %A 2>/dev/null | tr '\n' ' ') || ids=""
  [ -n "${ids// /}" ] || return 0
  say "cancelling the cluster's jobs: ${ids% }"
  # shellcheck disable=SC2086
  timeout -k 2 20 scancel $ids || say "scancel failed; stopping the daemons anyway"
  for ((i = 0; i < 30; i++)); do
    ids=$(timeout -k 2 10 squeue -h -t PD,R,CG,S -o %A 2>/dev/null | tr '\n' ' ') || ids=""
    [ -n "${ids// /}" ] || return 0
    sleep 1
  done
  say "jobs still not finished after 30s: ${ids% } (stopping the daemons anyway)"
}

stop_daemon() {
  local name=$1 pidfile=$2 pid i
  pid=$(live_pid "$pidfile" "$name")
  if [ -z "$pid" ]; then
    say "$name: not running"
    rm -f "$pidfile"
    return 0
  fi
  say "stopping $name (pid $pid)"
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 150; i++)); do
    [ -d "/proc/$pid" ] || break
    sleep 0.2
  done
  if [ -d "/proc/$pid" ]; then
    say "$name (pid $pid) still runs 30s after TERM: killing it"
    kill -KILL "$pid" 2>/dev/null || true
    sleep 1
    [ ! -d "/proc/$pid" ] || die "could not stop $name (pid $pid)"
  fi
  rm -f "$pidfile"
  say "$name stopped"
}

cmd_stop() {
  need_root
  local dir
  dir=$(cluster_dir "${1:-}")
  [ -d "$dir" ] || say "$dir does not exist: nothing to stop"
  if [ -n "$(live_pid "$dir/run/slurmctld.pid" slurmctld)" ] &&
    [ -n "$(live_pid "$dir/run/slurmd-$NODE.pid" slurmd)" ]; then
    cancel_jobs "$dir"
  fi
  stop_daemon slurmd "$dir/run/slurmd-$NODE.pid"
  stop_daemon slurmctld "$dir/run/slurmctld.pid"
  stop_daemon munged "$dir/munge/munged.pid"
  if [ -L "$ETC_CONF" ]; then
    local target
    target=$(readlink "$ETC_CONF")
    case $target in
      "$dir"/*)
        rm -f "$ETC_CONF"
        say "removed the link $ETC_CONF -> $target"
        ;;
      *) say "left $ETC_CONF -> $target alone (not into $dir)" ;;
    esac
  fi
  say "the cluster of $dir is stopped"
}

case ${1:-} in
  install) cmd_install ;;
  start) cmd_start "${2:-}" ;;
  status) cmd_status "${2:-}" ;;
  stop) cmd_stop "${2:-}" ;;
  *) usage ;;
esac
