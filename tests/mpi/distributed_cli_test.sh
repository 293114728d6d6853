#!/usr/bin/env bash
# CLI tests of distributed rendering (render/distributed_render.h), run by CTest:
#   distributed_cli_test.sh MODE MANYLIGHT WORKDIR
#   mpi-identical  mpirun -np 2 renders path, ir and lightcuts bit-identical to one process
#                  (passes split across ranks; a single-pass render split into row bands), and
#                  a part rendered by two ranks merges exactly
#   split-merge    farm parts (--pixel-bounds, --passes-range) merged == the whole job; merges
#                  of incomplete, foreign or overlapping parts and pixel splits of MRCS refused
#   killed-rank    rank 1 killed mid-job: the job fails with a message and a checkpoint that
#                  --resume finishes with one process, bit-identical to the whole job
set -euo pipefail
mode=$1 ml=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work"
mpirun=(mpirun -np 2 --oversubscribe)
if [ "$(id -u)" = 0 ]; then mpirun+=(--allow-run-as-root); fi
fail() { echo "FAIL: $*" >&2; exit 1; }
same() { cmp -s "$1" "$2" || fail "$1 and $2 differ"; echo "ok: $1 == $2"; }

case $mode in
mpi-identical)
  film=(--width 40 --height 32 -t 1 -q)
  for m in "path --spp 12" "ir --passes 3 --vpls 150" "lightcuts --passes 3 --vpls 150" "lightcuts --spp 2 --vpls 150"; do
    name=${m%% *}-$(echo "$m" | tr -dc '0-9')
    # shellcheck disable=SC2086
    "$ml" render "${film[@]}" -m $m -o "$name-single.exr"
    # shellcheck disable=SC2086
    "${mpirun[@]}" "$ml" render "${film[@]}" -m $m -o "$name-mpi.exr" --stats-json "$name.json"
    same "$name-single.exr" "$name-mpi.exr"
    grep -q '"mpi_ranks": 2' "$name.json" || fail "$name.json does not name 2 ranks"
  done
  # A farm part rendered by two ranks (its one pass in two row bands) merges exactly too.
  o=(--width 40 --height 32 --spp 8 -m path -t 1 -q)  # 4 passes: 1, 2, 4, 1 spp
  "$ml" render "${o[@]}" -o whole.exr
  "$ml" render "${o[@]}" --passes-range 0:3 -o first.exr
  "${mpirun[@]}" "$ml" render "${o[@]}" --passes-range 3:4 -o last.exr
  "$ml" merge first.exr last.exr -o merged.exr
  same whole.exr merged.exr
  ;;
