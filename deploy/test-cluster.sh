#!/usr/bin/env bash
# The real cluster test: builds the images, runs the docker-compose cluster, kills a worker and the coordinator mid-job, restarts and rescales it, and checks the results against the embedded engine.
#
# No step sleeps for a fixed time: each waits on a condition (runs done, a container's state, a
# line of the coordinator's log), bounded. A kill or a rescale waits until the job has done a
# given share of its budget and checks right before it that the job still runs; what it asserts
# afterwards holds at any speed (the job goes on, the coordinator drops the lost worker, the
# result equals the embedded engine's). When a slow machine lets a job end before an action has
# landed, that step says so (SKIP) and the result is still checked.
#
# Usage: deploy/test-cluster.sh        (exit 0: every step passed, or no Docker engine answers)
# Environment:
#   ARLEQUIN_BIN                 the host `arlequin` binary that submits and runs the embedded
#                                design (default: the static release binary that
#                                build-images.sh builds, under $CARGO_TARGET_DIR or target/)
#   ARLEQUIN_TEST_SKIP_BUILD     1: use the images as they are (no cargo, no docker build)
#   ARLEQUIN_TEST_WORKER_CPUS    CPU limit of each worker container (default 0.1): slows the
#                                designs down to some 15 s and 30 s so that the kills and
#                                rescales land mid-job
#   ARLEQUIN_COORDINATOR_IMAGE, ARLEQUIN_WORKER_IMAGE   image tags (as for build-images.sh)
#   ARLEQUIN_COMPOSE             the compose command (default docker-compose, else docker compose)
set -euo pipefail

if ! command -v docker >/dev/null || ! timeout 10 docker info >/dev/null 2>&1; then
    echo "cluster test skipped: no Docker engine answers"
    exit 0
fi

started=$SECONDS
deploy_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo_dir="$(cd "$deploy_dir/.." && pwd)"
project="arlequin-test-$$"
bin="${ARLEQUIN_BIN:-${CARGO_TARGET_DIR:-$repo_dir/target}/x86_64-unknown-linux-gnu/release/arlequin}"
worker_cpus="${ARLEQUIN_TEST_WORKER_CPUS:-0.1}"
health_timeout=60 # s, for the coordinator to turn healthy
job_timeout=300   # s, for a job to finish, or to do the runs a step waits for
event_timeout=60  # s, for a container to stop or restart, a worker to connect or be dropped
# The design killed through (some 15 s on 3 workers at 0.1 CPU), and the one run while the
# workers are rescaled (a larger budget: a rescale takes longer than a kill, some 10 s on a busy
# machine, where the workers, bounded by their CPU limit, hardly slow down).
budget1=2000
budget2=4500
design1=(--method chocolate --mission foraging --robots 10 --duration 20 --budget "$budget1" --seed 11)
design2=(--method chocolate --mission foraging --robots 10 --duration 20 --budget "$budget2" --seed 12)

if [[ -n "${ARLEQUIN_COMPOSE:-}" ]]; then
    read -r -a compose <<<"$ARLEQUIN_COMPOSE"
elif command -v docker-compose >/dev/null; then
    compose=(docker-compose)
else
    compose=(docker compose)
fi

tmp="$(mktemp -d "${TMPDIR:-/tmp}/arlequin-test-cluster.XXXXXX")"
step_failed=""

log() { printf '    %s\n' "$*"; }
pass() { printf 'PASS  [%3d s] %s\n' $((SECONDS - started)) "$*"; }
skip() { printf 'SKIP  [%3d s] %s\n' $((SECONDS - started)) "$*"; }
fail() {
    printf 'FAIL  [%3d s] %s\n' $((SECONDS - started)) "$*"
    step_failed="$*"
    exit 1
}

dc() { "${compose[@]}" -p "$project" -f "$deploy_dir/docker-compose.yml" -f "$tmp/limits.yml" "$@"; }

