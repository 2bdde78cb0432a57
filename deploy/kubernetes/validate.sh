#!/usr/bin/env bash
# Validates the Kubernetes manifests of deploy/kubernetes/ offline: against the Kubernetes JSON
# schemas (kubernetes-validate from PyPI, strict: unknown fields are errors) of the oldest and the
# newest Kubernetes release they target, then cross-checks what no schema sees (labels and
# selectors, ports and probes, Secret, Service and volume names, the non-root settings, the
# kustomization's resource list).
#
# Usage: deploy/kubernetes/validate.sh   (exit 0: every check passed, or kubernetes-validate cannot
#                                         be installed, said in one line; 1: a manifest is wrong)
# Environment:
#   ARLEQUIN_K8S_VERSIONS   Kubernetes versions to validate against (default "1.27.0 1.37.0":
#                           1.27 is the first with GA gRPC probes)
#   KUBERNETES_VALIDATE     an installed kubernetes-validate to use instead of a fresh venv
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

if ((failed)); then
    echo "kubernetes validation: FAIL ($((SECONDS - started)) s)"
    exit 1
fi
echo "kubernetes validation: PASS ($((SECONDS - started)) s; validated offline, not run on a cluster)"
