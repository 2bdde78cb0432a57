#!/usr/bin/env bash
# Runs the study of docs/study/parts/config.toml one cell at a time (all ten designs of one
# mission and method), writing docs/study/parts/<mission>.<method>.json and committing each part
# as it is written. Resumable: cells whose file exists are skipped, and an interrupted cell
# resumes from its store when the store is still there. Arlequin's cells need
# data/modules/paper-seed1.json and are refused until it exists.
#
# usage: docs/study/parts/run.sh ARLEQUIN_BINARY STORE_ROOT [MISSION:METHOD...]
# Each line of docs/study/parts/log.tsv records one part: file, wall seconds, runs simulated,
# binary's build.
set -euo pipefail
cd "$(dirname "$0")/../../.."
bin=$1; stores=$2; shift 2
cells=("$@")
[ ${#cells[@]} -gt 0 ] || cells=(aggregation-xor:chocolate aggregation-xor:evostick
  foraging:chocolate foraging:evostick aggregation-xor:arlequin foraging:arlequin)
build=${ARLEQUIN_BUILD:-unknown}
dir=docs/study/parts
log=$dir/log.tsv
[ -f "$log" ] || printf 'file\twall_s\tsimulated\tbuild\tfinished_utc\n' > "$log"
for cell in "${cells[@]}"; do
  out=$dir/${cell/:/.}.json
  [ -f "$out" ] && continue
  start=$(date +%s)
  summary=$(nice -n 10 "$bin" experiment --config $dir/config.toml --out "$stores/${cell/:/.}" \
    --cells "$cell" --part "$out.tmp" --json 2> "$stores/${cell/:/.}.log")
  mv "$out.tmp" "$out"
  simulated=$(printf '%s' "$summary" | sed -n 's/.*"simulated_now":\([0-9]*\).*/\1/p')
  printf '%s\t%s\t%s\t%s\t%s\n' "$out" "$(( $(date +%s) - start ))" "$simulated" "$build" \
    "$(date -u +%FT%TZ)" >> "$log"
  for _ in $(seq 1 30); do
    if git add -- "$out" "$log" && git commit -q -m "docs/study: the $cell part of the study (model version 2)" -- "$out" "$log"; then
      break
    fi
    sleep 2
  done
done
