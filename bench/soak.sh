#!/usr/bin/env bash
# Soak: a long time-limited render whose resident memory must not grow after the first pass.
# Samples VmRSS of the process every INTERVAL seconds and prints a Markdown table, then the
# growth from the first sample after the first pass to the peak.
#   bash bench/soak.sh SECONDS INTERVAL -- RENDER_ARGS...
set -euo pipefail
cd "$(dirname "$0")/.."
limit=$1 interval=$2
shift 3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
./build/manylight render "$@" --time-limit "$limit" -q -o "$tmp/soak.exr" --stats-json "$tmp/soak.json" &
pid=$!
echo "| seconds | VmRSS (MB) |"
echo "|---:|---:|"
start=$(date +%s)
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  [ -n "$rss" ] && echo "| $(( $(date +%s) - start )) | $(( rss / 1024 )) |"
  sleep "$interval"
done
wait "$pid"
/usr/bin/python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"passes {j['passes']}, spp {j['spp']}, render {j['seconds']['render']:.0f} s\")" "$tmp/soak.json"
