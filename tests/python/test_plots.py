"""The bench side: bench_table.py --runs-json gathers runs one budget after another, and
bench/tools/plots.py draws them (relMSE against time) and Google Benchmark's scaling rows
(time against lights) as log-log PNGs; bad input is refused naming the file."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import run_cli

REPO = Path(__file__).resolve().parents[2]
PLOTS = REPO / "bench" / "tools" / "plots.py"


def tool(*args):
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, timeout=120)


def png_pixels(path):
    import matplotlib.image
    return matplotlib.image.imread(path)


def test_bench_table_runs_file_plot_and_report(exe, tmp_path):
    ref = tmp_path / "ref.exr"
    run_cli(exe, "render", "--spp", "8", "--width", "16", "--height", "12", "-q", "-o", ref)
    runs = tmp_path / "runs.json"
    for spp in (1, 4):  # two "budgets", one call each, as the equal-time scripts do
        proc = tool(REPO / "bench" / "bench_table.py", "--bin", exe, "--keep", tmp_path / f"k{spp}",
                    "--runs-json", runs, "", ref,  # scene "": the built-in Cornell box
                    "--config", f"path:::--method path --width 16 --height 12 --spp {spp} --time-limit {0.05 * spp}")
        assert proc.returncode == 0, proc.stderr
    data = json.loads(runs.read_text())
    assert data["manylight_runs"] == 1 and len(data["runs"]) == 2
    first = data["runs"][0]
    assert first["series"] == "path" and first["label"] == "path, 0.05 s" and first["time_limit"] == 0.05
    assert Path(first["image"]).is_file() and Path(first["stats"]).is_file()
    assert first["relmse"] > 0 and first["seconds"] > 0
    out = tmp_path / "plot.png"
    proc = tool(PLOTS, "relmse-time", runs, "-o", out)
    assert proc.returncode == 0, proc.stderr
    px = png_pixels(out)
    assert px.shape[0] > 300 and px[..., :3].std() > 0.01
    # The same runs file makes a report page.
    assert "2 run(s)" in run_cli(exe, "report", runs, "-o", tmp_path / "page.html").stdout


def test_time_against_lights_from_google_benchmark_json(tmp_path):
    bench = {"context": {}, "benchmarks": [
        {"name": f"BM_LightcutsShade/{n}/real_time", "run_name": f"BM_LightcutsShade/{n}/real_time",
         "run_type": "iteration", "real_time": t, "time_unit": "ms"} for n, t in [(1000, 40), (10000, 200), (100000, 250)]
    ] + [{"name": "BM_BruteForceShade/1000/real_time", "run_type": "iteration", "real_time": 15e6, "time_unit": "ns"}]}
    src = tmp_path / "b.json"
    src.write_text(json.dumps(bench))
    out = tmp_path / "t.png"
    proc = tool(PLOTS, "time-lights", src, "-o", out, "--filter", "Shade")
    assert proc.returncode == 0, proc.stderr
    assert png_pixels(out)[..., :3].std() > 0.01


@pytest.mark.parametrize("content,message", [
    ("{", "invalid JSON at line 1"),
    ('{"runs": []}', "not a runs file"),
    ('{"manylight_runs": 1, "runs": [{"label": "x"}]}', "run 1 has no numeric"),
])
def test_bad_input_is_refused_naming_the_file(tmp_path, content, message):
    src = tmp_path / "in.json"
    src.write_text(content)
    proc = tool(PLOTS, "relmse-time", src, "-o", tmp_path / "p.png")
    assert proc.returncode == 1 and f"plots: {src}" in proc.stderr and message in proc.stderr
    assert not (tmp_path / "p.png").exists() and list(tmp_path.glob("*.tmp-*")) == []
