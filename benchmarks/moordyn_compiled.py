"""Benchmark (issue 16, item 5): MoorDyn cases on the reference engine, on the compiled engine
(MoorDyn's C API called from the stepping loop, ``flotilla.lines.moordyn_native``) and in
MoorDyn's own driver on the same lines, real-time factor of the loop and of the whole command
side by side, numba cache warm.

- Flotilla: each run is a fresh process of ``flotilla run CASE -q -o OUT`` (what a user
  types), timed from its start to its exit; the loop is the results file's
  ``integration_wall_time_s`` (the stepping loop, MoorDyn's calls included; MoorDyn's start and
  settling are before it). The reference engine is forced by replacing
  ``flotilla.engines.choose`` in that process (``flotilla run`` picks the compiled engine).
- MoorDyn's driver: the ``moordyn`` Python wrapper in a fresh process: ``Create``, ``Init``
  with the body at its initial position, then ``Step`` every coupling interval over the case's
  duration with a prescribed motion of the coupled body (surge 2 m, heave 1 m, pitch 2 deg,
  period 15 s), the case's settling first when it has one (as Flotilla does). Loop = the
  ``Step`` calls over the duration; whole = the process.

One warm-up run of each (not counted), then ``--repeat`` runs, median shown. CPU = the process's
user + system time (less sensitive than wall time to the other processes of a shared machine).

Usage: python benchmarks/moordyn_compiled.py [--repeat 3] [--cases cuboid_moordyn,barge_spread_moordyn]
       [--duration S]   (default: the examples' own durations)
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "src" / "flotilla" / "examples"

FORCE_REFERENCE = ("import sys, flotilla.engines as engines; "
                   "engines.choose = lambda model, engine='auto': 'reference'; "
                   "from flotilla.cli import main; sys.exit(main(sys.argv[1:]))")
"""``flotilla run`` with the reference engine (the CLI has no engine option)."""

COMPILED = "import sys; from flotilla.cli import main; sys.exit(main(sys.argv[1:]))"

DRIVER = textwrap.dedent('''
    import json, math, os, sys, time
    import moordyn
    from flotilla.model.compile import compile_case
    from flotilla.case.load import load_case
    case, out = sys.argv[1], sys.argv[2]
    started = time.perf_counter()
    model = compile_case(load_case(case), progress=False)
    coupling, duration = model.moordyn, model.settings.duration
    folder = os.path.dirname(out)
    path = os.path.join(folder, coupling.file_name)
    open(path, "w").write(coupling.input_text)
    for name, text in coupling.extra_files:
        open(os.path.join(folder, name), "w").write(text)
    cog = [float(v) for v in model.initial_position[0]]
    x0 = cog + [0.0, 0.0, 0.0]
    system = moordyn.Create(path)
    moordyn.SetVerbosity(system, moordyn.LEVEL_NONE)
    moordyn.Init(system, x0, [0.0] * 6)
    dt = coupling.coupling_interval
    t = 0.0
    settle = coupling.settle_time
    for k in range(int(math.ceil(settle / dt - 1e-9))):     # bodies held, as Flotilla settles
        moordyn.Step(system, x0, [0.0] * 6, t, dt)
        t += dt
    steps = int(round(duration / dt))
    w = 2 * math.pi / 15.0
    def position(s):
        return [cog[0] + 2.0 * math.sin(w * s), cog[1], cog[2] + 1.0 * math.sin(w * s + 1.0), 0.0,
                math.radians(2.0) * math.sin(w * s + 2.0), 0.0]
    loop = time.perf_counter()
    for k in range(steps):
        x, x1 = position(k * dt), position((k + 1) * dt)
        moordyn.Step(system, x, [(b - a) / dt for a, b in zip(x, x1)], t, dt)
        t += dt
    loop = time.perf_counter() - loop
    moordyn.Close(system)
    json.dump({"loop": loop, "simulated": steps * dt}, open(out, "w"))
''')


def case_file(name: str, folder: Path, duration: float | None) -> Path:
    """The example ``name`` written to ``folder`` (its paths made absolute), with ``duration``."""
    data = yaml.safe_load((EXAMPLES / f"{name}.yaml").read_text())
    if duration is not None:
        data["simulation"]["duration"] = float(duration)
    database = data.get("hydrodynamics", {}).get("database")
    if database:
        data["hydrodynamics"]["database"] = str((EXAMPLES / database).resolve())
    if data.get("moordyn", {}).get("input_file"):
        data["moordyn"]["input_file"] = str((EXAMPLES / data["moordyn"]["input_file"]).resolve())
    path = folder / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _timed(command: list[str]) -> tuple[float, float]:
    """(wall [s], CPU [s]) of a subprocess (it must succeed)."""
    environment = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(command, env=environment, capture_output=True, text=True)
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed:\n{done.stderr[-3000:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def run_flotilla(case: Path, output: Path, engine: str) -> tuple[float, float, float, float]:
    """(command wall, command CPU, loop wall [s], simulated [s]) of ``flotilla run`` on ``engine``."""
    code = FORCE_REFERENCE if engine == "reference" else COMPILED
    wall, cpu = _timed([sys.executable, "-c", code, "run", str(case), "-q", "-o", str(output)])
    import netCDF4
    with netCDF4.Dataset(output) as results:
        loop = float(results.getncattr("integration_wall_time_s"))
        simulated = float(results.variables["time"][-1])
        used = results.getncattr("engine")
    if used != engine:
        raise RuntimeError(f"{case}: ran on {used}, expected {engine}")
    output.unlink()
    return wall, cpu, loop, simulated


def run_driver(case: Path, output: Path) -> tuple[float, float, float, float]:
    """(process wall, process CPU, loop wall [s], simulated [s]) of MoorDyn's own driver."""
    import json
    wall, cpu = _timed([sys.executable, "-c", DRIVER, str(case), str(output)])
    result = json.loads(output.read_text())
    return wall, cpu, result["loop"], result["simulated"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--cases", default="cuboid_moordyn,barge_spread_moordyn")
    parser.add_argument("--duration", type=float, default=None)
    args = parser.parse_args()
    print("| case | simulated [s] | runner | loop [s] | loop real-time factor | command [s] | command "
          "real-time factor | command CPU [s] |\n|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as folder:
        folder = Path(folder)
        for name in args.cases.split(","):
            case = case_file(name, folder, args.duration)
            runners = {"reference engine": lambda: run_flotilla(case, folder / "out.nc", "reference"),
                       "compiled engine": lambda: run_flotilla(case, folder / "out.nc", "compiled"),
                       "MoorDyn driver": lambda: run_driver(case, folder / "driver.json")}
            for label, runner in runners.items():
                runner()                          # warm-up
                runs = [runner() for _ in range(args.repeat)]
                wall, cpu, loop, simulated = (statistics.median(r[i] for r in runs) for i in range(4))
                print(f"| {name} | {simulated:.0f} | {label} | {loop:.2f} | {simulated / loop:,.0f} | {wall:.2f} | "
                      f"{simulated / wall:,.0f} | {cpu:.2f} |", flush=True)


if __name__ == "__main__":
    main()
