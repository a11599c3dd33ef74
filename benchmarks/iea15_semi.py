"""Benchmark (issue 5d): the IEA 15 MW UMaine VolturnUS-S semi-submersible, platform alone
(WAMIT data of ../shared/data/wamit-iea15-semi, mass = rho V), quadratic drag, three linear
mooring springs standing in for the catenary chains, 3-hour JONSWAP (Hs 4 m, Tp 10 s), output
every 0.5 s; radiation by convolution (60 s kernel) and by state space.

Quadratic drag (diagonal, about the CoG) is an estimate from Morison drag on the columns and
heave plates (Cd 0.6 / 4.8), not a calibrated value: the case is for timing, not for motions.

Second-order loads (issue 11): ``--second-order full_qtf`` adds the drift from the full
difference QTF and the sum-frequency force (``.12d``, ``.12s``), ``newman`` / ``mean`` the drift
alone; ``compare`` runs first order only and the full QTF side by side.

Current and wind (issue 12): ``--flows current_wind`` adds a 1 m/s current at 30 deg with a
depth profile, a 20 m/s NPD-gusty wind at -20 deg, and hull-load tables on the semi (cosine-shaped
coefficients of the order of a semi's, with a yaw-rate term); ``compare`` runs both side by side.

Usage: python benchmarks/iea15_semi.py [--duration 10800] [--radiation convolution|state_space|both]
       [--second-order none|mean|newman|full_qtf|compare] [--flows none|current_wind|compare]
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from common import HEADER, measure

REPO = Path(__file__).resolve().parents[1]
WAMIT = REPO.parent / "shared" / "data" / "wamit-iea15-semi" / "IEA-15-240-RWT-UMaineSemi"
RHO, VOLUME = 1025.0, 20206.35


def case(duration: float, radiation: str, second_order: str = "none") -> dict:
    mass = RHO * VOLUME
    lines = []
    for k, angle in enumerate((180.0, 60.0, -60.0)):
        a = math.radians(angle)
        lines.append({"type": "spring", "name": f"line{k + 1}", "body": "semi",
                      "point": [58.0 * math.cos(a), 58.0 * math.sin(a), -14.0],
                      "anchor": [837.6 * math.cos(a), 837.6 * math.sin(a), -200.0],
                      "stiffness": 9.0e4, "pretension": 2.44e6})
    return {
        "name": "iea15_semi",
        "environment": {"water_depth": 200.0, "water_density": RHO, "gravity": 9.80665},
        "hydrodynamics": {"wamit": str(WAMIT), "radiation_cutoff_time": 60.0,
                          "second_order": {"drift": second_order, "sum_frequency": second_order == "full_qtf"}},
        "bodies": [{"name": "semi", "hydrodynamics_name": 1, "mass": mass,
                    "center_of_gravity": [0.0, 0.0, -14.4],
                    "inertia": [[1.2507e10, 0, 0], [0, 1.2507e10, 0], [0, 0, 2.3667e10]],
                    "additional_damping": {"quadratic": [2.5e5, 2.5e5, 2.0e6, 2.0e9, 2.0e9, 1.0e9]}}],
        "connections": lines,
        "waves": {"type": "jonswap", "hs": 4.0, "tp": 10.0, "gamma": 3.3, "direction": 0.0, "seed": 3},
        "simulation": {"duration": duration, "output_interval": 0.5, "ramp_duration": 60.0,
                       "integrator": "rkv65", "rtol": 1e-6, "atol": 1e-8, "radiation": radiation},
    }


def _table(c_x: float, c_y: float, c_mz: float) -> list[list[float]]:
    rows = []
    for angle in range(0, 361, 15):
        b = math.radians(angle)
        rows.append([float(angle), c_x * math.cos(b), c_y * math.sin(b), 0.0, 0.0, 0.0, c_mz * math.sin(2 * b)])
    return rows


def with_flows(data: dict) -> dict:
    """The case with a current, a gusty wind and hull-load tables on the semi."""
    data = {**data, "environment": {**data["environment"],
                                    "current": {"speed": 1.0, "direction": 30.0,
                                                "profile": [[0.0, 1.0], [-50.0, 0.7], [-200.0, 0.3]]},
                                    "wind": {"speed": 20.0, "direction": -20.0, "spectrum": "npd", "seed": 2}}}
    body = dict(data["bodies"][0])
    body["current_load"] = {"table": _table(1.2e6, 1.2e6, 1.0e6), "reference_z": -10.0,
                            "yaw_rate_coefficient": 1.0e11}
    body["wind_load"] = {"table": _table(2.0e3, 2.0e3, 5.0e3), "reference_z": 20.0}
    data["bodies"] = [body]
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--radiation", default="both", choices=["convolution", "state_space", "both"])
    parser.add_argument("--second-order", default="none", choices=["none", "mean", "newman", "full_qtf", "compare"])
    parser.add_argument("--flows", default="none", choices=["none", "current_wind", "compare"])
    args = parser.parse_args()
    if not Path(str(WAMIT) + ".1").exists():
        raise SystemExit(f"WAMIT data not found at {WAMIT}.*")
    methods = ["convolution", "state_space"] if args.radiation == "both" else [args.radiation]
    print(HEADER)
    orders = ["none", "full_qtf"] if args.second_order == "compare" else [args.second_order]
    flows = ["none", "current_wind"] if args.flows == "compare" else [args.flows]
    for method in methods:
        for order in orders:
            for flow in flows:
                label = ("" if order == "none" else f", second order {order}") + (
                    "" if flow == "none" else ", current and wind")
                data = case(args.duration, method, order)
                print(measure(f"IEA 15 MW semi, JONSWAP Hs 4 m, {method}{label}",
                              with_flows(data) if flow == "current_wind" else data).row(), flush=True)


if __name__ == "__main__":
    main()
