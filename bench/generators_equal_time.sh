#!/usr/bin/env bash
# Equal-time comparison of the VPL generators of §4.2 (issue 17): random-walk, rejection,
# metropolis and camera, each through brute force (`--method ir`) and Lightcuts (`--method
# lightcuts`) with the presets' defaults, and the path tracer, against a reference; with the
# share of VPL flux that reaches the image (vpl_image_share: the mean over VPLs of the image
# radiance each gives per watt of its flux) and the VPLs generated per second.
#   bash bench/generators_equal_time.sh SCENE REFERENCE.exr WIDTH HEIGHT [BUDGETS...]
# Prints one Markdown table per budget (bench/bench_table.py); paste them into RESULTS.md.
# Also writes, beside the tables ($BENCH_OUT, default out/bench/NAME-SCENE/): tables.md,
# runs.json, relmse_vs_time.png (log-log, bench/tools/plots.py) and report.html (manylight report).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/tools/bench_outputs.sh
scene=$1 ref=$2 w=$3 h=$4
shift 4
[ $# -gt 0 ] && budgets=("$@") || budgets=(20 60)
bench_outputs_init generators_equal_time "$scene"
for t in "${budgets[@]}"; do
  echo "### ${t} s, ${w}x${h}: $scene"
  configs=(--config "path tracer:::--method path --width $w --height $h --time-limit $t")
  for e in ir lightcuts; do
    for g in random-walk rejection metropolis camera; do
      configs+=(--config "$e, $g:::--method $e --generator $g --width $w --height $h --time-limit $t")
    done
  done
  /usr/bin/python3 bench/bench_table.py "$scene" "$ref" $(bench_outputs_args "$t") "${configs[@]}" --stat vpl_image_share --stat vpls_per_second \
    --stat vpls_per_pass
  echo
done
bench_outputs_finish
