#!/usr/bin/env bash
# The Lightcuts scaling rows of bench/RESULTS.md: brute force, Lightcuts, Stochastic Lightcuts
# and the light tree build at 10^3..10^6 lights (Google Benchmark, bench/bench_lightcuts.cpp;
# MANYLIGHT_BENCH_LC_SCENE picks the scene), and their log-log plot of time against lights.
#   bash bench/lightcuts_scaling.sh [BUILD_DIR] [EXTRA BENCHMARK ARGS...]
# Writes $BENCH_OUT (default out/bench/lightcuts_scaling/): scaling.json (Google Benchmark's
# JSON), scaling.txt (its console table) and time_vs_lights.png (bench/tools/plots.py).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
shift || true
out=${BENCH_OUT:-out/bench/lightcuts_scaling}
mkdir -p "$out"
"$build/bench/manylight_bench" --benchmark_filter='BM_(BruteForceShade|LightcutsShade|StochasticLightcutsShade|LightTreeBuild)' \
  --benchmark_out="$out/scaling.json" --benchmark_out_format=json "$@" | tee "$out/scaling.txt"
/usr/bin/python3 bench/tools/plots.py time-lights "$out/scaling.json" -o "$out/time_vs_lights.png" \
  --title "time against lights (${MANYLIGHT_BENCH_LC_SCENE:-default scene})"
echo "Plot: \`$out/time_vs_lights.png\`."
