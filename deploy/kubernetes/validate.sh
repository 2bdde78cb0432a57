#!/usr/bin/env bash
# Validates the Kubernetes manifests of deploy/kubernetes/ offline: against the Kubernetes JSON
# schemas (kubernetes-validate from PyPI, strict: unknown fields are errors) of the oldest and the
# newest Kubernetes release they target, then cross-checks what no schema sees (labels and
# selectors, ports and probes, Secret, Service and volume names, the non-root settings, the
# kustomization's resource list); and, where a Docker engine answers and the images are built,
# runs both pods' containers with the settings of their specs (user, fsGroup, read-only root, no
# capabilities, limits, Secret and volume mounts) and checks their health, a design and SIGTERM.
#
# Usage: deploy/kubernetes/validate.sh   (exit 0: every check passed, or kubernetes-validate cannot
#                                         be installed, said in one line; 1: a manifest is wrong)
# Environment:
#   ARLEQUIN_K8S_VERSIONS   Kubernetes versions to validate against (default "1.27.0 1.37.0":
#                           1.27 is the first with GA gRPC probes)
#   KUBERNETES_VALIDATE     an installed kubernetes-validate to use instead of a fresh venv
#   ARLEQUIN_K8S_NO_DOCKER  1: leave out the run of the pods' containers on Docker
#   ARLEQUIN_COORDINATOR_IMAGE, ARLEQUIN_WORKER_IMAGE   the local images standing for the
#                           manifests' (default arlequin-coordinator:local, arlequin-worker:local)
set -euo pipefail

k8s_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
versions="${ARLEQUIN_K8S_VERSIONS:-1.27.0 1.37.0}"
# The manifests: every resource file (the kustomization is not a Kubernetes resource).
manifests=(namespace.yaml secret.example.yaml coordinator.yaml worker.yaml hpa.yaml)
started=$SECONDS

tmp="$(mktemp -d "${TMPDIR:-/tmp}/arlequin-k8s-validate.XXXXXX")"
trap 'rm -rf "$tmp"' EXIT

# ---- the validator: kubernetes-validate in a throw-away venv ----
if [[ -n "${KUBERNETES_VALIDATE:-}" ]]; then
    kv="$KUBERNETES_VALIDATE"
    py="$(dirname "$(command -v "$kv")")/python"
    [[ -x "$py" ]] || py=python3
else
    if ! command -v python3 >/dev/null; then
        echo "kubernetes validation skipped: no python3"
        exit 0
    fi
    if ! python3 -m venv "$tmp/venv" >"$tmp/venv.log" 2>&1 ||
        ! timeout 300 "$tmp/venv/bin/pip" install -q --disable-pip-version-check kubernetes-validate \
            >"$tmp/pip.log" 2>&1; then
        echo "kubernetes validation skipped: kubernetes-validate cannot be installed ($(tail -1 "$tmp/pip.log" 2>/dev/null || tail -1 "$tmp/venv.log"))"
        exit 0
    fi
    kv="$tmp/venv/bin/kubernetes-validate"
    py="$tmp/venv/bin/python"
fi

failed=0
cd "$k8s_dir"

# ---- 1. the schemas, strict ----
for v in $versions; do
    # Exit status 1 on an invalid resource; a kind or apiVersion without a schema is only a WARN
    # there, so any WARN fails too (a typo in apiVersion must not pass as "no schema").
    if out="$("$kv" --strict -k "$v" "${manifests[@]}" 2>&1)" && ! grep -q -e WARN -e ERROR <<<"$out"; then
        n="$(grep -c ' passed for resource ' <<<"$out" || true)"
        echo "PASS  schemas of Kubernetes $v (strict): $n resources in ${#manifests[@]} files"
    else
        grep -v '^INFO' <<<"$out" | sed 's/^/    /'
        echo "FAIL  schemas of Kubernetes $v (strict)"
        failed=1
    fi
done

# ---- 2. what the schemas do not check ----
if "$py" - "${manifests[@]}" <<'PY'; then
import sys, yaml

docs = []
for name in sys.argv[1:]:
    with open(name) as f:
        for d in yaml.safe_load_all(f):
            if d:
                docs.append((name, d))
with open("kustomization.yaml") as f:
    kustomization = yaml.safe_load(f)

problems = []
def check(cond, what):
    if not cond:
        problems.append(what)

