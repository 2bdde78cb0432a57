#!/usr/bin/env bash
# The real Slurm test: a one-node Slurm cluster on this machine (munged, slurmctld and slurmd on
# 127.0.0.1, everything in a temporary directory), the coordinator as a Slurm job
# (arlequin-coordinator.sbatch) and the workers as a job array (arlequin-worker.sbatch); a
# Chocolate design survives the scancel of one array task, the self-requeue of another (the
# time-limit signal) and the requeue of the coordinator job onto a new port, and its result is
# checked against the embedded engine's.
#
# Usage: deploy/slurm/test-slurm.sh    (as root: slurmd must run as root)
#   exit 0: every step passed, or Slurm cannot be installed or started here (then the single line
#   "slurm test skipped: <reason>"); 1: a step failed.
# Environment:
#   ARLEQUIN_BIN, ARLEQUIN_WORKER_BIN  the binaries (default: the static release binaries that
#                                deploy/build-images.sh builds, under $CARGO_TARGET_DIR or target/)
#   ARLEQUIN_TEST_SKIP_BUILD     1: use the binaries as they are (no cargo)
#   ARLEQUIN_TEST_NO_INSTALL     1: do not apt-get install slurm-wlm and munge when missing
set -euo pipefail

slurm_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_dir="$(cd "$slurm_dir/../.." && pwd)"
started=$SECONDS
job_timeout=300    # s, for the design to finish
start_timeout=60   # s, for a daemon, a job or a worker to start
# The design: 180-s runs (the mission's default) and 3000 runs, so that it lasts some 40 s on
# two 1-CPU workers and the scancel and the requeues below land while it runs.
design=(--method chocolate --mission foraging --robots 10 --duration 180 --budget 3000 --seed 11)
budget=3000

skipped=0
skip() {
    echo "slurm test skipped: $*"
    skipped=1
    exit 0
}
# The test's own token and coordinator only (sbatch passes this environment on to the jobs).
unset ARLEQUIN_TOKEN ARLEQUIN_TOKEN_FILE ARLEQUIN_COORDINATOR ARLEQUIN_COORDINATOR_FILE ARLEQUIN_STORE \
    ARLEQUIN_PORT ARLEQUIN_SLOTS ARLEQUIN_LISTEN

# ---- can Slurm run here? ----
[[ "$(uname -s)" == Linux ]] || skip "not Linux"
[[ "$(id -u)" == 0 ]] || skip "not root (slurmd must run as root)"
command -v python3 >/dev/null || command -v jq >/dev/null || skip "needs python3 or jq"

need_install() {
    local c
    for c in munged munge slurmctld slurmd sbatch squeue scontrol scancel; do
        command -v "$c" >/dev/null || return 0
    done
    return 1
}
if need_install; then
    [[ "${ARLEQUIN_TEST_NO_INSTALL:-0}" != 1 ]] || skip "slurm-wlm or munge is not installed (ARLEQUIN_TEST_NO_INSTALL=1)"
    command -v apt-get >/dev/null || skip "slurm-wlm or munge is not installed and there is no apt-get"
    # No daemon of the packages may start: the test runs its own, in its own directory.
    policy_made=0
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\n# made by deploy/slurm/test-slurm.sh during apt-get install\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        policy_made=1
    fi
    install_log="$(mktemp)"
    install() { DEBIAN_FRONTEND=noninteractive timeout 600 apt-get install -y -q --no-install-recommends slurm-wlm munge; }
    install >"$install_log" 2>&1 || { timeout 300 apt-get update && install; } >>"$install_log" 2>&1 || true
    ((policy_made)) && rm -f /usr/sbin/policy-rc.d
    if need_install; then
        reason="$(grep -E '^(E:|Err)' "$install_log" | head -n 1 || true)"
        rm -f "$install_log"
        skip "slurm-wlm and munge cannot be installed${reason:+ ($reason)}"
    fi
    rm -f "$install_log"
fi

tmp="$(mktemp -d /tmp/arlequin-test-slurm.XXXXXX)"
chmod 755 "$tmp"
step_failed=""
log() { printf '    %s\n' "$*"; }
pass() { printf 'PASS  [%3d s] %s\n' $((SECONDS - started)) "$*"; }
fail() {
    printf 'FAIL  [%3d s] %s\n' $((SECONDS - started)) "$*"
    step_failed="$*"
    exit 1
}

