"""Generate the example hydrodynamic databases shipped in ``src/flotilla/examples/data/``.

The Space@Sea cuboid modules of the seed paper at full scale (model scale 1:70): box
45.0 m x 45.0 m, draft 8.96 m, water depth 175 m, fresh water (rho = 1000 kg/m^3), g = 9.81.
Centres of gravity from the paper's Table 1 (KG = 0.169, 0.152, 0.148 m at model scale, times 70,
minus the draft): z_G = 2.87 m (single), 1.68 m (double), 1.40 m (triple), on the box axes.

- ``cuboid_single.nc``: one module at the origin; 52 frequencies (0.05 to 2.5 rad/s, 50 values,
  plus the test frequencies 0.415 and 0.628 rad/s), 28 directions (every 15 deg plus 25, 155, 205,
  335 deg).
- ``cuboid_double.nc``: two modules along x with a 7.56 m gap (centres x = 0 and 52.56 m), full
  interaction, directions 135, 155, 180, 205, 225 deg.
- ``cuboid_triple.nc``: three modules (centres x = 0, 52.56, 105.12 m), same directions.
- ``barge.nc``: a flat-deck barge, box 91.44 m x 27.43 m (300 ft x 90 ft), draft 5.5 m, CoG
  0.5 m above the water line (KG 6.0 m), in 30 m of sea water (rho = 1025 kg/m^3): the barge
  of the quay and spread-mooring examples; frequencies and directions as the single cuboid.

Regenerate (from the repository root; long, run it niced on one core)::

    OMP_NUM_THREADS=1 nice python scripts/make_example_databases.py            # all four
    OMP_NUM_THREADS=1 nice python scripts/make_example_databases.py single     # only one
    python scripts/make_example_databases.py single --time-one                 # timing check

Options: ``--panel-size`` (default 2.0 m), ``--out`` (output
directory), ``--no-cache``. Results are also cached in the BEM cache (``bem/`` of ``$FLOTILLA_CACHE``).
"""

from __future__ import annotations

import argparse
import logging
import sys
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from flotilla.hydro.bem import BodyGeometry, compute_database  # noqa: E402
from flotilla.hydro.capytaine_io import write_database  # noqa: E402

LENGTH = BEAM = 45.0
DRAFT = 8.96
GAP = 7.56
WATER_DEPTH = 175.0
RHO = 1000.0
G = 9.81
Z_G = {"single": 2.87, "double": 1.68, "triple": 1.40}
N_BODIES = {"single": 1, "double": 2, "triple": 3}
PANEL_SIZE = {"single": 2.0, "double": 2.0, "triple": 2.0, "barge": 2.0}
BARGE = {"length": 91.44, "beam": 27.43, "draft": 5.5, "z_g": 0.5, "water_depth": 30.0, "rho": 1025.0}
CONFIGS = ("single", "double", "triple", "barge")


def frequencies(config: str = "single") -> np.ndarray:
    """50 values from 0.05 to 2.5 rad/s plus 0.415 and 0.628 rad/s, sorted; for the barge in
    30 m of water 0.09 rad/s replaces 0.05 (Capytaine's finite-depth Green function needs
    k h >= 0.15, flotilla.hydro.bem.MIN_KH_FINITE_DEPTH)."""
    omega = np.unique(np.concatenate([np.linspace(0.05, 2.5, 50), [0.415, 0.628]]))
    if config == "barge":
        omega[0] = 0.09
    return omega


def directions(config: str) -> np.ndarray:
    if config in ("single", "barge"):
        deg = np.concatenate([np.arange(0.0, 360.0, 15.0), [25.0, 155.0, 205.0, 335.0]])
    else:
        deg = np.array([135.0, 155.0, 180.0, 205.0, 225.0])
    return np.deg2rad(np.unique(deg))


def bodies(config: str) -> list[BodyGeometry]:
    if config == "barge":
        b = BARGE
        return [BodyGeometry(name="barge", kind="box",
                             parameters={"length": b["length"], "beam": b["beam"], "draft": b["draft"]},
                             center=(0.0, 0.0), rotation_center=(0.0, 0.0, b["z_g"]))]
    out = []
    for i in range(N_BODIES[config]):
        x = i * (LENGTH + GAP)
        name = "cuboid" if config == "single" else f"cuboid{i + 1}"
        out.append(BodyGeometry(
            name=name, kind="box",
            parameters={"length": LENGTH, "beam": BEAM, "draft": DRAFT},
            center=(x, 0.0), rotation_center=(x, 0.0, Z_G[config])))
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("configs", nargs="*", default=list(CONFIGS), choices=CONFIGS)
    parser.add_argument("--panel-size", type=float, default=None)
    parser.add_argument("--out", type=Path, default=REPO / "src" / "flotilla" / "examples" / "data")
    parser.add_argument("--time-one", action="store_true",
                        help="solve one frequency only, print the time, write nothing")
    parser.add_argument("--no-cache", action="store_true")
    parser.add_argument("--no-progress", action="store_true")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(name)s: %(message)s")
    logging.getLogger("capytaine").setLevel(logging.WARNING)

    for config in args.configs:
        panel = args.panel_size or PANEL_SIZE[config]
        omega = frequencies(config)
        if args.time_one:
            omega = np.array([1.0])
        start = time.perf_counter()
        depth, rho = (BARGE["water_depth"], BARGE["rho"]) if config == "barge" else (WATER_DEPTH, RHO)
        db = compute_database(bodies(config), omega, directions(config), depth, rho, G,
                              panel_size=panel, interaction=True,
                              cache_dir=False if (args.no_cache or args.time_one) else None,
                              progress=not args.no_progress)
        elapsed = time.perf_counter() - start
        panels = db.metadata.get("panels", {})
        print(f"{config}: {len(db.omega)} frequencies x {len(db.directions)} directions, "
              f"panel size {panel} m, panels {panels}, {elapsed:.1f} s "
              f"({elapsed / len(db.omega):.2f} s per frequency incl. limits)", flush=True)
        if args.time_one:
            continue
        path = args.out / ("barge.nc" if config == "barge" else f"cuboid_{config}.nc")
        write_database(db, path)
        path.chmod(0o644)  # package data: readable by everyone
        print(f"  wrote {path} ({path.stat().st_size / 1e6:.2f} MB)", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
