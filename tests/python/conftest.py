"""Shared fixtures of the Python tests (run by CTest: tests/python/CMakeLists.txt).

MANYLIGHT_EXE names the command-line binary of the same build, PYTHONPATH holds the module.
In the ASan+UBSan build the interpreter runs with LD_PRELOAD=libasan.so:libstdc++.so and
detect_leaks=0 (CPython itself is not instrumented and keeps memory until exit); the browser
is started without that preload.
"""
import os
import subprocess
from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def exe():
    path = os.environ.get("MANYLIGHT_EXE")
    if not path or not Path(path).is_file():
        pytest.fail("MANYLIGHT_EXE must name the manylight binary (CTest sets it)")
    return path


@pytest.fixture(scope="session")
def ml():
    import manylight
    return manylight


def run_cli(exe, *args, check=True):
    """Runs the command line; returns the CompletedProcess (text)."""
    proc = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, timeout=120)
    if check and proc.returncode != 0:
        raise AssertionError(f"manylight {' '.join(map(str, args))} failed ({proc.returncode}):\n{proc.stderr}")
    return proc


def cli_error(exe, *args):
    """The message of `manylight: error: MESSAGE` from a command that must fail."""
    proc = run_cli(exe, *args, check=False)
    assert proc.returncode == 1, proc.stderr
    lines = [l for l in proc.stderr.splitlines() if l.startswith("manylight: error: ")]
    assert len(lines) == 1, proc.stderr
    return lines[0][len("manylight: error: "):]
