#!/usr/bin/env bash
# The real Docker Swarm test: deploys deploy/swarm/stack.yml on this machine's engine (a one-node
# swarm made for the test, on 127.0.0.1, unless the engine already manages one), runs a Chocolate
# design through it while a worker's container is killed (and rescheduled), the workers are
# scaled 3 -> 1 -> 4 and the coordinator is replaced by a rolling update (its store volume kept),
# checks the result against the embedded engine, and removes everything it made.
#
# Usage: deploy/swarm/test-swarm.sh
#   exit 0: every step passed, or no Docker engine answers / no swarm can be used (then the single
#   line "swarm test skipped: <reason>"); 1: a step failed.
# Environment:
#   ARLEQUIN_BIN                 the host `arlequin` (default: the static release binary that
#                                deploy/build-images.sh builds, under $CARGO_TARGET_DIR or target/)
#   ARLEQUIN_TEST_SKIP_BUILD     1: use the images as they are (no cargo, no docker build)
#   ARLEQUIN_TEST_WORKER_CPUS    CPU limit of each worker (default 0.1): stretches the design to
#                                some 30 s so that the kill, the scaling and the update land mid-job
#   ARLEQUIN_COORDINATOR_IMAGE, ARLEQUIN_WORKER_IMAGE   image tags (as for build-images.sh)
set -euo pipefail

skip() {
    echo "swarm test skipped: $*"
    exit 0
}
if ! command -v docker >/dev/null || ! timeout 10 docker info >/dev/null 2>&1; then
    skip "no Docker engine answers"
fi
command -v python3 >/dev/null || command -v jq >/dev/null || skip "needs python3 or jq to read JSON"
swarm_state="$(timeout 10 docker info --format '{{.Swarm.LocalNodeState}}' 2>/dev/null || echo unknown)"
case "$swarm_state" in
inactive) ;;
active)
    [[ "$(timeout 10 docker info --format '{{.Swarm.ControlAvailable}}')" == true ]] ||
        skip "the engine is a worker node of a swarm, not a manager: stacks cannot be deployed from here"
    ;;
*) skip "the engine's swarm state is '$swarm_state'" ;;
esac

started=$SECONDS
swarm_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
deploy_dir="$(cd "$swarm_dir/.." && pwd)"
repo_dir="$(cd "$deploy_dir/.." && pwd)"
bin="${ARLEQUIN_BIN:-${CARGO_TARGET_DIR:-$repo_dir/target}/x86_64-unknown-linux-gnu/release/arlequin}"
stack="arlequin-swarm-test-$$"
secret="$stack-token"
health_timeout=90 # s, for the coordinator to serve (a task start, then the health check)
task_timeout=60   # s, for the swarm to converge after a kill, an update or a scale
job_timeout=300   # s, for the design to finish
# 60-s runs: with workers of 0.1 CPU the design lasts some 30 s, so that the kill, the rescaling
# and the update below land while it runs (the update last: the new coordinator finds the runs
# already recorded and catches up at once).
design=(--method chocolate --mission foraging --robots 10 --duration 60 --budget 1500 --seed 11)
budget=1500
export ARLEQUIN_WORKER_CPUS="${ARLEQUIN_TEST_WORKER_CPUS:-0.1}" ARLEQUIN_WORKERS=3
export ARLEQUIN_TOKEN_SECRET="$secret"
unset ARLEQUIN_TOKEN ARLEQUIN_TOKEN_FILE ARLEQUIN_COORDINATOR

tmp="$(mktemp -d "${TMPDIR:-/tmp}/arlequin-test-swarm.XXXXXX")"
step_failed=""
we_made_swarm=0
had_gwbridge=1
label_added=0
node=""
log() { printf '    %s\n' "$*"; }
pass() { printf 'PASS  [%3d s] %s\n' $((SECONDS - started)) "$*"; }
fail() {
    printf 'FAIL  [%3d s] %s\n' $((SECONDS - started)) "$*"
    step_failed="$*"
    exit 1
}