by_kind = {}
for name, d in docs:
    by_kind.setdefault(d["kind"], []).append(d)
def one(kind, name):
    found = [d for d in by_kind.get(kind, []) if d["metadata"]["name"] == name]
    return found[0] if found else None

namespaces = {d["metadata"]["name"] for d in by_kind.get("Namespace", [])}
for name, d in docs:
    if d["kind"] != "Namespace":
        check(d["metadata"].get("namespace") in namespaces,
              f"{name}: {d['kind']}/{d['metadata']['name']} is not in the namespace {sorted(namespaces)}")

secrets = {d["metadata"]["name"]: d for d in by_kind.get("Secret", [])}
workloads = by_kind.get("StatefulSet", []) + by_kind.get("Deployment", [])
check(len(workloads) == 2, "one StatefulSet (coordinator) and one Deployment (workers)")
for w in workloads:
    wname = f"{w['kind']}/{w['metadata']['name']}"
    spec = w["spec"]
    pod = spec["template"]["spec"]
    labels = spec["template"]["metadata"]["labels"]
    for k, v in spec["selector"]["matchLabels"].items():
        check(labels.get(k) == v, f"{wname}: selector {k}={v} does not match the pod labels")
    psc = pod.get("securityContext", {})
    check(psc.get("runAsNonRoot") is True, f"{wname}: runAsNonRoot")
    check(psc.get("runAsUser") == 10001 and psc.get("runAsGroup") == 10001,
          f"{wname}: runs as the images' user 10001:10001")
    check(psc.get("fsGroup") == 10001, f"{wname}: fsGroup 10001 (volume and Secret readable by the user)")
    check(psc.get("seccompProfile", {}).get("type") == "RuntimeDefault", f"{wname}: seccomp RuntimeDefault")
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    claims = {c["metadata"]["name"] for c in spec.get("volumeClaimTemplates", [])}
    for v in volumes.values():
        if "secret" in v:
            check(v["secret"]["secretName"] in secrets,
                  f"{wname}: volume {v['name']} uses a Secret that is not defined: {v['secret']['secretName']}")
    for c in pod["containers"]:
        cname = f"{wname} container {c['name']}"
        csc = c.get("securityContext", {})
        check(csc.get("allowPrivilegeEscalation") is False, f"{cname}: allowPrivilegeEscalation false")
        check(csc.get("readOnlyRootFilesystem") is True, f"{cname}: readOnlyRootFilesystem")
        check(csc.get("capabilities", {}).get("drop") == ["ALL"], f"{cname}: drops ALL capabilities")
        res = c.get("resources", {})
        check({"cpu", "memory"} <= set(res.get("requests", {})) and {"cpu", "memory"} <= set(res.get("limits", {})),
              f"{cname}: CPU and memory requests and limits")
        ports = {p["containerPort"]: p.get("name") for p in c.get("ports", [])}
        for probe in ("startupProbe", "readinessProbe", "livenessProbe"):
            if probe in c:
                check("grpc" in c[probe], f"{cname}: {probe} is a gRPC probe")
                check(c[probe].get("grpc", {}).get("port") in ports,
                      f"{cname}: {probe} port is not a container port")
        for m in c.get("volumeMounts", []):
            check(m["name"] in volumes or m["name"] in claims, f"{cname}: mount {m['name']} has no volume")
        args = c.get("args", [])
        if "--token-file" in args:
            path = args[args.index("--token-file") + 1]
            mounted = [m for m in c.get("volumeMounts", [])
                       if path.startswith(m["mountPath"].rstrip("/") + "/") and "secret" in volumes.get(m["name"], {})]
            check(bool(mounted), f"{cname}: --token-file {path} is not in a mounted Secret")
            for m in mounted:
                secret = secrets.get(volumes[m["name"]]["secret"]["secretName"], {})
                key = path[len(m["mountPath"].rstrip("/")) + 1:]
                check(key in secret.get("stringData", {}) or key in secret.get("data", {}),
                      f"{cname}: the Secret has no key {key}")
        if "--coordinator" in args:
            url = args[args.index("--coordinator") + 1]
            host, port = url.split("://", 1)[1].rsplit(":", 1)
            svc = one("Service", host.split(".")[0])
            check(svc is not None, f"{cname}: --coordinator {url}: no Service {host}")
            if svc:
                check(int(port) in [p["port"] for p in svc["spec"]["ports"]],
                      f"{cname}: --coordinator {url}: the Service has no port {port}")
                sts = one("StatefulSet", "arlequin-coordinator")
                sel = svc["spec"]["selector"]
                check(sts and all(sts["spec"]["template"]["metadata"]["labels"].get(k) == v for k, v in sel.items()),
                      f"Service {host} does not select the coordinator's pod")

