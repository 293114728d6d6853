#!/usr/bin/env bash
# The matrix methods (issue: MRCS, LightSlice, importance caching; §6.3, §6.4, §6.6) beside
# Lightcuts and Stochastic Lightcuts on one VPL set per image: time, relMSE against the path
# tracer's reference, and relMSE against brute force over the same VPLs (same seed, same
# generator: every method's VPL set is identical). 1 receiver per pixel, one pass.
#   bash bench/matrix_table.sh SCENE PT_REFERENCE.exr WIDTH HEIGHT [VPLS] [CLAMPING]
# Renders the brute-force image first (it is the slowest), then prints one Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 ref=$2 w=$3 h=$4
n=${5:-100000}
clamping=${6:-0.05}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
common="--vpls $n -p clamping=$clamping --width $w --height $h --spp 1 --seed 1 -q"
start=$(date +%s.%N)
build/manylight render "$scene" --method ir -p direct=vpl $common -o "$tmp/brute.exr" --stats-json "$tmp/brute.json" >&2
echo "brute force: $(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['total_seconds'])" "$tmp/brute.json") s" >&2
echo "### $(basename "$(dirname "$scene")"), ${w}x${h}, $n VPLs (direct light as VPLs), clamping $clamping"
/usr/bin/python3 bench/bench_table.py "$scene" "$ref" --also-against "brute force=$tmp/brute.exr" \
  --config "brute force (ir, direct as VPLs):::--method ir -p direct=vpl $common" \
  --config "mrcs rows 100, clusters 300:::--method mrcs -p rows=100 -p clusters=300 $common" \
  --config "mrcs rows 300, clusters 1000:::--method mrcs -p rows=300 -p clusters=1000 $common" \
  --config "mrcs rows 432, clusters 3000:::--method mrcs -p rows=432 -p clusters=3000 $common" \
  --config "lightslice slices 64, clusters 100:::--method lightslice -p slices=64 -p clusters=100 $common" \
  --config "lightslice slices 256, clusters 300:::--method lightslice $common" \
  --config "lightslice slices 256, clusters 1000:::--method lightslice -p clusters=1000 $common" \
  --config "importance caching 64 samples:::--method importance-caching -p direct=vpl $common" \
  --config "importance caching 256 samples:::--method importance-caching -p direct=vpl -p samples=256 $common" \
  --config "lightcuts 2%:::--method lightcuts $common" \
  --config "lightcuts 5%, max cut 300:::--method lightcuts -p threshold=0.05 -p max_cut=300 $common" \
  --config "stochastic lightcuts cut 32:::--method stochastic-lightcuts $common" \
  --config "stochastic lightcuts cut 128:::--method stochastic-lightcuts -p cut_size=128 $common"