# Ends what this test started: the jobs, the Slurm daemons, munged, any process still using the
# temporary directory; then removes it.
cleanup() {
    local rc=$? pid pids i
    trap - EXIT INT TERM
    if [[ $rc -ne 0 && -d "$tmp" ]]; then
        echo "---- last lines of the logs ----"
        for f in "$tmp"/log/*.log "$tmp"/jobs/*.log; do
            [[ -f "$f" ]] || continue
            echo "  == ${f#"$tmp"/}"
            tail -n 12 "$f" | sed 's/^/    /'
        done
        echo "--------------------------------"
    fi
    if [[ -f "$tmp/slurm.conf" ]] && [[ -f "$tmp/slurmctld.pid" ]]; then
        export SLURM_CONF="$tmp/slurm.conf"
        timeout 10 scancel --quiet --partition=test 2>/dev/null || true
        for ((i = 0; i < 40; i++)); do
            [[ -z "$(timeout 5 squeue -h -o %i 2>/dev/null)" ]] && break
            sleep 0.5
        done
        timeout 10 scontrol shutdown >/dev/null 2>&1 || true
    fi
    # The Slurm daemons stop by themselves after `scontrol shutdown`; munged on SIGTERM.
    for f in slurmd.pid slurmctld.pid munge/munged.pid; do
        pid="$(cat "$tmp/$f" 2>/dev/null || true)"
        [[ -n "$pid" ]] || continue
        [[ "$f" == munge/* ]] && kill -TERM "$pid" 2>/dev/null
        for ((i = 0; i < 40; i++)); do
            kill -0 "$pid" 2>/dev/null || break
            ((i == 20)) && kill -TERM "$pid" 2>/dev/null
            sleep 0.25
        done
        kill -KILL "$pid" 2>/dev/null || true
    done
    # Any process of ours left (a job step outliving slurmd): they all name the directory.
    # (Listed first, killed after: the grep names the directory too.)
    pids="$(grep -l -F -s -- "$tmp" /proc/[0-9]*/cmdline 2>/dev/null | cut -d/ -f3 || true)"
    for pid in $pids; do
        if [[ "$pid" != "$$" ]]; then kill -KILL "$pid" 2>/dev/null || true; fi
    done
    if [[ -n "${embedded_pid:-}" ]]; then
        { kill -KILL "$embedded_pid" && wait "$embedded_pid"; } 2>/dev/null || true
    fi
    rm -rf "$tmp"
    if ((skipped)); then
        exit 0
    elif [[ $rc -eq 0 ]]; then
        echo "slurm test: PASS ($((SECONDS - started)) s)"
    else
        echo "slurm test: FAIL${step_failed:+ at: $step_failed} ($((SECONDS - started)) s)"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'step_failed=interrupted; exit 130' INT
trap 'step_failed=interrupted; exit 143' TERM

# ---- JSON helpers: python3, else jq ----
if command -v python3 >/dev/null; then
    status_fields() { python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["state"], d["progress"]["budget_used"])'; }
    design_fields() { python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps({k: d[k] for k in ("best", "best_race_mean", "elites", "budget_used")}, sort_keys=True))'; }
else
    status_fields() { jq -r '"\(.state) \(.progress.budget_used)"'; }
    design_fields() { jq -S -c '{best, best_race_mean, elites, budget_used}'; }
fi
free_port() {
    python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])' 2>/dev/null ||
        echo $((20000 + RANDOM % 40000))
}

# ---- step 0: the one-node cluster (a skip, if any, comes before any other output) ----
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/jobs"
chmod 700 "$tmp/munge"
head -c 1024 /dev/urandom >"$tmp/munge/munge.key"
chmod 600 "$tmp/munge/munge.key"
munged --force --socket="$tmp/munge/munge.socket" --key-file="$tmp/munge/munge.key" \
    --log-file="$tmp/log/munged.log" --pid-file="$tmp/munge/munged.pid" \
    --seed-file="$tmp/munge/munged.seed" >"$tmp/log/munged.out" 2>&1 ||
    skip "munged does not start: $(tail -n 1 "$tmp/log/munged.out" "$tmp/log/munged.log" 2>/dev/null | grep -v '^==' | tail -n 1)"
