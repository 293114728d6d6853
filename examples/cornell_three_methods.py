#!/usr/bin/python3
# %% [markdown]
# # The Cornell box with three methods, from Python
#
# Renders the built-in Cornell box with the reference path tracer (a converged reference),
# then with three methods at two equal-time budgets each — the path tracer, instant radiosity
# with clamping, and Lightcuts — measures each against the reference with relMSE, and writes
# one HTML comparison page (`manylight report`). Cells are marked `# %%` (Jupyter, VS Code).
#
#     PYTHONPATH=build/python /usr/bin/python3 examples/cornell_three_methods.py [OUT_DIR] [--quick]

# %%
import json
import sys
import time
from pathlib import Path

import manylight as ml

args = [a for a in sys.argv[1:] if not a.startswith("--")]
quick = "--quick" in sys.argv
out = Path(args[0] if args else "out/example")
out.mkdir(parents=True, exist_ok=True)
size = dict(width=96, height=96) if quick else dict(width=256, height=256)
budgets = (0.5, 1.5) if quick else (2.0, 8.0)

# %% The reference: the path tracer, many samples.
t = time.monotonic()
reference = ml.render(method="path", spp=256 if quick else 2048, seed=1000, **size)
ml.write_image(out / "reference.exr", reference)
print(f"reference {reference.shape[1]}x{reference.shape[0]}, {time.monotonic() - t:.1f} s")

# %% Corner and glossy pixel masks, for region-wise errors and the page's crops.
ml.write_image(out / "regions.exr", ml.regions(**size))

# %% Three methods, each at two budgets: image, statistics, relMSE.
methods = {
    "path tracer": dict(method="path"),
    "instant radiosity, clamping 0.1": dict(method="ir", params={"vpls": 100, "clamping": 0.1}),
    # A time limit always renders one whole pass: keep Lightcuts' pass short enough for the budget.
    "lightcuts": dict(method="lightcuts", params={"vpls": 1000 if quick else 10000, "clamping": 0.05}),
}
runs = []
for label, options in methods.items():
    for budget in budgets:
        r = ml.render_result(time_limit=budget, seed=1, **options, **size)
        name = f"{options['method']}-{budget:g}s"
        ml.write_image(out / f"{name}.exr", r.image)
        (out / f"{name}.json").write_text(json.dumps(r.stats, indent=2))
        err = ml.compare(r.image, reference)["relmse"]
        print(f"{label:34s} {budget:4g} s budget: {r.stats['total_seconds']:.2f} s, {r.stats['spp']} spp, "
              f"relMSE {err:.3e}")
        runs.append({"label": f"{label}, {budget:g} s", "series": label, "image": f"{name}.exr",
                     "stats": f"{name}.json", "time_limit": budget,
                     "command": f"manylight.render_result(time_limit={budget:g}, **{options})"})

# %% The runs file (the format bench/bench_table.py --runs-json writes) and the report.
runs_file = out / "runs.json"
runs_file.write_text(json.dumps({"manylight_runs": 1, "title": "Cornell box: three methods at equal time",
                                 "reference": "reference.exr", "regions": "regions.exr", "runs": runs}, indent=1))
n = ml.report(out / "report.html", runs=runs_file)
print(f"report of {n} runs: {out / 'report.html'}")
