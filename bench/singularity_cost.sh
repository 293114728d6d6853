#!/usr/bin/env bash
# What each singularity method costs for the same work (issue: the VPL singularity, §5): the
# same PASSES passes of 100 VPLs, bounded or compensated, time and relMSE against the reference
# (whole image, corners, glossy pixels). Complements singularity_equal_time.sh, which fixes
# the time instead.
#   bash bench/singularity_cost.sh SCENE REFERENCE.exr WIDTH HEIGHT [PASSES]
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 ref=$2 w=$3 h=$4
passes=${5:-16}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
build/manylight regions "$scene" --width "$w" --height "$h" -o "$tmp/regions.exr" >&2
ir="--method ir --vpls 100 --passes $passes --width $w --height $h"
echo "### $passes passes of 100 VPLs, ${w}x${h}: $(basename "$scene")"
/usr/bin/python3 bench/bench_table.py "$scene" "$ref" --regions "$tmp/regions.exr" \
  --config "ir clamping 0.3 (bounded):::$ir -p clamping=0.3" \
  --config "ir clamping 0.3 + path-traced compensation:::$ir -p clamping=0.3 --singularity compensate" \
  --config "ir clamping 0.3 + screen-space compensation:::$ir -p clamping=0.3 --singularity screen-space" \
  --config "ir clamping 0.3 + local VPLs:::$ir -p clamping=0.3 --singularity local" \
  --config "ir virtual spherical lights:::$ir --clamp none --singularity vsl" \
  --config "ir unbounded:::$ir --clamp none"
