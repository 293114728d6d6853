# Sourced by the equal-time scripts: their outputs besides the Markdown tables on stdout.
#   bench_outputs_init NAME SCENE   out=${BENCH_OUT:-out/bench/NAME-SCENE}; stdout is also
#                                   written to $out/tables.md; a fresh $out/runs.json
#   bench_outputs_args BUDGET       the bench_table.py options that keep the images and add
#                                   the runs to $out/runs.json
#   bench_outputs_finish            $out/relmse_vs_time.png (bench/tools/plots.py, log-log)
#                                   and $out/report.html (manylight report: images, error
#                                   maps, crops, table, error-against-time plot)
bench_outputs_init() {
  out=${BENCH_OUT:-out/bench/$1-$(basename "$(dirname "$2")")-$(basename "$2" .xml)}
  mkdir -p "$out"
  rm -f "$out/runs.json"
  exec > >(tee "$out/tables.md")
}
bench_outputs_args() {
  echo "--keep $out/images-$1 --runs-json $out/runs.json"
}
bench_outputs_finish() {
  /usr/bin/python3 bench/tools/plots.py relmse-time "$out/runs.json" -o "$out/relmse_vs_time.png" \
    --title "$(basename "$out")" >&2
  build/manylight report "$out/runs.json" -o "$out/report.html" --title "$(basename "$out")" >&2
  echo "Plot: \`$out/relmse_vs_time.png\`; report: \`$out/report.html\`."
}
