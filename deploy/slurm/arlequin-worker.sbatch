#!/bin/bash
# arlequin workers as a Slurm job array: each array task runs one `arlequin-worker` that dials the
# coordinator and simulates the runs it hands out, with as many slots as the task has CPUs.
#
#   sbatch deploy/slurm/arlequin-worker.sbatch                     # the defaults below: 4 tasks of 4 CPUs
#   sbatch --array=0-15 --cpus-per-task=8 deploy/slurm/arlequin-worker.sbatch
#   sbatch ... deploy/slurm/arlequin-worker.sbatch --ca-cert ca.pem   # extra arlequin-worker options
#
# Environment (sbatch passes yours on; see deploy/slurm/README.md):
#   ARLEQUIN_COORDINATOR       the coordinator's URL, http://HOST:PORT (or https:// with --ca-cert);
#                              if unset, read from ARLEQUIN_COORDINATOR_FILE (written by
#                              arlequin-coordinator.sbatch), and followed when it changes
#   ARLEQUIN_COORDINATOR_FILE  default ~/.arlequin/coordinator-url
#   ARLEQUIN_TOKEN_FILE        the token file (default ~/.arlequin/token); it must be yours and
#                              readable by you only (chmod 600): a file readable or writable by
#                              group or others is refused
#   ARLEQUIN_TOKEN             the token itself, used when there is no token file (sbatch then
#                              stores it with the job: prefer the file)
#   ARLEQUIN_WORKER_BIN        the arlequin-worker binary (default: arlequin-worker on PATH)
#   ARLEQUIN_SLOTS             simulations at once (default: SLURM_CPUS_PER_TASK, the CPUs of the task)
#   ARLEQUIN_WAIT_COORDINATOR  seconds to wait for the URL file to appear (default 900)
#   ARLEQUIN_FOLLOW_INTERVAL   seconds between checks of the URL file for a moved coordinator (default 15)
#   ARLEQUIN_REQUEUE_AT_TIMEOUT  1 (default): requeue this task when Slurm warns of the time limit
#                              (SIGUSR1, --signal below); 0: let it end at the limit
#
# Preemption and the time limit: --requeue puts a preempted task (or one on a failed node) back
# in the queue; Slurm sends SIGTERM first, the worker closes its stream and exits within a
# second, and the coordinator hands its unfinished runs to the other workers at once. Near the
# time limit, --signal=B:USR1@300 makes this script requeue its own task. Nothing is lost either
# way: workers hold no state.
#
#SBATCH --job-name=arlequin-worker
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=256M
#SBATCH --time=1-00:00:00
#SBATCH --requeue
#SBATCH --signal=B:USR1@300
#SBATCH --open-mode=append
#SBATCH --output=arlequin-worker-%A_%a.log

set -uo pipefail

me=arlequin-worker.sbatch
say() { printf '%s %s: %s\n' "$(date '+%Y-%m-%dT%H:%M:%S')" "$me" "$*"; }
die() {
    say "error: $*" >&2
    exit 2
}

