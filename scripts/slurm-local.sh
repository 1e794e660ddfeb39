#!/bin/bash
# A one-node Slurm cluster on this machine, from the distribution's packages (docs/cluster.md).
#
#   scripts/slurm-local.sh [start]   install (once), configure, start munged, slurmctld, slurmd
#   scripts/slurm-local.sh status    say what runs
#   scripts/slurm-local.sh stop      stop the three daemons (by the ids in their pid files)
#
# Needs root. Idempotent: `start` when the cluster is up does nothing. No systemd needed (the
# daemons are started directly, as containers often have no init system). This host is both the
# controller and the single node, with its real CPU count and memory (`slurmd -C`); no cgroups
# (proctrack/linuxproc, task/none), no accounting. For testing the repository's sbatch script
# (scripts/cluster-check.sh), not for production; not part of CI (it installs system packages).
set -euo pipefail

CONF_DIR=/etc/slurm
CONF=$CONF_DIR/slurm.conf
MARKER="# written by scripts/slurm-local.sh"
RUN_DIR=/run/slurm
STATE_DIR=/var/lib/slurm
LOG_DIR=/var/log/slurm
MUNGE_PID=/run/munge/munged.pid
CTLD_PID=$RUN_DIR/slurmctld.pid
SLURMD_PID=$RUN_DIR/slurmd.pid
PARTITION=local

say() { echo "slurm-local: $*"; }
die() {
    echo "slurm-local: $*" >&2
    exit 1
}

# True when the pid file names a live process.
alive() { [[ -s $1 ]] && kill -0 "$(cat "$1")" 2>/dev/null; }

need_root() { [[ $(id -u) == 0 ]] || die "needs root (it installs packages and starts daemons)"; }

