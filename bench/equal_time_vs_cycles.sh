#!/usr/bin/env bash
# Equal time against Cycles (issue 16): in one run, Blender Cycles (Debian's blender, through
# the reference script render_xml.py --time-limit, 2 threads) and our path tracer, `auto` and
# each many-light method with the budget-aware defaults, each for SECONDS of rendering, on
# each scene; prints relMSE against the scene's reference and the ratio to Cycles' relMSE
# (below 1: ours is better).
#   bash bench/equal_time_vs_cycles.sh SECONDS [SCENE.xml REFERENCE.exr WIDTH HEIGHT]...
# With no scene: the Cornell box of ../shared/references/cornell-box (256 x 256). WIDTH and
# HEIGHT must be the reference's. Environment: THREADS (2), BLENDER (/usr/bin/blender),
# METHODS (the many-light presets to run). Markdown on stdout, progress on stderr.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { sed -n 2,10p "$0"; exit 2; }
t=$1
shift
shared=$(cd .. && pwd)/shared
[ -d "$shared" ] || shared=/work/shared
if [ $# -eq 0 ]; then
  set -- "$shared/references/cornell-box/scene.xml" "$shared/references/cornell-box/reference.exr" 256 256
fi
threads=${THREADS:-2}
blender=${BLENDER:-/usr/bin/blender}
methods=${METHODS:-"ir lightcuts progressive-lightcuts stochastic-lightcuts interleaved mrcs lightslice importance-caching mdlc"}
render_xml="$shared/references/cornell-box/render_xml.py"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
while [ $# -ge 4 ]; do
  scene=$1 ref=$2 w=$3 h=$4
  shift 4
  echo "### ${t} s, ${w}x${h}, ${threads} threads: $scene" 
  echo
  # Cycles for the same time (render_xml.py stops after --time-limit seconds of rendering).
  echo "Cycles ..." >&2
  cy="nan"
  if "$blender" -b --factory-startup -P "$render_xml" -- "$scene" --spp 1000000 --time-limit "$t" --seeds 7 \
       --threads "$threads" --override-res "${w},${h}" --out "$tmp/cycles" > "$tmp/cycles.log" 2>&1; then
    cy=$(build/manylight compare "$tmp/cycles_seed7.exr" "$ref" | sed -n 's/.*relmse=\([^ ]*\).*/\1/p')
  else
    echo "Cycles failed; its log:" >&2
    tail -5 "$tmp/cycles.log" >&2
  fi
  cy_s=$(grep -o 'CYCLES_TIME.*seconds=[0-9.]*' "$tmp/cycles.log" | tail -1 | sed 's/.*seconds=//' || true)
  common="--time-limit $t --threads $threads --width $w --height $h"  # the reference's film, whatever the scene says
  args=(--config "path:::--method path $common" --config "auto:::--method auto $common")
  for m in $methods; do args+=(--config "$m:::--method $m $common"); done
  /usr/bin/python3 bench/bench_table.py "$scene" "$ref" "${args[@]}" --stat passes --stat spp --output "$tmp/table.md" \
    > /dev/null || true
  # The table with Cycles' row first and each row's ratio to Cycles.
  /usr/bin/python3 - "$tmp/table.md" "$cy" "${cy_s:-?}" "$t" <<'PY'
import sys
path, cy, cy_s, t = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4]
lines = open(path).read().splitlines()
cyv = float(cy) if cy not in ("", "nan") else float("nan")
out = []
for line in lines:
    if line.startswith("| config"):
        out.append(line + " ratio to Cycles |")
        continue
    if line.startswith("|---"):
        out.append(line + "---:|")
        ncol = line.count("|") - 1
        row = ["Cycles 3.4 (render_xml.py)", f"`--time-limit {t}`", t, f"{cyv:.3e}"] + [""] * (ncol - 4)
        out.append("| " + " | ".join(row) + " | 1 |")
        continue
    if line.startswith("| "):
        cells = [c.strip() for c in line.strip("|").split("|")]
        try:
            ratio = f"{float(cells[3]) / cyv:.2f}"
        except ValueError:
            ratio = "n/a"
        out.append(line + f" {ratio} |")
        continue
    out.append(line)
print("\n".join(out))
print(f"\nCycles: --time-limit {t}, {cy_s} s in its render call (BVH and load included).")
PY
  echo
done
