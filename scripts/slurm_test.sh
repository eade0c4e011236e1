#!/usr/bin/env bash
# Tests kaen's Slurm workflow on a real single-node Slurm cluster on this machine:
# `scripts/slurm_test.sh [--cluster-only]`.
#
# 1. Installs Debian's slurm-wlm and munge if sbatch, slurmctld, slurmd or munged is missing
#    (needs root and the Debian mirrors; when that is not possible, or not on Linux, it prints
#    `slurm_test: SKIPPED: <reason>` and exits 0).
# 2. Starts a private cluster on localhost in a temp folder ($TMPDIR/kaen-slurm-XXXX): one node
#    (this host, `hostname -s`), partition `debug`, no cgroups, no systemd, no accounting; the
#    system munged is used (started, and stopped again, only if it was not running). A trivial
#    array job and a job depending on it prove the cluster before kaen is involved.
# 3. Unless --cluster-only: `kaen sweep slurm experiments/sweeps/tiny.toml --shards 3`, submits
#    its DIR/slurm/submit.sh from the repository root, waits for the array and the merge job,
#    then runs the same sweep locally (`kaen sweep run` + `kaen sweep merge`) and compares
#    results.csv and summary.csv of the two byte for byte.
#
# Everything it started is stopped on exit (jobs cancelled, slurmd and slurmctld killed, munged
# only if this script started it) and the temp folder removed, unless KEEP=1 (then its path is
# printed; the cluster is still stopped). Environment: KEEP=1; SWEEP (default
# experiments/sweeps/tiny.toml); SHARDS (default 3); SLURM_TEST_PORT (first of the two TCP
# ports on 127.0.0.1, default: the first free pair from 16817); NODE_TIMEOUT (default 60 s);
# JOB_TIMEOUT (default 600 s); KAEN (the binary, default target/release/kaen, built with
# `cargo build --release` if missing). Not run by .ci/run.
#
# Exit status: 0 on PASSED or SKIPPED, 1 on a failure (with the daemon or job logs printed),
# 2 on a usage error.
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$(pwd -P)

cluster_only=0
case "${1:-}" in
    "") ;;
    --cluster-only) cluster_only=1 ;;
    -h | --help)
        sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
        exit 0
        ;;
    *)
        echo "usage: scripts/slurm_test.sh [--cluster-only]" >&2
        exit 2
        ;;
esac

SWEEP=${SWEEP:-experiments/sweeps/tiny.toml}
SHARDS=${SHARDS:-3}
NODE_TIMEOUT=${NODE_TIMEOUT:-60}
JOB_TIMEOUT=${JOB_TIMEOUT:-600}
# KAEN: another kaen binary (to test this script itself); the contract is target/release/kaen.
KAEN=${KAEN:-"$REPO/target/release/kaen"}
# The Slurm daemons and mungekey live in sbin, which a non-login root shell may lack.
PATH="$PATH:/usr/sbin:/sbin"

say() { echo "slurm_test: $*"; }
skip() {
    say "SKIPPED: $*"
    exit 0
}
fail() {
    say "FAILED: $*" >&2
    exit 1
}
# A cluster that does not come up is this machine's problem, not kaen's: with
# SLURM_BRINGUP=skip (as .ci/run sets it) it is a skip with its reason, else a failure.
bringup_fail() {
    if [ "${SLURM_BRINGUP:-fail}" = skip ]; then
        say "the cluster did not come up: $*" >&2
        skip "no working one-node cluster here ($*)"
    fi
    fail "$@"
}
t_start=$SECONDS
phase_start=$SECONDS
phase_done() { # NAME: prints how long the phase since the last call took
    say "$1 took $((SECONDS - phase_start)) s"
    phase_start=$SECONDS
}

# --- 1. Slurm and munge present ------------------------------------------------------------
[ "$(uname -s)" = Linux ] || skip "not Linux ($(uname -s))"
missing=()
for cmd in sbatch squeue sinfo scontrol scancel slurmctld slurmd munged munge unmunge; do
    command -v "$cmd" >/dev/null 2>&1 || missing+=("$cmd")
