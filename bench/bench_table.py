#!/usr/bin/python3
"""Time and error of several render configurations against a reference, as a Markdown table.

For each configuration (a label and extra `manylight render` arguments) this runs

    manylight render SCENE -o TMP.exr --stats-json TMP.json ARGS...

--repeat times, takes the render time from the stats JSON ("total_seconds"; the wall clock
of the process when the key is missing), measures each image with

    manylight compare TMP.exr REFERENCE

and prints one row per configuration with the median time and the median relMSE:

    | config | command | time (s) | relMSE |

With --also-against LABEL=IMAGE (repeatable) each image is compared with IMAGE too, in a
column "relMSE vs LABEL" (e.g. brute force over the same VPLs besides the path tracer).

With --stat KEY (repeatable) the table gains a column with the median of that figure from
the stats JSON: a method value (e.g. avg_cut_size, shadow_rays_per_receiver), a stage time
(e.g. shading, in seconds) or a top-level count (e.g. shadow_rays); "n/a" where a run has none.

With --regions REGIONS.exr (`manylight regions`), compare also measures the corner and glossy
pixels (`compare --regions`) and the table gains the columns "relMSE corners" and
"relMSE glossy" (medians too).

With --runs-json FILE (needs --keep DIR, where the images stay) every configuration is also
added to a runs file, the input of `manylight report` (an HTML comparison page) and of
bench/tools/plots.py (relMSE against time); runs already in FILE are kept, so the equal-time
scripts gather one budget after another:
    {"manylight_runs": 1, "reference": REFERENCE, "runs": [{"label": "LABEL, 20 s",
     "series": "LABEL", "image": DIR/...exr, "stats": DIR/...json, "time_limit": 20,
     "command": "manylight render ...", "seconds": median time, "relmse": median relMSE}]}
("time_limit" from the configuration's --time-limit, when it has one).

Configurations come from repeated --config "label:::args" and/or a JSON file (--configs):
    [{"label": "pt 64spp", "args": "--method path --spp 64"},
     {"label": "ir 1k", "args": ["--method", "ir", "--vpls", "1000"]}]
(a list, or an object whose "configs" key holds the list; "args" is a shell-style string or a
list). Standard library only, so it runs under the system /usr/bin/python3.

Exit status: 0 when every configuration rendered and compared, 1 when any failed (its row
says so and the tool's stderr is echoed), 2 on bad usage.
"""

import argparse
import json
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
# The key=value line `manylight compare` prints (src/app/compare_command.cpp).
RELMSE_RE = re.compile(r"\brelmse=(\S+)")
REGION_RES = {"corner": re.compile(r"\brelmse_corner=(\S+)"), "glossy": re.compile(r"\brelmse_glossy=(\S+)")}
REGION_PIXELS_RES = {"corner": re.compile(r"\bcorner_pixels=(\S+)"), "glossy": re.compile(r"\bglossy_pixels=(\S+)")}