cleanup() {
    local rc=$?
    trap - EXIT INT TERM
    if [[ -f "$tmp/limits.yml" && -f "$tmp/arlequin.env" ]]; then
        if [[ $rc -ne 0 ]]; then
            echo "---- last logs of the cluster ----"
            dc logs --no-color --tail=25 2>&1 | sed 's/^/    /' || true
            echo "----------------------------------"
        fi
        dc down -v --remove-orphans -t 10 >"$tmp/down.log" 2>&1 || {
            echo "cleanup: '${compose[*]} -p $project down -v' failed:"
            cat "$tmp/down.log"
        }
    fi
    rm -rf "$tmp"
    if [[ $rc -eq 0 ]]; then
        echo "cluster test: PASS ($((SECONDS - started)) s)"
    else
        echo "cluster test: FAIL${step_failed:+ at: $step_failed} ($((SECONDS - started)) s)"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'step_failed=interrupted; exit 130' INT
trap 'step_failed=interrupted; exit 143' TERM

# ---- JSON helpers: python3, else jq ----
if command -v python3 >/dev/null; then
    # "state budget_used" of an `arlequin status JOB --json` document.
    status_fields() { python3 -c 'import json,sys; d=json.load(sys.stdin); print(d["state"], d["progress"]["budget_used"])'; }
    # The fields the designs are compared on, in a canonical form.
    design_fields() { python3 -c 'import json,sys; d=json.load(sys.stdin); print(json.dumps({k: d[k] for k in ("best", "best_race_mean", "elites", "budget_used")}, sort_keys=True))'; }
elif command -v jq >/dev/null; then
    status_fields() { jq -r '"\(.state) \(.progress.budget_used)"'; }
    design_fields() { jq -S -c '{best, best_race_mean, elites, budget_used}'; }
else
    echo "cluster test: needs python3 or jq to read JSON" >&2
    exit 1
fi

free_port() {
    if command -v python3 >/dev/null; then
        python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
    else
        local p
        for _ in $(seq 100); do
            p=$((20000 + RANDOM % 40000))
            if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
                echo "$p"
                return
            fi
        done
        return 1
    fi
}

# Running containers of a service of this project.
containers() {
    docker ps -q --filter "label=com.docker.compose.project=$project" \
        --filter "label=com.docker.compose.service=$1"
}

health_of() { docker inspect -f '{{if .State.Health}}{{.State.Health.Status}}{{else}}none{{end}}' "$1" 2>/dev/null || echo gone; }

# Waits until the coordinator container is healthy; prints the seconds it took.
wait_healthy() {
    local cid t0=$SECONDS
    while ((SECONDS - t0 < health_timeout)); do
        cid="$(containers coordinator)"
        if [[ -n "$cid" && "$(health_of "$cid")" == healthy ]]; then
            echo "$((SECONDS - t0))"
            return 0
        fi
        sleep 0.5
    done
    return 1
}

cli() { ARLEQUIN_TOKEN="$token" "$bin" "$@" --coordinator "$url"; }

# "state budget_used" of a job, or "unreachable 0" while the coordinator does not answer.
job_status() {
    local json
    if json="$(cli status "$1" --json 2>/dev/null)"; then
        status_fields <<<"$json"
    else
        echo "unreachable 0"
    fi
}

# "state budget_used" of a job, waiting (at most $event_timeout s) while the coordinator does
# not answer.
job_status_now() {
    local t0=$SECONDS state used
    while :; do
        read -r state used < <(job_status "$1")
        if [[ "$state" != unreachable ]] || ((SECONDS - t0 >= event_timeout)); then
            echo "$state $used"
            return 0
        fi
        sleep 0.2
    done
}

# Waits until job $1 has used at least $2 runs (or ended); prints "state budget_used".
wait_runs() {
    local job=$1 runs=$2 t0=$SECONDS state used=0
    while ((SECONDS - t0 < job_timeout)); do
        read -r state used < <(job_status "$job")
        if [[ "$state" != running && "$state" != unreachable ]] || ((used >= runs)); then
            echo "$state $used"
            return 0
        fi
        sleep 0.1
    done
    echo "timeout $used"
}

# Waits until job $1 ends; prints its final state.
wait_end() {
    local job=$1 t0=$SECONDS state used
    while ((SECONDS - t0 < job_timeout)); do
        read -r state used < <(job_status "$job")
        case "$state" in
        finished | failed | cancelled)
            echo "$state"
            return 0
            ;;
        esac
        sleep 0.5
    done
    echo "timeout"
}

