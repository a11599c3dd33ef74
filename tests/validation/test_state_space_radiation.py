"""State-space radiation against the convolution reference (issue 5): steady regular-wave
amplitudes within 0.5 % (of the largest translation / rotation amplitude of the case) and
the heave standard deviation of a 1-hour irregular run within 1 %. Both runs use the same
compiled engine, model and waves; only the radiation method differs."""

import numpy as np
import pytest

from flotilla.analysis.harmonics import harmonic_amplitude
from flotilla.simulate import simulate

from support.cases import build_model, cuboid_case

DAMPING = {"linear": [3e6, 3e6, 0.0, 0.0, 0.0, 1e9]}   # slow mooring modes only


def _run(radiation, waves, duration, interval):
    data = cuboid_case(waves=waves, simulation={"duration": duration, "output_interval": interval,
                                                "ramp_duration": 60.0, "radiation": radiation})
    data["bodies"][0]["additional_damping"] = DAMPING
    model = build_model(data)
    return model, simulate(model)


@pytest.mark.parametrize("omega, direction", [(0.415, 135.0), (0.628, 135.0)])
def test_regular_wave_amplitudes_agree(omega, direction):
    waves = {"type": "regular", "amplitude": 1.0, "frequency": omega, "direction": direction}
    _, conv = _run("convolution", waves, 700.0, 0.2)
    model, ss = _run("state_space", waves, 700.0, 0.2)
    assert ss.attrs["radiation"] == "state_space" and ss.attrs["radiation_states"] > 0
    amp = lambda ds: np.array([harmonic_amplitude(ds.time.values, ds.motion.values[:, 0, k], omega)  # noqa: E731
                               for k in range(6)])
    a, b = amp(conv), amp(ss)
    for group in ((0, 1, 2), (3, 4, 5)):
        scale = max(abs(a[k]) for k in group)
        for k in group:
            assert abs(abs(b[k]) - abs(a[k])) < 0.005 * scale, (k, abs(a[k]), abs(b[k]))
    print(f"\n{omega} rad/s: max relative difference "
          f"{max(abs(abs(b[k]) - abs(a[k])) / abs(a).max() for k in range(6)):.2e}")


@pytest.mark.slow
def test_irregular_heave_standard_deviation_agrees():
    waves = {"type": "jonswap", "hs": 2.5, "tp": 10.0, "gamma": 3.3, "direction": 180.0, "seed": 11}
    _, conv = _run("convolution", waves, 3600.0, 0.5)
    _, ss = _run("state_space", waves, 3600.0, 0.5)
    keep = conv.time.values > 300
    s1 = conv.motion.values[keep, 0, 2].std()
    s2 = ss.motion.values[keep, 0, 2].std()
    print(f"\nheave std convolution {s1:.5f} m, state space {s2:.5f} m ({abs(s2 / s1 - 1):.2e})")
    assert abs(s2 / s1 - 1) < 0.01


# -- triple cuboid with full hydrodynamic interaction (18 DOF) ------------------------------

def _triple(radiation, waves=None, duration=400.0):
    import yaml
    from flotilla.examples import example_path
    data = yaml.safe_load(example_path("triple_hinged").read_text())
    if waves is not None:
        data["waves"] = waves
    data["simulation"].update(duration=duration, output_interval=0.25, radiation=radiation)
    return build_model(data)


@pytest.fixture(scope="module")
def triple_state_space():
    return _triple("state_space")


@pytest.mark.slow
def test_triple_cuboid_realisation_is_stable_passive_and_within_target(triple_state_space):
    """The realised part of the 18 x 18 kernel matrix: stable, passive as a whole matrix on
    a fine grid up to 5 w_max, every realised entry within 1 % (time, B, A); the couplings
    between bodies that the passivity step gives up are left to convolution (docs/theory.md)."""
    from flotilla.radiation.state_space import passivity_violation
    ss = triple_state_space.radiation.state_space
    assert ss.n_states > 0 and np.linalg.eigvals(ss.A).real.max() < 0
    w = np.linspace(0.0, 5.0 * ss.bandwidth, 5001)
    assert passivity_violation(ss, w) >= -1e-9
    realised = ss.orders > 0
    worst = np.fmax(np.fmax(ss.errors, ss.damping_errors), ss.added_mass_errors)[realised]
    assert worst.max() <= 0.01 + 1e-9
    # every body's own heave and pitch are realised
    for b in range(3):
        assert realised[6 * b + 2, 6 * b + 2] and realised[6 * b + 4, 6 * b + 4]
    print(f"\ntriple cuboid: {ss.n_states} states, {int(realised.sum())} entries realised, "
          f"{int(ss.fallback.sum())} convolved, max error {worst.max():.4f}")


@pytest.mark.slow
def test_triple_cuboid_regular_wave_amplitudes_agree(triple_state_space):
    """Hinged triple cuboid, the example's wave (0.628 rad/s from 225 deg): steady amplitudes
    of every body's motions with state space within 0.5 % of the largest translation / rotation
    amplitude of the convolution run."""
    omega = 0.628
    conv = simulate(_triple("convolution"))
    ss = simulate(triple_state_space)
    assert ss.attrs["radiation"] == "state_space"
    keep = ss.time.values > 200.0
    amp = lambda ds, b, k: abs(harmonic_amplitude(ds.time.values[keep], ds.motion.values[keep, b, k], omega))  # noqa: E731
    worst = 0.0
    for group in ((0, 1, 2), (3, 4, 5)):
        a = np.array([[amp(conv, b, k) for k in group] for b in range(3)])
        c = np.array([[amp(ss, b, k) for k in group] for b in range(3)])
        difference = np.abs(c - a).max() / a.max()
        worst = max(worst, difference)
        assert difference < 0.005, (group, a, c)
    print(f"\ntriple cuboid, {omega} rad/s: max difference {worst:.2e} of the largest amplitude")