class BenchError(Exception):
    """A problem with one configuration's run; reported in its row."""


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    p.add_argument("scene", help="scene file passed to `manylight render`")
    p.add_argument("reference", help="reference image (EXR) passed to `manylight compare`")
    p.add_argument("--bin", default="build/manylight",
                   help="the manylight binary (default build/manylight, relative to the current "
                        "directory or, failing that, the repository root)")
    p.add_argument("--config", action="append", default=[], metavar="LABEL:::ARGS",
                   help="a configuration: a label, ':::', then extra render arguments (repeatable)")
    p.add_argument("--configs", metavar="FILE.json", help="a JSON file of configurations")
    p.add_argument("--repeat", type=int, default=1, help="renders per configuration; the median time is reported")
    p.add_argument("--timeout", type=float, default=None, help="seconds allowed for each render (default: none)")
    p.add_argument("--keep", metavar="DIR", help="keep the rendered images and stats JSON in DIR")
    p.add_argument("--output", metavar="FILE.md", help="also write the table to this file")
    p.add_argument("--also-against", action="append", default=[], metavar="LABEL=IMAGE",
                   help="also compare with IMAGE, in a column 'relMSE vs LABEL' (repeatable)")
    p.add_argument("--stat", action="append", default=[], metavar="KEY",
                   help="add a column with this figure from the stats JSON (repeatable)")
    p.add_argument("--runs-json", metavar="FILE.json",
                   help="also add every configuration to this runs file (needs --keep)")
    p.add_argument("--regions", metavar="REGIONS.exr",
                   help="masks from `manylight regions`: add corner and glossy relMSE columns")
    args = p.parse_args(argv)
    if args.repeat < 1:
        p.error("--repeat must be at least 1")
    if args.runs_json and not args.keep:
        p.error("--runs-json needs --keep DIR (the report and the plots read the images there)")
    try:
        args.configs_list = load_configs(args.config, args.configs)
    except ValueError as e:
        p.error(str(e))
    if not args.configs_list:
        p.error("no configurations: give --config LABEL:::ARGS or --configs FILE.json")
    args.extra_refs = []
    for text in args.also_against:
        label, sep, path = text.partition("=")
        if not sep or not label.strip() or not path:
            p.error(f"--also-against {text!r}: expected LABEL=IMAGE")
        if not Path(path).is_file():
            p.error(f"--also-against {text!r}: no such file {path}")
        args.extra_refs.append((label.strip(), path))
    args.bin = resolve_bin(args.bin)
    if args.bin is None:
        p.error("manylight binary not found (use --bin)")
    return args


def resolve_bin(path):
    candidates = [Path(path)]
    if not Path(path).is_absolute():
        candidates.append(REPO_ROOT / path)
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return str(c.resolve())
    return None


def split_args(value, where):
    if isinstance(value, str):
        try:
            return shlex.split(value)
        except ValueError as e:
            raise ValueError(f"{where}: cannot split arguments {value!r}: {e}")
    if isinstance(value, list) and all(isinstance(a, str) for a in value):
        return list(value)
    raise ValueError(f"{where}: 'args' must be a string or a list of strings")


def load_configs(cli_configs, json_path):
    configs = []
    if json_path:
        try:
            with open(json_path, encoding="utf-8") as f:
                data = json.load(f)
        except OSError as e:
            raise ValueError(f"cannot read {json_path}: {e.strerror}")
        except json.JSONDecodeError as e:
            raise ValueError(f"{json_path}: invalid JSON at line {e.lineno}: {e.msg}")
        if isinstance(data, dict):
            data = data.get("configs")
        if not isinstance(data, list):
            raise ValueError(f"{json_path}: expected a list of configurations (or {{\"configs\": [...]}})")
        for i, c in enumerate(data):
            where = f"{json_path}: configuration {i + 1}"
            if not isinstance(c, dict) or not isinstance(c.get("label"), str) or not c["label"].strip():
                raise ValueError(f"{where}: needs a non-empty string 'label'")
            unknown = set(c) - {"label", "args"}
            if unknown:
                raise ValueError(f"{where}: unknown keys {sorted(unknown)}")
            configs.append((c["label"].strip(), split_args(c.get("args", []), where)))
    for text in cli_configs:
        label, sep, rest = text.partition(":::")
        if not sep or not label.strip():
            raise ValueError(f"--config {text!r}: expected LABEL:::ARGS")
        configs.append((label.strip(), split_args(rest, f"--config {text!r}")))
    return configs


def slug(index, label):
    return f"{index:02d}-" + (re.sub(r"[^A-Za-z0-9._-]+", "_", label)[:40] or "config")


def run(cmd, timeout=None):
    """Runs cmd, returns (CompletedProcess, wall seconds); raises BenchError when it fails."""
    start = time.perf_counter()
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        raise BenchError(f"timed out after {timeout:g} s: {shlex.join(cmd)}")
    except OSError as e:
        raise BenchError(f"cannot run {cmd[0]}: {e.strerror}")
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        tail = "\n".join(proc.stderr.strip().splitlines()[-5:])
        raise BenchError(f"exit status {proc.returncode}: {shlex.join(cmd)}\n{tail}")
    return proc, wall


