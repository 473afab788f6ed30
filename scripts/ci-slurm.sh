#!/usr/bin/env bash
# CI test of scripts/slurm-sweep.sh on a real, throwaway, single-node Slurm cluster on this
# machine: installs Debian's slurm-wlm and munge if missing, starts a private munged, slurmctld
# and slurmd (loopback only), runs a small sweep as a 3-shard job array plus its merge job, and
# checks that the merged CSV is byte-identical to the CSV of a local unsharded run of the same
# sweep file. It also checks resuming: the first submission runs only shards 1 and 3 (so the
# merge job must fail for lack of shard 2) and loses a row of shard 1 as an interrupted task
# would; resubmitting the same command must then complete the sweep.
#
# Exit status:
#   0   passed
#   77  skipped: Slurm cannot be installed or its daemons cannot run on this machine (the
#       failing command and the relevant daemon log lines are printed, and a one-line reason
#       is written to $CI_SLURM_SKIP_FILE if set); nothing of gelcrawl's was tested
#   1   failed: the cluster works but the sweep, the merge or the comparison did not
#   2   bad usage
#
# Environment:
#   GELCRAWL_BIN            gelcrawl binary (default: target/release/gelcrawl, built if missing)
#   GELCRAWL_SLURM_CI_DIR   working directory: config, state, logs, outputs
#                           (default: /tmp/gelcrawl-ci-slurm; wiped at the start of each run)
#   GELCRAWL_SLURM_CI_PORT  slurmctld port; slurmd uses the next one (default: 16817, away from
#                           the standard 6817/6818 so that a real Slurm on the host is left alone)
#   CI_SLURM_SKIP_FILE      file that receives the reason of a skip
#   GELCRAWL_SLURM_CI_KEEP  1: leave the cluster running after a pass, to try things on it
#
# Idempotent: it first stops the daemons a previous run may have left (by the pid files in its
# working directory, checking the process names) and wipes that directory. Everything it starts
# is stopped on exit. Must run as root (slurmd launches jobs as their users).
#
# What the configuration needs, and why (Debian 12, slurm-wlm 22.05, in a container):
#   - A private munged (own key, own socket in the work directory, AuthInfo=socket=...): no
#     dependence on, or change to, a system munge and its /etc/munge key. Its directory must be
#     world-executable (munged refuses a socket that other users cannot reach) and the key 0600.
#   - SlurmUser=root and SlurmdUser=root: state and spool live in the work directory, owned by
#     root; no need for the slurm user to own anything.
#   - ProctrackType=proctrack/linuxproc, TaskPlugin=task/none, JobAcctGatherType=none: no
#     cgroups, which a container usually cannot create or delegate.
#   - AccountingStorageType=none (no slurmdbd; so no sacct: job states are read from slurmctld,
#     which keeps finished jobs for MinJobAge seconds).
#   - SlurmctldHost=NAME(127.0.0.1) and NodeAddr=127.0.0.1: every RPC stays on the loopback,
#     whether or not the host name resolves.
#   - The node line is `slurmd -C`'s (real CPU count and memory): a node that claims more than
#     the machine has is drained by slurmctld.
#   - PlugStackConfig pointing to an empty file, MailProg=/bin/true: nothing from /etc/slurm is
#     read, and slurmctld does not complain about a missing mailer.
#   - Debian's packages ask to start their services on installation; in containers
#     policy-rc.d usually refuses, and either way those use /etc/slurm and the standard ports,
#     which this test does not.
set -euo pipefail

prog="ci-slurm"
root="$(cd "$(dirname "$0")/.." && pwd)"
SKIP=77
dir="${GELCRAWL_SLURM_CI_DIR:-/tmp/gelcrawl-ci-slurm}"
ctld_port="${GELCRAWL_SLURM_CI_PORT:-16817}"
slurmd_port=$((ctld_port + 1))
skip_file="${CI_SLURM_SKIP_FILE:-}"
keep="${GELCRAWL_SLURM_CI_KEEP:-0}"
sweep_file="$root/tests/data/slurm-ci.sweep.toml"
stem="slurm-ci"
shards=3
partition="gelcrawl"
job_timeout=240 # seconds to wait for one submission (array + merge) to finish

case "${1:-}" in
    -h | --help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    "") ;;
    *) echo "usage: $0 [--help]" >&2; exit 2 ;;
esac

t_start=$SECONDS
say() { printf '%s: %s\n' "$prog" "$*"; }

