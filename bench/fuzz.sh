#!/usr/bin/env bash
# Runs each libFuzzer harness (fuzz/) for SECONDS, seeded from ../shared/scenes, and prints a
# Markdown table: harness, runs, coverage, crashes. Build first (clang):
#   CXX=clang++ cmake -G Ninja -S . -B build-fuzz -DMANYLIGHT_FUZZ=ON -DMANYLIGHT_TESTS=OFF -DMANYLIGHT_BENCH=OFF
#   cmake --build build-fuzz
#   bash bench/fuzz.sh build-fuzz SECONDS
# A crash leaves its input in build-fuzz/crashes/<harness>/ (make it a regression test).
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1 seconds=${2:-60}
shared=../shared/scenes
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seed() {  # seed DIR EXT...: small files of these extensions from the shared scenes
  local dir=$1; shift
  mkdir -p "$dir"
  for ext in "$@"; do
    find "$shared" -name "*.$ext" -size -200k -print0 | while IFS= read -r -d '' f; do cp "$f" "$dir/$(echo "$f" | md5sum | cut -c1-12).$ext"; done
  done
}
seed "$work/xml" xml
seed "$work/obj" obj
seed "$work/ply" ply
seed "$work/image" exr png pfm
echo "| harness | seconds | runs | coverage (edges) | crashes |"
echo "|---|---:|---:|---:|---:|"
for h in mitsuba_xml:xml obj:obj ply:ply image:image; do
  name=${h%%:*} corpus=$work/${h##*:}
  mkdir -p "$build/crashes/$name"
  log=$work/$name.log
  set +e
  "$build/fuzz/fuzz_$name" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=4096 -artifact_prefix="$build/crashes/$name/" \
    "$corpus" > "$log" 2>&1
  set -e
  runs=$( (grep -o 'stat::number_of_executed_units: [0-9]*' "$log" || true) | awk '{print $2}' | tail -1)
  cov=$( (grep -o 'cov: [0-9]*' "$log" || true) | tail -1 | awk '{print $2}')
  crashes=$(find "$build/crashes/$name" -type f | wc -l)
  echo "| fuzz_$name | $seconds | ${runs:-?} | ${cov:-?} | $crashes |"
done