munge -n --socket="$tmp/munge/munge.socket" | unmunge --socket="$tmp/munge/munge.socket" >/dev/null 2>&1 ||
    skip "munge does not work: credentials do not decode"

ctld_port="$(free_port)"
slurmd_port="$(free_port)"
while [[ "$slurmd_port" == "$ctld_port" ]]; do slurmd_port="$(free_port)"; done
# Four CPUs declared on the two-core machine (config_overrides): one for the coordinator job,
# two for workers, and the array's throttle (%2) keeps its third task pending until one ends.
cat >"$tmp/slurm.conf" <<EOF
# One-node Slurm cluster of deploy/slurm/test-slurm.sh (temporary).
ClusterName=arlequintest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$tmp/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool/slurmd.%n
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
SlurmdParameters=config_overrides
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
SwitchType=switch/none
ReturnToService=2
KillWait=10
MinJobAge=600
MailProg=/bin/true
NodeName=localhost NodeHostname=localhost NodeAddr=127.0.0.1 CPUs=4 RealMemory=2048 State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld -f "$SLURM_CONF" >"$tmp/log/slurmctld.out" 2>&1 ||
    skip "slurmctld does not start: $(tail -n 1 "$tmp/log/slurmctld.out")"
slurmd -f "$SLURM_CONF" -N localhost >"$tmp/log/slurmd.out" 2>&1 ||
    skip "slurmd does not start: $(tail -n 1 "$tmp/log/slurmd.out")"
t0=$SECONDS
until [[ "$(timeout 5 sinfo -h -n localhost -o %t 2>/dev/null)" == idle ]]; do
    ((SECONDS - t0 < start_timeout)) ||
        skip "the Slurm node does not turn idle within ${start_timeout} s ($(timeout 5 sinfo -h -o '%t %E' 2>&1 | head -n 1))"
    sleep 0.5
done
pass "one-node Slurm cluster up: slurmctld on 127.0.0.1:$ctld_port, slurmd on 127.0.0.1:$slurmd_port ($(slurmd -V))"

# ---- step 1: binaries, and the embedded reference in the background ----
target_dir="${CARGO_TARGET_DIR:-$repo_dir/target}"
if [[ "$(uname -m)" == x86_64 ]]; then
    release_dir="$target_dir/x86_64-unknown-linux-gnu/release"
    build=(env RUSTFLAGS="-C target-feature=+crt-static" cargo build --release --locked
        --target x86_64-unknown-linux-gnu -p coordinator -p worker)
else
    release_dir="$target_dir/release"
    build=(cargo build --release --locked -p coordinator -p worker)
fi
bin="${ARLEQUIN_BIN:-$release_dir/arlequin}"
worker_bin="${ARLEQUIN_WORKER_BIN:-$release_dir/arlequin-worker}"
if [[ "${ARLEQUIN_TEST_SKIP_BUILD:-0}" != 1 && -z "${ARLEQUIN_BIN:-}${ARLEQUIN_WORKER_BIN:-}" ]]; then
    # The same build as deploy/build-images.sh: nothing to do when it (or test-cluster.sh) ran.
    if ! (cd "$repo_dir" && CARGO_TARGET_DIR="$target_dir" nice -n 10 "${build[@]}") >"$tmp/build.log" 2>&1; then
        tail -n 30 "$tmp/build.log" | sed 's/^/    /'
        fail "build the release binaries (${build[*]})"
    fi
fi
[[ -x "$bin" ]] || fail "arlequin binary $bin is missing (set ARLEQUIN_BIN)"
[[ -x "$worker_bin" ]] || fail "arlequin-worker binary $worker_bin is missing (set ARLEQUIN_WORKER_BIN)"
pass "binaries: $bin, $worker_bin"
# The reference design of the embedded engine, computed while the cluster starts.
# (Its scratch store goes to TMPDIR: inside the test's directory, removed whatever happens.)
TMPDIR="$tmp" "$bin" design "${design[@]}" --assess 0 --json >"$tmp/embedded.json" 2>"$tmp/embedded.err" &
embedded_pid=$!

