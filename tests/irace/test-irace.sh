#!/usr/bin/env bash
# R irace (Debian's r-cran-irace, 3.5) tunes the Chocolate grammar, then the Arlequin grammar, on
# AGGREGATION-XOR through `arlequin target-runner`, as docs/irace.md tells a user to: the
# parameter file of `arlequin grammar NAME`, an instance file, a targetRunner script and a
# scenario in a temporary directory. It checks that irace finishes (exit 0), that every cost it
# got is a number in [-1, 0], and that its best configuration is a control software that
# `arlequin eval --fsm` runs. It installs r-cran-irace when missing; when that cannot be done it
# prints one line "irace test skipped: <reason>" and exits 0. No network is used: irace runs
# here, and its target runners are local processes.
set -euo pipefail
cd "$(dirname "$0")/../.."

skip() {
  echo "irace test skipped: $*"
  exit 0
}

have_irace() {
  command -v Rscript >/dev/null 2>&1 && Rscript -e 'suppressMessages(library(irace))' >/dev/null 2>&1
}

if ! have_irace; then
  command -v apt-get >/dev/null 2>&1 || skip "r-cran-irace is not installed and there is no apt-get"
  [ "$(id -u)" = 0 ] || skip "r-cran-irace is not installed and installing it needs root"
  { timeout 600 apt-get install -y --no-install-recommends r-cran-irace ||
    { timeout 300 apt-get update && timeout 600 apt-get install -y --no-install-recommends r-cran-irace; }; } \
    >/dev/null 2>&1 || skip "r-cran-irace could not be installed from Debian"
  have_irace || skip "r-cran-irace was installed but R cannot load the irace package"
fi
version=$(Rscript -e 'cat(as.character(packageVersion("irace")))')

cargo build --locked --quiet -p coordinator --bin arlequin
bin="${CARGO_TARGET_DIR:-$PWD/target}/debug/arlequin"
[ -x "$bin" ] || { echo "irace test: $bin was not built" >&2; exit 1; }

dir=$(mktemp -d)
irace_pid=
cleanup() {
  # irace and the target runners it started are one process group.
  if [ -n "$irace_pid" ] && kill -0 "$irace_pid" 2>/dev/null; then
    kill -- "-$irace_pid" 2>/dev/null || true
  fi
  rm -rf "$dir"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# tune GRAMMAR: irace tunes the grammar in a directory of its own; its best is then checked.
tune() {
  local grammar=$1
  local work="$dir/$1"
  local eval_flags=()
  if [ "$grammar" = arlequin ]; then eval_flags=(--arlequin); fi
  mkdir "$work"
  # The scenario, as docs/irace.md writes it, made small: with irace's default settings the 133
  # parameters of Chocolate (121 of Arlequin) need maxExperiments >= 1350 (9 iterations, races
  # down to 9 survivors); with nbIterations = 3 the minimum irace 3.5 accepts is 240
  # (10 * 3 * (mu 5 + 1 + 2)), and 300 runs of 5 robots for 10 s take well under a minute.
  "$bin" grammar "$grammar" >"$work/parameters.txt"
  printf 'aggregation-xor\n' >"$work/instances.txt"
  printf '%s\n' '#!/bin/sh' \
    '# irace calls: target-runner <configuration id> <instance id> <seed> <instance> <switches...>' \
    'unset ARLEQUIN_LOG' \
    "exec \"$bin\" target-runner --grammar $grammar --robots 5 --duration 10 \"\$@\"" \
    >"$work/target-runner"
  chmod +x "$work/target-runner"
  printf '%s\n' \
    'parameterFile = "parameters.txt"' \
    'trainInstancesDir = ""' \
    'trainInstancesFile = "instances.txt"' \
    'targetRunner = "./target-runner"' \
    'execDir = "."' \
    'logFile = "irace.Rdata"' \
    '# irace 3.x takes the digits of real parameters from the scenario (the grammars have 2).' \
    'digits = 2' \
    'maxExperiments = 300' \
    'nbIterations = 3' \
    'seed = 1' \
    >"$work/scenario.txt"

  local start=$SECONDS
  local status=0
  (cd "$work" && exec setsid timeout --kill-after=10 600 \
    Rscript -e 'irace::irace.cmdline(c("--scenario", "scenario.txt"))') >"$work/irace.log" 2>&1 &
  irace_pid=$!
  wait "$irace_pid" || status=$?
  irace_pid=
  if [ "$status" != 0 ]; then
    echo "irace test ($grammar): irace $version exited with status $status; the end of its output:" >&2
    tail -n 30 "$work/irace.log" >&2
    exit 1
  fi

  # The experiments run, whether their costs are all in [-1, 0], and the best configuration.
  local summary runs costs id best score mean
  summary=$(cd "$work" && Rscript -e '
    suppressMessages(library(irace))
    load("irace.Rdata")
    p <- iraceResults$parameters
    best <- getFinalElites(iraceResults, n = 1)
    costs <- iraceResults$experiments[!is.na(iraceResults$experiments)]
    ok <- length(costs) > 0 && all(is.finite(costs)) && all(costs >= -1 & costs <= 0)
    cat(nrow(iraceResults$experimentLog), if (ok) "ok" else "bad", best$.ID., "\n")
    cat(trimws(buildCommandLine(best[1, p$names, drop = FALSE], p$switches)), "\n")')
  read -r runs costs id <<<"$(sed -n 1p <<<"$summary")"
  best=$(sed -n 2p <<<"$summary" | sed 's/ *$//')
  if [ "$costs" != ok ]; then
    echo "irace test ($grammar): the costs irace got are not all numbers in [-1, 0]" >&2
    exit 1
  fi
  if [ "$runs" -lt 100 ] || [ "$runs" -gt 300 ]; then
    echo "irace test ($grammar): irace ran $runs experiments; expected 100 to 300" >&2
    exit 1
  fi
  case "$best" in
    --nstates*) ;;
    *) echo "irace test ($grammar): no best configuration in irace.Rdata: '$best'" >&2; exit 1 ;;
  esac
  if ! score=$("$bin" eval "${eval_flags[@]}" --mission aggregation-xor --robots 5 --duration 10 \
    --runs 3 --fsm "$best" --json 2>"$work/eval.err"); then
    echo "irace test ($grammar): arlequin eval refused irace's best configuration: $best" >&2
    cat "$work/eval.err" >&2
    exit 1
  fi
  mean=$(sed 's/.*"mean":\([-0-9.e]*\).*/\1/' <<<"$score")
  echo "irace test ($grammar): irace $version ran $runs experiments in $((SECONDS - start)) s;" \
    "its best, configuration $id, has mean score $mean in 3 runs of arlequin eval: $best"
}

tune chocolate
tune arlequin
echo "irace test passed: irace $version tuned the chocolate and arlequin grammars"
