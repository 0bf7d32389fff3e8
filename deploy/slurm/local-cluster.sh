#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for trying `patwin sweep` array jobs.
#
#   deploy/slurm/local-cluster.sh start|stop|status
#
# start   installs Debian's slurmctld, slurmd and slurm-client when missing (needs root),
#         writes $DIR/slurm.conf (no munge, no cgroups, no accounting, free TCP ports), starts
#         both daemons as root and waits until the node is idle. Clients find the cluster
#         through SLURM_CONF: `source $DIR/env` (start also prints the export line).
# stop    cancels this cluster's jobs, then stops the daemons it started (by their pid files).
# status  shows sinfo and squeue; exits 0 when the cluster is up, 3 when it is not.
#
# DIR is ${PATWIN_SLURM_DIR:-/tmp/patwin-slurm}; it holds the config, the state, spool and log
# directories and the pid files. PATWIN_SLURM_TIMEOUT (seconds, default 60) bounds the wait.
set -euo pipefail

DIR=${PATWIN_SLURM_DIR:-/tmp/patwin-slurm}
TIMEOUT=${PATWIN_SLURM_TIMEOUT:-60}
CONF=$DIR/slurm.conf
NODE=$(hostname -s)
PACKAGES=(slurmctld slurmd slurm-client)

die() { echo "local-cluster: $*" >&2; exit 1; }
log() { echo "local-cluster: $*" >&2; }

# Whether process PID is alive (not a zombie) and, given NAME, is named NAME (not a reused pid).
alive() {
    local stat
    stat=$(cat "/proc/$1/stat" 2>/dev/null) || return 1
    [[ $stat =~ ^[0-9]+\ \((.*)\)\ ([A-Za-z]) ]] || return 1
    [[ ${BASH_REMATCH[2]} != [ZX] && (-z ${2:-} || ${BASH_REMATCH[1]} == "$2") ]]
}

# The pid in $DIR/run/NAME.pid when that process is alive and is NAME.
daemon_pid() {
    local pidfile=$DIR/run/$1.pid pid
    [[ -r $pidfile ]] || return 1
    pid=$(<"$pidfile")
    [[ $pid =~ ^[0-9]+$ ]] && alive "$pid" "$1" || return 1
    echo "$pid"
}

log_tail() {
    local f
    for f in "$DIR"/log/slurmctld.log "$DIR"/log/slurmd.log; do
        [[ -f $f ]] || continue
        echo "---- last lines of $f ----" >&2
        tail -n 25 "$f" >&2
    done
}