sts = one("StatefulSet", "arlequin-coordinator")
check(sts is not None, "StatefulSet arlequin-coordinator")
if sts:
    check(sts["spec"]["replicas"] == 1, "the coordinator StatefulSet has exactly 1 replica (one store writer)")
    gov = one("Service", sts["spec"]["serviceName"])
    check(gov is not None and gov["spec"].get("clusterIP") == "None",
          "the StatefulSet's serviceName is a headless Service")
    c = sts["spec"]["template"]["spec"]["containers"][0]
    store = c["args"][c["args"].index("--store") + 1]
    check(any(store.startswith(m["mountPath"].rstrip("/") + "/") and
              m["name"] in {t["metadata"]["name"] for t in sts["spec"]["volumeClaimTemplates"]}
              for m in c["volumeMounts"]),
          f"the store {store} is on the PersistentVolumeClaim")
    named = {p.get("name"): p["containerPort"] for p in c["ports"]}
    for svc in by_kind.get("Service", []):
        for p in svc["spec"]["ports"]:
            tp = p.get("targetPort", p["port"])
            check(tp in named or tp in named.values(), f"Service {svc['metadata']['name']}: targetPort {tp} is no coordinator port")

for hpa in by_kind.get("HorizontalPodAutoscaler", []):
    ref = hpa["spec"]["scaleTargetRef"]
    check(one(ref["kind"], ref["name"]) is not None, f"HPA {hpa['metadata']['name']}: no {ref['kind']} {ref['name']}")

listed = set(kustomization.get("resources", []))
expected = {n for n in sys.argv[1:] if n != "secret.example.yaml"}
check(listed == expected, f"kustomization.yaml lists {sorted(listed)}, expected {sorted(expected)}")

for p in problems:
    print("    " + p)
sys.exit(1 if problems else 0)
PY
    echo "PASS  cross-references: selectors, Services, ports, probes, Secret, volumes, non-root, kustomization"
else
    echo "FAIL  cross-references (above)"
    failed=1
fi

