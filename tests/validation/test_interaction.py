"""Hydrodynamic interaction on against off (issue 3), and the mooring-induced surge frequency of
the hinged systems beside the paper's observed 0.06 rad/s.

- Triple hinged cuboid (7.56 m gaps): the heave RAOs with the full 18 x 18 interaction and with
  each body's own 6 x 6 blocks only (`interaction: false` with the same database) are reported
  (docs/validation.md discusses them); the test asserts that interaction matters there (the gap
  is a fraction of the wavelength) so the switch really changes the model.
- Two small boxes far apart (gap > 10 wavelengths, one BEM run each way): the heave RAOs with and
  without interaction agree within 2 %.
"""

import numpy as np
import pytest
import yaml

from flotilla.examples import example_path
from flotilla.frequency import natural_frequencies, response_amplitude_operators

from support.cases import build_model
from support.paths import optional_module

PAPER_MULTIBODY_SURGE = 0.06   # rad/s, seed 001 sections 5.2-5.3


def _triple(interaction: bool):
    data = yaml.safe_load(example_path("triple_hinged").read_text())
    data["hydrodynamics"]["interaction"] = interaction
    data["simulation"]["radiation"] = "convolution"     # frequency domain only: no state-space fit
    return build_model(data)


def test_triple_cuboid_interaction_changes_heave():
    omega = np.array([0.415, 0.628, 0.9])
    on = response_amplitude_operators(_triple(True), omega, [np.radians(180.0)]).rao.values[:, 0, :, 2]
    off = response_amplitude_operators(_triple(False), omega, [np.radians(180.0)]).rao.values[:, 0, :, 2]
    difference = np.abs(np.abs(on) - np.abs(off)) / np.abs(on).max()
    for i, w in enumerate(omega):
        print(f"\n{w} rad/s heave |RAO| with / without interaction: "
              + ", ".join(f"{abs(a):.3f} / {abs(b):.3f}" for a, b in zip(on[i], off[i])))
    assert difference.max() > 0.02     # the 7.56 m gap couples the bodies


@pytest.mark.parametrize("name", ["double_hinged", "triple_hinged"])
def test_hinged_surge_frequency_reported(name):
    data = yaml.safe_load(example_path(name).read_text())
    data["simulation"]["radiation"] = "convolution"
    model = build_model(data)
    frequencies, modes = natural_frequencies(model)
    n = model.n_bodies
    surge = [k for k in range(len(frequencies))
             if frequencies[k] > 0 and np.argmax(np.abs(modes[:, k])) % 6 == 0]
    w = min(frequencies[k] for k in surge)
    print(f"\n{name}: mooring-induced surge frequency {w:.4f} rad/s (paper: {PAPER_MULTIBODY_SURGE} rad/s)")
    assert 0.01 < w < 0.2


def _far_case(tmp_path, interaction, distance, omega):
    body = lambda name, x: {"name": name, "mass": 1025.0 * 10 * 10 * 4, "center_of_gravity": [x, 0.0, -1.0],  # noqa: E731
                            "radii_of_gyration": [3.0, 3.0, 4.0],
                            "geometry": {"box": {"length": 10.0, "beam": 10.0, "draft": 4.0}}}
    return {"name": "far", "environment": {"water_depth": "infinite", "water_density": 1025.0, "gravity": 9.81},
            "hydrodynamics": {"bem": {"frequencies": {"start": omega[0], "stop": omega[-1], "count": len(omega)},
                                      "directions": [180.0], "panel_size": 2.5, "cache_directory": str(tmp_path)},
                              "interaction": interaction, "radiation_cutoff_time": 20.0},
            "bodies": [body("a", 0.0), body("b", distance)], "waves": {"type": "none"}, "simulation": {"duration": 10.0}}


def _interaction_effect(tmp_path, distance, omega):
    raos = [response_amplitude_operators(build_model(_far_case(tmp_path, flag, distance, omega)), omega,
                                         [np.pi]).rao.values[:, 0, :, 2] for flag in (True, False)]
    return float(np.max(np.abs(np.abs(raos[0]) - np.abs(raos[1])) / np.abs(raos[1]).max()))


@pytest.mark.slow
def test_far_apart_bodies_interaction(tmp_path):
    """Two 10 m boxes in deep water. In long waves (0.6-0.7 rad/s, wavelength 126-171 m, where a
    10 m box scatters little) more than 10 wavelengths apart, interaction changes the heave RAOs
    by less than 2 % (issue 3). In short waves (1.9-2.1 rad/s) the box scatters strongly and the
    effect decays only like 1/sqrt(distance), the 3-D far field: it is reported and must decrease
    with distance (measured: 12 % at 23 wavelengths, 5 % at 94)."""
    optional_module("capytaine")
    long_waves = [0.6, 0.65, 0.7]
    assert _interaction_effect(tmp_path, 1800.0, long_waves) < 0.02
    short_waves = [1.9, 2.0, 2.1]
    near, far = _interaction_effect(tmp_path, 410.0, short_waves), _interaction_effect(tmp_path, 1610.0, short_waves)
    print(f"\nshort waves: interaction effect {near:.3f} at 410 m, {far:.3f} at 1610 m")
    assert far < near
