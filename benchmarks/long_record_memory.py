"""Benchmark (issue 17, item 4): the peak memory of a long streamed run does not grow with its
duration. The 16-module hinged grid (8 x 2, ``flotilla.vlfs``, the single-module database
``examples/data/cuboid_single.nc`` without interaction, convolution radiation) in the 1-hour
JONSWAP sea of ``module_grid.py`` with outputs every 0.1 s, run by ``flotilla run`` (results
streamed to disk in chunks) for each duration.

Each duration runs the command in a process of its own, started by a small wrapper process that
reads the command's peak resident memory (``resource.getrusage(RUSAGE_CHILDREN).ru_maxrss``,
the command being its only child). Reported: the peak [MB], the loop's real-time factor (the
results' ``real_time_factor``: simulated s per wall s of the stepping loop), the whole command's
(simulated s per wall s of the process, start-up, compile or cache load and writing included),
and what holding every output in memory would take (``model.plausibility.output_bytes``).

Usage: python benchmarks/long_record_memory.py [--durations 3600,10800,86400] [--output-interval 0.1]
       [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def case(duration: float, output_interval: float) -> dict:
    """The 16-module grid case of ``module_grid.py`` (no interaction, convolution) with the given
    duration and output interval [s]."""
    sys.path.insert(0, str(HERE))
    from module_grid import case as grid
    data = grid(16, False, "convolution", duration)
    data["simulation"]["output_interval"] = output_interval
    return data


def measure_one(duration: float, output_interval: float, folder: Path) -> dict:
    """Run ``flotilla run`` on the case of ``duration`` [s] as this process's only child; its
    peak memory, wall time and the results' attributes."""
    import yaml
    path = folder / f"grid16_{int(duration)}s.yaml"
    path.write_text(yaml.safe_dump(case(duration, output_interval)))
    output = folder / f"grid16_{int(duration)}s.nc"
    started = time.perf_counter()
    result = subprocess.run([sys.executable, "-W", "ignore", "-m", "flotilla.cli", "run", str(path), "-o", str(output),
                             "-q"], capture_output=True, text=True)
    wall = time.perf_counter() - started
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0       # MiB (ru_maxrss: KiB)
    if result.returncode:
        return {"duration": duration, "error": (result.stderr.strip().splitlines() or ["?"])[-1]}
    import netCDF4
    with netCDF4.Dataset(output) as handle:
        attributes = {name: handle.getncattr(name) for name in ("real_time_factor", "integration_wall_time_s",
                                                                 "startup_time_s", "integrator_steps", "status")}
        n_outputs = len(handle.dimensions["time"])
        n_bodies = len(handle.dimensions["body"])
    return {"duration": duration, "peak_mb": peak_mb, "wall_s": wall, "outputs": n_outputs, "bodies": n_bodies,
            "loop_rtf": float(attributes["real_time_factor"]), "loop_s": float(attributes["integration_wall_time_s"]),
            "startup_s": float(attributes["startup_time_s"]), "steps": int(attributes["integrator_steps"]),
            "status": str(attributes["status"]), "command_rtf": duration / wall,
            "file_mb": output.stat().st_size / 1e6, "in_memory_gb": in_memory_bytes(duration, output_interval) / 1e9}


def in_memory_bytes(duration: float, output_interval: float) -> float:
    """What the run's outputs would take held in memory (``model.plausibility.output_bytes``)."""
    from flotilla.dynamics.registry import N_SOURCES
    from flotilla.model.plausibility import output_bytes
    data = case(duration, output_interval)
    n_outputs = int(duration / output_interval + 1e-9) + 1
    kinds = [c["type"] for c in data.get("connections", [])]
    return output_bytes(n_outputs, len(data["bodies"]), N_SOURCES, kinds.count("spring"), 0, len(data["joints"]), 0)


def run_in_subprocess(duration: float, output_interval: float, folder: Path) -> dict:
    args = [sys.executable, "-W", "ignore", str(Path(__file__).resolve()), "--one", str(duration),
            "--output-interval", str(output_interval), "--keep", str(folder)]
    result = subprocess.run(args, capture_output=True, text=True, cwd=HERE)
    if result.returncode:
        return {"duration": duration, "error": (result.stderr.strip().splitlines() or ["?"])[-1]}
    return json.loads(result.stdout.strip().splitlines()[-1])


def table(rows: list[dict]) -> str:
    lines = ["| duration [h] | outputs | peak memory [MiB] | held in memory if not streamed [GB] | results file [MB] | "
             "loop real-time factor | command real-time factor | command wall [s] | start-up [s] | steps |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if "error" in r:
            lines.append(f"| {r['duration'] / 3600:g} | failed: {r['error']} | | | | | | | | |")
            continue
        lines.append(f"| {r['duration'] / 3600:g} | {r['outputs']:,} | {r['peak_mb']:.0f} | {r['in_memory_gb']:.2f} | "
                     f"{r['file_mb']:.0f} | {r['loop_rtf']:.0f} | {r['command_rtf']:.0f} | {r['wall_s']:.0f} | "
                     f"{r['startup_s']:.1f} | {r['steps']:,} |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--durations", default="3600,10800,86400", help="durations [s], comma-separated")
    parser.add_argument("--output-interval", type=float, default=0.1)
    parser.add_argument("--keep", help="folder for the cases and results files (default: a temporary one, removed)")
    parser.add_argument("--one", type=float, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(measure_one(args.one, args.output_interval, Path(args.keep))))
        return
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(args.keep or temporary)
        folder.mkdir(parents=True, exist_ok=True)
        rows = []
        for duration in (float(v) for v in args.durations.split(",")):
            row = run_in_subprocess(duration, args.output_interval, folder)
            rows.append(row)
            print(json.dumps(row), file=sys.stderr, flush=True)
            if args.keep is None:
                for name in os.listdir(folder):
                    (folder / name).unlink()
    print(table(rows))


if __name__ == "__main__":
    main()