# ---- 3. the pods' container settings, run on Docker ----
# No Kubernetes here, but the images are: run each container as its pod spec says (the
# manifest's image, args, user and group, fsGroup as a supplementary group owning the volume,
# read-only root file system, no capabilities, no privilege escalation, CPU and memory limits,
# the Secret's file with its mode, the store and /tmp mounts), on a network where the
# coordinator answers to its Service's name, and check what the probes and a design need.
# shellcheck disable=SC2154 # the pod specs' variables come from the sourced $tmp/pods.sh
pods_on_docker() {
    local net="arlequin-k8s-check-$$" c w t0 job state
    if ! command -v docker >/dev/null || ! timeout 10 docker info >/dev/null 2>&1; then
        echo "SKIP  pod settings on Docker: no Docker engine answers"
        return 0
    fi
    # The pod specs, as shell assignments.
    "$py" - >"$tmp/pods.sh" <<'PY' || return 1
import shlex, yaml
def load(name):
    with open(name) as f:
        return [d for d in yaml.safe_load_all(f) if d]
def cpus(q):
    q = str(q)
    return str(int(q[:-1]) / 1000) if q.endswith("m") else q
def mem(q):
    q = str(q)
    for suffix, unit in (("Ki", "k"), ("Mi", "m"), ("Gi", "g")):
        if q.endswith(suffix):
            return q[: -len(suffix)] + unit
    return q
out = []
def emit(prefix, workload, service=None):
    pod = workload["spec"]["template"]["spec"]
    c = pod["containers"][0]
    sc, csc = pod["securityContext"], c["securityContext"]
    volumes = {v["name"]: v for v in pod.get("volumes", [])}
    mounts = {m["name"]: m["mountPath"] for m in c.get("volumeMounts", [])}
    secret = next(n for n, v in volumes.items() if "secret" in v)
    out.append(f"{prefix}_image={shlex.quote(c['image'])}")
    out.append(f"{prefix}_args=({' '.join(shlex.quote(a) for a in c['args'])})")
    out.append(f"{prefix}_user={sc['runAsUser']}:{sc['runAsGroup']}")
    out.append(f"{prefix}_fsgroup={sc['fsGroup']}")
    out.append(f"{prefix}_cpus={cpus(c['resources']['limits']['cpu'])}")
    out.append(f"{prefix}_memory={mem(c['resources']['limits']['memory'])}")
    out.append(f"{prefix}_secret_dir={shlex.quote(mounts[secret])}")
    out.append(f"{prefix}_secret_mode={oct(volumes[secret]['secret']['defaultMode'])[2:]}")
    out.append(f"{prefix}_read_only={1 if csc.get('readOnlyRootFilesystem') else 0}")
    out.append(f"{prefix}_tmp={shlex.quote(mounts.get('tmp', ''))}")
    out.append(f"{prefix}_store_dir={shlex.quote(mounts.get('store', ''))}")
for d in load("coordinator.yaml"):
    if d["kind"] == "StatefulSet":
        emit("coordinator", d)
    if d["kind"] == "Service" and d["spec"].get("clusterIP") != "None":
        out.append(f"service_name={shlex.quote(d['metadata']['name'])}")
for d in load("worker.yaml"):
    if d["kind"] == "Deployment":
        emit("worker", d)
        args = d["spec"]["template"]["spec"]["containers"][0]["args"]
        out.append(f"worker_health={shlex.quote(args[args.index('--health-listen') + 1].rsplit(':', 1)[1])}")
print("\n".join(out))
PY
    # shellcheck disable=SC1091
    . "$tmp/pods.sh"
    # The manifests' images (arlequin-*:local), or the local tags standing for them.
    coordinator_image="${ARLEQUIN_COORDINATOR_IMAGE:-$coordinator_image}"
    worker_image="${ARLEQUIN_WORKER_IMAGE:-$worker_image}"
    if ! docker image inspect "$coordinator_image" "$worker_image" >/dev/null 2>&1; then
        echo "SKIP  pod settings on Docker: images $coordinator_image and $worker_image are not built (deploy/build-images.sh)"
        return 0
    fi
    # The volume and the Secret as the kubelet makes them with fsGroup: group-owned by fsGroup,
    # group-writable and setgid for the volume, the Secret's file root-owned with its mode.
    mkdir -p "$tmp/pods/store" "$tmp/pods/secret"
    chmod 2775 "$tmp/pods/store"
    od -An -tx1 -N24 /dev/urandom | tr -d ' \n' >"$tmp/pods/secret/token"
    chmod "$coordinator_secret_mode" "$tmp/pods/secret/token"
    if [[ "$(id -u)" == 0 ]]; then
        chown "0:$coordinator_fsgroup" "$tmp/pods/store" "$tmp/pods/secret/token"
    else
        echo "SKIP  pod settings on Docker: not root, cannot give the volume to group $coordinator_fsgroup"
        return 0
    fi
    c="$net-coordinator"
    w="$net-worker"
    pods_cleanup() { docker rm -f "$c" "$w" >/dev/null 2>&1; docker network rm "$net" >/dev/null 2>&1; }
    docker network create "$net" >/dev/null || return 1
    run_pod() { # name alias prefix extra-docker-args... -- container-args...
        local name=$1 alias=$2 p=$3 image user cpus memory secret_dir read_only fsgroup
        shift 3
        eval "image=\$${p}_image user=\$${p}_user cpus=\$${p}_cpus memory=\$${p}_memory secret_dir=\$${p}_secret_dir read_only=\$${p}_read_only fsgroup=\$${p}_fsgroup"
        local flags=(--user "$user" --group-add "$fsgroup" --cap-drop ALL --security-opt no-new-privileges
            --cpus "$cpus" --memory "$memory" -v "$tmp/pods/secret:$secret_dir:ro" -e ARLEQUIN_LOG=info)
        ((read_only)) && flags+=(--read-only)
        [[ -n "$alias" ]] && flags+=(--network-alias "$alias")
        while [[ $# -gt 0 && "$1" != -- ]]; do flags+=("$1"); shift; done
        shift
        docker run -d --name "$name" --network "$net" "${flags[@]}" "$image" "$@" >/dev/null
    }
    local cflags=()
    [[ -n "$coordinator_tmp" ]] && cflags+=(--tmpfs "$coordinator_tmp")
    run_pod "$c" "$service_name" coordinator -v "$tmp/pods/store:$coordinator_store_dir" "${cflags[@]}" -- "${coordinator_args[@]}" ||
        { pods_cleanup; return 1; }
    run_pod "$w" "" worker -- "${worker_args[@]}" || { pods_cleanup; return 1; }
    local ok=1 why=""
    t0=$SECONDS
    until docker exec "$c" /arlequin health --addr 127.0.0.1:50051 >/dev/null 2>&1; do
        ((SECONDS - t0 < 60)) || { ok=0; why="the coordinator's gRPC health (its probes) does not serve within 60 s"; break; }
        sleep 0.5
    done
    if ((ok)); then
        t0=$SECONDS
        until docker exec "$w" /arlequin-worker health --addr "127.0.0.1:$worker_health" >/dev/null 2>&1; do
            ((SECONDS - t0 < 60)) || { ok=0; why="the worker's gRPC health (its readiness probe) does not serve within 60 s"; break; }
            sleep 0.5
        done
    fi
    if ((ok)) && [[ "$(stat -c %u "$tmp/pods/store/store" 2>/dev/null)" != "${coordinator_user%%:*}" ]]; then
        ok=0
        why="the coordinator (uid ${coordinator_user%%:*}) did not create its store in the fsGroup volume"
    fi
    # A small design through the worker, checked against the embedded engine of the same image.
    local small=(--method chocolate --mission foraging --robots 10 --duration 20 --budget 1500 --seed 5)
    local cli=(--coordinator http://127.0.0.1:50051 --token-file "$coordinator_secret_dir/token")
    if ((ok)); then
        if job="$(docker exec "$c" /arlequin submit "${small[@]}" "${cli[@]}" 2>"$tmp/pods/err")" &&
            timeout 300 docker exec "$c" /arlequin watch "$job" "${cli[@]}" >/dev/null 2>"$tmp/pods/err" &&
            docker exec "$c" /arlequin result "$job" --json "${cli[@]}" >"$tmp/pods/result.json" 2>"$tmp/pods/err" &&
            docker exec "$c" /arlequin design "${small[@]}" --assess 0 --json >"$tmp/pods/embedded.json" 2>"$tmp/pods/err"; then
            same="$("$py" -c 'import json,sys
f=lambda p:{k:json.load(open(p))[k] for k in ("best","best_race_mean","elites","budget_used")}
print(f(sys.argv[1])==f(sys.argv[2]))' "$tmp/pods/result.json" "$tmp/pods/embedded.json")"
            [[ "$same" == True ]] || { ok=0; why="the design's result differs from the embedded engine's"; }
        else
            ok=0
            why="a design through the worker (submit, watch, result) or the embedded one failed: $(tail -n 1 "$tmp/pods/err")"
        fi
    fi
    if ((ok)); then
        # SIGTERM within the grace periods (30 s and 10 s), exit 0.
        docker stop -t 30 "$c" >/dev/null
        docker stop -t 10 "$w" >/dev/null
        state="$(docker inspect -f '{{.State.ExitCode}}' "$c") $(docker inspect -f '{{.State.ExitCode}}' "$w")"
        [[ "$state" == "0 0" ]] || { ok=0; why="coordinator and worker exit 0 on SIGTERM (exit codes $state)"; }
    fi
    if ((!ok)); then
        for x in "$c" "$w"; do docker logs --tail 8 "$x" 2>&1 | sed "s/^/    ${x##*-}: /"; done
        pods_cleanup
        echo "FAIL  pod settings on Docker: $why"
        return 1
    fi
    pods_cleanup
    echo "PASS  pod settings on Docker: both containers as their pod specs say (uid/gid ${coordinator_user}, fsGroup ${coordinator_fsgroup} volume and Secret mode ${coordinator_secret_mode}, read-only root, no capabilities, CPU/memory limits); gRPC health of both probes serving, store created by the non-root user, a design through the worker equal to the embedded one, exit 0 on SIGTERM"
}
if [[ "${ARLEQUIN_K8S_NO_DOCKER:-0}" == 1 ]]; then
    echo "SKIP  pod settings on Docker: ARLEQUIN_K8S_NO_DOCKER=1"
elif ! pods_on_docker; then
    failed=1
fi

if ((failed)); then
    echo "kubernetes validation: FAIL ($((SECONDS - started)) s)"
    exit 1
fi
echo "kubernetes validation: PASS ($((SECONDS - started)) s; validated offline, not run on a cluster)"