done
if [ "${#missing[@]}" -gt 0 ]; then
    [ "$(id -u)" -eq 0 ] || skip "${missing[*]} missing, and not root to install slurm-wlm and munge"
    command -v apt-get >/dev/null 2>&1 || skip "${missing[*]} missing, and no apt-get to install them"
    say "installing slurm-wlm and munge (missing: ${missing[*]})"
    apt_log=$(mktemp)
    # Bounded: a closed network must give a skip, not a hung CI run.
    if ! { timeout 300 apt-get update -qq &&
        DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y --no-install-recommends slurm-wlm munge; } \
        >"$apt_log" 2>&1; then
        reason=$(grep -E '^(E|W): ' "$apt_log" | head -n 1 || true)
        rm -f "$apt_log"
        skip "apt-get install slurm-wlm munge failed: ${reason:-see apt-get output}"
    fi
    rm -f "$apt_log"
    for cmd in "${missing[@]}"; do
        command -v "$cmd" >/dev/null 2>&1 || skip "$cmd still missing after installing slurm-wlm and munge"
    done
    phase_done "install"
fi
# slurmd must run as root (it starts the jobs), and SlurmUser=root below.
[ "$(id -u)" -eq 0 ] || skip "not root: the private slurmd and slurmctld run as root"
slurm_version=$(slurmd -V 2>/dev/null | awk '{print $2}')
say "Slurm ${slurm_version:-(unknown version)}"

# --- 2. The private cluster ----------------------------------------------------------------
# slurm.conf cannot hold a path with a space: such a TMPDIR is passed over for /tmp.
tmp_base=${TMPDIR:-/tmp}
[[ "$tmp_base" =~ [[:space:]] ]] && tmp_base=/tmp
T=$(mktemp -d "$tmp_base/kaen-slurm-XXXX")
T=$(cd "$T" && pwd -P)
mkdir -p "$T/etc" "$T/state" "$T/spool" "$T/log" "$T/smoke"
CONF="$T/etc/slurm.conf"
export SLURM_CONF="$CONF"
# Client commands must not pick up another cluster's settings from the environment.
unset SLURM_CLUSTERS SBATCH_PARTITION SLURM_PARTITION

ctld_pid=""
slurmd_pid=""
munged_started=0
munged_pid=""
job_logs=() # StdOut files of the jobs submitted for kaen, printed on failure

stop_pid() { # PID: TERM, up to 10 s, then KILL
    local pid=$1 i
    kill -0 "$pid" 2>/dev/null || return 0
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < 20; i++)); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.5
    done
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
}