install_packages() {
    local missing=()
    command -v munged >/dev/null || missing+=(munge)
    command -v slurmctld >/dev/null || missing+=(slurmctld)
    command -v slurmd >/dev/null || missing+=(slurmd)
    command -v sbatch >/dev/null || missing+=(slurm-client)
    ((${#missing[@]} == 0)) && return
    say "installing ${missing[*]}"
    # The packages' scripts would start the daemons through the init system (absent in most
    # containers, and we start them ourselves with our configuration): forbid that while
    # installing, and put back whatever policy there was.
    local policy=/usr/sbin/policy-rc.d saved=""
    if [[ -e $policy ]]; then
        saved=$(mktemp)
        cp -p "$policy" "$saved"
    fi
    printf '#!/bin/sh\nexit 101\n' >"$policy"
    chmod +x "$policy"
    local status=0
    { apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"; } || status=$?
    if [[ -n $saved ]]; then mv "$saved" "$policy"; else rm -f "$policy"; fi
    ((status == 0)) || die "apt-get install ${missing[*]} failed"
}

write_conf() {
    if [[ -e $CONF ]] && ! grep -qxF "$MARKER" "$CONF"; then
        die "$CONF exists and was not written by this script: not touching it"
    fi
    local host node
    host=$(hostname -s)
    # `slurmd -C` prints this machine's node line (CPUs, sockets, cores, threads, RealMemory).
    node=$(slurmd -C | head -n 1)
    [[ $node == NodeName=* ]] || die "slurmd -C did not describe the node: $node"
    node=${node#NodeName=* }
    mkdir -p "$CONF_DIR"
    local tmp
    tmp=$(mktemp "$CONF_DIR/.slurm.conf.XXXXXX")
    cat >"$tmp" <<EOF
$MARKER
# A one-node cluster: $host is the controller and the only node. Rewritten at every start.
ClusterName=local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
MpiDefault=none
# No cgroups: processes are tracked by their parent ids, and tasks are not bound.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
# No accounting and no job completion log.
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# CPUs are the consumable resource: several one-CPU array tasks share the node.
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
SlurmctldPidFile=$CTLD_PID
SlurmdPidFile=$SLURMD_PID
StateSaveLocation=$STATE_DIR/slurmctld
SlurmdSpoolDir=$STATE_DIR/slurmd
SlurmctldLogFile=$LOG_DIR/slurmctld.log
SlurmdLogFile=$LOG_DIR/slurmd.log
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$host NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=$PARTITION Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
    chmod 644 "$tmp"
    mv "$tmp" "$CONF"
    say "wrote $CONF ($node)"
}

start_munge() {
    if alive "$MUNGE_PID"; then
        return
    fi
    if [[ ! -s /etc/munge/munge.key ]]; then
        say "creating /etc/munge/munge.key"
        mkdir -p /etc/munge
        if command -v mungekey >/dev/null; then
            mungekey --create --keyfile=/etc/munge/munge.key
        else
            dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
        fi
    fi
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /etc/munge /etc/munge/munge.key /run/munge /var/lib/munge /var/log/munge
    chmod 700 /etc/munge /var/lib/munge /var/log/munge
    chmod 600 /etc/munge/munge.key
    chmod 755 /run/munge
    # munged refuses to run as root; it daemonizes itself and writes its pid file.
    runuser -u munge -- /usr/sbin/munged --pid-file="$MUNGE_PID"
    say "started munged (pid $(cat "$MUNGE_PID"))"
}

start_slurm() {
    mkdir -p "$RUN_DIR" "$STATE_DIR/slurmctld" "$STATE_DIR/slurmd" "$LOG_DIR"
    if ! alive "$CTLD_PID"; then
        slurmctld
        wait_for "slurmctld to answer" 30 sh -c 'scontrol ping | grep -q UP'
        say "started slurmctld (pid $(cat "$CTLD_PID"))"
    fi
    if ! alive "$SLURMD_PID"; then
        slurmd
        wait_for "slurmd's pid file" 30 test -s "$SLURMD_PID"
        say "started slurmd (pid $(cat "$SLURMD_PID"))"
    fi
    local host
    host=$(hostname -s)
    # A node left down or drained by an earlier unclean stop comes back.
    if sinfo -h -n "$host" -o %T | grep -qiE 'down|drain'; then
        scontrol update NodeName="$host" State=RESUME || true
    fi
    wait_for "node $host to be idle or in use" 60 \
        sh -c "sinfo -h -n $host -o %T | grep -qE '^(idle|mixed|allocated|completing)'"
}

# wait_for WHAT SECONDS COMMAND...: runs COMMAND every half second until it succeeds.
wait_for() {
    local what=$1 seconds=$2
    shift 2
    local i
    for ((i = 0; i < seconds * 2; i++)); do
        "$@" >/dev/null 2>&1 && return 0
        sleep 0.5
    done
    die "timed out after ${seconds} s waiting for $what (logs in $LOG_DIR)"
}

# True when all three daemons run and the node is usable.
is_up() {
    alive "$MUNGE_PID" && alive "$CTLD_PID" && alive "$SLURMD_PID" &&
        scontrol ping 2>/dev/null | grep -q UP &&
        sinfo -h -n "$(hostname -s)" -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated|completing)'
}

# stop_daemon NAME PIDFILE: SIGTERM, then wait up to 30 s for the process to end.
stop_daemon() {
    local name=$1 pidfile=$2
    if ! alive "$pidfile"; then
        say "$name is not running"
        rm -f "$pidfile"
        return
    fi
    local pid i
    pid=$(cat "$pidfile")
    kill -TERM "$pid"
    for ((i = 0; i < 60; i++)); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.5
    done
    if kill -0 "$pid" 2>/dev/null; then
        die "$name (pid $pid) did not stop within 30 s"
    fi
    rm -f "$pidfile"
    say "stopped $name (pid $pid)"
}

case ${1:-start} in
start)
    need_root
    if command -v scontrol >/dev/null && is_up; then
        say "already up: $(sinfo -h -o '%P %D node(s) %T, %c CPUs')"
        exit 0
    fi
    install_packages
    # Rewritten only while slurmctld is down: a running controller keeps the file it read.
    alive "$CTLD_PID" || write_conf
    start_munge
    start_slurm
    say "up: $(sinfo -h -o '%P %D node(s) %T, %c CPUs, %m MB')"
    ;;
stop)
    need_root
    # Slurm first (it needs munge to shut down cleanly), the node daemon before the controller.
    stop_daemon slurmd "$SLURMD_PID"
    stop_daemon slurmctld "$CTLD_PID"
    stop_daemon munged "$MUNGE_PID"
    ;;
status)
    for d in "munged:$MUNGE_PID" "slurmctld:$CTLD_PID" "slurmd:$SLURMD_PID"; do
        name=${d%%:*} pidfile=${d#*:}
        if alive "$pidfile"; then echo "$name: running (pid $(cat "$pidfile"))"; else echo "$name: stopped"; fi
    done
    if command -v sinfo >/dev/null && alive "$CTLD_PID"; then sinfo; fi
    ;;
*)
    echo "usage: $0 [start|stop|status]" >&2
    exit 2
    ;;
esac