# Waits until container $1 has stopped (at most $event_timeout s).
wait_stopped() {
    local t0=$SECONDS
    until [[ "$(docker inspect -f '{{.State.Running}}' "$1" 2>/dev/null || echo gone)" != true ]]; do
        ((SECONDS - t0 < event_timeout)) || return 1
        sleep 0.2
    done
}

# The number of lines of the coordinator's log (both lives of its container) matching $1.
log_count() { { docker logs "$coordinator" 2>&1 || true; } | grep -c -e "$1" || true; }

# Waits until the coordinator's log has at least $2 lines matching $1 (at most
# $event_timeout s); prints the count.
wait_log() {
    local t0=$SECONDS n
    while :; do
        n="$(log_count "$1")"
        if ((n >= $2)); then
            echo "$n"
            return 0
        fi
        if ((SECONDS - t0 >= event_timeout)); then
            echo "$n"
            return 1
        fi
        sleep 0.5
    done
}

# The coordinator's "worker dropped" lines of the worker in container $1 (named after the
# container's hostname, its short id, and its pid).
dropped_pattern() { echo "worker dropped.* name=${1:0:12}-[0-9]* "; }
# Waits (at most $event_timeout s) until the coordinator has dropped the worker in container $1
# once more than the $2 (default 0) times its log showed before; prints how many runs it
# re-queued then.
wait_dropped() {
    local t0=$SECONDS lines
    while :; do
        lines="$({ docker logs "$coordinator" 2>&1 || true; } | grep -e "$(dropped_pattern "$1")" || true)"
        if (($(grep -c . <<<"$lines" || true) > ${2:-0})); then
            tail -1 <<<"$lines" | sed -n 's/.* requeued=\([0-9]*\).*/\1/p'
            return 0
        fi
        ((SECONDS - t0 < event_timeout)) || return 1
        sleep 0.5
    done
}

# ---- the test cluster's settings (first, so that the cleanup can always run `down -v`) ----
token="$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')"
printf 'ARLEQUIN_TOKEN=%s\n' "$token" >"$tmp/arlequin.env"
# The resource limits documented in docker-compose.yml, applied for real; the workers' CPU limit
# stretches the designs so that the kills and rescales below happen while they run.
cat >"$tmp/limits.yml" <<EOF
# Resource limits of the test cluster (written by deploy/test-cluster.sh).
version: "2.4"
services:
  coordinator:
    cpus: 1.0
    mem_limit: 512m
  worker:
    cpus: $worker_cpus
    mem_limit: 256m
EOF
export ARLEQUIN_BIND=127.0.0.1 ARLEQUIN_ENV_FILE="$tmp/arlequin.env"

# ---- step 0: tools and images ----
if [[ "${ARLEQUIN_TEST_SKIP_BUILD:-0}" != 1 ]]; then
    if ! "$deploy_dir/build-images.sh" >"$tmp/build.log" 2>&1; then
        sed 's/^/    /' "$tmp/build.log" | tail -40
        fail "build the binaries and images (deploy/build-images.sh)"
    fi
    pass "images built: $(docker image ls --format '{{.Repository}}:{{.Tag}} {{.Size}}' |
        grep -F -e "${ARLEQUIN_COORDINATOR_IMAGE:-arlequin-coordinator:local}" -e "${ARLEQUIN_WORKER_IMAGE:-arlequin-worker:local}" |
        tr '\n' ' ' || true)"
fi
[[ -x "$bin" ]] || fail "host binary: $bin is missing (set ARLEQUIN_BIN)"

# Reference designs from the embedded engine on the host (no store, no assessment).
"$bin" design "${design1[@]}" --assess 0 --json >"$tmp/embedded1.json" 2>"$tmp/embedded1.err" ||
    fail "embedded design of job 1: $(tail -3 "$tmp/embedded1.err")"
"$bin" design "${design2[@]}" --assess 0 --json >"$tmp/embedded2.json" 2>"$tmp/embedded2.err" ||
    fail "embedded design of job 2: $(tail -3 "$tmp/embedded2.err")"