# Job state of a Slurm job (array task ids like 12_1 too), e.g. RUNNING, PENDING, CANCELLED.
job_state() { timeout 10 scontrol -o show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p'; }
state_is() { [[ "$(job_state "$1")" == "$2" ]]; }
job_field() { timeout 10 scontrol -o show job "$1" 2>/dev/null | sed -n "s/.* $2=\([^ ]*\).*/\1/p"; }
# Waits (bounded) until command "$@" succeeds; $1 is the timeout in seconds, $2 a description.
wait_for() {
    local limit=$1 what=$2 t0=$SECONDS
    shift 2
    until "$@"; do
        ((SECONDS - t0 < limit)) || fail "$what (within $limit s)"
        sleep 0.25
    done
}

# ---- step 2: the token file ----
(umask 077 && od -An -tx1 -N24 /dev/urandom | tr -d ' \n' >"$tmp/token")
cp "$tmp/token" "$tmp/token-open"
chmod 644 "$tmp/token-open"
# The worker's batch script refuses a token file that others can read: under Slurm...
refused="$(timeout 90 sbatch --wait --parsable --array=0 --cpus-per-task=1 --output="$tmp/jobs/refused-%A_%a.log" \
    --export="ALL,ARLEQUIN_WORKER_BIN=$worker_bin,ARLEQUIN_TOKEN_FILE=$tmp/token-open,ARLEQUIN_COORDINATOR=http://127.0.0.1:9" \
    "$slurm_dir/arlequin-worker.sbatch" 2>"$tmp/refused.err")" && fail "the worker job with a 0644 token file fails"
refused="${refused%%;*}"
refused="${refused//[!0-9]/}_0"
grep -q "has mode 644: it must be readable by you only" "$tmp"/jobs/refused-*.log ||
    fail "the refused job says why ($(cat "$tmp"/jobs/refused-*.log "$tmp/refused.err" 2>/dev/null | tail -n 2))"
state="$(job_state "$refused")"
[[ "$state" == FAILED ]] || fail "the refused job ends FAILED (state $state)"
# ... and so does the coordinator's, run as a plain script.
if ARLEQUIN_BIN="$bin" ARLEQUIN_TOKEN_FILE="$tmp/token-open" ARLEQUIN_STORE="$tmp/never" \
    "$slurm_dir/arlequin-coordinator.sbatch" >"$tmp/refused-coordinator.log" 2>&1; then
    fail "the coordinator script with a 0644 token file fails"
fi
grep -q "has mode 644: it must be readable by you only" "$tmp/refused-coordinator.log" ||
    fail "the coordinator script says why ($(tail -n 1 "$tmp/refused-coordinator.log"))"
[[ ! -e "$tmp/never" ]] || fail "the refused coordinator created no store"
pass "a group/world-readable token file is refused (worker job $refused FAILED, coordinator script exit 2): \"$(grep -h -o 'token file .*' "$tmp"/jobs/refused-*.log | head -n 1)\""

# ---- step 3: the coordinator as a Slurm job, on any free loopback port ----
common_env="ALL,ARLEQUIN_TOKEN_FILE=$tmp/token,ARLEQUIN_COORDINATOR_FILE=$tmp/coordinator-url,ARLEQUIN_LOG=info"
coordinator_job="$(sbatch --parsable --cpus-per-task=1 --mem=256M --time=30 \
    --output="$tmp/jobs/coordinator-%j.log" \
    --export="$common_env,ARLEQUIN_BIN=$bin,ARLEQUIN_STORE=$tmp/store,ARLEQUIN_PORT=0,ARLEQUIN_LISTEN_HOST=127.0.0.1,ARLEQUIN_ADVERTISE_HOST=127.0.0.1" \
    "$slurm_dir/arlequin-coordinator.sbatch")" || fail "sbatch arlequin-coordinator.sbatch"
