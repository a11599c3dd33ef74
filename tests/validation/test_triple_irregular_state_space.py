"""State-space radiation against the convolution reference on the triple hinged cuboid in an
irregular sea (issue 5: "a 1-hour irregular run's heave standard deviation within 1 %").

Case: the example ``triple_hinged`` (Space@Sea TC14: three cuboids with full hydrodynamic
interaction from ``examples/data/cuboid_triple.nc``, two deck hinges, four mooring springs), the
sea of ``benchmarks/triple_hinged.py`` (JONSWAP Hs 2.5 m, Tp 10 s, gamma 3.3, head seas, seed 1),
3600 s, output every 0.5 s, ramp 60 s. Two runs with the default compiled engine, the same
model and the same wave components; only ``simulation.radiation`` differs (``state_space`` /
``convolution``). Standard deviations are taken after t = 300 s: the ramp (60 s) plus 240 s, so
that the kernels' memory (cut-off 300 s) holds nothing of the start-up.

Shared fit: the hydrodynamics section is the example's, unchanged (database, kernel time step,
cut-off, default fit options), exactly as the triple tests of ``test_state_space_radiation.py``
and the benchmark, and waves, damping and simulation settings are not inputs of the fit, so the
cached realisation (``flotilla.cache``; 474 states, 21 of 154 significant entries realised, 133
convolved) is shared with them (checked: the same cache entry): whichever test comes first fits
it, the others read it from the run's cache (``tests/conftest.py`` gives each run an empty one;
``support.cases.build_model`` holds a lock of the run while it compiles, so two xdist workers do
not fit it twice). The fit's cost is in ``benchmarks/results.md`` (triple hinged start-up).

What is compared, tolerances and why:

- ``as_built`` (the example as it is): heave std of each body within 1 % (the issue's
  requirement). Measured: -0.16 %, -0.09 %, -0.06 % (cuboid1..3; convolution 0.5773, 0.9271,
  0.9732 m; state space 0.5764, 0.9263, 0.9726 m). Pitch std: measured -0.98 %, -4.8 %, -0.70 %
  (convolution 0.05675, 0.02406, 0.06723 rad; state space 0.05619, 0.02290, 0.06676 rad);
  asserted within 2 % for the end bodies and 6 % for the middle one (1.25-2 x measured: the run
  is deterministic, the margin is for a refit after a change of the fitting code).
  What limits pitch is not the fit's accuracy at wave frequency (see ``slow_modes_damped``) but
  the slow surge mode: the chain starts 13 m off its mooring equilibrium and its surge mode
  (period about 600 s) has almost no damping, so it swings by +-10 m for the whole hour. Its
  residual damping is set by errors of ~1 % of the peak of B(w) near w = 0, in both methods
  (the kernels' cut-off round trip is itself within 2.6 % only), and differs: the swing keeps
  its amplitude with convolution and decays with state space (surge std 9.79 m against
  8.18 m, -16 %; surge apart by up to 1.1 m in 300-900 s, 4.1 m by 3600 s). The middle body's pitch
  difference grows with it (600 s windows: -2.5 % at 300-900 s, up to -9.6 % at 2700-3300 s),
  in its narrow band at 0.5-0.6 rad/s; heave stays within 0.25 % in every window. (How the
  surge excursion reaches the wave-frequency pitch was not isolated: excitation is evaluated at
  the rest positions; the geometrically exact springs and hinges at +-10 m are candidates.)
  Seeds 2 and 11 (not run here): middle-body pitch -2.8 % and -3.9 %, heave within 0.11 %.
- ``slow_modes_damped`` (the same plus linear damping 3e6 N s/m in surge and sway and 1e9 N m s
  in yaw on each body, as the single-cuboid tests of ``test_state_space_radiation.py``: slow
  mooring modes only, nothing at wave frequency): heave and pitch std within 1 %. Measured heave
  -0.12 %, -0.11 %, -0.08 % and pitch -0.15 %, -0.10 %, -0.11 %: with the slow oscillation damped
  the two methods agree at wave frequency for every body.

Marked slow as the other tests that use the triple cuboid's fit (two 3600 s runs per case).
"""

import numpy as np
import pytest
import yaml

from flotilla.examples import example_path
from flotilla.simulate import simulate

from support.cases import build_model

WAVES = {"type": "jonswap", "hs": 2.5, "tp": 10.0, "gamma": 3.3, "direction": 180.0, "seed": 1}
RAMP = 60.0
SETTLED = RAMP + 240.0           # s: discarded start (ramp + margin = the kernels' cut-off)
SLOW_MODE_DAMPING = {"linear": [3e6, 3e6, 0.0, 0.0, 0.0, 1e9]}
HEAVE_TOLERANCE = 0.01           # the requirement, every body
PITCH_TOLERANCE = {"as_built": {"cuboid1": 0.02, "cuboid2": 0.06, "cuboid3": 0.02},
                   "slow_modes_damped": {"cuboid1": 0.01, "cuboid2": 0.01, "cuboid3": 0.01}}


def _triple_irregular(radiation: str, damped: bool):
    data = yaml.safe_load(example_path("triple_hinged").read_text())
    data["waves"] = dict(WAVES)
    data["simulation"].update(duration=3600.0, output_interval=0.5, ramp_duration=RAMP, radiation=radiation)
    if damped:
        for body in data["bodies"]:
            body["additional_damping"] = SLOW_MODE_DAMPING
    return build_model(data)


def _std(ds, dof: str) -> dict[str, float]:
    settled = ds.motion.isel(time=ds.time.values > SETTLED).sel(dof=dof)
    return {str(b): float(settled.sel(body=b).std()) for b in ds.body.values}


@pytest.mark.slow
@pytest.mark.parametrize("variant", ["as_built", "slow_modes_damped"])
def test_triple_cuboid_irregular_heave_std_agrees(variant):
    damped = variant == "slow_modes_damped"
    conv = simulate(_triple_irregular("convolution", damped))
    model = _triple_irregular("state_space", damped)
    ss = simulate(model)
    assert ss.attrs["radiation"] == "state_space" and model.radiation.state_space.n_states > 0
    assert conv.attrs["radiation"] == "convolution"
    np.testing.assert_array_equal(conv.time.values, ss.time.values)
    report = [f"\ntriple cuboid, JONSWAP Hs 2.5 m Tp 10 s, 1 h, {variant}: std after {SETTLED:.0f} s "
              f"(convolution, state space, relative difference)"]
    failures = []
    for dof, unit in (("heave", "m"), ("pitch", "rad")):
        a, b = _std(conv, dof), _std(ss, dof)
        for body in a:
            difference = b[body] / a[body] - 1.0
            tolerance = HEAVE_TOLERANCE if dof == "heave" else PITCH_TOLERANCE[variant][body]
            report.append(f"  {body} {dof}: {a[body]:.5f} {unit}, {b[body]:.5f} {unit}, {difference:+.2e} "
                          f"(tolerance {tolerance:.0%})")
            if not abs(difference) < tolerance:
                failures.append((body, dof, a[body], b[body], difference))
    print("\n".join(report))
    assert not failures, failures
