#!/usr/bin/env bash
# Runs the study of docs/study/parts/config.toml one design of one cell (mission and method) at a
# time, writing docs/study/parts/<mission>.<method>.d<k>.json for design k and committing each part
# as it is written, so that an interrupted session loses one design at most. A cell written whole
# (docs/study/parts/<mission>.<method>.json, as the first cells were) is done. Resumable: parts
# whose file exists are skipped, and an interrupted design resumes from its store when the store
# is still there. Arlequin's cells need data/modules/paper-seed1.json and are refused until it
# exists. `arlequin experiment merge docs/study/parts/*.json --out DIR` builds the study.
#
# usage: docs/study/parts/run.sh ARLEQUIN_BINARY STORE_ROOT [MISSION:METHOD...]
# Each line of <parts>/log.tsv records one part: file, wall seconds, runs simulated, binary's build.
# Environment: ARLEQUIN_STUDY_PARTS, the parts directory holding config.toml (default
# docs/study/parts; docs/study/reduced-parts is the Arlequin cells with the reduced module set);
# ARLEQUIN_NICE, the niceness of the runs (default 10); ARLEQUIN_BUILD, the build named in the log.
set -euo pipefail
cd "$(dirname "$0")/../../.."
bin=$1; stores=$2; shift 2
cells=("$@")
[ ${#cells[@]} -gt 0 ] || cells=(aggregation-xor:chocolate aggregation-xor:evostick
  foraging:chocolate foraging:evostick aggregation-xor:arlequin foraging:arlequin)
build=${ARLEQUIN_BUILD:-unknown}
dir=${ARLEQUIN_STUDY_PARTS:-docs/study/parts}
niceness=${ARLEQUIN_NICE:-10}
log=$dir/log.tsv
designs=$(sed -n 's/^designs *= *\([0-9]*\).*/\1/p' $dir/config.toml)
[ -n "$designs" ] || { echo "no designs = N in $dir/config.toml" >&2; exit 2; }
[ -f "$log" ] || printf 'file\twall_s\tsimulated\tbuild\tfinished_utc\n' > "$log"
for cell in "${cells[@]}"; do
  name=${cell/:/.}
  [ -f "$dir/$name.json" ] && continue
  for k in $(seq 0 $((designs - 1))); do
    out=$dir/$name.d$k.json
    [ -f "$out" ] && continue
    start=$(date +%s)
    summary=$(nice -n "$niceness" "$bin" experiment --config $dir/config.toml --out "$stores/$name.d$k" \
      --cells "$cell" --design-range "$k..$((k + 1))" --part "$out.tmp" --json \
      2> "$stores/$name.d$k.log")
    mv "$out.tmp" "$out"
    simulated=$(printf '%s' "$summary" | sed -n 's/.*"simulated_now":\([0-9]*\).*/\1/p')
    printf '%s\t%s\t%s\t%s\t%s\n' "$out" "$(( $(date +%s) - start ))" "$simulated" "$build" \
      "$(date -u +%FT%TZ)" >> "$log"
    for _ in $(seq 1 30); do
      if git add -- "$out" "$log" && git commit -q -m "$dir: design $k of the $cell part of the study (model version 2)" -- "$out" "$log"; then
        break
      fi
      sleep 2
    done
  done
done
