#!/usr/bin/env bash
# Generates the paper-protocol module set part by part, one EvoStick design at a time, and commits
# each part as it is written: data/modules/parts/<behaviour>-d<k>.json for design k. `modules
# merge` chooses a behaviour's module once its ten designs are there, so the single-design parts
# are the set's parts (no store is needed to finish a behaviour: a session that lost its store
# goes on with the next design). Resumable: designs whose file exists are skipped, and an
# interrupted design resumes from its store when the store is still there.
#
# usage: data/modules/generate-parts.sh ARLEQUIN_BINARY STORE_ROOT [BEHAVIOUR...]
# Each line of data/modules/generation-log.tsv records one part: file, wall seconds, binary's build.
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=$1; stores=$2; shift 2
behaviours=("$@")
[ ${#behaviours[@]} -gt 0 ] || behaviours=(stop attraction repulsion exploration phototaxis anti-phototaxis)
build=${ARLEQUIN_BUILD:-unknown}
log=data/modules/generation-log.tsv
[ -f "$log" ] || printf 'file\twall_s\tbuild\tfinished_utc\n' > "$log"

commit() { # message, paths...
  local msg=$1; shift
  for _ in $(seq 1 30); do
    if git add -A -- "$@" && git commit -q -m "$msg" -- "$@"; then return 0; fi
    sleep 2
  done
  echo "could not commit $*" >&2; return 1
}

for b in "${behaviours[@]}"; do
  # A behaviour written whole (from one store) is done.
  [ -f "data/modules/parts/$b.json" ] && continue
  for k in $(seq 0 9); do
    out=data/modules/parts/$b-d$k.json
    [ -f "$out" ] && continue
    start=$(date +%s)
    nice -n 19 "$bin" modules generate --seed 1 --behaviours "$b" --design-range "$k..$((k + 1))" \
      --store "$stores/$b" --out "$out.tmp" 2> "$stores/$b-d$k.log"
    mv "$out.tmp" "$out"
    printf '%s\t%s\t%s\t%s\n' "$out" "$(( $(date +%s) - start ))" "$build" "$(date -u +%FT%TZ)" >> "$log"
    commit "data/modules: design $k of the $b part (model version 2)" "$out" "$log"
  done
done
