#!/usr/bin/env bash
# Distributed rendering throughput (issue 21): path, ir and lightcuts at 10^5 VPLs on the
# shared McGuire Cornell box, rendered by 1 process and by `mpirun -np 2` (one thread per rank),
# each REPS times (median of the render seconds rank 0 reports). Prints a Markdown table with the
# speed-up, the bytes a rank sends rank 0 per pass, the measured per-pass costs, and a model of
# the speed-up at 8, 64 and 512 ranks for a 1920x1080 frame built from those costs.
#   bash bench/mpi_throughput.sh [BUILD_DIR] [REPS] [NETWORK_GBIT]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build} reps=${2:-3} gbit=${3:-10}
ml=$(realpath "$build/manylight")
scene=$(realpath ../shared/scenes/cornell-box-mcguire/CornellBox-Original.obj)
mpirun=(mpirun -np 2 --oversubscribe --bind-to none)
if [ "$(id -u)" = 0 ]; then mpirun+=(--allow-run-as-root); fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
configs=(
  "path|--method path --width 96 --height 96 --spp 64"
  "ir|--method ir --vpls 100000 --width 12 --height 12 --passes 4"
  "lightcuts|--method lightcuts --vpls 100000 --width 32 --height 32 --passes 4"
)
for c in "${configs[@]}"; do
  name=${c%%|*} opts=${c#*|}
  for r in $(seq 1 "$reps"); do
    # CPU seconds (user + sys) of all processes, from bash's `time` (mpirun reaps its ranks).
    TIMEFORMAT='%U %S'
    # shellcheck disable=SC2086
    { time "$ml" render "$scene" $opts -t 1 -q -o "$work/x.exr" --stats-json "$work/$name-1-$r.json" 2> /dev/null; } 2> "$work/$name-1-$r.cpu"
    # shellcheck disable=SC2086
    { time "${mpirun[@]}" "$ml" render "$scene" $opts -t 1 -q -o "$work/y.exr" --stats-json "$work/$name-2-$r.json" 2> /dev/null; } 2> "$work/$name-2-$r.cpu"
    cmp -s "$work/x.exr" "$work/y.exr" || { echo "$name: the 2-rank image differs from the 1-process one" >&2; exit 1; }
  done
done
/usr/bin/python3 - "$work" "$reps" "$gbit" <<'PY'
import json, statistics, sys
work, reps, gbit = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
films = {"path": (96, 96), "ir": (12, 12), "lightcuts": (32, 32)}
frame = 1920 * 1080
bw = gbit * 1e9 / 8  # bytes per second into rank 0
print(f"| method | film | passes | 1 rank (s) | 2 ranks (s) | speed-up | CPU s, 1 rank | CPU s, 2 ranks | bytes sent per pass | per pass: VPLs + tree (s) | per pass: shading per pixel (us) | rank 0 adds per pixel (ns) |")
print("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
cpu = lambda f: sum(float(x) for x in open(f).read().split())
model = []
for name, (w, h) in films.items():
    one = [json.load(open(f"{work}/{name}-1-{r}.json")) for r in range(1, reps + 1)]
    two = [json.load(open(f"{work}/{name}-2-{r}.json")) for r in range(1, reps + 1)]
    t1 = statistics.median(s["seconds"]["render"] for s in one)
    t2 = statistics.median(s["seconds"]["render"] for s in two)
    passes = one[0]["passes"]
    sec = lambda s, k: s["seconds"].get(k, 0.0)
    fixed = statistics.median((sec(s, "vpl_generation") + sec(s, "light_tree")) / passes for s in one)
    shade = statistics.median((sec(s, "render") - sec(s, "vpl_generation") - sec(s, "light_tree")) / passes / (w * h) for s in one)
    sent = two[0]["values"]["mpi_bytes_per_remote_pass"]
    add = statistics.median(s["values"]["mpi_add_seconds"] / (passes * w * h) for s in two)
    c1 = statistics.median(cpu(f"{work}/{name}-1-{r}.cpu") for r in range(1, reps + 1))
    c2 = statistics.median(cpu(f"{work}/{name}-2-{r}.cpu") for r in range(1, reps + 1))
    print(f"| {name} | {w}x{h} | {passes} | {t1:.2f} | {t2:.2f} | {t1 / t2:.2f}x | {c1:.2f} | {c2:.2f} | {sent:,.0f} | {fixed:.3f} | {shade * 1e6:.1f} | {add * 1e9:.1f} |")
    model.append((name, fixed, shade, add))
print()
print(f"Model, 1920x1080 frame, one thread per rank, {gbit:g} Gbit/s into rank 0:")
print()
print("| method | pass at 1080p (s) | delta per pass (MB) | ranks | by passes: efficiency | one pass in bands: efficiency |")
print("|---|---:|---:|---:|---:|---:|")
delta = frame * 16 + 20
for name, fixed, shade, add in model:
    t_pass = fixed + shade * frame
    for R in (8, 64, 512):
        # By passes: a round is R passes in parallel, then rank 0 takes R-1 deltas and adds R.
        round_t = t_pass + (R - 1) * delta / bw + R * add * frame
        eff_pass = t_pass / round_t
        # One pass in R row bands: every rank makes the VPLs and the light tree again.
        band_t = fixed + shade * frame / R + (R - 1) * (delta / R) / bw + add * frame
        eff_band = t_pass / (R * band_t)
        print(f"| {name} | {t_pass:.1f} | {delta / 1e6:.1f} | {R} | {eff_pass * 100:.1f}% | {eff_band * 100:.1f}% |")
PY
