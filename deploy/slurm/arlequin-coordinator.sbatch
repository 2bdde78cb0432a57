#!/bin/bash
# The arlequin coordinator (`arlequin serve`: the design loops, the job API and the store) as a
# long Slurm job, or as a plain script on a service node. It publishes its URL in a file that
# arlequin-worker.sbatch reads, so the workers find it wherever Slurm placed it.
#
#   sbatch deploy/slurm/arlequin-coordinator.sbatch                    # as a job
#   sbatch --nodelist=node07 deploy/slurm/arlequin-coordinator.sbatch  # pinned (node-local store)
#   nohup deploy/slurm/arlequin-coordinator.sbatch > coordinator.log 2>&1 &   # on a service node
#   sbatch ... deploy/slurm/arlequin-coordinator.sbatch --max-jobs 4   # extra `arlequin serve` options
#
# Environment (see deploy/slurm/README.md):
#   ARLEQUIN_STORE             the store directory (default ~/arlequin/store). It must survive the
#                              job: a shared file system with working file locks, or a node-local
#                              disk of a node the job is pinned to. One coordinator per store.
#   ARLEQUIN_PORT              the port (default 50051; 0: any free port, published in the URL file)
#   ARLEQUIN_LISTEN_HOST       the address to listen on (default 0.0.0.0: every interface)
#   ARLEQUIN_ADVERTISE_HOST    the host name the workers dial (default: this node's `hostname -f`)
#   ARLEQUIN_COORDINATOR_FILE  where the URL is published (default ~/.arlequin/coordinator-url;
#                              on a file system the workers' nodes see)
#   ARLEQUIN_TOKEN_FILE        the token file (default ~/.arlequin/token); yours and chmod 600, or
#                              it is refused
#   ARLEQUIN_TOKEN             the token itself, when there is no token file
#   ARLEQUIN_BIN               the arlequin binary (default: arlequin on PATH)
#   ARLEQUIN_REQUEUE_AT_TIMEOUT  1 (default): requeue this job when Slurm warns of the time limit
#
# SIGTERM (scancel, preemption, the time limit): the coordinator ends each job's batch in
# progress, flushes the store and exits 0 within some 20 s (Slurm's KillWait is usually 30 s);
# at its next start it resumes every unfinished job, bit for bit.
#
#SBATCH --job-name=arlequin-coordinator
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=2
#SBATCH --mem=2G
#SBATCH --time=7-00:00:00
#SBATCH --requeue
#SBATCH --signal=B:USR1@300
#SBATCH --open-mode=append
#SBATCH --output=arlequin-coordinator-%j.log

set -uo pipefail

me=arlequin-coordinator.sbatch
say() { printf '%s %s: %s\n' "$(date '+%Y-%m-%dT%H:%M:%S')" "$me" "$*"; }
die() {
    say "error: $*" >&2
    exit 2
}

# Refuses a token file that is missing, not a regular file, someone else's, or open to group or
# others.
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