stack_containers() { docker ps -aq --filter "label=com.docker.stack.namespace=$stack" 2>/dev/null; }
# Running containers of a service of the stack.
running() { docker ps -q --filter "label=com.docker.swarm.service.name=${stack}_$1" --filter status=running; }

cleanup() {
    local rc=$? i
    trap - EXIT INT TERM
    if [[ $rc -ne 0 ]] && docker service inspect "${stack}_coordinator" >/dev/null 2>&1; then
        echo "---- last logs and tasks of the stack ----"
        docker stack ps "$stack" --no-trunc --format '{{.Name}} {{.CurrentState}} {{.Error}}' 2>&1 | head -n 20 | sed 's/^/    /'
        for s in coordinator worker; do
            docker service logs --no-task-ids --tail 15 "${stack}_$s" 2>&1 | sed 's/^/    /'
        done
        echo "------------------------------------------"
    fi
    if docker stack ls --format '{{.Name}}' 2>/dev/null | grep -qx "$stack"; then
        docker stack rm "$stack" >/dev/null 2>&1 || true
    fi
    # `stack rm` returns at once; the containers, then the network, go in the background.
    for ((i = 0; i < 120; i++)); do
        [[ -z "$(stack_containers)" ]] && break
        sleep 0.5
    done
    # A first `stack rm` can fail on a network still in use by a stopping task, and leave it
    # (with no service, so `stack ls` no longer lists the stack): run it again.
    if [[ -n "$(docker network ls -q --filter "name=^${stack}_" 2>/dev/null)" ]]; then
        docker stack rm "$stack" >/dev/null 2>&1 || echo "cleanup: docker stack rm $stack failed"
    fi
    for ((i = 0; i < 60; i++)); do
        [[ -z "$(docker volume ls -q --filter "name=^${stack}_")" ]] && break
        docker volume ls -q --filter "name=^${stack}_" | xargs -r docker volume rm >/dev/null 2>&1 || sleep 0.5
    done
    [[ -z "$(docker volume ls -q --filter "name=^${stack}_")" ]] || echo "cleanup: volumes of $stack are left: $(docker volume ls -q --filter "name=^${stack}_" | tr '\n' ' ')"
    for ((i = 0; i < 60; i++)); do
        [[ -z "$(docker network ls -q --filter "name=^${stack}_")" ]] && break
        sleep 0.5
    done
    if docker secret inspect "$secret" >/dev/null 2>&1; then
        docker secret rm "$secret" >/dev/null 2>&1 || echo "cleanup: docker secret rm $secret failed"
    fi
    if ((label_added)); then
        docker node update --label-rm arlequin.store "$node" >/dev/null 2>&1 || echo "cleanup: the label arlequin.store of node $node is left"
    fi
    if ((we_made_swarm)); then
        docker swarm leave --force >/dev/null 2>&1 || echo "cleanup: docker swarm leave --force failed"
        # `swarm init` also made the bridge of the overlay networks, which `leave` keeps.
        if ((!had_gwbridge)) && docker network inspect docker_gwbridge >/dev/null 2>&1; then
            docker network rm docker_gwbridge >/dev/null 2>&1 || echo "cleanup: docker network rm docker_gwbridge failed"
        fi
    fi
    rm -rf "$tmp"
    if [[ $rc -eq 0 ]]; then
        echo "swarm test: PASS ($((SECONDS - started)) s)"
    else
        echo "swarm test: FAIL${step_failed:+ at: $step_failed} ($((SECONDS - started)) s)"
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
# Waits (bounded) until command "$@" succeeds; $1 is the timeout in seconds, $2 a description.
wait_for() {
    local limit=$1 what=$2 t0=$SECONDS
    shift 2
    until "$@"; do
        ((SECONDS - t0 < limit)) || fail "$what (within $limit s)"
        sleep 0.25
    done
}

# ---- step 0: the swarm (a skip, if any, comes before any other output) ----
had_gwbridge=1
if [[ "$swarm_state" == inactive ]]; then
    docker network inspect docker_gwbridge >/dev/null 2>&1 || had_gwbridge=0
    # A one-node swarm, its management port on the loopback interface only.
    if ! timeout 60 docker swarm init --advertise-addr 127.0.0.1 --listen-addr 127.0.0.1:2377 >"$tmp/init.log" 2>&1; then
        # Nothing of ours exists yet: a swarm that cannot start here is a skip, not a failure.
        reason="$(tail -n 1 "$tmp/init.log")"
        docker swarm leave --force >/dev/null 2>&1 || true
        if ((!had_gwbridge)); then docker network rm docker_gwbridge >/dev/null 2>&1 || true; fi
        rm -rf "$tmp"
        trap - EXIT
        skip "docker swarm init failed: $reason"
    fi
    we_made_swarm=1
    swarm_note="one-node swarm made for the test (advertised on 127.0.0.1), left at the end"
else
    swarm_note="the engine's existing swarm (a manager), kept"
fi
node="$(docker info --format '{{.Swarm.NodeID}}')"
label="$(docker node inspect -f '{{index .Spec.Labels "arlequin.store"}}' "$node" 2>/dev/null || true)"
if [[ -z "$label" ]]; then
    docker node update --label-add arlequin.store=true "$node" >/dev/null || fail "label node $node arlequin.store=true"
    label=true
    label_added=1
fi
export ARLEQUIN_STORE_LABEL="$label"

# ---- step 1: images, host binary, reference design ----
if [[ "${ARLEQUIN_TEST_SKIP_BUILD:-0}" != 1 ]]; then
    # The same build as deploy/test-cluster.sh: cargo and docker have nothing to do when it ran.
    if ! nice -n 10 "$deploy_dir/build-images.sh" >"$tmp/build.log" 2>&1; then
        sed 's/^/    /' "$tmp/build.log" | tail -n 40
        fail "build the binaries and images (deploy/build-images.sh)"
    fi
fi
coordinator_image="${ARLEQUIN_COORDINATOR_IMAGE:-arlequin-coordinator:local}"
worker_image="${ARLEQUIN_WORKER_IMAGE:-arlequin-worker:local}"
docker image inspect "$coordinator_image" "$worker_image" >/dev/null 2>&1 ||
    fail "images $coordinator_image and $worker_image exist (deploy/build-images.sh)"
[[ -x "$bin" ]] || fail "host binary: $bin is missing (set ARLEQUIN_BIN)"
TMPDIR="$tmp" "$bin" design "${design[@]}" --assess 0 --json >"$tmp/embedded.json" 2>"$tmp/embedded.err" ||
    fail "embedded design: $(tail -n 3 "$tmp/embedded.err")"
pass "images $coordinator_image and $worker_image, embedded reference design computed on the host"

pass "swarm: $swarm_note; node ${node:0:12} labelled arlequin.store=$label"

# ---- step 2: the secret and the stack ----
token="$(od -An -tx1 -N24 /dev/urandom | tr -d ' \n')"
printf '%s' "$token" | docker secret create "$secret" - >/dev/null || fail "docker secret create $secret"
port="$(free_port)"
export ARLEQUIN_PORT="$port"
url="http://127.0.0.1:$port"
# In a swarm of several nodes the locally built images exist only here: keep the test's tasks on
# this node (the stack file itself has no such constraint on the workers).
cat >"$tmp/this-node.yml" <<EOF
# Written by deploy/swarm/test-swarm.sh: every task on this node, where the images are.
version: "3.8"
services:
  worker:
    deploy:
      placement:
        constraints:
          - node.id == $node
EOF
if ((!we_made_swarm)); then
    # Another node may carry the store label too: the test's coordinator stays here as well.
    cat >>"$tmp/this-node.yml" <<EOF
  coordinator:
    deploy:
      placement:
        constraints:
          - node.labels.arlequin.store == $label
          - node.id == $node
EOF
fi
docker stack deploy -c "$swarm_dir/stack.yml" -c "$tmp/this-node.yml" "$stack" >"$tmp/deploy.log" 2>&1 || {
    sed 's/^/    /' "$tmp/deploy.log"
    fail "docker stack deploy"
}
healthy() { "$bin" health --addr "127.0.0.1:$port" --timeout-ms 1000 >/dev/null 2>&1; }
wait_for "$health_timeout" "the coordinator serves on 127.0.0.1:$port" healthy
three_workers() { [[ "$(running worker | wc -l)" -eq 3 ]]; }
wait_for "$task_timeout" "3 worker tasks run" three_workers
# Every worker connected (the coordinator logs each session).
connected() { (($(docker service logs "${stack}_coordinator" 2>&1 | grep -c 'worker connected') >= $1)); }
wait_for "$task_timeout" "3 workers connected to the coordinator" connected 3
coordinator_cid="$(running coordinator)"
cli() { ARLEQUIN_TOKEN="$token" "$bin" "$@" --coordinator "$url"; }
ARLEQUIN_TOKEN=wrong "$bin" status --coordinator "$url" >/dev/null 2>&1 && fail "a wrong token is refused"
cli status >/dev/null || fail "the secret's token is accepted"
limits="$(docker service inspect -f '{{.Spec.TaskTemplate.Resources.Limits.NanoCPUs}} {{.Spec.TaskTemplate.Resources.Limits.MemoryBytes}}' "${stack}_worker")"
pass "stack $stack deployed: coordinator serving on $url, 3 workers connected (limits NanoCPUs/MemoryBytes $limits); the secret's token is accepted, a wrong one refused"

# ---- step 3: a design through a worker kill, rescaling and a coordinator update ----
job_status() {
    local json
    if json="$(cli status "$1" --json 2>/dev/null)"; then status_fields <<<"$json"; else echo "unreachable 0"; fi
}
wait_runs() {
    local runs=$1 t0=$SECONDS state used=0
    while ((SECONDS - t0 < job_timeout)); do
        read -r state used < <(job_status "$job")
        if [[ "$state" != running && "$state" != queued && "$state" != unreachable ]] || ((used >= runs)); then
            echo "$state $used"
            return 0
        fi
        sleep 0.1
    done
    echo "timeout $used"
}
job="$(cli submit "${design[@]}")" || fail "arlequin submit"
log "job $job: ${design[*]}, workers limited to $ARLEQUIN_WORKER_CPUS CPU"

read -r state used < <(wait_runs $((budget / 5)))
[[ "$state" == running ]] || fail "the design runs at a fifth of its budget (state $state, $used runs)"
victim="$(running worker | head -n 1)"
docker kill "$victim" >/dev/null || fail "docker kill a worker's container"
rescheduled() {
    local now
    now="$(running worker)"
    [[ "$(wc -l <<<"$now")" -eq 3 ]] && ! grep -q "^$victim" <<<"$now"
}
wait_for "$task_timeout" "the swarm replaces the killed worker (3 running, none of them the killed one)" rescheduled
failed_task="$(docker service ps "${stack}_worker" --no-trunc --format '{{.CurrentState}} {{.Error}}' | grep -c 'non-zero exit (137)' || true)"
((failed_task >= 1)) || fail "the killed task is recorded as failed (exit 137)"
read -r state_now used_now < <(job_status "$job")
pass "worker ${victim:0:12} killed at $used/$budget runs: its task failed (exit 137) and a new task replaced it (design $state_now at $used_now)"

read -r state used < <(wait_runs $((budget * 2 / 5)))
[[ "$state" == running ]] || fail "the design runs at two fifths of its budget (state $state, $used runs)"
docker service scale --detach "${stack}_worker=1" >/dev/null 2>&1 || fail "docker service scale worker=1"
one_worker() { [[ "$(running worker | wc -l)" -eq 1 ]]; }
wait_for "$task_timeout" "1 worker task left" one_worker
read -r state used < <(job_status "$job")
[[ "$state" == running ]] || fail "the design still runs with 1 worker (state $state)"
docker service scale --detach "${stack}_worker=4" >/dev/null 2>&1 || fail "docker service scale worker=4"
four_workers() { [[ "$(running worker | wc -l)" -eq 4 ]]; }
wait_for "$task_timeout" "4 worker tasks run" four_workers
read -r state_now used_now < <(job_status "$job")
pass "workers scaled to 1 (design running at $used/$budget runs) and up to 4 (design $state_now at $used_now)"

read -r state used < <(wait_runs $((budget * 3 / 5)))
[[ "$state" == running ]] || fail "the design runs at three fifths of its budget (state $state, $used runs)"
docker service update --detach --force "${stack}_coordinator" >/dev/null 2>&1 || fail "docker service update --force the coordinator"
replaced() {
    local now
    now="$(running coordinator)"
    [[ -n "$now" && "$now" != "$coordinator_cid" ]] && healthy
}
wait_for "$health_timeout" "the updated coordinator task serves" replaced
new_cid="$(running coordinator)"
stored="$(docker logs "$new_cid" 2>&1 | sed -n 's/.*store opened.*evaluations=\([0-9]*\).*/\1/p' | head -n 1)"
((${stored:-0} > 0)) || fail "the new coordinator task reopened the store volume with the evaluations (found ${stored:-none})"
read -r state_now used_now < <(job_status "$job")
[[ "$state_now" == running || "$state_now" == finished ]] || fail "the design resumed after the update (state $state_now)"
pass "coordinator replaced by a rolling update (stop-first) at $used/$budget runs: new task ${new_cid:0:12} reopened the store volume ($stored evaluations), design $state_now at $used_now"

t0=$SECONDS
until read -r state used < <(job_status "$job") && [[ "$state" == finished || "$state" == failed || "$state" == cancelled ]]; do
    ((SECONDS - t0 < job_timeout)) || fail "the design finishes within $job_timeout s (state $state, $used runs)"
    sleep 0.5
done
[[ "$state" == finished ]] || fail "the design finished (state $state)"
cli result "$job" --json >"$tmp/result.json" || fail "arlequin result $job --json"
design_fields <"$tmp/result.json" >"$tmp/result.fields"
design_fields <"$tmp/embedded.json" >"$tmp/embedded.fields"
if ! cmp -s "$tmp/result.fields" "$tmp/embedded.fields"; then
    diff <(tr ',' '\n' <"$tmp/embedded.fields") <(tr ',' '\n' <"$tmp/result.fields") | head -n 20 | sed 's/^/    /'
    fail "the result equals the embedded design (best, best_race_mean, elites, budget_used)"
fi
pass "design finished; its result equals the embedded design (best, best_race_mean, elites, budget_used: $used runs)"

# ---- step 4: removal, checked (the cleanup does it again whatever happens) ----
# `docker stack rm` removes the services, then the network; the network removal can race the
# tasks still stopping ("network ... is in use by task"), and it then exits non-zero with the
# services already gone. Docker's own remedy is to run it again once the tasks have stopped, so
# a failure counts only if it persists after the containers are gone.
stack_rm_err="$tmp/stack-rm.err"
docker stack rm "$stack" >/dev/null 2>"$stack_rm_err" || true
gone() { [[ -z "$(stack_containers)" ]]; }
wait_for "$task_timeout" "the stack's containers are gone" gone
# The services go first, so `docker stack ls` no longer lists a stack whose network is left;
# what is left is told by the network itself.
stack_removed() {
    [[ -z "$(docker network ls -q --filter "name=^${stack}_")" ]] && return 0
    docker stack rm "$stack" >/dev/null 2>"$stack_rm_err" || { sleep 1; return 1; }
    return 0
}
wait_for 30 "docker stack rm succeeds once the tasks have stopped (first error: $(tr '\n' ' ' <"$stack_rm_err"))" stack_removed
volume_removed() { docker volume rm "${stack}_store" >/dev/null 2>&1 || [[ -z "$(docker volume ls -q --filter "name=^${stack}_store$")" ]]; }
wait_for 30 "the store volume is removed" volume_removed
docker secret rm "$secret" >/dev/null || fail "docker secret rm"
network_gone() { [[ -z "$(docker network ls -q --filter "name=^${stack}_")" ]]; }
wait_for 30 "the stack's network is gone" network_gone
pass "stack, store volume, secret and network removed"