pass "embedded reference designs computed on the host"

# ---- step 1: the cluster ----
port="$(free_port)" || fail "find a free host port"
url="http://127.0.0.1:$port"
export ARLEQUIN_PORT="$port"
log "project $project, coordinator at $url, worker CPU limit $worker_cpus"

dc config -q || fail "docker-compose config"
dc up -d --scale worker=3 >"$tmp/up.log" 2>&1 || {
    sed 's/^/    /' "$tmp/up.log"
    fail "up -d --scale worker=3"
}
secs="$(wait_healthy)" || fail "coordinator healthy within ${health_timeout} s"
coordinator="$(containers coordinator)"
mapfile -t workers < <(containers worker)
((${#workers[@]} == 3)) || fail "3 workers running (found ${#workers[@]})"
pass "cluster up: coordinator healthy after ${secs} s, ${#workers[@]} workers running"

ARLEQUIN_TOKEN=wrong "$bin" status --coordinator "$url" >/dev/null 2>&1 &&
    fail "a wrong token is refused"
pass "a wrong token is refused"

# ---- step 2: a design through a worker crash and a coordinator crash ----
job1="$(cli submit "${design1[@]}")" || fail "submit job 1"
log "job 1 = $job1"

# A worker killed at a quarter of the budget: mid-job if the job still runs after the kill. (The
# calls between a check that the job runs and the next kill are kept few: on a busy machine,
# each takes seconds while the workers go on.)
read -r state used < <(wait_runs "$job1" $((budget1 / 4)))
case "$state" in
running)
    victim="${workers[0]}"
    drops="$(log_count "$(dropped_pattern "$victim")")"
    docker kill "$victim" >/dev/null || fail "docker kill a worker"
    read -r state_after used_after < <(job_status_now "$job1")
    requeued="$(wait_dropped "$victim" "$drops")" ||
        fail "the coordinator drops the killed worker ${victim:0:12} within ${event_timeout} s"
    if [[ "$state_after" == running ]]; then
        pass "worker ${victim:0:12} killed mid-job at $used/$budget1 runs: the coordinator dropped it, re-queueing ${requeued:-?} runs in flight (job 1 running at $used_after)"
    else
        skip "worker kill mid-job: job 1 $state_after before the kill landed (the coordinator dropped the worker)"
    fi
    ;;
finished) skip "worker kill mid-job: job 1 finished before a quarter of its budget was seen" ;;
*) fail "job 1 runs up to a quarter of its budget (state $state, $used runs)" ;;
esac

# The coordinator killed at half the budget, then started again: a kill mid-job if the restarted
# coordinator resumes the job from its store. Reaching half the budget shows that the two other
# workers carried the job on after the worker kill.
resumes="$(log_count "resuming job=$job1\b")"
read -r state used < <(wait_runs "$job1" $((budget1 / 2)))
case "$state" in
running | finished)
    docker kill "$coordinator" >/dev/null || fail "docker kill the coordinator"
    killed_at=$used
    wait_stopped "$coordinator" || fail "the killed coordinator stops within ${event_timeout} s"
    docker start "$coordinator" >/dev/null || fail "docker start the coordinator"
    secs="$(wait_healthy)" || fail "coordinator healthy again within ${health_timeout} s"
    read -r state used < <(job_status_now "$job1")
    [[ "$state" == running || "$state" == finished ]] ||
        fail "job 1 resumed after the coordinator restart (state $state)"
    # What the restarted coordinator found in its store (for the record only).
    stored="$(docker logs "$coordinator" 2>&1 | grep 'store opened' | tail -1 | sed -n 's/.*evaluations=\([0-9]*\).*/\1/p' || true)"
    if [[ "$state" == running ]] || (($(log_count "resuming job=$job1\b") > resumes)); then
        pass "coordinator killed mid-job at $killed_at/$budget1 runs, restarted: it resumed job 1 from its store (${stored:-?} evaluations), healthy after ${secs} s, job 1 $state at $used runs"
    else
        skip "coordinator kill mid-job: job 1 finished before the kill landed (seen running at $killed_at runs; restarted, healthy after ${secs} s, nothing to resume)"
    fi
    ;;
