"""Benchmark (issue 5c): hinged grids of Space@Sea modules (``flotilla.vlfs``), 1-hour JONSWAP
sea (Hs 2.5 m, Tp 10 s, head seas): cost per simulated second against the number of bodies, for
convolution and state-space radiation, with and without hydrodynamic interaction.

Layouts: 2 = 2x1, 4 = 4x1, 8 = 4x2, 16 = 8x2, 32 = 8x4 modules; hinges along x, stiff springs
across the rows, four corner mooring springs (see ``flotilla/vlfs.py``). With interaction the
hydrodynamics come from one Capytaine run of all modules (panel size 6 m, 25 frequencies: coarse,
the case is for timing) cached in ``~/.cache/flotilla/bem``; without, from the single-module
database ``examples/data/cuboid_single.nc`` reused at every position. Each case runs in its own
process (clean peak-memory figures). Start-up (case, BEM or database, kernels, state-space fit)
is reported apart from the stepping loop.

Usage: python benchmarks/module_grid.py [--duration 3600] [--sizes 2,4,8,16,32]
       [--interaction-up-to 16] [--state-space-interaction-up-to 4]
       [--radiation convolution,state_space] [--plot module_grid.png]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
LAYOUTS = {2: (2, 1), 4: (4, 1), 8: (4, 2), 16: (8, 2), 32: (8, 4)}


def case(n_bodies: int, interaction: bool, radiation: str, duration: float) -> dict:
    from flotilla.examples import EXAMPLES_DIRECTORY
    from flotilla.vlfs import GridLayout, grid_case
    nx, ny = LAYOUTS[n_bodies]
    if interaction:
        hydro = {"bem": {"frequencies": {"start": 0.1, "stop": 2.5, "count": 25}, "directions": [180.0],
                         "panel_size": 6.0}, "interaction": True}
    else:
        hydro = {"database": str(EXAMPLES_DIRECTORY / "data" / "cuboid_single.nc"), "interaction": False}
    data = grid_case(GridLayout(nx, ny), hydrodynamics=hydro,
                     simulation={"duration": duration, "output_interval": 0.5, "ramp_duration": 60.0,
                                 "radiation": radiation})
    if not interaction:
        for body in data["bodies"]:
            body["hydrodynamics_name"] = "cuboid"
    return data


def measure_one(n_bodies: int, interaction: bool, radiation: str, duration: float) -> dict:
    sys.path.insert(0, str(HERE))
    from common import measure
    m = measure(f"{n_bodies} modules", case(n_bodies, interaction, radiation, duration))
    return {"bodies": n_bodies, "interaction": interaction, "radiation": radiation, "simulated": m.simulated,
            "startup": m.startup, "run": m.run, "steps": m.steps, "rhs": m.rhs, "peak_memory_mb": m.peak_memory_mb,
            "real_time_factor": m.real_time_factor, "cost_per_second": m.run / m.simulated}


def run_in_subprocess(n_bodies: int, interaction: bool, radiation: str, duration: float) -> dict:
    args = [sys.executable, "-W", "ignore", str(Path(__file__).resolve()), "--one", str(n_bodies),
            "--radiation", radiation, "--duration", str(duration)] + (["--interaction"] if interaction else [])
    result = subprocess.run(args, capture_output=True, text=True, cwd=HERE)
    if result.returncode:
        tail = (result.stderr.strip().splitlines() or ["?"])[-1]
        return {"bodies": n_bodies, "interaction": interaction, "radiation": radiation, "error": tail}
    return json.loads(result.stdout.strip().splitlines()[-1])


def table(rows: list[dict]) -> str:
    lines = ["| bodies | interaction | radiation | real-time factor | cost [ms per simulated s] | start-up [s] | "
             "run [s] | steps | rhs evaluations | peak memory [MB] |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        head = f"| {r['bodies']} | {'on' if r['interaction'] else 'off'} | {r['radiation']} "
        if "error" in r:
            lines.append(head + f"| failed: {r['error']} | | | | | | |")
            continue
        lines.append(head + f"| {r['real_time_factor']:,.0f} | {1e3 * r['cost_per_second']:.3g} | "
                     f"{r['startup']:.1f} | {r['run']:.1f} | {r['steps']} | {r['rhs']} | {r['peak_memory_mb']:.0f} |")
    return "\n".join(lines)


def slopes(rows: list[dict]) -> str:
    """Fitted exponent p of cost ~ N^p per (interaction, radiation) series."""
    import numpy as np
    out = []
    for interaction in (True, False):
        for radiation in ("convolution", "state_space"):
            series = [r for r in rows if r["interaction"] == interaction and r["radiation"] == radiation
                      and "error" not in r]
            if len(series) >= 2:
                n = np.log([r["bodies"] for r in series])
                c = np.log([r["cost_per_second"] for r in series])
                p = np.polyfit(n, c, 1)[0]
                out.append(f"- interaction {'on' if interaction else 'off'}, {radiation}: cost ~ N^{p:.2f}")
    return "\n".join(out)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for interaction, style in ((True, "-"), (False, "--")):
        for radiation, marker in (("convolution", "o"), ("state_space", "s")):
            series = [r for r in rows if r["interaction"] == interaction and r["radiation"] == radiation
                      and "error" not in r]
            if series:
                ax.loglog([r["bodies"] for r in series], [1e3 * r["cost_per_second"] for r in series],
                          style + marker, label=f"{radiation.replace('_', ' ')}, interaction "
                                               f"{'on' if interaction else 'off'}")
    ax.set_xlabel("number of bodies")
    ax.set_ylabel("wall time per simulated second [ms]")
    ax.set_title("Hinged module grids, JONSWAP Hs 2.5 m Tp 10 s, one core")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3600.0)
    parser.add_argument("--sizes", default="2,4,8,16,32")
    parser.add_argument("--interaction-up-to", type=int, default=16)
    parser.add_argument("--radiation", default="convolution,state_space")
    parser.add_argument("--state-space-interaction-up-to", type=int, default=4,
                        help="largest interacting grid fitted with state space (the fit of interacting "
                             "bodies takes minutes and realises few coupling entries)")
    parser.add_argument("--plot", default=str(HERE / "module_grid.png"))
    parser.add_argument("--one", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--interaction", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.one:
        print(json.dumps(measure_one(args.one, args.interaction, args.radiation, args.duration)))
        return
    rows = []
    for n in (int(v) for v in args.sizes.split(",")):
        for interaction in ((True, False) if n <= args.interaction_up_to else (False,)):
            for radiation in args.radiation.split(","):
                if interaction and radiation == "state_space" and n > args.state_space_interaction_up_to:
                    continue
                rows.append(run_in_subprocess(n, interaction, radiation, args.duration))
                print(table(rows[-1:]).splitlines()[-1], flush=True)
    print()
    print(table(rows))
    print()
    print(slopes(rows))
    plot(rows, Path(args.plot))
    print(f"\nplot: {args.plot}")


if __name__ == "__main__":
    main()
