#!/usr/bin/env bash
# Equal-time comparison of instant radiosity configurations against the reference path
# tracer (issue: instant radiosity). For each time budget, every configuration renders for
# that long (--time-limit) and is measured against a converged reference with relMSE.
#   bash bench/ir_equal_time.sh SCENE REFERENCE.exr WIDTH HEIGHT [BUDGETS...]
# Prints one Markdown table per budget (bench/bench_table.py); paste them into RESULTS.md.
# Also writes, beside the tables ($BENCH_OUT, default out/bench/NAME-SCENE/): tables.md,
# runs.json, relmse_vs_time.png (log-log, bench/tools/plots.py) and report.html (manylight report).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/tools/bench_outputs.sh
scene=$1 ref=$2 w=$3 h=$4
shift 4
[ $# -gt 0 ] && budgets=("$@") || budgets=(5 20 60)
bench_outputs_init ir_equal_time "$scene"
for t in "${budgets[@]}"; do
  echo "### ${t} s, ${w}x${h}: $(basename "$scene")"
  /usr/bin/python3 bench/bench_table.py "$scene" "$ref" $(bench_outputs_args "$t") \
    --config "path tracer:::--method path --width $w --height $h --time-limit $t" \
    --config "ir unbounded, NEE direct, 100 VPLs/pass:::--method ir --vpls 100 --clamp none --width $w --height $h --time-limit $t" \
    --config "ir clamping 0.05, NEE direct:::--method ir --vpls 100 -p clamping=0.05 --width $w --height $h --time-limit $t" \
    --config "ir clamping 0.1, NEE direct:::--method ir --vpls 100 -p clamping=0.1 --width $w --height $h --time-limit $t" \
    --config "ir unbounded, direct as VPLs:::--method ir --vpls 100 --clamp none -p direct=vpl --width $w --height $h --time-limit $t" \
    --config "ir clamping 0.05, direct as VPLs:::--method ir --vpls 100 -p clamping=0.05 -p direct=vpl --width $w --height $h --time-limit $t"
  echo
done
bench_outputs_finish