*) fail "job 1 goes on up to half its budget (state $state, $used runs)" ;;
esac

state="$(wait_end "$job1")"
[[ "$state" == finished ]] || fail "job 1 finished within ${job_timeout} s (state $state)"
pass "job 1 finished with $(containers worker | wc -l) workers left"

cli result "$job1" --json >"$tmp/result1.json" || fail "result of job 1"
design_fields <"$tmp/result1.json" >"$tmp/result1.fields"
design_fields <"$tmp/embedded1.json" >"$tmp/embedded1.fields"
if ! cmp -s "$tmp/result1.fields" "$tmp/embedded1.fields"; then
    diff <(tr ',' '\n' <"$tmp/embedded1.fields") <(tr ',' '\n' <"$tmp/result1.fields") | head -20 | sed 's/^/    /'
    fail "job 1's result equals the embedded design (best, best_race_mean, elites, budget_used)"
fi
pass "job 1's result equals the embedded design (best, best_race_mean, elites, budget_used)"

# ---- step 3: down (volume kept) and up again ----
dc down -t 20 >"$tmp/down1.log" 2>&1 || {
    sed 's/^/    /' "$tmp/down1.log"
    fail "down"
}
[[ -z "$(containers coordinator)$(containers worker)" ]] || fail "down removed the containers"
dc up -d --scale worker=3 >"$tmp/up2.log" 2>&1 || {
    sed 's/^/    /' "$tmp/up2.log"
    fail "up -d after down"
}
secs="$(wait_healthy)" || fail "coordinator healthy after down and up within ${health_timeout} s"
coordinator="$(containers coordinator)"
read -r state used < <(job_status_now "$job1")
[[ "$state" == finished ]] || fail "job 1 still finished after down and up (state $state)"
cli result "$job1" --json >"$tmp/result1b.json" || fail "result of job 1 after down and up"
design_fields <"$tmp/result1b.json" | cmp -s - "$tmp/result1.fields" ||
    fail "job 1's result unchanged after down and up"
pass "after down and up (healthy after ${secs} s): job 1 finished, its result unchanged"

# ---- step 4: rescaling while a design runs ----
# Down to 1 worker, a crash of that worker, back to 3 workers: each is mid-job if the job still
# runs once it is done, and the job must then go on with the workers left (or finish). The job
# ends before an action has landed only on a machine so slow that the action takes longer than
# what is left of the job: then that check is a SKIP, and the result is still checked.
step=$((budget2 / 50)) # runs that show that the job goes on
connected="$(wait_log 'worker connected' 3)" || fail "the 3 workers connect to the coordinator (found $connected)"
job2="$(cli submit "${design2[@]}")" || fail "submit job 2"
log "job 2 = $job2"
read -r state used < <(wait_runs "$job2" $((budget2 / 20)))
[[ "$state" == running || "$state" == finished ]] ||
    fail "job 2 runs up to a twentieth of its budget (state $state, $used runs)"
