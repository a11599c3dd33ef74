"""Benchmark (issue 11): synthesis of second-order wave forces for 3 hours from a 100 x 100
component QTF (6 DOFs), by each path of ``flotilla.waves.second_order_synthesis``.

Not a test: run by hand on an idle machine::

    PYTHONPATH=src python benchmarks/second_order_synthesis.py [--components 100] [--step 0.1]

Cases (the target is under 5 s for 100 components, 3 hours):

- ``fft``: components on a grid ``w_0 + m dw`` with ``dw = 2 pi / 3 h``, time step dividing
  the 3-hour period: one FFT per force kind;
- ``harmonics``: the same components, a time step that does not divide the period: direct
  sum over the distinct difference (sum) harmonics;
- ``general``: frequencies drawn at random within their bins (not commensurate): the exact
  matrix form, n^2 per time step in BLAS;
- ``newman``: Newman's approximation (two linear syntheses);
- ``interpolate``: the transfer matrix of the components from the IEA-15 semi's ``.12d``
  (``QuadraticTransferFunction.at_components``), when the shared data are present.

Prints a markdown table of wall times [s].
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from flotilla.waves.second_order_synthesis import (difference_frequency_force, newman_force,
                                                   sum_frequency_force)

DURATION = 3 * 3600.0
SEMI = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "wamit-iea15-semi"
if not SEMI.exists():
    SEMI = Path("/work/shared/data/wamit-iea15-semi")


def _timed(function, *args, **kwargs) -> tuple[float, np.ndarray]:
    start = time.perf_counter()
    result = function(*args, **kwargs)
    return time.perf_counter() - start, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--components", type=int, default=100)
    parser.add_argument("--step", type=float, default=0.1, help="time step [s]")
    arguments = parser.parse_args()
    n = arguments.components
    rng = np.random.default_rng(11)
    dw = 2 * np.pi / DURATION
    index = np.rint(np.linspace(0.3, 1.5, n) / dw).astype(int)
    grid_frequencies = index * dw
    random_frequencies = grid_frequencies + rng.uniform(0.0, 1.0, n) * (grid_frequencies[1] - grid_frequencies[0])
    amplitudes = rng.uniform(0.05, 0.5, n)
    phases = rng.uniform(0, 2 * np.pi, n)
    raw = rng.normal(size=(n, n, 6)) + 1j * rng.normal(size=(n, n, 6))
    difference_qtf = 0.5 * (raw + np.conj(np.transpose(raw, (1, 0, 2))))
    sum_qtf = 0.5 * (raw + np.transpose(raw, (1, 0, 2)))
    diagonal = difference_qtf[np.arange(n), np.arange(n)].real
    dividing = np.arange(0.0, DURATION, arguments.step)
    odd_step = arguments.step * (1 + 1 / 7.3)
    other = np.arange(0.0, DURATION, odd_step)

    rows = []
    for name, frequencies, times in (("fft", grid_frequencies, dividing),
                                     ("harmonics", grid_frequencies, other),
                                     ("general", random_frequencies, dividing)):
        elapsed_d, _ = _timed(difference_frequency_force, amplitudes, frequencies, phases,
                              difference_qtf, times)
        elapsed_s, _ = _timed(sum_frequency_force, amplitudes, frequencies, phases, sum_qtf, times)
        rows.append((name, len(times), elapsed_d, elapsed_s))
    elapsed_n, _ = _timed(newman_force, amplitudes, grid_frequencies, phases, diagonal, dividing)
    rows.append(("newman", len(dividing), elapsed_n, float("nan")))

    print(f"Second-order synthesis, {n} components, 6 DOFs, {DURATION:.0f} s")
    print()
    print("| path | samples | difference [s] | sum [s] |")
    print("|---|---|---|---|")
    for name, samples, d, s in rows:
        print(f"| {name} | {samples} | {d:.3f} | {s:.3f} |")
    path = SEMI / "IEA-15-240-RWT-UMaineSemi.12d"
    if path.exists():
        from flotilla.hydro.wamit_second_order import read_wamit_qtf

        elapsed_r, qtf = _timed(read_wamit_qtf, path, gravity=9.80665)
        band = np.linspace(0.3, 2.4, n)
        elapsed_i, _ = _timed(qtf.at_components, band, 0.0)
        print()
        print(f"IEA-15 semi .12d: read {elapsed_r:.3f} s, transfer matrix of {n} components "
              f"{elapsed_i:.3f} s")


if __name__ == "__main__":
    main()