cleanup() {
    local rc=$? pid i
    set +e
    trap - EXIT INT TERM
    if [ -n "$ctld_pid" ] && kill -0 "$ctld_pid" 2>/dev/null; then
        scancel --quiet --user="$(id -un)" 2>/dev/null
        for ((i = 0; i < 30; i++)); do
            [ -z "$(squeue -h -o %i 2>/dev/null)" ] && break
            sleep 0.5
        done
    fi
    [ -n "$slurmd_pid" ] && stop_pid "$slurmd_pid"
    [ -n "$ctld_pid" ] && stop_pid "$ctld_pid"
    # Job steps this cluster started and that outlived slurmd: slurmstepd inherits SLURM_CONF
    # from our slurmd, so they are recognised by it (no other process is touched).
    for pid in $(pgrep -x slurmstepd 2>/dev/null); do
        if tr '\0' '\n' 2>/dev/null <"/proc/$pid/environ" | grep -qxF "SLURM_CONF=$CONF"; then
            kill -KILL "$pid" 2>/dev/null
        fi
    done
    if [ "$munged_started" -eq 1 ] && [ -n "$munged_pid" ]; then
        stop_pid "$munged_pid"
    fi
    if [ "${KEEP:-0}" = 1 ]; then
        say "kept $T"
    else
        rm -rf "$T"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

show_logs() {
    local f
    for f in "$T"/log/*; do
        [ -s "$f" ] || continue
        echo "----- last lines of $f" >&2
        tail -n 30 "$f" >&2
    done
}

# munge: a key, and munged answering.
key=/etc/munge/munge.key
if [ ! -s "$key" ]; then
    say "creating $key"
    install -d -m 0700 /etc/munge
    if command -v mungekey >/dev/null 2>&1; then
        mungekey --create --keyfile="$key" --force
    else
        dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
    fi
    if getent passwd munge >/dev/null; then chown munge:munge "$key" /etc/munge; fi
    chmod 0400 "$key"
fi
munge_ok() { munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; }
if ! munge_ok; then
    say "starting munged"
    if getent passwd munge >/dev/null; then
        install -d -o munge -g munge -m 0755 /run/munge
        install -d -o munge -g munge -m 0700 /var/lib/munge /var/log/munge
        if command -v runuser >/dev/null 2>&1; then
            runuser -u munge -- munged
        else
            su -s /bin/sh munge -c munged
        fi
    else
        install -d -m 0755 /run/munge
        munged --force
    fi
    munged_started=1
    for ((i = 0; i < 20; i++)); do
        munge_ok && break
        sleep 0.5
    done
    munged_pid=$(cat /run/munge/munged.pid 2>/dev/null || true)
    munge_ok || bringup_fail "munged does not answer (see /var/log/munge/munged.log)"
fi

# Two free TCP ports on 127.0.0.1 for slurmctld and slurmd.
port_busy() { (: </dev/tcp/127.0.0.1/"$1") 2>/dev/null; }
if [ -n "${SLURM_TEST_PORT:-}" ]; then
    ctld_port=$SLURM_TEST_PORT
else
    ctld_port=16817
    while port_busy "$ctld_port" || port_busy $((ctld_port + 1)); do
        ctld_port=$((ctld_port + 2))
        [ "$ctld_port" -lt 17817 ] || bringup_fail "no free port pair in 16817-17817"
    done
fi
slurmd_port=$((ctld_port + 1))

NODE=$(hostname -s)
CPUS=$(nproc)
mem_total=$(free -m | awk '/^Mem:/ {print $2}')
REAL_MEM=$((mem_total * 95 / 100))
cat >"$CONF" <<EOF
# Generated by scripts/slurm_test.sh: a private single-node cluster, removed on exit.
ClusterName=kaentest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
AuthType=auth/munge
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/log/slurmctld.log
SlurmdLogFile=$T/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$T/etc/plugstack.conf
MailProg=/bin/true
# No systemd, no cgroups (containers): plain /proc process tracking, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
# Finished jobs stay visible to scontrol (there is no accounting for sacct), and a job whose
# dependency can no longer be met (the array failed) is cancelled instead of pending forever.
MinJobAge=3600
DependencyParameters=kill_invalid_depend
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$REAL_MEM State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
: >"$T/etc/plugstack.conf"
# With proctrack/linuxproc and task/none, Slurm 22.05 loads no cgroup plugin; later versions
# may still initialise one in slurmd, which 23.11 and later let us switch off.
{
    echo "CgroupAutomount=no"
    echo "ConstrainCores=no"
    echo "ConstrainRAMSpace=no"
    echo "ConstrainDevices=no"
    if [[ "${slurm_version:-}" =~ ^([0-9]+)\.([0-9]+) ]] &&
        ((10#${BASH_REMATCH[1]} * 100 + 10#${BASH_REMATCH[2]} >= 2311)); then
        echo "CgroupPlugin=disabled"
    fi
} >"$T/etc/cgroup.conf"

slurmctld -D -f "$CONF" >"$T/log/slurmctld.stderr" 2>&1 &
ctld_pid=$!
slurmd -D -f "$CONF" -N "$NODE" >"$T/log/slurmd.stderr" 2>&1 &
slurmd_pid=$!

state=""
for ((i = 0; i < NODE_TIMEOUT * 2; i++)); do
    kill -0 "$ctld_pid" 2>/dev/null || {
        show_logs
        bringup_fail "slurmctld exited during start-up"
    }
    kill -0 "$slurmd_pid" 2>/dev/null || {
        show_logs
        bringup_fail "slurmd exited during start-up"
    }
    state=$(sinfo -h -N -n "$NODE" -o %T 2>/dev/null | head -n 1 || true)
    [ "$state" = idle ] && break
    sleep 0.5
done
if [ "$state" != idle ]; then
    show_logs
    bringup_fail "node $NODE not idle after ${NODE_TIMEOUT} s (state: ${state:-none})"
fi
say "cluster up: node $NODE idle ($CPUS CPUs, ${REAL_MEM} MB), ports $ctld_port/$slurmd_port, in $T"
phase_done "cluster bring-up"

job_id() { # sbatch --parsable output -> the job id
    local out=$1
    out=${out%%;*}
    [[ "$out" =~ ^[0-9]+$ ]] || return 1
    echo "$out"
}

wait_gone() { # TIMEOUT JOBID...: waits until none of the jobs is in the queue
    local timeout=$1 ids left start=$SECONDS
    shift
    ids=$(
        IFS=,
        echo "$*"
    )
    while :; do
        # After MinJobAge squeue forgets the ids and errors; that is gone as well.
        left=$(squeue -h -j "$ids" -o %i 2>/dev/null || true)
        [ -z "$left" ] && return 0
        [ $((SECONDS - start)) -lt "$timeout" ] || return 1
        sleep 2
    done
}

job_field() { # JOBID FIELD: the field of every record (array tasks) of `scontrol show job`
    scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | sed -n "s/^$2=//p"
}

jobs_ok() { # JOBID...: every record COMPLETED with ExitCode 0:0, else prints them and fails
    local id bad=0 line
    for id in "$@"; do
        while read -r line; do
            case "$line" in
                *" JobState=COMPLETED "*" ExitCode=0:0 "* | *" ExitCode=0:0 "*" JobState=COMPLETED "*) ;;
                *)
                    bad=1
                    echo "$line" | tr ' ' '\n' |
                        grep -E '^(JobId|ArrayJobId|ArrayTaskId|JobState|Reason|ExitCode|StdOut)=' |
                        tr '\n' ' ' >&2
                    echo >&2
                    ;;
            esac
        done < <(scontrol -o show job "$id" 2>/dev/null | sed 's/$/ /')
    done
    return "$bad"
}

# The cluster alone: an array of 3 and a job that runs after it.
smoke_a=$(job_id "$(sbatch --parsable --job-name=smoke --array=0-2 -o "$T/smoke/arr-%A_%a.out" \
    --wrap 'echo "task $SLURM_ARRAY_TASK_ID of $SLURM_ARRAY_TASK_COUNT on $(hostname -s)"')") ||
    bringup_fail "sbatch of the smoke array job failed"
smoke_d=$(job_id "$(sbatch --parsable --job-name=smoke-after --dependency="afterok:$smoke_a" \
    -o "$T/smoke/after-%j.out" --wrap "cd $(printf %q "$T/smoke") && cat arr-${smoke_a}_*.out | sort >all.txt")") ||
    bringup_fail "sbatch of the smoke dependent job failed"
if ! wait_gone 120 "$smoke_a" "$smoke_d"; then
    squeue >&2
    show_logs
    bringup_fail "smoke jobs $smoke_a and $smoke_d still queued after 120 s"
fi
expected=$(printf 'task %s of 3 on %s\n' 0 "$NODE" 1 "$NODE" 2 "$NODE")
if ! jobs_ok "$smoke_a" "$smoke_d" || [ "$(cat "$T/smoke/all.txt" 2>/dev/null)" != "$expected" ]; then
    for f in "$T"/smoke/*.out; do
        echo "----- $f" >&2
        cat "$f" >&2
    done
    show_logs
    bringup_fail "smoke jobs (array $smoke_a, dependent $smoke_d) did not run as expected"
fi
say "smoke test passed: array job $smoke_a (3 tasks), then job $smoke_d after it"
phase_done "smoke test"

if [ "$cluster_only" -eq 1 ]; then
    say "PASSED (cluster only: 3-task array and a dependent job on $NODE)"
    exit 0
fi

# --- 3. kaen -------------------------------------------------------------------------------
if [ ! -x "$KAEN" ] && [ "$KAEN" = "$REPO/target/release/kaen" ]; then
    say "building kaen (cargo build --release)"
    cargo build --release --quiet || fail "cargo build --release failed"
fi
"$KAEN" sweep --help >/dev/null 2>&1 ||
    fail "$KAEN has no working 'sweep' command (an old build? run cargo build --release)"
[ -f "$SWEEP" ] || fail "no sweep file $SWEEP"

show_job_logs() {
    local f
    for f in "${job_logs[@]}"; do
        echo "----- $f" >&2
        if [ -f "$f" ]; then cat "$f" >&2; else echo "(missing)" >&2; fi
    done
}

CL="$T/cluster"
say "kaen sweep slurm $SWEEP --shards $SHARDS --out $CL --partition debug --time 00:10:00"
if ! gen_out=$("$KAEN" sweep slurm "$SWEEP" --shards "$SHARDS" --out "$CL" \
    --partition debug --time 00:10:00 2>&1); then
    echo "$gen_out" >&2
    fail "kaen sweep slurm failed"
fi
echo "$gen_out" | sed 's/^/  | /'
for f in run.sbatch merge.sbatch submit.sh; do
    [ -f "$CL/slurm/$f" ] || fail "kaen sweep slurm wrote no $CL/slurm/$f"
done
grep -qE -- "--array[= ]0-$((SHARDS - 1))([^0-9]|$)" "$CL/slurm/run.sbatch" ||
    fail "$CL/slurm/run.sbatch has no --array=0-$((SHARDS - 1))"
# The jobs must not depend on where sbatch was run: a --chdir, or absolute paths only.
for f in run.sbatch merge.sbatch; do
    if ! grep -qE '^#SBATCH[[:space:]]+(--chdir[= ]|-D[[:space:]])' "$CL/slurm/$f" &&
        ! grep -qE '^[[:space:]]*cd[[:space:]]+["'\'']?/' "$CL/slurm/$f"; then
        say "WARNING: $f has no '#SBATCH --chdir' (nor a 'cd /...'): its relative paths resolve against the directory sbatch is run from"
    fi
done

submit_out=$(bash "$CL/slurm/submit.sh" 2>&1) || {
    echo "$submit_out" >&2
    fail "bash $CL/slurm/submit.sh failed"
}
echo "$submit_out" | sed 's/^/  | /'
ids_line=$(echo "$submit_out" | grep -E '^array=[0-9]+ merge=[0-9]+$' | tail -n 1 || true)
[ -n "$ids_line" ] || fail "submit.sh printed no line 'array=<id> merge=<id>'"
array_id=$(echo "$ids_line" | sed -E 's/^array=([0-9]+) .*/\1/')
merge_id=$(echo "$ids_line" | sed -E 's/.* merge=([0-9]+)$/\1/')
job_dep=$(job_field "$merge_id" Dependency | head -n 1)
case "$job_dep" in
    *"afterok:${array_id}"*) ;;
    *) say "WARNING: merge job $merge_id has Dependency=${job_dep:-(none)}, expected afterok:$array_id (it may be satisfied already)" ;;