mapfile -t before < <(containers worker)
t0=$SECONDS
dc up -d --scale worker=1 >"$tmp/scale1.log" 2>&1 || {
    sed 's/^/    /' "$tmp/scale1.log"
    fail "up -d --scale worker=1"
}
took=$((SECONDS - t0))
mapfile -t after < <(containers worker)
((${#after[@]} == 1)) || fail "1 worker after --scale worker=1 (found ${#after[@]})"
read -r state_after used_after < <(job_status_now "$job2")
requeued=0
for w in "${before[@]}"; do
    [[ "$w" == "${after[0]}" ]] && continue
    n="$(wait_dropped "$w")" || fail "the coordinator drops the removed worker ${w:0:12} within ${event_timeout} s"
    requeued=$((requeued + ${n:-0}))
done
if [[ "$state" == running && "$state_after" == running ]]; then
    read -r state used2 < <(wait_runs "$job2" $((used_after + step)))
    [[ "$state" == running || "$state" == finished ]] ||
        fail "job 2 goes on with 1 worker (state $state, $used2 runs)"
    pass "scaled to 1 worker mid-job from $used/$budget2 runs (in ${took} s, ${requeued} runs in flight re-queued): job 2 went on with 1 worker from $used_after to $used2 runs"
else
    pass "scaled to 1 worker (in ${took} s, ${requeued} runs in flight re-queued)"
    skip "scale-down mid-job: job 2 $state_after at $used_after runs once the scale-down was done"
fi

# A crash of the last worker that is not a `docker kill` (which Docker counts as a manual stop):
# the restart policy brings it back, it connects again and carries the job on. Needs the right
# to signal the container's process from here.
victim="${after[0]}"
pid="$(docker inspect -f '{{.State.Pid}}' "$victim")"
restarts="$(docker inspect -f '{{.RestartCount}}' "$victim")"
connected="$(log_count 'worker connected')"
drops="$(log_count "$(dropped_pattern "$victim")")"
read -r state used < <(job_status_now "$job2")
if kill -KILL "$pid" 2>/dev/null; then
    read -r state_after used_after < <(job_status_now "$job2")
    t0=$SECONDS
    until [[ "$(docker inspect -f '{{.RestartCount}} {{.State.Running}}' "$victim")" == "$((restarts + 1)) true" ]]; do
        ((SECONDS - t0 < event_timeout)) ||
            fail "restart: unless-stopped brings a crashed worker back within ${event_timeout} s"
        sleep 0.2
    done
    requeued="$(wait_dropped "$victim" "$drops")" ||
        fail "the coordinator drops the crashed worker ${victim:0:12} within ${event_timeout} s"
    wait_log 'worker connected' $((connected + 1)) >/dev/null ||
        fail "the restarted worker connects to the coordinator within ${event_timeout} s"
    if [[ "$state" == running && "$state_after" == running ]]; then
        read -r state used2 < <(wait_runs "$job2" $((used_after + step)))
        [[ "$state" == running || "$state" == finished ]] ||
            fail "job 2 goes on with the restarted worker (state $state, $used2 runs)"
        pass "crashed the last worker ${victim:0:12} mid-job at $used/$budget2 runs (kill -9 of its process, ${requeued:-?} runs in flight re-queued): restarted by the restart policy, connected again, job 2 went on from $used_after to $used2 runs"
    else
        pass "crashed the last worker ${victim:0:12} (kill -9 of its process): restarted by the restart policy, connected again"
        skip "worker crash mid-job: job 2 $state_after at $used_after runs when the crash landed"
    fi
else
    skip "crash of a worker's process: no permission to signal pid $pid"
fi

read -r state used < <(job_status_now "$job2")
connected="$(log_count 'worker connected')"
t0=$SECONDS
dc up -d --scale worker=3 >"$tmp/scale3.log" 2>&1 || {
    sed 's/^/    /' "$tmp/scale3.log"
    fail "up -d --scale worker=3"
}
took=$((SECONDS - t0))
n="$(containers worker | wc -l)"
((n == 3)) || fail "3 workers after --scale worker=3 (found $n)"
wait_log 'worker connected' $((connected + 2)) >/dev/null ||
    fail "the 2 new workers connect to the coordinator within ${event_timeout} s"
read -r state_after used_after < <(job_status_now "$job2")
if [[ "$state" == running && "$state_after" == running ]]; then
    read -r state used2 < <(wait_runs "$job2" $((used_after + step)))
    [[ "$state" == running || "$state" == finished ]] ||
        fail "job 2 goes on with 3 workers (state $state, $used2 runs)"
    pass "scaled back to 3 workers mid-job from $used/$budget2 runs (in ${took} s), the 2 new ones connected: job 2 went on with 3 workers from $used_after to $used2 runs"
else
    pass "scaled back to 3 workers (in ${took} s), the 2 new ones connected"
    skip "scale-up mid-job: job 2 $state_after at $used_after runs once the new workers connected"
fi

state="$(wait_end "$job2")"
[[ "$state" == finished ]] || fail "job 2 finished within ${job_timeout} s (state $state)"
cli result "$job2" --json | design_fields >"$tmp/result2.fields" || fail "result of job 2"
design_fields <"$tmp/embedded2.json" | cmp -s - "$tmp/result2.fields" ||
    fail "job 2's result equals the embedded design"
pass "job 2 finished; its result equals the embedded design"
