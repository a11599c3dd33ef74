"""Static equilibrium (``flotilla.statics``): residual below 1e-6 of the weight, two starts agree
to 1 mm, the stiffness at equilibrium against seed 001's springs and a central difference, the
neutral and impossible cases, ``simulation.start_from: equilibrium`` and ``flotilla equilibrium``."""

from __future__ import annotations

import contextlib
import copy
import io
import warnings
from dataclasses import replace

import numpy as np
import pytest
import xarray as xr
import yaml

from flotilla.cli import main
from flotilla.conventions import skew
from flotilla.dynamics.equations import EquationsOfMotion
from flotilla.kinematics import Kinematics
from flotilla.errors import FlotillaError, ModelError
from flotilla.examples import EXAMPLES_DIRECTORY, example_path
from flotilla.frequency.linear import LinearSystem, _rotation, mooring_stiffness
from flotilla.statics import apply_start, find_equilibrium
from support.cases import build_model, cuboid_case

AGREEMENT = 1e-3          # m: two starts agree to 1 mm (and rotations to 1e-6 rad)


def quick(data: dict) -> dict:
    """Still water, 30 s radiation kernels, convolution (compiles in a fraction of a second)."""
    data = copy.deepcopy(data)
    data["waves"] = {"type": "none"}
    if "hydrodynamics" in data:
        data["hydrodynamics"]["radiation_cutoff_time"] = 30.0
    data["simulation"]["radiation"] = "convolution"
    return data


def model_of(data: dict):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_model(quick(data))


def example(name: str) -> dict:
    return yaml.safe_load(example_path(name).read_text())


def asymmetric_springs() -> dict:
    """TC1 with spring1 pretensioned to 2.5 MN (others 1.29 MN) and spring2 attached 6 m higher:
    the cuboid settles about 6 m towards spring1, and rolls, pitches and yaws."""
    data = cuboid_case()
    data["connections"][0]["pretension"] = 2.5e6
    data["connections"][1]["point"] = [-22.5, 22.5, 6.0]
    return data


def assert_balanced(eq) -> None:
    """Residual force below 1e-6 of the weight, moment below 1e-6 weight x length scale."""
    assert eq.force_tolerance == pytest.approx(1e-6 * eq.weight)
    assert np.abs(eq.residual[:, :3]).max() <= 1e-6 * eq.weight
    assert np.abs(eq.residual[:, 3:]).max() <= 1e-6 * eq.weight * eq.length_scale


def assert_same(a, b) -> None:
    assert np.abs(a.position - b.position).max() <= AGREEMENT
    assert np.abs(a.euler - b.euler).max() <= 1e-6


def spring_stiffness(model, eq, geometric: bool = True) -> np.ndarray:
    """Seed 001 eq. 16-19 linearised at the equilibrium (one body, springs to anchors): the end
    stiffness ``k e e^T + T / L (I - e e^T)`` moved to the CoG through the lever arm r, plus the
    geometric term of the end force F turning with the body: ``-[F]x [r]x`` (``geometric=False``:
    ``k e e^T`` alone, the terms of the tension left out)."""
    springs = model.springs
    S = eq.kinematics().rotation[0]
    K = np.zeros((6, 6))
    for i in range(springs.count):
        r = S @ springs.local_a[i]
        d = eq.position[0] + r - springs.local_b[i]
        length = np.linalg.norm(d)
        e = d / length
        tension = springs.stiffness[i] * (length - springs.relaxation_length[i])
        tension = tension if geometric else 0.0
        Kp = springs.stiffness[i] * np.outer(e, e) + tension / length * (np.eye(3) - np.outer(e, e))
        R, F = skew(r), -tension * e
        K[:3, :3] += Kp
        K[:3, 3:] -= Kp @ R
        K[3:, :3] += R @ Kp
        K[3:, 3:] -= R @ Kp @ R + skew(F) @ R
    return K


def central_difference(model, eq, h_x=1e-3, h_r=1e-5) -> np.ndarray:
    """-dF/dx of the reference engine's static force (no waves) at the equilibrium, written
    independently of the solver: rotations R(theta) S about global axes."""
    equations = EquationsOfMotion(model)
    base = eq.kinematics()
    n = model.n_dofs

    def force(d):
        d = d.reshape(-1, 6)
        rotation = np.stack([_rotation(d[b, 3:]) @ base.rotation[b] for b in range(model.n_bodies)])
        forces = equations.applied_forces(0.0, Kinematics(base.position + d[:, :3], rotation, base.velocity))
        return sum(v for k, v in forces.items() if k != "excitation").ravel()

    K = np.zeros((n, n))
    for j in range(n):
        e = np.zeros(n)
        e[j] = h_x if j % 6 < 3 else h_r
        K[:, j] = -(force(e) - force(-e)) / (2 * e[j])
    return K