def stats_seconds(path, wall):
    """total_seconds from the stats JSON; the process wall clock when it is missing or bad."""
    try:
        with open(path, encoding="utf-8") as f:
            value = json.load(f).get("total_seconds")
        if isinstance(value, (int, float)) and value >= 0:
            return float(value), True
    except (OSError, ValueError, AttributeError):
        pass
    return wall, False


def stats_figure(path, key):
    """values[key], seconds[key] or the top-level key of the stats JSON; None when absent."""
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except (OSError, ValueError):
        return None
    for where in (data.get("values", {}), data.get("seconds", {}), data):
        value = where.get(key) if isinstance(where, dict) else None
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            return float(value)
    return None


def parse_float(regex, text, what):
    m = regex.search(text)
    if not m:
        raise BenchError(f"no {what} in the output of manylight compare: {text.strip()!r}")
    try:
        return float(m.group(1))
    except ValueError:
        raise BenchError(f"bad {what} value {m.group(1)!r}")


def bench_config(args, index, label, extra, workdir):
    times, errors, fallback = [], [], False
    region_errors = {k: [] for k in REGION_RES}
    extra_errors = {}
    figures = {k: [] for k in args.stat}
    for r in range(args.repeat):
        base = Path(workdir) / f"{slug(index, label)}-{r}"
        image, stats = str(base) + ".exr", str(base) + ".json"
        render = [args.bin, "render", args.scene, "-o", image, "--stats-json", stats] + extra
        _, wall = run(render, args.timeout)
        if not Path(image).is_file():
            raise BenchError(f"render wrote no image {image}")
        seconds, from_json = stats_seconds(stats, wall)
        fallback |= not from_json
        times.append(seconds)
        for k in args.stat:
            value = stats_figure(stats, k)
            if value is not None:
                figures[k].append(value)
        compare = [args.bin, "compare", image, args.reference]
        if args.regions:
            compare += ["--regions", args.regions]
        proc, _ = run(compare)
        errors.append(parse_float(RELMSE_RE, proc.stdout, "relmse="))
        if args.regions:
            for k, regex in REGION_RES.items():
                # A region with no pixel has no error to report (NaN prints as "n/a").
                pixels = parse_float(REGION_PIXELS_RES[k], proc.stdout, f"{k}_pixels=")
                value = parse_float(regex, proc.stdout, f"relmse_{k}=")
                region_errors[k].append(value if pixels > 0 else float("nan"))
        for label, path in args.extra_refs:
            proc, _ = run([args.bin, "compare", image, path])
            extra_errors.setdefault(label, []).append(parse_float(RELMSE_RE, proc.stdout, "relmse="))
    regions = {k: statistics.median(v) for k, v in region_errors.items() if v}
    extra = [statistics.median(extra_errors[label]) for label, _ in args.extra_refs]
    stats = [statistics.median(figures[k]) if figures[k] else None for k in args.stat]
    first = Path(workdir) / f"{slug(index, label)}-0"
    return (statistics.median(times), statistics.median(errors), fallback, regions, extra, stats,
            (str(first) + ".exr", str(first) + ".json"))


def md_cell(text):
    return text.replace("|", "\\|").replace("\n", " ")


