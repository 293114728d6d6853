"""`manylight report` in a real browser: headless Chromium loads the page; the page's own
script writes what it found into the DOM (#selfcheck: every image decoded at the film size,
every crop drawn with non-uniform pixels, the table's cells read back, a wheel zoom on one
view followed by every view, the reset, flip); this test checks those
against the inputs (relMSE as `manylight compare` prints it, times from the stats JSON), and
that a screenshot of the page is not blank. Chromium absent: skipped with the reason, except
under CI (CI=true), which installs it and where the test must run."""
import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from conftest import cli_error, run_cli

SIZE = ["--width", "48", "--height", "36"]


def chromium():
    path = shutil.which("chromium") or shutil.which("chromium-browser")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (scripts/install-deps.sh installs it); CI must run this test")
        pytest.skip("chromium is not installed (apt-get install chromium): the report's browser test did not run")
    return path


def browser(tmp_path, *args):
    env = {k: v for k, v in os.environ.items() if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    env["HOME"] = str(tmp_path)  # the profile and crash dumps stay in the test's folder
    cmd = [chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
           "--no-first-run", "--disable-extensions", f"--user-data-dir={tmp_path / 'profile'}",
           "--virtual-time-budget=5000", *args]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr[-2000:]
    return proc.stdout


@pytest.fixture(scope="module")
def report(exe, tmp_path_factory):
    d = tmp_path_factory.mktemp("report")
    ref = d / "ref.exr"
    run_cli(exe, "render", "--method", "path", "--spp", "16", "--seed", "7", *SIZE, "-q", "-o", ref)
    run_cli(exe, "regions", "-o", d / "regions.exr", *SIZE)
    runs = []
    for series, args in [("path", ["--method", "path"]), ("ir", ["--method", "ir", "--vpls", "50"])]:
        for t in (0.1, 0.3):
            name = f"{series}-{t}"
            run_cli(exe, "render", *args, "--time-limit", t, "--seed", "1", *SIZE, "-q", "-o", d / f"{name}.exr",
                    "--stats-json", d / f"{name}.json")
            runs.append({"label": f"{series}, {t} s", "series": series, "image": f"{name}.exr",
                         "stats": f"{name}.json", "time_limit": t, "command": " ".join(map(str, args))})
    (d / "runs.json").write_text(json.dumps({"manylight_runs": 1, "title": "browser test", "reference": "ref.exr",
                                             "regions": "regions.exr", "runs": runs}))
    page = d / "page.html"
    out = run_cli(exe, "report", d / "runs.json", "--crop", "0,0,12,12", "-o", page).stdout
    assert "4 run(s)" in out
    return d, page, runs


def test_page_is_self_contained(report):
    _, page, _ = report
    text = page.read_text()
    # No file or network fetch: every image is a data URI; the only URL is the SVG namespace.
    assert not re.search(r"""(src|href)\s*=\s*["'](?!data:)""", text)
    assert "<link" not in text and "@import" not in text
    assert set(re.findall(r"https?://[^\s\"'<>]+", text)) <= {"http://www.w3.org/2000/svg"}


def test_browser_decodes_every_image_and_shows_the_input_numbers(exe, report, tmp_path):
    d, page, runs = report
    dom = browser(tmp_path, "--dump-dom", page.as_uri())
    m = re.search(r'<pre id="selfcheck" data-status="(\w+)">(.*?)</pre>', dom, re.S)
    assert m, "the page's self-check did not run:\n" + dom[-2000:]
    check = json.loads(html.unescape(m.group(2)))
    assert m.group(1) == "ok", check
    # The reference and 4 runs, each with its error map, in the grids, the compare view and the crops' sources.
    assert check["expected_images"] == 5
    # 5 in the image grid, 4 relMSE maps, 2 in the compare view, 5 sources of the crops.
    assert check["decoded"] == check["images"] == 5 + 4 + 2 + 5 and not check["failed"]
    # The corners' crop (the built-in Cornell box has no glossy pixels) and the --crop, by 5 images.
    assert check["crops"] == check["crops_drawn"] == 2 * 5
    assert check["plot_points"] == 4
    # A wheel zoom on one view moved every view (5 images, 4 maps, the compare view); reset, flip.
    assert check["views"] == 10 and check["zoom_synced"] and check["reset_works"] and check["flip_works"]
    header, rows = check["table"][0], {r[0]: r for r in check["table"][1:]}
    col = {name: i for i, name in enumerate(header)}
    for r in runs:
        row = rows[r["label"]]
        line = run_cli(exe, "compare", d / r["image"], d / "ref.exr", "--regions", d / "regions.exr").stdout
        values = dict(kv.split("=") for kv in line.split())
        assert row[col["relMSE"]] == values["relmse"]
        assert row[col["relMSE corners"]] == values["relmse_corner"]
        stats = json.loads((d / r["stats"]).read_text())
        assert row[col["time (s)"]] == f"{stats['total_seconds']:.3f}"
        assert row[col["spp"]] == str(stats["spp"]) and row[col["passes"]] == str(stats["passes"])
        assert row[col["render (s)"]] == f"{stats['seconds']['render']:.3f}"
        assert row[col["budget (s)"]] == f"{r['time_limit']:g}"


def test_screenshot_is_not_blank(report, tmp_path):
    import matplotlib.image
    import numpy as np
    _, page, _ = report
    shot = tmp_path / "shot.png"
    browser(tmp_path, f"--screenshot={shot}", "--window-size=1000,900", "--hide-scrollbars", page.as_uri())
    px = matplotlib.image.imread(shot)
    assert px.shape[0] >= 900 and px.shape[1] >= 1000
    colours = np.unique((px[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0)
    assert len(colours) > 200, f"only {len(colours)} colours: a blank page?"
    # The compare view (dark, with the image in it) is drawn, not only the page background.
    assert px[..., :3].std() > 0.1


def test_report_errors(exe, report, tmp_path):
    d, _, _ = report
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"manylight_runs": 1, "reference": str(d / "ref.exr"), "runs": [{"imag": "x.exr"}]}))
    assert cli_error(exe, "report", bad, "-o", tmp_path / "p.html") == \
        f"runs file '{bad}', run 1: unknown key \"imag\" (label, series, image, stats, time_limit, command, seconds, relmse)"
    small = tmp_path / "small.exr"
    run_cli(exe, "render", "--spp", "1", "--width", "8", "--height", "8", "-q", "-o", small)
    msg = cli_error(exe, "report", small, "--reference", d / "ref.exr", "-o", tmp_path / "p.html")
    assert msg.startswith(f"comparing '{small}' with reference '{d / 'ref.exr'}'")
    assert not (tmp_path / "p.html").exists()  # nothing written, no temporary left
    assert [p.name for p in tmp_path.iterdir() if ".tmp-" in p.name] == []
    assert "must end in .html" in cli_error(exe, "report", small, "--reference", small, "-o", tmp_path / "p.htm")