# -- spring-moored cuboid -----------------------------------------------------------------------
def test_springs_balanced_and_two_starts_agree():
    model = model_of(asymmetric_springs())
    eq = find_equilibrium(model)
    assert_balanced(eq)
    assert np.hypot(*eq.displacement[0, :2]) > 5.0          # a real offset, not the rest position
    for start in ([10.0, -5.0, 1.0, 0.02, -0.03, 0.2], [-8.0, 8.0, -0.5, 0.0, 0.0, -0.3]):
        other = find_equilibrium(model, np.array([start]))
        assert_balanced(other)
        assert_same(eq, other)
    assert eq.neutral == ()


def test_spring_stiffness_matches_seed_001_and_central_difference():
    model = model_of(asymmetric_springs())
    eq = find_equilibrium(model)
    analytic = spring_stiffness(model, eq)
    scale = np.abs(analytic).max()
    assert np.abs(eq.mooring_stiffness - analytic).max() <= 1e-7 * scale
    # the pretension's geometric stiffness matters: without it surge and sway are 12-15 % lower
    plain = spring_stiffness(model, eq, geometric=False)
    assert np.abs(np.diag(eq.mooring_stiffness - plain)[:2] / np.diag(plain)[:2]).min() > 0.05
    numeric = central_difference(model, eq)
    assert np.abs(eq.stiffness - numeric).max() <= 1e-6 * np.abs(numeric).max()
    assert np.allclose(eq.stiffness, eq.hydrostatic_stiffness + eq.mooring_stiffness, rtol=0, atol=1e-9 * scale)


def test_symmetric_tc1_only_heaves():
    model = model_of(cuboid_case())
    eq = find_equilibrium(model)
    assert_balanced(eq)
    C33 = model.hydrostatics.stiffness[0, 2, 2] + eq.mooring_stiffness[2, 2]
    expected = model.hydrostatics.static_force[0, 2] / C33            # (rho V - m) g / C33 (springs ~ level)
    assert eq.displacement[0, 2] == pytest.approx(expected, rel=1e-3)
    assert np.abs(eq.displacement[0, [0, 1, 3, 4, 5]]).max() < 1e-9


# -- catenary-moored cuboid, hinged pair ----------------------------------------------------------
def test_catenary_balanced_two_starts_and_frequency_domain():
    model = model_of(example("cuboid_catenary"))
    eq = find_equilibrium(model)
    assert_balanced(eq)
    assert -0.2 < eq.displacement[0, 2] < -0.1        # the chains' weight sinks the cuboid 14 cm
    other = find_equilibrium(model, np.array([[12.0, -7.0, 0.5, 0.01, 0.02, 0.1]]))
    assert_balanced(other)
    assert_same(eq, other)
    numeric = central_difference(model, eq)
    assert np.abs(eq.stiffness - numeric).max() <= 1e-5 * np.abs(numeric).max()
    # the frequency domain linearised about this equilibrium has the same stiffness
    system = LinearSystem.of(replace(model, equilibrium=eq))
    assert np.abs(system.stiffness - eq.stiffness).max() <= 1e-6 * np.abs(eq.stiffness).max()


def test_hinged_pair_balanced_and_two_starts_agree():
    model = model_of(example("double_hinged"))
    eq = find_equilibrium(model)
    assert_balanced(eq)
    from flotilla.constraints.joints import violation_norms
    assert max(violation_norms(model.joints, eq.kinematics())) <= 1e-9
    assert -6.0 < eq.displacement[0, 0] < -4.5            # the chain settles about 5 m towards -x
    start = np.zeros((2, 6))
    start[0] = [3.0, 1.0, 0.2, 0.0, 0.01, 0.02]
    start[1] = [2.0, -1.0, -0.3, 0.01, 0.0, -0.02]     # violates the hinge: Newton puts it back
    other = find_equilibrium(model, start)
    assert_balanced(other)
    assert_same(eq, other)
    # the constraint reactions' geometric stiffness is part of the total
    total = eq.hydrostatic_stiffness + eq.mooring_stiffness + eq.constraint_stiffness
    assert np.allclose(eq.stiffness, total, rtol=0, atol=1e-9 * np.abs(total).max())


