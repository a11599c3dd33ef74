"""Benchmark (issue 5b): the Space@Sea triple hinged cuboid (TC14 layout, 18 DOF, full
hydrodynamic interaction from ``examples/data/cuboid_triple.nc``, two deck hinges, four
springs) in a 3-hour JONSWAP sea (Hs 2.5 m, Tp 10 s, head seas), output every 0.5 s, with
state-space and convolution radiation.

Usage: python benchmarks/triple_hinged.py [--duration 10800] [--radiation state_space|convolution|both]
"""

from __future__ import annotations

import argparse

from common import HEADER, example_data, measure


def case(duration: float, radiation: str) -> dict:
    data = example_data("triple_hinged")
    data["waves"] = {"type": "jonswap", "hs": 2.5, "tp": 10.0, "gamma": 3.3, "direction": 180.0, "seed": 1}
    data["simulation"].update(duration=duration, output_interval=0.5, ramp_duration=60.0, radiation=radiation)
    return data


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10800.0)
    parser.add_argument("--radiation", default="both", choices=["state_space", "convolution", "both"])
    args = parser.parse_args()
    radiations = ["state_space", "convolution"] if args.radiation == "both" else [args.radiation]
    print(HEADER)
    for radiation in radiations:
        m = measure(f"triple hinged cuboid, JONSWAP, {radiation}", case(args.duration, radiation))
        print(m.row(), flush=True)


if __name__ == "__main__":
    main()