coordinator_log="$tmp/jobs/coordinator-$coordinator_job.log"
wait_for "$start_timeout" "the coordinator job publishes its URL" test -s "$tmp/coordinator-url"
url="$(head -n 1 "$tmp/coordinator-url")"
[[ "$url" =~ ^http://127\.0\.0\.1:[0-9]+$ ]] || fail "the published URL is a loopback URL ($url)"
"$bin" health --addr "${url#http://}" >/dev/null || fail "the coordinator at $url is healthy"
cli() { "$bin" "$@" --coordinator "$url" --token-file "$tmp/token"; }
ARLEQUIN_TOKEN=wrong "$bin" status --coordinator "$url" >/dev/null 2>&1 && fail "a wrong token is refused"
pass "coordinator job $coordinator_job $(job_state "$coordinator_job"), healthy, published $url; a wrong token is refused"

# ---- step 4: the workers as a job array ----
worker_job="$(sbatch --parsable --array=0-2%2 --cpus-per-task=1 --mem-per-cpu=128M --time=30 \
    --output="$tmp/jobs/worker-%A_%a.log" \
    --export="$common_env,ARLEQUIN_WORKER_BIN=$worker_bin,ARLEQUIN_FOLLOW_INTERVAL=1" \
    "$slurm_dir/arlequin-worker.sbatch")" || fail "sbatch --array=0-2%2 arlequin-worker.sbatch"
wlog() { echo "$tmp/jobs/worker-${worker_job}_$1.log"; }
# Times task $1's worker has connected (its log is appended to across requeues).
connections() {
    local n
    n="$(grep -c -E '(connected|reconnected) to http' "$(wlog "$1")" 2>/dev/null)" || true
    echo "${n:-0}"
}
connected() { (($(connections "$1") >= ${2:-1})); }
both_connected() { connected 0 && connected 1; }
wait_for "$start_timeout" "array tasks 0 and 1 start and connect" both_connected
[[ "$(job_state "${worker_job}_2")" == PENDING ]] || fail "array task 2 waits (throttle %2) (state $(job_state "${worker_job}_2"))"
grep -q 'slots=1' "$(wlog 0)" || fail "a worker has --slots from SLURM_CPUS_PER_TASK=1 ($(grep -m1 dialling "$(wlog 0)"))"
pass "worker array $worker_job: tasks 0 and 1 connected with 1 slot each (SLURM_CPUS_PER_TASK), task 2 pending"

# ---- step 5: a design through a scancel, a self-requeue and a coordinator requeue ----
job_status() {
    local json
    if json="$(cli status "$1" --json 2>/dev/null)"; then status_fields <<<"$json"; else echo "unreachable 0"; fi
}
# Waits until the design has used at least $1 runs (or ended); prints "state budget_used".
wait_runs() {
    local runs=$1 t0=$SECONDS state used=0
    while ((SECONDS - t0 < job_timeout)); do
        read -r state used < <(job_status "$design_job")
        if [[ "$state" != running && "$state" != queued && "$state" != unreachable ]] || ((used >= runs)); then
            echo "$state $used"
            return 0
        fi
        sleep 0.1
    done
    echo "timeout $used"
}

# Lets a requeued job start now: once it is pending again and the second of its requeue (the
# time of the revocation of its old credential, in whole seconds) is over.
past() { (($(date +%s) > $1)); }
start_now() {
    local requeued_at
    wait_for 30 "job $1 pending after its requeue" state_is "$1" PENDING
    requeued_at="$(date +%s)"
    wait_for 5 "a second passes" past $((requeued_at + 1))
    scontrol update JobId="$1" StartTime=now || fail "scontrol update JobId=$1 StartTime=now"
}

design_job="$(cli submit "${design[@]}")" || fail "arlequin submit"
log "design job $design_job: ${design[*]}"

read -r state used < <(wait_runs $((budget / 4)))
[[ "$state" == running ]] || fail "the design runs at a quarter of its budget (state $state, $used runs)"
scancel "${worker_job}_1" || fail "scancel ${worker_job}_1"
stopped_cleanly() { grep -q 'worker exited with status 0' "$(wlog 1)"; }
wait_for 30 "the cancelled worker exits cleanly on SIGTERM" stopped_cleanly
grep -q 'SIGTERM: shutting down' "$(wlog 1)" || fail "the cancelled worker logs its SIGTERM"
wait_for 30 "task ${worker_job}_1 is CANCELLED" state_is "${worker_job}_1" CANCELLED
wait_for "$start_timeout" "array task 2 takes the freed place and connects" connected 2
read -r state_now used_now < <(job_status "$design_job")
pass "scancel ${worker_job}_1 at $used/$budget runs: its worker stopped on SIGTERM (exit 0), task 2 started and connected (design $state_now at $used_now)"

read -r state used < <(wait_runs $((budget / 2)))
[[ "$state" == running ]] || fail "the design runs at half its budget (state $state, $used runs)"
# The time-limit warning (--signal=B:USR1@300) delivered now: the script requeues its own task.
scancel --batch --signal=USR1 "${worker_job}_0" || fail "scancel --batch --signal=USR1 ${worker_job}_0"
requeued() { [[ "$(job_field "${worker_job}_0" Restarts)" == 1 ]]; }
wait_for 30 "task ${worker_job}_0 requeues itself" requeued
grep -q 'time limit near: requeueing job' "$(wlog 0)" || fail "task 0 logs its self-requeue"
wait_for 30 "the requeued task's worker exits cleanly" grep -q 'worker exited with status 0' "$(wlog 0)"
# Slurm holds a requeued job back some 2 minutes; the test lets it start sooner, but not within
# the second of the requeue (slurmd refuses the new launch as "Job credential revoked" then).
start_now "${worker_job}_0"
wait_for "$start_timeout" "the requeued task 0 runs again and reconnects" connected 0 2
read -r state_now used_now < <(job_status "$design_job")
pass "task ${worker_job}_0 requeued itself on the time-limit signal at $used/$budget runs (Restarts=1), worker exit 0, restarted and reconnected (design $state_now at $used_now)"

read -r state used < <(wait_runs $((budget * 2 / 3)))
[[ "$state" == running ]] || fail "the design runs at two thirds of its budget (state $state, $used runs)"
# The coordinator job is requeued (as by a preemption): SIGTERM, store flushed, back on a new port.
scontrol requeue "$coordinator_job" || fail "scontrol requeue $coordinator_job"
coordinator_stopped() { grep -q 'coordinator exited with status 0' "$coordinator_log"; }
wait_for 40 "the coordinator stops cleanly on SIGTERM (exit 0)" coordinator_stopped
start_now "$coordinator_job"
moved() { [[ -s "$tmp/coordinator-url" && "$(head -n 1 "$tmp/coordinator-url")" != "$url" ]]; }
wait_for "$start_timeout" "the requeued coordinator publishes its new URL" moved
old_url="$url"
url="$(head -n 1 "$tmp/coordinator-url")"
follow() { [[ "$(grep -c 'the coordinator moved to' "$(wlog 0)" "$(wlog 2)" | awk -F: '$2 > 0' | wc -l)" == 2 ]]; }
wait_for 30 "both workers follow the coordinator to $url" follow
read -r state used < <(job_status "$design_job")
[[ "$state" == running || "$state" == finished ]] || fail "the design resumed after the coordinator's requeue (state $state)"
pass "coordinator job requeued at ${used}/$budget runs: stopped cleanly, restarted (Restarts=$(job_field "$coordinator_job" Restarts)) at $url (was $old_url), both workers followed it"

# ---- step 6: the result ----
t0=$SECONDS
until read -r state used < <(job_status "$design_job") && [[ "$state" == finished || "$state" == failed || "$state" == cancelled ]]; do
    ((SECONDS - t0 < job_timeout)) || fail "the design finishes within $job_timeout s (state $state, $used runs)"
    sleep 0.5
done
[[ "$state" == finished ]] || fail "the design finished (state $state)"
cli result "$design_job" --json >"$tmp/result.json" || fail "arlequin result $design_job --json"
wait "$embedded_pid" || fail "embedded design: $(tail -n 3 "$tmp/embedded.err")"
embedded_pid=""
design_fields <"$tmp/result.json" >"$tmp/result.fields"
design_fields <"$tmp/embedded.json" >"$tmp/embedded.fields"
if ! cmp -s "$tmp/result.fields" "$tmp/embedded.fields"; then
    diff <(tr ',' '\n' <"$tmp/embedded.fields") <(tr ',' '\n' <"$tmp/result.fields") | head -n 20 | sed 's/^/    /'
    fail "the result equals the embedded design (best, best_race_mean, elites, budget_used)"
fi
pass "design finished; its result equals the embedded design (best, best_race_mean, elites, budget_used: $used runs)"

# ---- step 7: stop the workers and the coordinator through Slurm ----
scancel "$worker_job" "$coordinator_job" || fail "scancel the array and the coordinator"
all_done() { [[ -z "$(squeue -h -o %i)" ]]; }
wait_for 40 "every job ends" all_done
grep -q 'coordinator exited with status 0' <(tail -n 3 "$coordinator_log") || fail "the coordinator stopped cleanly at scancel"
[[ ! -e "$tmp/coordinator-url" ]] || fail "the stopped coordinator unpublished its URL"
pass "scancel of the array and the coordinator: every job ended, the coordinator exited 0 and unpublished its URL"