def test_user_force_is_part_of_the_static_force():
    """A constant 200 kN push in surge (user force at t = 0) moves the TC1 cuboid by about
    F / K_surge (pretensioned springs, 2.8e5 N/m)."""
    push = 2.0e5
    model = model_of(cuboid_case())

    def force(t, state):
        f = np.zeros((1, 6))
        f[0, 0] = push
        return f

    base = find_equilibrium(model)
    eq = find_equilibrium(model.with_user_force(force))
    assert_balanced(eq)
    expected = np.linalg.solve(base.stiffness, np.r_[push, 0, 0, 0, 0, 0])[0]
    assert eq.displacement[0, 0] == pytest.approx(expected, rel=1e-2)


def test_fixed_body_stays_put():
    data = cuboid_case()
    data["bodies"][0]["fixed"] = True
    model = model_of(data)
    eq = find_equilibrium(model, np.array([[2.0, 1.0, 0.5, 0.0, 0.0, 0.1]]))
    assert np.abs(eq.displacement).max() < 1e-12
    assert_balanced(eq)                      # the weld's reaction takes the static force


@pytest.mark.skipif(not (EXAMPLES_DIRECTORY / "barge_quay.yaml").exists(), reason="no barge_quay example")
def test_hawsers_and_fenders_barge_at_quay():
    """Nonlinear pretensioned hawsers pull the barge onto its fenders (about 18 cm towards the
    quay); two starts, one off the fenders, agree."""
    model = model_of(example("barge_quay"))
    eq = find_equilibrium(model)
    assert_balanced(eq)
    assert 0.05 < eq.displacement[0, 1] < 0.5
    other = find_equilibrium(model, np.array([[2.0, -1.0, 0.3, 0.0, 0.0, 0.02]]))
    assert_balanced(other)
    assert_same(eq, other)
    system = LinearSystem.of(replace(model, equilibrium=eq))      # frequency domain there
    assert np.abs(system.stiffness - eq.stiffness).max() <= 1e-6 * np.abs(eq.stiffness).max()


# -- neutral, undetermined, unstable, not converged ----------------------------------------------
def test_free_floating_body_keeps_surge_sway_yaw():
    model = model_of(cuboid_case(connections=[]))
    eq = find_equilibrium(model, np.array([[3.0, 2.0, 0.5, 0.01, 0.02, 0.1]]))
    assert set(eq.neutral) == {"cuboid surge", "cuboid sway", "cuboid yaw"}
    assert eq.displacement[0, :2] == pytest.approx([3.0, 2.0], abs=1e-12)
    assert eq.displacement[0, 5] == pytest.approx(0.1, abs=1e-3)     # no yaw step (Euler yaw moves by 2nd order)
    assert np.abs(eq.displacement[0, 3:5]).max() < 1e-9
    expected = model.hydrostatics.static_force[0, 2] / model.hydrostatics.stiffness[0, 2, 2]
    assert eq.displacement[0, 2] == pytest.approx(expected, rel=1e-9)
    assert_balanced(eq)


def test_unsupported_dry_body_is_undetermined():
    data = cuboid_case(connections=[])
    data.pop("hydrodynamics")
    data["bodies"][0]["dry"] = True
    with pytest.raises(ModelError, match="no restoring in heave"):
        find_equilibrium(model_of(data))


def test_negative_metacentric_height_is_unstable():
    data = cuboid_case(connections=[])
    data["bodies"][0]["center_of_gravity"] = [0.0, 0.0, 20.0]        # GM about -5 m
    with pytest.raises(ModelError, match="unstable"):
        find_equilibrium(model_of(data))


def test_no_convergence_names_the_body():
    model = model_of(example("cuboid_catenary"))
    with pytest.raises(ModelError, match="body 'cuboid' has a residual force"):
        find_equilibrium(model, np.array([[30.0, 0.0, 0.0, 0.0, 0.0, 0.0]]), max_iterations=1)


# -- start_from: equilibrium ---------------------------------------------------------------------
def start_from(data: dict, duration: float = 100.0) -> dict:
    data = quick(data)
    data["simulation"].update(duration=duration, output_interval=1.0, start_from="equilibrium")
    return data