esac
say "submitted: array $array_id, merge $merge_id; waiting (up to ${JOB_TIMEOUT} s)"
wait_ok=1
wait_gone "$JOB_TIMEOUT" "$array_id" "$merge_id" || wait_ok=0
mapfile -t job_logs < <({
    job_field "$array_id" StdOut
    job_field "$merge_id" StdOut
    job_field "$array_id" StdErr
    job_field "$merge_id" StdErr
} | sort -u)
if [ "$wait_ok" -eq 0 ]; then
    squeue >&2
    show_job_logs
    show_logs
    fail "jobs $array_id and $merge_id still queued after ${JOB_TIMEOUT} s"
fi
# Job output written into the repository (no --output in the scripts and no --chdir) is moved
# into the temp folder, so the test leaves the work tree as it found it.
moved=()
for f in "${job_logs[@]}"; do
    case "$f" in
        "$REPO"/*)
            if [ -f "$f" ]; then
                mkdir -p "$T/joblogs"
                mv "$f" "$T/joblogs/" && moved+=("${f#"$REPO"/}")
            fi
            ;;
    esac
done
if [ "${#moved[@]}" -gt 0 ]; then
    say "WARNING: the jobs wrote their output into the repository (${moved[*]}); moved to $T/joblogs"
    for i in "${!job_logs[@]}"; do
        case "${job_logs[$i]}" in "$REPO"/*) job_logs[i]="$T/joblogs/$(basename "${job_logs[$i]}")" ;; esac
    done
fi
if ! jobs_ok "$array_id" "$merge_id"; then
    show_job_logs
    fail "the array job $array_id or the merge job $merge_id did not complete"
fi
[ -f "$CL/results.csv" ] || {
    show_job_logs
    fail "the jobs completed but $CL/results.csv does not exist"
}
phase_done "the sweep on the cluster"

LO="$T/local"
"$KAEN" sweep run "$SWEEP" --out "$LO" >"$T/local-run.log" 2>&1 || {
    cat "$T/local-run.log" >&2
    fail "kaen sweep run $SWEEP --out $LO failed"
}
"$KAEN" sweep merge "$LO" >"$T/local-merge.log" 2>&1 || {
    cat "$T/local-merge.log" >&2
    fail "kaen sweep merge $LO failed"
}
for f in results.csv summary.csv; do
    [ -f "$CL/$f" ] || fail "no $CL/$f"
    [ -f "$LO/$f" ] || fail "no $LO/$f"
    cmp "$CL/$f" "$LO/$f" >&2 || {
        diff "$CL/$f" "$LO/$f" | head -n 20 >&2 || true
        fail "$f differs between the cluster ($SHARDS shards) and the local run"
    }
done
phase_done "the same sweep locally"
# results.csv has a row for each run (a point and a seed); its first column is the point.
runs=$(($(wc -l <"$CL/results.csv") - 1))
if [ "$(head -n 1 "$CL/results.csv" | cut -d, -f1)" = point ]; then
    points=$(tail -n +2 "$CL/results.csv" | cut -d, -f1 | sort -u | wc -l)
    counted="$points points, $runs runs"
else
    counted="$runs points"
fi
say "total $((SECONDS - t_start)) s"
say "PASSED ($SHARDS shards on $NODE, $counted)"
