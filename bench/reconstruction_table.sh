#!/usr/bin/env bash
# Reconstruction cuts (Walter et al. 2005, §5) against plain Lightcuts and brute force over one
# VPL set per image (same seed, same generator: identical VPLs): time, relMSE against brute
# force, shading time, average cut, shadow rays per receiver, the share of pixels that were
# samples and the clusters discarded per reconstructed pixel. 1 receiver per pixel, one pass.
#   bash bench/reconstruction_table.sh SCENE WIDTH HEIGHT [VPLS] [CLAMPING]
# Renders the brute-force image first (it is the reference and the slowest; its time is in the
# table's heading, not rendered twice), then prints one Markdown table.
set -euo pipefail
cd "$(dirname "$0")/.."
scene=$1 w=$2 h=$3
n=${4:-100000}
clamping=${5:-0.05}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
common="--vpls $n -p clamping=$clamping --width $w --height $h --spp 1 --seed 1 -q"
build/manylight render "$scene" --method ir -p direct=vpl $common -o "$tmp/brute.exr" --stats-json "$tmp/brute.json" >&2
figure() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get('$1', d['seconds'].get('$1')))" "$tmp/brute.json"; }
echo "### $(basename "$(dirname "$scene")"), ${w}x${h}, $n VPLs (direct light as VPLs), clamping $clamping; relMSE against brute force"
echo
echo "Brute force (\`manylight render $scene --method ir -p direct=vpl $common\`): $(figure total_seconds) s, shading $(figure shading) s."
echo
/usr/bin/python3 bench/bench_table.py "$scene" "$tmp/brute.exr" \
  --stat shading --stat avg_cut_size --stat shadow_rays_per_receiver \
  --stat reconstruction_sample_fraction --stat reconstruction_discarded_per_pixel \
  --config "lightcuts 2%:::--method lightcuts $common" \
  --config "lightcuts 2%, reconstruction spacing 4:::--method lightcuts -p reconstruction=4 $common" \
  --config "lightcuts 2%, reconstruction spacing 8:::--method lightcuts -p reconstruction=8 $common" \
  --config "lightcuts 2%, reconstruction spacing 16:::--method lightcuts -p reconstruction=16 $common"
