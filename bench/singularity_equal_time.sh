#!/usr/bin/env bash
# Equal-time comparison of the ways to handle the VPL singularity (issue: the VPL singularity,
# §5 of the report): bounded IR, path-traced compensation, screen-space compensation, local
# VPLs, virtual spherical lights, against the path tracer. Every configuration renders for the
# budget (--time-limit) and is measured against the reference over the whole image, the corner
# pixels and the glossy pixels (`manylight regions`, `manylight compare --regions`).
#   bash bench/singularity_equal_time.sh SCENE REFERENCE.exr WIDTH HEIGHT [BUDGET]
# Prints one Markdown table (bench/bench_table.py); paste it into RESULTS.md.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 ref=$2 w=$3 h=$4
t=${5:-20}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/manylight regions "$scene" --width "$w" --height "$h" -o "$tmp/regions.exr" >&2
common="--width $w --height $h --time-limit $t"
ir="--method ir --vpls 100 $common"
echo "### ${t} s, ${w}x${h}: $(basename "$scene")"
/usr/bin/python3 bench/bench_table.py "$scene" "$ref" --regions "$tmp/regions.exr" \
  --config "path tracer:::--method path $common" \
  --config "ir unbounded:::$ir --clamp none" \
  --config "ir clamping 0.1 (bounded):::$ir -p clamping=0.1" \
  --config "ir clamping 0.1 + path-traced compensation:::$ir -p clamping=0.1 --singularity compensate" \
  --config "ir clamping 0.1 + screen-space compensation:::$ir -p clamping=0.1 --singularity screen-space" \
  --config "ir clamping 0.1 + local VPLs:::$ir -p clamping=0.1 --singularity local" \
  --config "ir clamping 0.3 (bounded):::$ir -p clamping=0.3" \
  --config "ir clamping 0.3 + path-traced compensation:::$ir -p clamping=0.3 --singularity compensate" \
  --config "ir virtual spherical lights:::$ir --clamp none --singularity vsl" \
  --config "lightcuts, virtual spherical lights, 10^4 VPLs/pass:::--method lightcuts --vpls 10000 --clamp none --singularity vsl $common"
