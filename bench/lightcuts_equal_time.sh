#!/usr/bin/env bash
# Equal-time relMSE of Lightcuts, Stochastic Lightcuts and plain IR (same bounded point-VPL
# kernel, direct light as VPLs) against the path tracer (issue: Lightcuts).
#   bash bench/lightcuts_equal_time.sh SCENE REFERENCE.exr WIDTH HEIGHT [BUDGETS...]
# Also writes, beside the tables ($BENCH_OUT, default out/bench/NAME-SCENE/): tables.md,
# runs.json, relmse_vs_time.png (log-log, bench/tools/plots.py) and report.html (manylight report).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/tools/bench_outputs.sh
scene=$1 ref=$2 w=$3 h=$4
shift 4
[ $# -gt 0 ] && budgets=("$@") || budgets=(20 60)
bench_outputs_init lightcuts_equal_time "$scene"
for t in "${budgets[@]}"; do
  echo "### ${t} s, ${w}x${h}: $scene"
  /usr/bin/python3 bench/bench_table.py "$scene" "$ref" $(bench_outputs_args "$t") \
    --config "path tracer:::--method path --width $w --height $h --time-limit $t" \
    --config "ir, 100 VPLs/pass, clamping 0.05, direct as VPLs:::--method ir --vpls 100 -p clamping=0.05 -p direct=vpl --width $w --height $h --time-limit $t" \
    --config "lightcuts 2%, 10000 VPLs/pass, clamping 0.05:::--method lightcuts --vpls 10000 -p clamping=0.05 --width $w --height $h --time-limit $t" \
    --config "stochastic lightcuts, cut 32, 10000 VPLs/pass, clamping 0.05:::--method stochastic-lightcuts --vpls 10000 -p clamping=0.05 --width $w --height $h --time-limit $t"
  echo
done
bench_outputs_finish