def main(argv):
    args = parse_args(argv)
    rows, failed, runs = [], False, []
    with tempfile.TemporaryDirectory(prefix="manylight-bench-") as tmp:
        workdir = args.keep or tmp
        if args.keep:
            os.makedirs(args.keep, exist_ok=True)
        for i, (label, extra) in enumerate(args.configs_list):
            command = "`" + md_cell(shlex.join(["manylight", "render", args.scene] + extra)) + "`"
            print(f"[{i + 1}/{len(args.configs_list)}] {label} ...", file=sys.stderr, flush=True)
            try:
                seconds, relmse, fallback, regions, extra_rel, figures, files = bench_config(args, i, label, extra,
                                                                                             workdir)
                runs.append(run_entry(label, extra, command, seconds, relmse, files))
                if fallback:
                    print(f"  {label}: no total_seconds in the stats JSON; wall clock used", file=sys.stderr)
                row = [label, command, f"{seconds:.3f}" + ("*" if fallback else ""), f"{relmse:.3e}"]
                row += ["n/a" if regions[k] != regions[k] else f"{regions[k]:.3e}" for k in REGION_RES if k in regions]
                row += [f"{v:.3e}" for v in extra_rel]
                row += ["n/a" if v is None else f"{v:.4g}" for v in figures]
                rows.append(row)
            except BenchError as e:
                failed = True
                print(f"  {label}: failed: {e}", file=sys.stderr)
                rows.append([label, command] +
                            ["failed"] * ((4 if args.regions else 2) + len(args.extra_refs) + len(args.stat)))

    header = ["config", "command", "time (s)", "relMSE"] + (["relMSE corners", "relMSE glossy"] if args.regions else [])
    header += [f"relMSE vs {label}" for label, _ in args.extra_refs]
    header += [md_cell(k) for k in args.stat]
    lines = ["| " + " | ".join(header) + " |", "|---|---|" + "---:|" * (len(header) - 2)]
    lines += ["| " + md_cell(r[0]) + " | " + " | ".join(r[1:]) + " |" for r in rows]
    note = f"Scene `{md_cell(args.scene)}`, reference `{md_cell(args.reference)}`; median of {args.repeat} run(s)."
    for label, path in args.extra_refs:
        note += f" {md_cell(label)}: `{md_cell(path)}`."
    if args.regions:
        note += f" Regions `{md_cell(args.regions)}` (`manylight regions`)."
    if any(r[2].endswith("*") for r in rows):
        note += " *: wall clock of the process (no total_seconds in the stats JSON)."
    table = "\n".join(lines) + "\n\n" + note + "\n"
    sys.stdout.write(table)
    if args.output:
        # Atomic, like the renderer's own outputs: a failed run never leaves half a table.
        tmp_path = f"{args.output}.tmp-{os.getpid()}"
        try:
            with open(tmp_path, "w", encoding="utf-8") as f:
                f.write(table)
            os.replace(tmp_path, args.output)
        except OSError as e:
            if os.path.exists(tmp_path):
                os.remove(tmp_path)
            print(f"bench_table: cannot write {args.output}: {e.strerror}", file=sys.stderr)
            return 1
    if args.runs_json:
        try:
            add_runs(args.runs_json, args.reference, args.regions, runs)
        except (OSError, ValueError) as e:
            print(f"bench_table: cannot update {args.runs_json}: {e}", file=sys.stderr)
            return 1
    return 1 if failed else 0


def time_limit_of(extra):
    for i, a in enumerate(extra):
        if a == "--time-limit" and i + 1 < len(extra):
            return float(extra[i + 1])
        if a.startswith("--time-limit="):
            return float(a.split("=", 1)[1])
    return None


def run_entry(label, extra, command, seconds, relmse, files):
    t = time_limit_of(extra)
    entry = {"label": label if t is None else f"{label}, {t:g} s", "series": label,
             "image": os.path.abspath(files[0]), "command": command.strip("`")}
    if Path(files[1]).is_file():
        entry["stats"] = os.path.abspath(files[1])
    if t is not None:
        entry["time_limit"] = t
    entry["seconds"], entry["relmse"] = seconds, relmse
    return entry


def add_runs(path, reference, regions, runs):
    """Appends to the runs file (created when missing), atomically."""
    data = {"manylight_runs": 1, "reference": os.path.abspath(reference), "runs": []}
    if regions:
        data["regions"] = os.path.abspath(regions)
    if Path(path).is_file():
        with open(path, encoding="utf-8") as f:
            old = json.load(f)
        if old.get("manylight_runs") != 1 or not isinstance(old.get("runs"), list):
            raise ValueError("not a runs file")
        if old.get("reference") != data["reference"]:
            raise ValueError(f"it holds runs against another reference ({old.get('reference')})")
        data["runs"] = old["runs"]
    data["runs"] += runs
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w", encoding="utf-8") as f:
        json.dump(data, f, indent=1)
        f.write("\n")
    os.replace(tmp, path)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
