#!/usr/bin/env bash
# Runs each libFuzzer harness (fuzz/) for SECONDS, seeded from ../shared/scenes, JOBS harnesses at
# a time, and prints a Markdown table: harness, runs, coverage, crashes. Exits non-zero when any
# harness found a crash. Build first (clang):
#   CXX=clang++ CC=clang cmake -G Ninja -S . -B build-fuzz -DMANYLIGHT_FUZZ=ON -DMANYLIGHT_TESTS=OFF -DMANYLIGHT_BENCH=OFF
#   cmake --build build-fuzz
#   bash bench/fuzz.sh build-fuzz SECONDS [JOBS]
# A 64 KB input that allocates over 1 GB counts as a finding (-malloc_limit_mb).
# A crash leaves its input in build-fuzz/crashes/<harness>/ (make it a regression test).
set -euo pipefail
cd "$(dirname "$0")/.."
build=$1 seconds=${2:-60} jobs=${3:-1}
shared=../shared/scenes
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seed() {  # seed DIR EXT...: small files of these extensions from the shared scenes
  local dir=$1; shift
  mkdir -p "$dir"
  [ -d "$shared" ] || return 0
  for ext in "$@"; do
    find "$shared" -name "*.$ext" -size -64k -print0 | while IFS= read -r -d '' f; do cp "$f" "$dir/$(echo "$f" | md5sum | cut -c1-12).$ext"; done
  done
}
seed "$work/xml" xml
seed "$work/pbrt" pbrt
seed "$work/gltf" gltf glb
cp tests/data/gltf/cornell-box.gltf tests/data/gltf/cornell-box.glb "$work/gltf/"
seed "$work/obj" obj
seed "$work/ply" ply
seed "$work/image" exr png pfm jpg hdr tga
# Small images of each written format, so the image harness is not slowed by large textures.
"$build/manylight" render --width 8 --height 8 --spp 1 --quiet -o "$work/image/tiny.exr" -o "$work/image/tiny.pfm" \
  -o "$work/image/tiny.png" > /dev/null 2>&1 || true
# FUZZ_HARNESSES="ply:ply image:image" runs a subset (name:corpus pairs).
read -r -a harnesses <<< "${FUZZ_HARNESSES:-mitsuba_xml:xml obj:obj ply:ply image:image pbrt:pbrt gltf:gltf}"
touch "$work/start"  # crashes are counted from here: older ones in crashes/ are earlier runs'
run_one() {  # run_one NAME CORPUS
  local name=$1 corpus=$2
  mkdir -p "$build/crashes/$name"
  "$build/fuzz/fuzz_$name" -max_total_time="$seconds" -print_final_stats=1 -rss_limit_mb=4096 -malloc_limit_mb=1024 -max_len=65536 -timeout=60 \
    -artifact_prefix="$build/crashes/$name/" "$corpus" > "$work/$name.log" 2>&1 || true
}
for h in "${harnesses[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  run_one "${h%%:*}" "$work/${h##*:}" &
done
wait
echo "| harness | seconds | runs | coverage (edges) | crashes | slow units (time alone) |"
echo "|---|---:|---:|---:|---:|---|"
found=0
for h in "${harnesses[@]}"; do
  name=${h%%:*} log=$work/${h%%:*}.log
  runs=$( (grep -o 'stat::number_of_executed_units: [0-9]*' "$log" || true) | awk '{print $2}' | tail -1)
  cov=$( (grep -o 'cov: [0-9]*' "$log" || true) | tail -1 | awk '{print $2}')
  # crash-, leak-, oom-, timeout- files are findings; a slow unit (over 10 s) is run again alone:
  # on a loaded machine most are the load, and its time alone says which.
  crashes=$(find "$build/crashes/$name" -type f -newer "$work/start" ! -name 'slow-unit-*' | wc -l)
  slow=""
  for f in $(find "$build/crashes/$name" -type f -newer "$work/start" -name 'slow-unit-*'); do
    t0=$(date +%s.%N)
    "$build/fuzz/fuzz_$name" "$f" > /dev/null 2>&1 || true
    slow="$slow $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.2f s", b-a}')"
  done
  [ "$crashes" = 0 ] || { found=1; grep -m1 -A12 'ERROR\|==ERROR\|deadly signal\|uncaught' "$log" >&2 || true; }
  echo "| fuzz_$name | $seconds | ${runs:-?} | ${cov:-?} | $crashes | ${slow:-none} |"
done
exit $found