# --- diagnostics -----------------------------------------------------------------------------
show_logs() {
    local f
    for f in "$dir/log/munged.log" "$dir/log/slurmctld.log" "$dir/log/slurmd.log"; do
        # Before a daemon opens its log file, it writes to stderr (its .out file).
        [ -s "$f" ] || f="${f%.log}.out"
        [ -s "$f" ] || continue
        echo "---- $f: errors"
        # The PMIx lines are noise: Debian's slurmd probes mpi/pmix without libpmix installed.
        grep -iE 'error|fatal|fail|denied|cannot|unable' "$f" | grep -v -i pmix | tail -n 15 || true
        echo "---- $f: last lines"
        tail -n 8 "$f"
    done
}
show_job_logs() {
    local f
    for f in "$dir"/cluster/slurm/*.log; do
        [ -e "$f" ] || continue
        echo "---- $f"
        tail -n 20 "$f"
    done
}
log_reason() { # log_reason LOGFILE: the daemon's last fatal (else error) line, without timestamp
    local line
    line="$(grep -i 'fatal' "$1" 2>/dev/null | tail -n 1)" ||
        line="$(grep -i 'error' "$1" 2>/dev/null | grep -vi -e pmix -e 'state file' -e 'backup state' | tail -n 1)" ||
        return 0
    printf '%s' "${line#\[*\] }"
}
skip() {
    say "SKIP: $*"
    show_logs
    [ -z "$skip_file" ] || printf '%s\n' "$*" >"$skip_file"
    exit "$SKIP"
}
fail() {
    say "FAIL: $*"
    show_job_logs
    show_logs
    exit 1
}

[ "$(id -u)" = 0 ] || skip "not running as root (slurmd must run as root to launch jobs)"

# One run at a time per work directory (two would share its daemons and ports): concurrent
# runs, e.g. of several checkouts on one machine, wait for each other. The daemons do not
# inherit the lock's descriptor.
command -v flock >/dev/null || skip "flock (util-linux) is missing"
exec 9>"$dir.lock"
flock --wait 600 9 || skip "another ci-slurm run held $dir.lock for 10 minutes"

# --- stop what a previous run left, wipe the work directory ----------------------------------
alive() { # alive PID NAME: is PID a running (not zombie) process called NAME?
    [ "$(cat "/proc/$1/comm" 2>/dev/null)" = "$2" ] &&
        [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != Z ]
}
running() { # running PID: is that child still running (not exited, not a zombie)? Right after
    # `cmd &` the child may not have exec'd yet, so its name is not checked.
    [ -e "/proc/$1" ] && [ "$(awk '{print $3}' "/proc/$1/stat" 2>/dev/null)" != Z ]
}
stop_pid() { # stop_pid PIDFILE NAME: stops that process if it is still NAME
    local pidfile="$1" name="$2" pid i
    [ -s "$pidfile" ] || return 0
    pid="$(cat "$pidfile")"
    if [[ "$pid" =~ ^[0-9]+$ ]] && alive "$pid" "$name"; then
        kill "$pid" 2>/dev/null || true
        for ((i = 0; i < 50; i++)); do
            alive "$pid" "$name" || break
            sleep 0.2
        done
        if alive "$pid" "$name"; then
            kill -9 "$pid" 2>/dev/null || true
        fi
    fi
    rm -f "$pidfile"
}
stop_all() {
    local pid
    pid="$(cat "$dir/run/slurmctld.pid" 2>/dev/null || true)"
    if [[ "$pid" =~ ^[0-9]+$ ]] && alive "$pid" slurmctld && [ -s "$dir/slurm.conf" ]; then
        # Cancel whatever is left (only this private cluster's jobs), then stop both daemons.
        SLURM_CONF="$dir/slurm.conf" timeout 10 scancel --partition="$partition" >/dev/null 2>&1 || true
        SLURM_CONF="$dir/slurm.conf" timeout 10 scontrol shutdown >/dev/null 2>&1 || true
    fi
    stop_pid "$dir/run/slurmd.pid" slurmd
    stop_pid "$dir/run/slurmctld.pid" slurmctld
    stop_pid "$dir/run/munged.pid" munged
}
stop_all
rm -rf "$dir"
mkdir -p "$dir"/{run,log,state,spool,munge,local,cluster}
chmod 0755 "$dir" "$dir/munge"
trap 'stop_all' EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Slurm variables of an enclosing job (CI itself running under Slurm) or of the user's
# environment would steer sbatch and squeue; this test talks only to its own cluster.
while read -r v; do
    case "$v" in
        SLURM_* | SBATCH_* | SALLOC_* | SRUN_* | SQUEUE_* | SINFO_* | SCONTROL_* | GELCRAWL_SLURM_* | GELCRAWL_SBATCH_OPTS)
            unset "$v" ;;
    esac
done < <(compgen -e)
export SLURM_CONF="$dir/slurm.conf"

# --- gelcrawl --------------------------------------------------------------------------------
bin="${GELCRAWL_BIN:-}"
if [ -z "$bin" ]; then
    (cd "$root" && cargo build --release --quiet)
    bin="${CARGO_TARGET_DIR:-$root/target}/release/gelcrawl"
fi
[ -x "$bin" ] || fail "gelcrawl binary $bin is not executable"
bin="$(realpath "$bin")"

# --- packages --------------------------------------------------------------------------------
apt_install() { # apt_install PACKAGE...: installs, refreshing the package lists if needed
    local log="$dir/log/apt.log"
    export DEBIAN_FRONTEND=noninteractive
    # Wait for another apt/dpkg run (e.g. of a concurrent job) instead of failing on its lock.
    local opts=(-y -q --no-install-recommends -o DPkg::Lock::Timeout=300)
    apt-get install "${opts[@]}" "$@" >>"$log" 2>&1 && return 0
    apt-get update -q -o DPkg::Lock::Timeout=300 >>"$log" 2>&1 &&
        apt-get install "${opts[@]}" "$@" >>"$log" 2>&1 && return 0
    tail -n 5 "$log" >&2
    return 1
}
missing=0
for c in munged mungekey munge slurmctld slurmd sbatch squeue scontrol sinfo; do
    command -v "$c" >/dev/null || missing=1
done
if [ "$missing" = 1 ]; then
    say "installing slurm-wlm and munge (Debian)"
    apt_install slurm-wlm munge || skip "apt-get install slurm-wlm munge failed (see above)"
fi
if ! command -v shellcheck >/dev/null; then
    apt_install shellcheck || say "shellcheck cannot be installed: the scripts are not linted"
fi
# (Not `sbatch --version`: without a slurm.conf yet, it retries reading one for a minute.)
say "slurm $(dpkg-query -W -f='${Version}' slurmd 2>/dev/null || echo '?'), $(munged --version 2>&1 | head -n 1)"
if command -v shellcheck >/dev/null; then
    shellcheck "$root/scripts/slurm-sweep.sh" "$root/scripts/ci-slurm.sh" ||
        fail "shellcheck found problems in the Slurm scripts"
    say "shellcheck: clean"
fi
t_packages=$SECONDS

# --- munge -----------------------------------------------------------------------------------
sock="$dir/munge/munge.socket"
mungekey --create --keyfile="$dir/munge/munge.key" >/dev/null 2>"$dir/log/mungekey.log" ||
    skip "mungekey --create --keyfile=$dir/munge/munge.key failed: $(cat "$dir/log/mungekey.log")"
chmod 0600 "$dir/munge/munge.key"
munged_cmd=(munged --foreground --key-file="$dir/munge/munge.key" --socket="$sock"
    --pid-file="$dir/run/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/seed")
"${munged_cmd[@]}" </dev/null >>"$dir/log/munged.log" 2>&1 9>&- &
munged_pid=$!
for ((i = 0; i < 50; i++)); do
    [ -S "$sock" ] && break
    running "$munged_pid" || break
    sleep 0.1
done
[ -S "$sock" ] || skip "munged did not start (${munged_cmd[*]}): $(tail -n 1 "$dir/log/munged.log")"
munge -n -S "$sock" 2>"$dir/log/munge-test.log" | unmunge -S "$sock" >/dev/null 2>>"$dir/log/munge-test.log" ||
    skip "munge -n | unmunge fails on $sock: $(cat "$dir/log/munge-test.log")"

# --- slurm.conf ------------------------------------------------------------------------------
node_line="$(slurmd -C 2>"$dir/log/slurmd-C.log" | head -n 1)" || true
[[ "$node_line" == NodeName=* ]] || skip "slurmd -C did not describe this node: $(cat "$dir/log/slurmd-C.log")"
node="${node_line#NodeName=}"
node="${node%% *}"
: >"$dir/plugstack.conf"
cat >"$SLURM_CONF" <<EOF
# Written by scripts/ci-slurm.sh: a throwaway single-node cluster on the loopback.
ClusterName=gelcrawl-ci
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sock
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
PlugStackConfig=$dir/plugstack.conf
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MinJobAge=600
$node_line NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=$partition Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF

# --- daemons ---------------------------------------------------------------------------------
# Started in the foreground (-D) as children of this script, output into their logs, so that an
# early exit is seen at once; the pid files let a later run stop them if this one is killed.
slurmctld -D -f "$SLURM_CONF" </dev/null >>"$dir/log/slurmctld.out" 2>&1 9>&- &
ctld_pid=$!
up=0
for ((i = 0; i < 100; i++)); do
    running "$ctld_pid" || break
    if scontrol ping 2>/dev/null | grep -q 'is UP'; then up=1; break; fi
    sleep 0.2
done
if [ "$up" = 0 ]; then
    skip "slurmctld did not come up (slurmctld -D -f $SLURM_CONF): $(log_reason "$dir/log/slurmctld.log")"
fi

slurmd -D -N "$node" -f "$SLURM_CONF" </dev/null >>"$dir/log/slurmd.out" 2>&1 9>&- &
slurmd_pid=$!
state=""
for ((i = 0; i < 150; i++)); do
    running "$slurmd_pid" || break
    state="$(sinfo --noheader --nodes="$node" --format=%T 2>/dev/null || true)"
    [ "$state" = idle ] && break
    sleep 0.2
done
if [ "$state" != idle ]; then
    skip "slurmd did not bring node $node to idle (slurmd -D -N $node -f $SLURM_CONF; node state '${state:-none}'$(
        sinfo -R --noheader --format='; reason: %E' 2>/dev/null | head -n 1)): $(log_reason "$dir/log/slurmd.log")"
fi
terminal_state() { # is every job/array task of these ids finished?
    local id s
    for id in "$@"; do
        s="$(scontrol show job -o "$id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sed 's/JobState=//' | sort -u)" ||
            return 1
        [ -n "$s" ] || return 1
        if grep -qvE '^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|DEADLINE|PREEMPTED|BOOT_FAIL)$' <<<"$s"; then
            return 1
        fi
    done
}
job_states() { # job_states ID: the states of a job or of each array task, e.g. "COMPLETED FAILED"
    scontrol show job -o "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sed 's/JobState=//' | sort -u | tr '\n' ' ' | sed 's/ $//'
}
say "cluster up: node $node idle ($(sinfo --noheader --format='%c CPUs, %m MB' --nodes="$node"))"

# A trivial job: if even that cannot run, the machine cannot run Slurm jobs (slurmstepd needs
# privileges a container may lack) and nothing about gelcrawl can be learnt here. (Polled here
# rather than with sbatch --wait, which checks only every few seconds.)
smoke_ok=0
if smoke_id="$(sbatch --parsable --output="$dir/log/smoke.out" --wrap='echo smoke-ok' 2>&1)"; then
    for ((i = 0; i < 300; i++)); do
        terminal_state "$smoke_id" && break
        sleep 0.2
    done
    if [ "$(job_states "$smoke_id")" = COMPLETED ] && grep -qx smoke-ok "$dir/log/smoke.out" 2>/dev/null; then
        smoke_ok=1
    fi
fi
if [ "$smoke_ok" = 0 ]; then
    [ ! -e "$dir/log/smoke.out" ] || cat "$dir/log/smoke.out"
    skip "a trivial batch job (sbatch --wrap='echo smoke-ok', job ${smoke_id:-?}) did not run: state '$(job_states "${smoke_id:-0}")'"
fi
t_cluster=$SECONDS
say "a trivial job ran; from here on a failure fails CI"

# --- the sweep -------------------------------------------------------------------------------
submit_and_wait() { # submit_and_wait [slurm-sweep.sh options...]: sets array_id, merge_id
    local ids start
    ids="$("$root/scripts/slurm-sweep.sh" --parsable --bin "$bin" --partition "$partition" \
        --time 10 --merge-time 5 --cpus-per-task 1 "$@" "$sweep_file" "$shards" "$dir/cluster")" ||
        fail "scripts/slurm-sweep.sh $* failed"
    read -r array_id merge_id <<<"$ids"
    [[ "$array_id" =~ ^[0-9]+$ && "$merge_id" =~ ^[0-9]+$ ]] ||
        fail "scripts/slurm-sweep.sh --parsable printed '$ids', expected two job ids"
    say "submitted: shard array $array_id, merge job $merge_id"
    start=$SECONDS
    until terminal_state "$array_id" "$merge_id"; do
        if ((SECONDS - start > job_timeout)); then
            squeue
            fail "jobs $array_id and $merge_id not finished after ${job_timeout}s"
        fi
        sleep 0.5
    done
    say "finished after $((SECONDS - start))s: shards $(job_states "$array_id"), merge $(job_states "$merge_id")"
}

local_csv="$dir/local/$stem.csv"
merged="$dir/cluster/$stem.csv"
say "local unsharded reference: gelcrawl sweep $(basename "$sweep_file")"
"$bin" sweep "$sweep_file" -q --jobs 2 -o "$local_csv" >"$dir/log/local-sweep.log" 2>&1 ||
    fail "the local reference sweep failed: $(cat "$dir/log/local-sweep.log")"
points="$(($(wc -l <"$local_csv") - 1))"
say "reference: $points points"
((points >= shards)) || fail "the reference CSV has $points points, fewer than $shards shards"

# Round 1: a partial run. Only shards 1 and 3 are submitted, so the merge job must fail; and
# shard 1 loses its last row, as if its task had been killed before that point was written.
submit_and_wait --tasks 1,3
[ "$(job_states "$array_id")" = COMPLETED ] || fail "round 1: shard tasks ended $(job_states "$array_id")"
[ "$(job_states "$merge_id")" = FAILED ] ||
    fail "round 1: the merge job without shard 2 ended $(job_states "$merge_id"), expected FAILED"
[ ! -e "$merged" ] || fail "round 1: the failed merge left $merged behind"
[ ! -e "$dir/cluster/$stem.shard-2-of-$shards.csv" ] || fail "round 1: shard 2 ran although not submitted"
shard1="$dir/cluster/$stem.shard-1-of-$shards.csv"
rows1="$(($(wc -l <"$shard1") - 1))"
((rows1 >= 2)) || fail "round 1: shard 1 has $rows1 rows"
sed -i '$d' "$shard1"
say "round 1 as expected: merge refused the incomplete shards; dropped shard 1's last row"

# Round 2: the same command for all shards resumes and completes the sweep.
submit_and_wait
[ "$(job_states "$array_id")" = COMPLETED ] || fail "round 2: shard tasks ended $(job_states "$array_id")"
[ "$(job_states "$merge_id")" = COMPLETED ] || fail "round 2: the merge job ended $(job_states "$merge_id")"
[ -f "$merged" ] || fail "round 2: no merged CSV $merged"
for ((k = 1; k <= shards; k++)); do
    n="$(($(wc -l <"$dir/cluster/$stem.shard-$k-of-$shards.csv") - 1))"
    say "shard $k/$shards: $n rows"
done
if ! cmp "$local_csv" "$merged"; then
    diff "$local_csv" "$merged" | head -n 20 || true
    fail "the merged CSV differs from the local unsharded run"
fi
say "merged CSV ($points points from $shards shards) is byte-identical to the unsharded run"
# The shard summaries tell what each task of round 2 computed: shard 1 only its dropped point,
# shard 2 everything, shard 3 nothing.
summary_field() { # summary_field K FIELD: a number from shard K's JSON summary
    python3 -c 'import json, sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' \
        "$dir/cluster/$stem.shard-$1-of-$shards.json" "$2"
}
for expect in "1 ran 1" "1 resumed $((rows1 - 1))" "2 resumed 0" "3 ran 0"; do
    read -r k field want <<<"$expect"
    got="$(summary_field "$k" "$field")" || fail "cannot read shard $k's JSON summary"
    [ "$got" = "$want" ] || fail "round 2: shard $k's summary says $field = $got, expected $want"
done
say "round 2 resumed: shard 1 ran only its missing point, shard 3 ran none"

t_end=$SECONDS
if [ "$keep" = 1 ]; then
    trap - EXIT
    say "cluster left running (GELCRAWL_SLURM_CI_KEEP=1): export SLURM_CONF=$SLURM_CONF; the next run stops it"
else
    stop_all
    trap - EXIT
fi
say "times: setup (packages, lint) $((t_packages - t_start))s, cluster start $((t_cluster - t_packages))s, sweep test $((t_end - t_cluster))s, total $((t_end - t_start))s"
say "passed"