def test_start_from_equilibrium_stays_at_rest():
    """100 s in still water from the equilibrium: velocities below 1e-6 m/s and 1e-8 rad/s, the
    CoG moves less than 1e-5 m (from rest the same cuboid heaves by centimetres)."""
    from flotilla.simulate import simulate
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = apply_start(build_model(start_from(asymmetric_springs())))
    assert model.equilibrium is not None
    np.testing.assert_allclose(model.initial_position, model.equilibrium.position)
    ds = simulate(model, engine="reference")
    velocity = ds.velocity.values if "velocity" in ds else None
    motion = ds.motion.values                                              # (time, body, dof)
    drift = np.abs(motion[:, 0, :3] - model.equilibrium.position[0]).max()
    assert drift < 1e-5
    assert np.abs(motion[:, 0, 3:] - model.equilibrium.euler[0]).max() < 1e-7
    if velocity is not None:
        assert np.abs(velocity[..., :3]).max() < 1e-6
        assert np.abs(velocity[..., 3:]).max() < 1e-8
    # the frequency domain linearises about the same equilibrium
    system = LinearSystem.of(model)
    assert np.abs(system.stiffness - model.equilibrium.stiffness).max() <= 1e-6 * np.abs(system.stiffness).max()
    assert mooring_stiffness(model) is model.equilibrium.mooring_stiffness


def test_hinged_raos_about_the_equilibrium():
    """The frequency domain of double_hinged linearised about its equilibrium (5.3 m from rest):
    the RAOs stay within the motions the hinge allows there, and the static multipliers are the
    equilibrium's."""
    from flotilla.frequency import response_amplitude_operators
    from flotilla.frequency.linear import rest_jacobian, static_multipliers
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        model = apply_start(build_model(start_from(example("double_hinged"))))
    eq = model.equilibrium
    ds = response_amplitude_operators(model, [0.628], [np.pi])
    rao = ds.rao.values[0, 0].ravel()
    assert np.all(np.isfinite(rao)) and np.abs(rao).max() > 0.1
    J = rest_jacobian(model)                         # at the linearisation point
    assert np.abs(J @ rao).max() < 1e-9 * np.abs(rao).max() * eq.length_scale
    lam = static_multipliers(model)
    assert np.abs(lam - eq.multipliers).max() <= 1e-9 * np.abs(eq.multipliers).max()


def test_start_from_schema():
    from flotilla.case.load import validate_case_data
    data = cuboid_case()
    assert validate_case_data(data, "<test>").simulation.start_from == "rest"
    data["simulation"]["start_from"] = "somewhere"
    with pytest.raises(FlotillaError, match="simulation.start_from"):
        validate_case_data(data, "<test>")


# -- command line --------------------------------------------------------------------------------
def run_cli(*argv) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), warnings.catch_warnings():
        warnings.simplefilter("ignore")
        code = main(list(argv))
    return code, out.getvalue(), err.getvalue()


def test_cli_prints_and_writes(tmp_path):
    data = quick(asymmetric_springs())
    data["hydrodynamics"]["database"] = str(EXAMPLES_DIRECTORY / "data" / "cuboid_single.nc")
    case = tmp_path / "case.yaml"
    case.write_text(yaml.safe_dump(data))
    code, out, _ = run_cli("equilibrium", str(case), "-q", "-o", str(tmp_path / "eq.nc"))
    assert code == 0
    assert "Static equilibrium" in out and "cuboid" in out and "mooring stiffness" in out
    assert "cuboid.surge" in out
    ds = xr.open_dataset(tmp_path / "eq.nc")
    assert ds.mooring_stiffness.shape == (6, 6) and float(ds.position.sel(body="cuboid", axis="x")) > 5.0
    ds.close()
    code, _, _ = run_cli("equilibrium", str(case), "-q", "-o", str(tmp_path / "eq.yaml"))
    assert code == 0
    written = yaml.safe_load((tmp_path / "eq.yaml").read_text())
    assert len(written["mooring_stiffness"]) == 6 and "cuboid" in written["bodies"]


def test_cli_bad_input(tmp_path):
    code, _, err = run_cli("equilibrium", str(tmp_path / "missing.yaml"))
    assert code == 1 and "does not exist" in err
    code, _, err = run_cli("equilibrium", "--example", "tc1", "-o", str(tmp_path / "eq.txt"))
    assert code == 1 and "--output" in err
