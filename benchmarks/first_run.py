"""Benchmark (issue 16, item 2): the first ``flotilla run`` on a machine whose numba cache is
empty, as a new user lives it.

A fresh, empty ``NUMBA_CACHE_DIR``; then ``flotilla run --example CASE`` (what ``make demo`` runs,
progress bar on), timed from the command's start: when the progress bar first shows a simulated
second or more, when the command ends, which engine produced the results; then how long the
background compile it started takes to fill the cache, and a second run of the same command
(which loads the kernels). ``--wait`` does the same with ``FLOTILLA_FIRST_RUN=wait`` (the
compile in the foreground, the former behaviour).

Usage: python benchmarks/first_run.py [--case tc1] [--wait]
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import xarray as xr

SIMULATED = re.compile(r"\| *([0-9]+)/([0-9]+) s ")


def timed_run(case: str, output: Path, environment: dict) -> dict:
    """Wall time [s] to the first progress report at 1 simulated second or more, to the end;
    the results' engine."""
    started = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "flotilla.cli", "run", "--example", case, "-o", str(output)],
                               env=environment, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    first = None
    buffer = b""
    while True:
        chunk = process.stderr.read1(4096) if hasattr(process.stderr, "read1") else process.stderr.read(4096)
        if not chunk:
            break
        buffer = (buffer + chunk)[-4096:]
        if first is None:
            for match in SIMULATED.finditer(buffer.decode("utf-8", "replace")):
                if int(match.group(1)) >= 1:
                    first = time.perf_counter() - started
                    break
    process.wait()
    end = time.perf_counter() - started
    with xr.open_dataset(output) as results:
        engine = results.attrs["engine"]
    return {"first_second_s": first, "command_s": end, "engine": engine, "status": process.returncode}


def wait_for_compile(environment: dict, limit: float = 3600.0) -> float:
    """Seconds until the kernels are in the cache (probed in fresh processes every 2 s)."""
    probe = ("from flotilla.jit import kernels_cached, compile_in_progress\n"
             "from flotilla.engines.compiled import ENTRY_KERNELS\n"
             "print(kernels_cached(*ENTRY_KERNELS) and not compile_in_progress(*ENTRY_KERNELS))")
    started = time.perf_counter()
    while time.perf_counter() - started < limit:
        answer = subprocess.run([sys.executable, "-c", probe], env=environment, capture_output=True, text=True)
        if answer.stdout.strip() == "True":
            return time.perf_counter() - started
        time.sleep(2.0)
    return float("nan")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="tc1")
    parser.add_argument("--wait", action="store_true", help="FLOTILLA_FIRST_RUN=wait (foreground compile)")
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="flotilla-first-run-"))
    cache = folder / "numba-cache"
    cache.mkdir()
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(cache),
                       FLOTILLA_FIRST_RUN="wait" if args.wait else "background")
    first = timed_run(args.case, folder / "first.nc", environment)
    print(f"first run ({'foreground compile' if args.wait else 'background compile'}), {args.case}: "
          f"first simulated second at {first['first_second_s']:.1f} s, command {first['command_s']:.1f} s, "
          f"engine {first['engine']}, exit {first['status']}")
    compile_left = wait_for_compile(environment)
    print(f"kernels in the cache {compile_left:.1f} s after the first run ended")
    second = timed_run(args.case, folder / "second.nc", environment)
    print(f"second run: first simulated second at {second['first_second_s']:.1f} s, command "
          f"{second['command_s']:.1f} s, engine {second['engine']}")


if __name__ == "__main__":
    main()