split-merge)
  o=(--width 40 --height 32 --spp 8 -m path -t 1 -q)  # 4 passes: 1, 2, 4, 1 spp
  "$ml" render "${o[@]}" -o whole.exr
  "$ml" render "${o[@]}" --pixel-bounds 0,40,0,13 --passes-range 0:2 -o a.exr
  "$ml" render "${o[@]}" --pixel-bounds 0,40,13,32 --passes-range 0:2 -o b.exr
  "$ml" render "${o[@]}" --pixel-bounds 0,17,0,32 --passes-range 2:4 -o c.exr
  "$ml" render "${o[@]}" --pixel-bounds 17,40,0,32 --passes-range 2: -o d.exr
  "$ml" merge d.exr a.exr c.exr b.exr -o merged.exr
  same whole.exr merged.exr
  # A part missing (its process died): the gap is named and nothing is written.
  if "$ml" merge a.exr b.exr c.exr -o missing.exr 2> missing.txt; then fail "merge of an incomplete set succeeded"; fi
  grep -q "passes 2:4 missing for 736 pixels within \[17,40) x \[0,32)" missing.txt || { cat missing.txt; fail "missing part not reported"; }
  [ ! -e missing.exr ] || fail "an incomplete merge wrote its output"
  # A part of another job (other spp) and overlapping parts are refused.
  "$ml" render --width 40 --height 32 --spp 9 -m path -t 1 -q --pixel-bounds 17,40,0,32 --passes-range 2: -o foreign.exr
  if "$ml" merge a.exr b.exr c.exr foreign.exr -o x.exr 2> foreign.txt; then fail "merge of a foreign part succeeded"; fi
  grep -q "is a part of another job" foreign.txt || { cat foreign.txt; fail "foreign part not reported"; }
  if "$ml" merge a.exr a.exr b.exr c.exr d.exr -o x.exr 2> overlap.txt; then fail "merge of overlapping parts succeeded"; fi
  grep -q "must not overlap" overlap.txt || { cat overlap.txt; fail "overlap not reported"; }
  # Bad splits are refused with the option named.
  expect_error() {  # expect_error TEXT ARGS...: the command fails and says TEXT
    local text=$1
    shift
    if "$ml" render "${o[@]}" "$@" 2> err.txt; then fail "accepted: $*"; fi
    grep -qF -- "$text" err.txt || { cat err.txt; fail "no '$text' for: $*"; }
  }
  expect_error "are empty or not inside the 40x32 film" --pixel-bounds 0,41,0,13 -o x.exr
  expect_error "give x0,x1,y0,y1" --pixel-bounds 0,4,0 -o x.exr
  expect_error "a:b needs a < b <= 4" --passes-range 2:9 -o x.exr
  expect_error "give one output, -o PART.exr" --pixel-bounds 0,4,0,4 -o x.png
  expect_error "not --time-limit" --pixel-bounds 0,4,0,4 --time-limit 2 -o x.exr
  # An image-global method: pixel splits refused, pass splits exact.
  g=(--width 40 --height 32 -m mrcs --passes 3 --vpls 100 -t 1 -q)
  if "$ml" render "${g[@]}" --pixel-bounds 0,20,0,32 -o x.exr 2> global.txt; then fail "MRCS pixel split accepted"; fi
  grep -q "shades the whole image at once" global.txt || { cat global.txt; fail "MRCS refusal unclear"; }
  "$ml" render "${g[@]}" -o mrcs-whole.exr
  "$ml" render "${g[@]}" --passes-range 0:1 -o m0.exr
  "$ml" render "${g[@]}" --passes-range 1:3 -o m1.exr
  "$ml" merge m0.exr m1.exr -o mrcs-merged.exr
  same mrcs-whole.exr mrcs-merged.exr
  ;;
killed-rank)
  o=(--width 32 --height 32 --spp 256 -m path -t 1 -q)  # 20 passes
  "$ml" render "${o[@]}" -o whole.exr
  "${mpirun[@]}" "$ml" render "${o[@]}" --checkpoint ck.bin --checkpoint-every 0.001 -o killed.exr 2> err.txt &
  launcher=$!
  for _ in $(seq 1 3000); do [ -e ck.bin ] && break; sleep 0.01; done
  [ -e ck.bin ] || fail "no checkpoint appeared"
  rank1=""
  for p in $(ps -o pid= --ppid "$launcher"); do
    if tr '\0' '\n' < "/proc/$p/environ" 2>/dev/null | grep -qx 'OMPI_COMM_WORLD_RANK=1'; then rank1=$p; fi
  done
  [ -n "$rank1" ] || fail "rank 1 not found among mpirun's children"
  kill -9 "$rank1"
  rc=0
  wait "$launcher" || rc=$?
  cat err.txt
  [ "$rc" != 0 ] || fail "the job with a killed rank exited 0 (did it finish before the kill?)"
  grep -q "the job stopped after [0-9]* of its passes" err.txt || fail "no message from rank 0"
  grep -q "Checkpoint 'ck.bin' holds them" err.txt || fail "the message names no checkpoint"
  [ ! -e killed.exr ] || fail "the failed job wrote an image"
  passes=$(od -An -t d4 -j 16 -N 4 ck.bin | tr -d ' ')
  [ "$passes" -gt 0 ] && [ "$passes" -lt 20 ] || fail "checkpoint holds $passes passes, not part of the job"
  "$ml" render "${o[@]}" --resume ck.bin -o resumed.exr
  same whole.exr resumed.exr
  ;;
*) fail "unknown mode $mode" ;;
esac