# Refuses a token file that is missing, not a regular file, someone else's, or open to group or
# others (a token readable by others lets them run jobs and workers on your coordinator).
check_token_file() {
    local file=$1 mode owner
    [[ -e "$file" ]] || die "token file $file does not exist"
    [[ -f "$file" ]] || die "token file $file is not a regular file"
    [[ -r "$file" ]] || die "token file $file is not readable"
    mode="$(stat -L -c '%a' "$file")" || die "cannot stat token file $file"
    owner="$(stat -L -c '%u' "$file")" || die "cannot stat token file $file"
    [[ "$owner" == "$(id -u)" ]] ||
        die "token file $file belongs to uid $owner, not to you (uid $(id -u)): use a token file of your own"
    if (((8#$mode & 8#077) != 0)); then
        die "token file $file has mode $mode: it must be readable by you only; run: chmod 600 $file"
    fi
}

# ---- the worker binary ----
bin="${ARLEQUIN_WORKER_BIN:-arlequin-worker}"
if [[ "$bin" != */* ]]; then
    bin="$(command -v "$bin")" ||
        die "arlequin-worker is not on PATH: set ARLEQUIN_WORKER_BIN=/path/to/arlequin-worker"
fi
[[ -x "$bin" ]] || die "$bin is not an executable"

# ---- the token: a file only you can read, else ARLEQUIN_TOKEN ----
token_args=()
default_token_file="${HOME:-/nonexistent}/.arlequin/token"
if [[ -n "${ARLEQUIN_TOKEN_FILE:-}" ]]; then
    check_token_file "$ARLEQUIN_TOKEN_FILE"
    token_args=(--token-file "$ARLEQUIN_TOKEN_FILE")
    token_from="file $ARLEQUIN_TOKEN_FILE"
elif [[ -n "${ARLEQUIN_TOKEN:-}" ]]; then
    token_from="ARLEQUIN_TOKEN" # passed to the worker in its environment, not on its command line
elif [[ -e "$default_token_file" ]]; then
    check_token_file "$default_token_file"
    token_args=(--token-file "$default_token_file")
    token_from="file $default_token_file"
else
    die "no token: put it in $default_token_file (chmod 600), or set ARLEQUIN_TOKEN_FILE or ARLEQUIN_TOKEN"
fi
if ((${#token_args[@]})); then
    unset ARLEQUIN_TOKEN ARLEQUIN_TOKEN_FILE
else
    export ARLEQUIN_TOKEN
    unset ARLEQUIN_TOKEN_FILE
fi

# ---- slots: the CPUs Slurm gave the task ----
slots="${ARLEQUIN_SLOTS:-${SLURM_CPUS_PER_TASK:-}}"
if [[ -z "$slots" && -n "${SLURM_JOB_CPUS_PER_NODE:-}" ]]; then
    slots="${SLURM_JOB_CPUS_PER_NODE%%[(,]*}" # "8(x2)" or "8,4": the first node's count
fi
slot_args=()
if [[ -n "$slots" ]]; then
    [[ "$slots" =~ ^[1-9][0-9]*$ ]] || die "slots '$slots' is not a positive integer (ARLEQUIN_SLOTS)"
    slot_args=(--slots "$slots")
fi

# ---- the coordinator's URL ----
url_file="${ARLEQUIN_COORDINATOR_FILE:-${HOME:-/nonexistent}/.arlequin/coordinator-url}"
read_url_file() { [[ -s "$url_file" ]] && head -n 1 "$url_file" | tr -d '[:space:]'; }

stopping=0
restart=0
# The worker's pid and, once it has ended, its exit status, written by the wrapper below.
status_file="$(mktemp "${TMPDIR:-/tmp}/arlequin-worker-status.XXXXXX")"
trap 'rm -f "$status_file" "$status_file.pid"' EXIT
signal_worker() {
    local pid
    pid="$(cat "$status_file.pid" 2>/dev/null)" && [[ -n "$pid" ]] && kill -TERM "$pid" 2>/dev/null
}
on_term() {
    stopping=1
    say "SIGTERM: stopping the worker"
    signal_worker
}
on_usr1() {
    if [[ "${ARLEQUIN_REQUEUE_AT_TIMEOUT:-1}" == 1 && -n "${SLURM_JOB_ID:-}" ]]; then
        say "time limit near: requeueing job $SLURM_JOB_ID (Slurm stops this run with SIGTERM)"
        scontrol requeue "$SLURM_JOB_ID" || say "scontrol requeue $SLURM_JOB_ID failed"
    else
        say "time limit near: the worker stops at the limit"
    fi
}
on_usr2() {
    restart=1
    say "the coordinator moved to $(read_url_file): restarting the worker"
    signal_worker
}
trap on_term TERM INT
trap on_usr1 USR1
trap on_usr2 USR2

# Sleeps without deferring the traps.
pause() {
    sleep "$1" &
    wait $! 2>/dev/null
}

if [[ -n "${ARLEQUIN_COORDINATOR:-}" ]]; then
    url="$ARLEQUIN_COORDINATOR"
    follow=0
else
    waited=0
    wait_max="${ARLEQUIN_WAIT_COORDINATOR:-900}"
    until url="$(read_url_file)" && [[ -n "$url" ]]; do
        ((stopping)) && exit 0
        ((waited < wait_max)) ||
            die "no coordinator URL: $url_file did not appear within $wait_max s (set ARLEQUIN_COORDINATOR, or start arlequin-coordinator.sbatch)"
        ((waited == 0)) && say "waiting for the coordinator's URL in $url_file"
        pause 5
        waited=$((waited + 5))
    done
    follow=1
fi
unset ARLEQUIN_COORDINATOR

task="${SLURM_ARRAY_JOB_ID:-${SLURM_JOB_ID:-local}}_${SLURM_ARRAY_TASK_ID:-0}"
name="slurm-$task@$(hostname -s 2>/dev/null || hostname)"

rc=0
while :; do
    say "task $task (job ${SLURM_JOB_ID:-none}, restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): $bin --coordinator $url ${slot_args[*]} (token from $token_from)"
    restart=0
    rm -f "$status_file.pid"
    : > "$status_file"
    # The worker runs under a wrapper that ignores the job's signals (the worker installs its own
    # SIGTERM handler), so the wrapper's `wait` is never interrupted. This script's `wait` is
    # interrupted by its traps, and bash can then lose the exit status of a child that ends at
    # the same moment (it reported -1 when Slurm signalled the worker and this script together).
    (
        trap '' TERM INT USR1 USR2
        "$bin" --coordinator "$url" --name "$name" "${slot_args[@]}" "${token_args[@]}" "$@" &
        echo "$!" > "$status_file.pid"
        wait "$!"
        echo "$?" > "$status_file"
    ) &
    runner=$!
    watcher=""
    if ((follow)); then
        # Follows a coordinator that moved (a requeued coordinator job on another node or port).
        (
            trap - TERM INT USR1 USR2
            while sleep "${ARLEQUIN_FOLLOW_INTERVAL:-15}"; do
                now="$(read_url_file)" || continue
                if [[ -n "$now" && "$now" != "$url" ]]; then
                    kill -USR2 $$ 2>/dev/null
                    exit 0
                fi
            done
        ) &
        watcher=$!
    fi
    # `wait` returns early when a trap runs; wait again until the wrapper itself has ended.
    while kill -0 "$runner" 2>/dev/null; do
        wait "$runner" 2>/dev/null
    done
    wait "$runner" 2>/dev/null
    rc="$(cat "$status_file" 2>/dev/null)"
    [[ "$rc" =~ ^[0-9]+$ ]] || { say "the worker's exit status was not recorded"; rc=1; }
    [[ -n "$watcher" ]] && kill "$watcher" 2>/dev/null && wait "$watcher" 2>/dev/null
    if ((restart && !stopping)); then
        url="$(read_url_file)"
        continue
    fi
    break
done
say "worker exited with status $rc"
exit "$rc"
