#!/usr/bin/env bash
# A/B of two `manylight` binaries on fixed work: each method preset (and a few stage
# combinations) renders the same passes with each binary, alternating, `reps` times; the
# table gives the median render seconds ("render" of --stats-json) and whether the images
# are bit-identical. Used to show the stage pipeline costs nothing (issue 15).
#   bash bench/pipeline_ab.sh OLD_BINARY NEW_BINARY SCENE WIDTH HEIGHT [REPS]
set -euo pipefail
old=$1 new=$2 scene=$3 w=$4 h=$5 reps=${6:-3}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
configs=(
  "--method ir --vpls 2000 --passes 2"
  "--method ir --vpls 2000 -p clamping=0.1 --singularity compensate"
  "--method ir --vpls 2000 -p clamping=0.1 --singularity local"
  "--method lightcuts --vpls 20000"
  "--method lightcuts --vpls 20000 -p reconstruction=4"
  "--method stochastic-lightcuts --vpls 20000"
  "--method mdlc --vpls 20000 --spp 4"
  "--method mrcs --vpls 5000"
  "--method lightslice --vpls 5000"
  "--method importance-caching --vpls 5000"
  "--method lightcuts --vpls 20000 --singularity vsl"
)
seconds() { /usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds']['render'])" "$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
echo "| configuration | old (s) | new (s) | new / old | images |"
echo "|---|---:|---:|---:|---|"
for c in "${configs[@]}"; do
  to=() tn=()
  for ((r = 0; r < reps; ++r)); do
    # shellcheck disable=SC2086
    "$old" render "$scene" $c --width "$w" --height "$h" --seed 1 -q -o "$tmp/old.pfm" --stats-json "$tmp/old.json"
    # shellcheck disable=SC2086
    "$new" render "$scene" $c --width "$w" --height "$h" --seed 1 -q -o "$tmp/new.pfm" --stats-json "$tmp/new.json"
    to+=("$(seconds "$tmp/old.json")") tn+=("$(seconds "$tmp/new.json")")
  done
  mo=$(median "${to[@]}") mn=$(median "${tn[@]}")
  same=$(cmp -s "$tmp/old.pfm" "$tmp/new.pfm" && echo identical || echo DIFFERENT)
  printf '| `%s` | %.3f | %.3f | %.3f | %s |\n' "$c" "$mo" "$mn" "$(/usr/bin/python3 -c "import sys; print(float(sys.argv[2]) / float(sys.argv[1]))" "$mo" "$mn")" "$same"
done