install_packages() {
    local missing=() p
    for p in "${PACKAGES[@]}"; do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
    done
    ((${#missing[@]} == 0)) && return 0
    ((EUID == 0)) || die "the packages ${missing[*]} are missing and installing them needs root"
    log "installing ${missing[*]}"
    apt-get update -qq
    # The recommended extra plugins (hdf5, influxdb, ..., and their -dev packages) are not needed.
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Two distinct TCP ports free on every address, outside the kernel's ephemeral range.
free_ports() {
    python3 - <<'EOF'
import random, socket
ports = []
while len(ports) < 2:
    p = random.randint(20000, 32000)
    if p in ports:
        continue
    s = socket.socket()
    try:
        s.bind(("", p))
        ports.append(p)
    except OSError:
        pass
    finally:
        s.close()
print(*ports)
EOF
}

write_conf() {
    local ctld_port slurmd_port
    read -r ctld_port slurmd_port < <(free_ports)
    cat >"$CONF" <<EOF
# Written by deploy/slurm/local-cluster.sh: a one-node test cluster, everything as root.
ClusterName=patwin
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
# No munge: trusted single-machine test cluster.
AuthType=auth/none
CredType=cred/none
# No cgroups: plain process tracking, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
# No accounting daemon: finished jobs stay visible to scontrol for MinJobAge seconds.
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MinJobAge=600
MailProg=/bin/true
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=local Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
    echo "export SLURM_CONF=$CONF" >"$DIR/env"
}

node_state() { sinfo -h -n "$NODE" -o %t 2>/dev/null | head -n1; }

cmd_start() {
    install_packages
    export SLURM_CONF=$CONF
    mkdir -p "$DIR"/{state,spool,log,run}
    local ctld slurmd f fresh=0
    ctld=$(daemon_pid slurmctld) || ctld=
    slurmd=$(daemon_pid slurmd) || slurmd=
    if [[ -n $ctld && -n $slurmd ]]; then
        log "already running (slurmctld $ctld, slurmd $slurmd)"
    else
        # Only a cluster with no daemon left gets a new config (new ports, clean job state).
        if [[ -z $ctld && -z $slurmd ]]; then
            write_conf
            fresh=1
            # Keep the previous run's logs as *.log.old.
            for f in "$DIR"/log/*.log; do [[ -f $f ]] && mv -f "$f" "$f.old"; done
        fi
        [[ -f $CONF ]] || die "$CONF is missing but a daemon is running: run stop first"
        if [[ -z $ctld ]]; then
            local args=(-f "$CONF")
            ((fresh)) && args+=(-c) # -c: start without recovering old jobs
            slurmctld "${args[@]}" || { log_tail; die "slurmctld did not start"; }
        fi
        if [[ -z $slurmd ]]; then
            slurmd -f "$CONF" -N "$NODE" || { log_tail; die "slurmd did not start"; }
        fi
    fi
    # Wait until the node is schedulable (idle, or busy with jobs) and responding. A daemon
    # writes its pid file only after it forked, so a missing one counts after a few seconds.
    local t0=$SECONDS state dead
    while :; do
        state=$(node_state)
        [[ $state =~ ^(idle|mix|alloc|comp)$ ]] && break
        dead=
        if ((SECONDS - t0 >= 5)); then
            daemon_pid slurmctld >/dev/null || dead+=" slurmctld"
            daemon_pid slurmd >/dev/null || dead+=" slurmd"
        fi
        if ((SECONDS - t0 >= TIMEOUT)) || [[ -n $dead ]]; then
            log_tail
            sinfo -R 2>/dev/null >&2 || true
            [[ -n $dead ]] && log "not running:$dead"
            die "node $NODE not idle after $((SECONDS - t0))s (state: '${state:-none}'; logs in $DIR/log; '$0 stop' cleans up)"
        fi
        sleep 0.5
    done
    log "node $NODE is $state; config $CONF"
    echo "export SLURM_CONF=$CONF"
}

# Send TERM, wait up to 15 s for the process to exit, then KILL.
stop_pid() {
    local name=$1 pid=$2 i
    kill -TERM "$pid" 2>/dev/null || return 0
    for ((i = 0; i < 150; i++)); do
        alive "$pid" "$name" || return 0
        sleep 0.1
    done
    log "$name ($pid) ignored TERM; killing it"
    kill -KILL "$pid" 2>/dev/null || true
    for ((i = 0; i < 50; i++)); do
        alive "$pid" "$name" || return 0
        sleep 0.1
    done
}

# PID and all its descendants.
process_tree() {
    local child
    echo "$1"
    for child in $(pgrep -P "$1" || true); do process_tree "$child"; done
}

cmd_stop() {
    export SLURM_CONF=$CONF
    local ctld slurmd pid i leftovers=()
    ctld=$(daemon_pid slurmctld) || ctld=
    slurmd=$(daemon_pid slurmd) || slurmd=
    if [[ -z $ctld && -z $slurmd ]]; then
        log "not running"
    fi
    # Cancel this cluster's jobs first so that no job step outlives the daemons.
    if [[ -n $ctld && -n $(squeue -h -o %i 2>/dev/null) ]]; then
        log "cancelling the cluster's jobs"
        scancel --full --user=root 2>/dev/null || true
        for ((i = 0; i < 100; i++)); do
            [[ -z $(squeue -h -t running,completing -o %i 2>/dev/null) ]] && break
            sleep 0.1
        done
    fi
    [[ -n $slurmd ]] && stop_pid slurmd "$slurmd"
    [[ -n $ctld ]] && stop_pid slurmctld "$ctld"
    # A slurmstepd left by this cluster's slurmd (e.g. after a crash) carries our SLURM_CONF in
    # its environment: kill it and the job's processes under it.
    for pid in $(pgrep -x slurmstepd || true); do
        alive "$pid" slurmstepd || continue
        if { tr '\0' '\n' <"/proc/$pid/environ"; } 2>/dev/null | grep -qxF "SLURM_CONF=$CONF"; then
            log "killing leftover slurmstepd $pid and its children"
            mapfile -t -O "${#leftovers[@]}" leftovers < <(process_tree "$pid")
        fi
    done
    if ((${#leftovers[@]})); then
        kill -KILL "${leftovers[@]}" 2>/dev/null || true
        for ((i = 0; i < 50; i++)); do
            for pid in "${leftovers[@]}"; do alive "$pid" && break; done
            alive "$pid" || break
            sleep 0.1
        done
    fi
    rm -f "$DIR"/run/slurmctld.pid "$DIR"/run/slurmd.pid
    [[ -n $ctld$slurmd ]] && log "stopped"
    return 0
}

cmd_status() {
    export SLURM_CONF=$CONF
    local ctld slurmd
    ctld=$(daemon_pid slurmctld) || ctld=
    slurmd=$(daemon_pid slurmd) || slurmd=
    echo "slurmctld: ${ctld:-not running}; slurmd: ${slurmd:-not running}; config: $CONF"
    [[ -n $ctld ]] || return 3
    sinfo
    squeue
    [[ -n $slurmd ]] || return 3
}

case ${1:-} in
start) cmd_start ;;
stop) cmd_stop ;;
status) cmd_status ;;
*) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