# ---- the binary ----
bin="${ARLEQUIN_BIN:-arlequin}"
if [[ "$bin" != */* ]]; then
    bin="$(command -v "$bin")" || die "arlequin is not on PATH: set ARLEQUIN_BIN=/path/to/arlequin"
fi
[[ -x "$bin" ]] || die "$bin is not an executable"

# ---- the token ----
token_args=()
default_token_file="${HOME:-/nonexistent}/.arlequin/token"
if [[ -n "${ARLEQUIN_TOKEN_FILE:-}" ]]; then
    check_token_file "$ARLEQUIN_TOKEN_FILE"
    token_args=(--token-file "$ARLEQUIN_TOKEN_FILE")
    token_from="file $ARLEQUIN_TOKEN_FILE"
elif [[ -n "${ARLEQUIN_TOKEN:-}" ]]; then
    token_from="ARLEQUIN_TOKEN"
elif [[ -e "$default_token_file" ]]; then
    check_token_file "$default_token_file"
    token_args=(--token-file "$default_token_file")
    token_from="file $default_token_file"
else
    die "no token: put one in $default_token_file (chmod 600), or set ARLEQUIN_TOKEN_FILE or ARLEQUIN_TOKEN"
fi
if ((${#token_args[@]})); then
    unset ARLEQUIN_TOKEN ARLEQUIN_TOKEN_FILE
else
    export ARLEQUIN_TOKEN
    unset ARLEQUIN_TOKEN_FILE
fi

# ---- store, address, URL file ----
store="${ARLEQUIN_STORE:-${HOME:-/nonexistent}/arlequin/store}"
port="${ARLEQUIN_PORT:-50051}"
[[ "$port" =~ ^[0-9]+$ ]] || die "ARLEQUIN_PORT '$port' is not a port number"
listen_host="${ARLEQUIN_LISTEN_HOST:-0.0.0.0}"
advertise="${ARLEQUIN_ADVERTISE_HOST:-$(hostname -f 2>/dev/null || hostname)}"
url_file="${ARLEQUIN_COORDINATOR_FILE:-${HOME:-/nonexistent}/.arlequin/coordinator-url}"
mkdir -p "$(dirname "$store")" || die "cannot create the parent directory of the store $store"
# shellcheck disable=SC2174 # only the innermost directory (e.g. ~/.arlequin) is made private
mkdir -p -m 700 "$(dirname "$url_file")" || die "cannot create the directory of $url_file"
unset ARLEQUIN_STORE ARLEQUIN_LISTEN
case "$listen_host" in
0.0.0.0 | :: | "[::]") local_host=127.0.0.1 ;;
*) local_host="$listen_host" ;;
esac
# With `--tls-cert ... --tls-key ...` among the extra options it serves TLS only.
scheme=http
for arg in "$@"; do
    [[ "$arg" == --tls-cert || "$arg" == --tls-cert=* ]] && scheme=https
done
# Is the coordinator serving on port $1? The health check (plain HTTP/2 only), or for TLS a
# TCP connection.
serving() {
    if [[ "$scheme" == http ]]; then
        "$bin" health --addr "$local_host:$1" --timeout-ms 1000 >/dev/null 2>&1
    else
        local h="${local_host#[}"
        (exec 3<>"/dev/tcp/${h%]}/$1") 2>/dev/null
    fi
}

run_dir="$(mktemp -d "${TMPDIR:-/tmp}/arlequin-coordinator.XXXXXX")" || die "cannot make a temporary directory"
server=""
url=""
stopping=0
cleanup() {
    # Unpublishes the URL only if it is still ours (a newer coordinator may have replaced it).
    if [[ -n "$url" && -f "$url_file" && "$(head -n 1 "$url_file" 2>/dev/null)" == "$url" ]]; then
        rm -f "$url_file"
    fi
    rm -rf "$run_dir"
}
trap cleanup EXIT
on_term() {
    stopping=1
    say "SIGTERM: stopping the coordinator (it flushes the store first)"
    [[ -n "$server" ]] && kill -TERM "$server" 2>/dev/null
}
on_usr1() {
    if [[ "${ARLEQUIN_REQUEUE_AT_TIMEOUT:-1}" == 1 && -n "${SLURM_JOB_ID:-}" ]]; then
        say "time limit near: requeueing job $SLURM_JOB_ID (Slurm stops this run with SIGTERM)"
        scontrol requeue "$SLURM_JOB_ID" || say "scontrol requeue $SLURM_JOB_ID failed"
    else
        say "time limit near: the coordinator stops at the limit"
    fi
}
trap on_term TERM INT
trap on_usr1 USR1

say "job ${SLURM_JOB_ID:-none} (restart ${SLURM_RESTART_COUNT:-0}) on $(hostname): store $store, listening on $listen_host:$port, token from $token_from"
# stdout carries one line, "listening on ADDR": it gives the port when ARLEQUIN_PORT=0.
"$bin" serve --listen "$listen_host:$port" --store "$store" "${token_args[@]}" "$@" >"$run_dir/stdout" &
server=$!

# Publishes the URL once the coordinator answers its health check (the store is open).
t0=$SECONDS
published=0
while kill -0 "$server" 2>/dev/null && ((!stopping)); do
    if ((!published)); then
        bound="$(sed -n 's/^listening on .*:\([0-9][0-9]*\)$/\1/p' "$run_dir/stdout" 2>/dev/null | head -n 1)"
        if [[ -n "$bound" ]] && serving "$bound"; then
            url="$scheme://$advertise:$bound"
            printf '%s\n' "$url" >"$url_file.tmp.$$" && mv -f "$url_file.tmp.$$" "$url_file"
            say "$(head -n 1 "$run_dir/stdout"), serving after $((SECONDS - t0)) s; published $url in $url_file"
            published=1
        elif ((SECONDS - t0 > 600)); then
            say "error: the coordinator did not turn healthy within 600 s"
            kill -TERM "$server" 2>/dev/null
        fi
        sleep 0.5 &
    else
        sleep 5 &
    fi
    wait $! 2>/dev/null
done
while :; do
    wait "$server"
    rc=$?
    kill -0 "$server" 2>/dev/null || break
done
wait "$server" 2>/dev/null
last=$?
((last != 127)) && rc=$last
say "coordinator exited with status $rc"
exit "$rc"
