#!/usr/bin/env bash
# A single-node SLURM cluster on this machine, to try profiles/slurm without a real cluster.
#
#   profiles/slurm/local-cluster.sh install        # Debian's slurm-wlm and munge, the executor plugin
#   profiles/slurm/local-cluster.sh start  [DIR]   # munged, slurmctld, slurmd; config and logs in DIR
#   profiles/slurm/local-cluster.sh stop   [DIR]   # stops the three daemons by their process ids
#   profiles/slurm/local-cluster.sh status [DIR]
#
# DIR defaults to /tmp/grt-slurm. After `start`, put the cluster's clients first on PATH and run:
#   export PATH=DIR/bin:$PATH
#   snakemake --profile profiles/slurm --slurm-status-command squeue --slurm-no-account
# The cluster has one node (127.0.0.1, this machine's cores and memory), one partition `debug`,
# no accounting database (accounting_storage/none: sacct does not work, hence squeue for status)
# and keeps finished jobs visible to squeue for MinJobAge = 600 s. Daemons run as the calling user;
# installing needs root (apt-get). GRT_SLURM_PORT (default 16817) moves the daemons' ports, so that
# two such clusters (a test's and a person's) can run side by side.
set -euo pipefail

cmd=${1:-}
dir=${2:-/tmp/grt-slurm}
port=${GRT_SLURM_PORT:-16817}   # slurmctld's port; slurmd listens on the next one

die() { echo "local-cluster: $*" >&2; exit 1; }

pid_alive() { [[ -f $1 ]] && kill -0 "$(cat "$1" 2>/dev/null)" 2>/dev/null; }

install() {
    if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
        [[ $(id -u) == 0 ]] || die "installing slurm-wlm and munge needs root (apt-get)"
        export DEBIAN_FRONTEND=noninteractive
        apt-get install -y -q slurm-wlm munge >/dev/null \
            || { apt-get update -q >/dev/null && apt-get install -y -q slurm-wlm munge >/dev/null; }
    fi
    python -c "import snakemake_executor_plugin_slurm" 2>/dev/null \
        || python -m pip install --quiet snakemake-executor-plugin-slurm
    echo "local-cluster: slurm $(slurmctld -V | cut -d' ' -f2), munge and the executor plugin installed"
}

write_conf() {
    local host cpus mem_mb user
    host=$(hostname -s)
    cpus=$(nproc)
    # leave a quarter of the memory to the system and the daemons
    mem_mb=$(awk '/MemTotal/ {print int($2 / 1024 * 0.75)}' /proc/meminfo)
    user=$(id -un)
    cat >"$dir/slurm.conf" <<EOF
# written by profiles/slurm/local-cluster.sh
ClusterName=grt-local
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
SlurmctldPort=$port
SlurmdPort=$((port + 1))
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
MpiDefault=none
ReturnToService=2
MinJobAge=600
KillWait=10
InactiveLimit=0
SlurmdTimeout=300
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

# The SLURM clients, each with this cluster's SLURM_CONF set. A PATH entry rather than SLURM_CONF
# alone, because the executor's job step strips SLURM_* variables before it calls srun.
write_wrappers() {
    mkdir -p "$dir/bin"
    local c
    for c in sbatch srun squeue scancel sinfo scontrol sacct; do
        printf '#!/bin/sh\nSLURM_CONF=%s exec %s "$@"\n' "$dir/slurm.conf" "$(command -v "$c")" \
            >"$dir/bin/$c"
        chmod +x "$dir/bin/$c"
    done
}

start() {
    command -v slurmctld >/dev/null || die "slurm is not installed: run '$0 install' first"
    if pid_alive "$dir/slurmctld.pid"; then die "already running in $dir (stop it first)"; fi
    mkdir -p "$dir"/{munge,state,spool}
    chmod 0700 "$dir" "$dir/munge"
    write_conf
    # munge: a fresh key, socket and log inside DIR
    dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
    chmod 0400 "$dir/munge/munge.key"
    local force=()
    [[ $(id -u) == 0 ]] && force=(--force)
    munged "${force[@]}" --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
        --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
        --seed-file="$dir/munge/munged.seed"
    write_wrappers
    export SLURM_CONF=$dir/slurm.conf
    slurmctld -f "$dir/slurm.conf"
    slurmd -f "$dir/slurm.conf"
    # wait until the node accepts jobs
    local i
    for i in $(seq 60); do
        if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
            echo "local-cluster: up in $dir (node $(hostname -s), $(nproc) CPUs)"
            echo "export PATH=$dir/bin:\$PATH"
            return 0
        fi
        sleep 1
    done
    sinfo -N -l || true
    tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
    die "the node did not come up within 60 s (logs above)"
}

stop() {
    local name pidfile
    for name in slurmd slurmctld munge/munged; do
        pidfile=$dir/$name.pid
        if pid_alive "$pidfile"; then
            kill "$(cat "$pidfile")"
            for _ in $(seq 30); do pid_alive "$pidfile" || break; sleep 0.5; done
            pid_alive "$pidfile" && kill -9 "$(cat "$pidfile")"
        fi
        rm -f "$pidfile"
    done
    echo "local-cluster: stopped ($dir)"
}

status() {
    local name
    for name in munge/munged slurmctld slurmd; do
        if pid_alive "$dir/$name.pid"; then echo "$name: running (pid $(cat "$dir/$name.pid"))"
        else echo "$name: not running"; fi
    done
    if pid_alive "$dir/slurmctld.pid"; then SLURM_CONF=$dir/slurm.conf sinfo; fi
}

case $cmd in
    install) install ;;
    start) start ;;
    stop) stop ;;
    status) status ;;
    *) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 2 ;;
esac
