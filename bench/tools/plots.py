#!/usr/bin/python3
"""Log-log plots for the bench scripts (matplotlib from Debian, /usr/bin/python3).

    plots.py relmse-time RUNS.json... -o relmse_vs_time.png [--title T]
        relMSE against render time, one line per series, from the runs files that
        bench/bench_table.py --runs-json writes (each run's "seconds" and "relmse").
    plots.py time-lights BENCH.json... -o time_vs_lights.png [--filter REGEX] [--title T]
        time against the number of lights, one line per benchmark, from Google Benchmark's
        JSON (--benchmark_out=FILE --benchmark_out_format=json); a benchmark's first
        argument is the light count (BM_LightcutsShade/10000).

The image is written to a temporary beside the target and renamed (whole or not at all).
Exit status 0, 1 on bad input (named with the file), 2 on bad usage.
"""
import argparse
import json
import os
import re
import sys
from collections import OrderedDict


class InputError(Exception):
    pass


def load_json(path):
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}: invalid JSON at line {e.lineno}: {e.msg}")


def relmse_series(paths):
    """{series: [(seconds, relmse)]} from runs files."""
    series = OrderedDict()
    for path in paths:
        data = load_json(path)
        if not isinstance(data, dict) or data.get("manylight_runs") != 1 or not isinstance(data.get("runs"), list):
            raise InputError(f"{path}: not a runs file (expected \"manylight_runs\": 1 and a list \"runs\")")
        for i, run in enumerate(data["runs"], 1):
            seconds, relmse = run.get("seconds"), run.get("relmse")
            if not isinstance(seconds, (int, float)) or not isinstance(relmse, (int, float)):
                raise InputError(f"{path}: run {i} has no numeric \"seconds\" and \"relmse\"")
            name = run.get("series") or run.get("label") or f"run {i}"
            if seconds > 0 and relmse > 0:
                series.setdefault(name, []).append((float(seconds), float(relmse)))
    return series


TIME_UNITS = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}


def lights_series(paths, pattern):
    """{benchmark: [(lights, milliseconds)]} from Google Benchmark JSON files."""
    series = OrderedDict()
    regex = re.compile(pattern) if pattern else None
    for path in paths:
        data = load_json(path)
        if not isinstance(data, dict) or not isinstance(data.get("benchmarks"), list):
            raise InputError(f"{path}: not Google Benchmark JSON (no list \"benchmarks\")")
        for b in data["benchmarks"]:
            if b.get("run_type") == "aggregate" and b.get("aggregate_name") != "median":
                continue
            name = b.get("run_name") or b.get("name", "")
            family, _, arg = name.partition("/")
            if regex and not regex.search(family):
                continue
            try:
                lights = float(arg.split("/")[0])
                ms = float(b["real_time"]) * TIME_UNITS[b.get("time_unit", "ns")]
            except (ValueError, KeyError):
                raise InputError(f"{path}: benchmark {name!r} has no light count argument or time")
            series.setdefault(family.removeprefix("BM_"), []).append((lights, ms))
    return series


def plot(series, xlabel, ylabel, title, output):
    if not series:
        raise InputError("nothing to plot: no run with a positive time and value")
    import matplotlib  # here, after the input is read: a bad file is refused at once
    matplotlib.use("Agg")  # no display: files only
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for name, points in series.items():
        points.sort()
        ax.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=name)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title, fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="best")
    fig.tight_layout()
    tmp = f"{output}.tmp-{os.getpid()}.png"
    try:
        fig.savefig(tmp)
        os.replace(tmp, output)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.remove(tmp)


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    sub = p.add_subparsers(dest="kind", required=True)
    a = sub.add_parser("relmse-time", help="relMSE against time from runs files")
    a.add_argument("inputs", nargs="+")
    b = sub.add_parser("time-lights", help="time against lights from Google Benchmark JSON")
    b.add_argument("inputs", nargs="+")
    b.add_argument("--filter", help="regular expression on the benchmark names")
    for s in (a, b):
        s.add_argument("-o", "--output", required=True, help="the PNG to write")
        s.add_argument("--title", default="")
    args = p.parse_args(argv)
    try:
        if args.kind == "relmse-time":
            plot(relmse_series(args.inputs), "render time (s)", "relMSE", args.title, args.output)
        else:
            plot(lights_series(args.inputs, args.filter), "lights", "time (ms)", args.title, args.output)
    except InputError as e:
        print(f"plots: {e}", file=sys.stderr)
        return 1
    print(f"plots: wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
