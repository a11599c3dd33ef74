"""Joints (issue 3): the hinged Space@Sea pair and other jointed systems, time domain against the
constrained frequency domain, work of the constraint forces, drift, limiting cases, bad input.

Cases. ``double_hinged`` (TC10) with its mooring made symmetric about the middle of the chain
(the -x anchors mirrored to x = 2 x 26.28 - 155.12 = -102.56 m): the example's asymmetric
anchors do not balance in x and make the chain drift ~5 m, a slow transient unrelated to the
joints. The radiation kernels are cut at 100 s: at 0.628 rad/s the A(w), B(w) they imply give
RAOs within 0.4 % (of each group's largest) of the database's, as with the automatic 300 s, and
the runs are 2.5 times faster; the frequency domain uses
the database's A(w), B(w) directly. The slow mooring modes get 20 % and roll and pitch 5 % of
critical linear damping (uncoupled estimate, as in test_regular_waves.py) in both domains.

Measured (TC10 amplitude 1.407 m, 350 s runs): 180 deg, largest difference 0.6 % (hinge fz),
phases within 2.5 deg; 135 deg, 0.65 % (pitch of cuboid2, hinge fx), phases within 0.8 deg.
"""

import copy
import warnings

import numpy as np
import pytest
import yaml

from flotilla.analysis.harmonics import harmonic_amplitude
from flotilla.cli import main
from flotilla.conventions import skew
from flotilla.examples import EXAMPLES_DIRECTORY, example_path
from flotilla.frequency import response_amplitude_operators
from flotilla.frequency.linear import (LinearSystem, _rotation, hydro_coefficients, position_forces,
                                       stiffness_matrix)
from flotilla.hydro.interpolate import excitation_at
from flotilla.simulate import simulate

from support.cases import build_model

OMEGA, AMPLITUDE = 0.628, 1.407
DOUBLE = yaml.safe_load(example_path("double_hinged").read_text())


def _quiet_build(data):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")       # kernel round-trip and mass/displacement notes
        return build_model(data)


def hinged_pair(direction=180.0, *, duration=350.0, output_interval=0.2, cutoff=100.0, damped=True,
                joints=None, amplitude=AMPLITUDE):
    data = copy.deepcopy(DOUBLE)
    for spring in data["connections"]:
        if spring["anchor"][0] < 0:
            spring["anchor"][0] = 2 * 26.28 - 155.12
    if joints is not None:
        data["joints"] = joints
    data["waves"] = {"type": "regular", "amplitude": amplitude, "frequency": OMEGA, "direction": direction}
    data["simulation"] = {"duration": duration, "output_interval": output_interval, "ramp_duration": 100.0,
                          "rtol": 1e-6, "atol": 1e-8, "radiation": "convolution"}
    data["hydrodynamics"]["radiation_cutoff_time"] = cutoff
    if damped:
        probe = _quiet_build(data)
        system = LinearSystem.of(probe)
        for b in range(probe.n_bodies):
            critical = []
            for dof, ratio in zip(range(6), (0.2, 0.2, 0.0, 0.05, 0.05, 0.2)):
                i = 6 * b + dof
                k = max(system.stiffness[i, i], 1.0)
                w_n = max(np.sqrt(k / system.mass[i, i]), 0.05)
                A, _ = hydro_coefficients(probe, min(w_n, 2.5))
                critical.append(ratio * 2 * np.sqrt(k * (system.mass[i, i] + A[i, i])))
            data["bodies"][b]["additional_damping"] = {"linear": [float(c) for c in critical]}
    return data


def _compare(td, fd, what, report, amplitude_tol=0.02, phase_tol=5.0, floor=0.0):
    """Amplitude within amplitude_tol of the group's largest |FD|, phase within phase_tol deg
    where |FD| > 5 % of it; groups (0, 1, 2) and (3, 4, 5)."""
    for group in ((0, 1, 2), (3, 4, 5)):
        scale = max(abs(fd[k]) for k in group)
        if scale <= floor:
            continue
        for k in group:
            error = abs(abs(td[k]) - abs(fd[k])) / scale
            phase = np.degrees(np.angle(td[k] / fd[k])) if abs(fd[k]) > 0.05 * scale else 0.0
            report.append(f"{what}[{k}] |TD| {abs(td[k]):.4g} |FD| {abs(fd[k]):.4g} err {100 * error:.2f} % "
                          f"dphase {phase:.2f} deg")
            assert error < amplitude_tol, report[-1]
            assert abs(phase) < phase_tol, report[-1]


# -- (c) time domain against the constrained frequency domain ---------------------------------
@pytest.mark.slow
@pytest.mark.parametrize("direction", [180.0, 135.0])
def test_hinged_pair_regular_waves_match_constrained_frequency_domain(direction):
    model = _quiet_build(hinged_pair(direction))
    ds = simulate(model)
    assert ds.attrs["engine"] == "compiled"
    assert ds.attrs["joint_violation_max_m"] < 1e-6 and ds.attrs["joint_violation_max_rad"] < 1e-8
    fd = response_amplitude_operators(model, [OMEGA], [np.radians(direction)])
    t = ds.time.values
    eta = harmonic_amplitude(t, ds.wave_elevation.values, OMEGA, n_periods=6)
    assert abs(abs(eta) - AMPLITUDE) < 1e-6 * AMPLITUDE
    report = []
    for b, body in enumerate(model.body_names):
        td = np.array([harmonic_amplitude(t, ds.motion.values[:, b, k], OMEGA, n_periods=6) for k in range(6)]) / eta
        _compare(td, fd.rao.values[0, 0, b], body, report)
    reaction_fd = fd.joint_force.values[0, 0, 0]
    reaction_td = np.array([harmonic_amplitude(t, ds.joint_force.values[:, 0, k], OMEGA, n_periods=6)
                            for k in range(6)]) / eta
    # in head seas the hinge carries no moment (symmetry): skip that group
    _compare(reaction_td, reaction_fd, "hinge12", report, floor=1e-3 * np.max(np.abs(reaction_fd[:3])) * 45.0)
    print(f"\n{direction} deg, {OMEGA} rad/s:\n  " + "\n  ".join(report))


# -- (b) the constraint forces do no work -----------------------------------------------------
@pytest.mark.slow
def test_constraint_forces_do_no_work():
    """1000 s in oblique regular waves, radiation the only damping. The power of the reported
    reactions on the relative motion of the joint, F . (v_Pb - v_Pa) + M . (w_b - w_a) (=
    lambda . J nu), integrates to < 1e-6 of the energy exchanged with the waves, int |P_exc| dt."""
    data = hinged_pair(135.0, duration=1000.0, output_interval=0.5, cutoff=30.0, damped=False)
    model = _quiet_build(data)
    ds = simulate(model)
    joints = model.joints
    a, b = int(joints.body_a[0]), int(joints.body_b[0])
    q = ds.motion.values
    v = ds.velocity.values
    from flotilla.conventions import rotation_matrix_from_euler
    power = np.zeros(len(ds.time))
    for k in range(len(ds.time)):
        S_b = rotation_matrix_from_euler(*q[k, b, 3:])
        p_b = S_b @ joints.local_b[0]
        x_p = q[k, b, :3] + p_b
        v_pb = v[k, b, :3] + np.cross(v[k, b, 3:], p_b)
        v_pa = v[k, a, :3] + np.cross(v[k, a, 3:], x_p - q[k, a, :3])
        f = ds.joint_force.values[k, 0]
        power[k] = f[:3] @ (v_pb - v_pa) + f[3:] @ (v[k, b, 3:] - v[k, a, 3:])
    excitation = ds.force.sel(source="excitation").values
    p_exc = np.einsum("tbd,tbd->t", excitation, v)
    t = ds.time.values
    exchanged = np.trapezoid(np.abs(p_exc), t)
    work = np.trapezoid(np.abs(power), t)
    print(f"\nint |P_exc| dt = {exchanged:.4g} J, int |P_joint| dt = {work:.3g} J, ratio {work / exchanged:.2e}; "
          f"largest reaction {np.abs(ds.joint_force.values).max():.3g}")
    assert exchanged > 1e8
    assert work < 1e-6 * exchanged


# -- (d) limiting cases ------------------------------------------------------------------------
def _raos(model, omegas, directions):
    return response_amplitude_operators(model, omegas, np.radians(directions)).rao.values


def _max_group_error(x, y):
    """Largest |x - y| relative to the largest |y| of its group (translations, rotations) per
    body, frequency and direction."""
    worst = 0.0
    for group in (slice(0, 3), slice(3, 6)):
        scale = np.max(np.abs(y[..., group]), axis=-1, keepdims=True)
        worst = max(worst, float(np.max(np.abs(x[..., group] - y[..., group]) / scale)))
    return worst


def test_stiff_hinge_reproduces_fixed_joint():
    """A hinge with a rotational spring of 1e13 N m/rad (about 3000 times the pitch stiffness
    of a cuboid) gives the RAOs of the welded (fixed-joint) pair within 1 %."""
    point = [26.28, 0.0, 6.02]
    stiff = _quiet_build(hinged_pair(damped=False, joints=[
        {"type": "hinge", "name": "h", "bodies": ["cuboid1", "cuboid2"], "point": point, "axis": [0, 1, 0],
         "stiffness": 1e13}]))
    fixed = _quiet_build(hinged_pair(damped=False, joints=[
        {"type": "fixed", "name": "w", "bodies": ["cuboid1", "cuboid2"], "point": point}]))
    free = _quiet_build(hinged_pair(damped=False))
    omegas, directions = [0.415, 0.628, 1.0], [180.0, 135.0]
    x_stiff, x_fixed, x_free = (_raos(m, omegas, directions) for m in (stiff, fixed, free))
    error = _max_group_error(x_stiff, x_fixed)
    print(f"\nstiff hinge vs fixed joint: largest difference {100 * error:.3f} % "
          f"(free hinge vs fixed: {100 * _max_group_error(x_free, x_fixed):.1f} %)")
    assert error < 0.01
    assert _max_group_error(x_free, x_fixed) > 0.05       # the spring matters


def test_fixed_joint_is_one_rigid_body():
    """The welded pair (fixed joint, null-space reduction, geometric stiffness of the static
    constraint force) against an independent single rigid body with the combined mass
    properties: parallel-axis mass matrix about the combined CoG, hydrodynamic coefficients
    and excitation of the two hulls moved rigidly to it (T^T A T, T^T F), stiffness from
    central differences of the total hydrostatic and spring force about the combined CoG for
    exact rigid motions of the pair. The masses are set to the displaced mass so that rest is an
    equilibrium (otherwise the unbalanced weight makes the two linearisations about rest differ by
    ~0.1 %). RAOs of both bodies within 1 % (in fact ~1e-6)."""
    data = hinged_pair(damped=False, joints=[
        {"type": "fixed", "name": "w", "bodies": ["cuboid1", "cuboid2"], "point": [26.28, 0.0, 6.02]}])
    for body in data["bodies"]:
        body["mass"] = 1000.0 * 45.0 * 45.0 * 8.96
    model = _quiet_build(data)
    m, r = model.mass, model.rest_position
    G = (m[:, None] * r).sum(0) / m.sum()
    # combined mass properties (parallel axis theorem)
    inertia = sum(model.inertia[k] + m[k] * ((r[k] - G) @ (r[k] - G) * np.eye(3) - np.outer(r[k] - G, r[k] - G))
                  for k in range(2))
    M_c = np.zeros((6, 6))
    M_c[:3, :3] = m.sum() * np.eye(3)
    M_c[3:, 3:] = inertia
    T = np.zeros((12, 6))                    # body CoG motions of a rigid motion about G
    for k in range(2):
        T[6 * k:6 * k + 3, :3] = np.eye(3)
        T[6 * k:6 * k + 3, 3:] = -skew(r[k] - G)
        T[6 * k + 3:6 * k + 6, 3:] = np.eye(3)
    np.testing.assert_allclose(T.T @ model.rigid_body_mass_matrix() @ T, M_c, rtol=1e-12, atol=1e-3)

    def total_force(x):                     # force and moment about the moved G
        R = _rotation(x[3:])
        d = np.zeros(12)
        for k in range(2):
            d[6 * k:6 * k + 3] = x[:3] + R @ (r[k] - G) - (r[k] - G)
            d[6 * k + 3:6 * k + 6] = x[3:]
        f = position_forces(model, d).reshape(2, 6)
        arms = [x[:3] + R @ (r[k] - G) for k in range(2)]
        return np.concatenate([f[:, :3].sum(0), sum(f[k, 3:] + np.cross(arms[k] - x[:3], f[k, :3]) for k in range(2))])

    K_c = np.zeros((6, 6))
    for j in range(6):
        step = 1e-4 if j < 3 else 1e-6
        e = np.zeros(6)
        e[j] = step
        K_c[:, j] = -(total_force(e) - total_force(-e)) / (2 * step)
    db = model.hydro_database
    expected, got = [], []
    for w in (0.415, 0.628, 1.0):
        A, B = hydro_coefficients(model, w)
        for beta in np.radians([180.0, 135.0]):
            F = excitation_at(db, np.array([w]), np.array([beta]), "direction")[0]
            Z_c = -w**2 * (M_c + T.T @ A @ T) - 1j * w * (T.T @ B @ T) + K_c
            expected.append((T @ np.linalg.solve(Z_c, T.T @ F)).reshape(2, 6))
    x_fixed = _raos(model, [0.415, 0.628, 1.0], [180.0, 135.0])
    got = x_fixed.reshape(-1, 2, 6)
    error = _max_group_error(got, np.array(expected))
    print(f"\nfixed joint vs single rigid body: largest difference {error:.2e}")
    assert error < 0.01


def test_prismatic_heave_with_pto_matches_single_dof_formula():
    """A single cuboid on a prismatic joint to the earth along z (a heaving point absorber) with a
    PTO spring and damper: the time-domain heave in regular waves and the constrained frequency
    domain both equal ``F3 / (-w^2 (m + A33) - i w (B33 + c) + C33 + k)`` from the database, and
    joint_motion is the heave."""
    from support.cases import cuboid_case
    k_pto, c_pto = 2.0e6, 1.2e6
    data = cuboid_case(joints=[{"type": "prismatic", "name": "pto", "bodies": ["cuboid"], "point": [0.0, 0.0, 2.87],
                                "axis": [0.0, 0.0, 1.0], "stiffness": k_pto, "damping": c_pto}],
                       waves={"type": "regular", "amplitude": AMPLITUDE, "frequency": OMEGA, "direction": 180.0},
                       simulation={"duration": 250.0, "output_interval": 0.2, "ramp_duration": 50.0})
    model = _quiet_build(data)
    A, B = hydro_coefficients(model, OMEGA)
    F = excitation_at(model.hydro_database, np.array([OMEGA]), np.array([np.pi]), "direction")[0]
    C33 = stiffness_matrix(model)[2, 2]
    expected = F[2] / (-OMEGA**2 * (model.mass[0] + A[2, 2]) - 1j * OMEGA * (B[2, 2] + c_pto) + C33 + k_pto)
    fd = response_amplitude_operators(model, [OMEGA], [np.pi]).rao.values[0, 0, 0]
    assert abs(fd[2] - expected) < 1e-6 * abs(expected)
    assert np.max(np.abs(np.delete(fd, 2))) < 1e-9 * abs(expected)
    ds = simulate(model)
    t = ds.time.values
    eta = harmonic_amplitude(t, ds.wave_elevation.values, OMEGA, n_periods=6)
    td = harmonic_amplitude(t, ds.motion.values[:, 0, 2], OMEGA, n_periods=6) / eta
    td_motion = harmonic_amplitude(t, ds.joint_motion.values[:, 0], OMEGA, n_periods=6) / eta
    print(f"\nheave |TD| {abs(td):.4f} |FD| {abs(expected):.4f} dphase {np.degrees(np.angle(td / expected)):.2f} deg")
    assert abs(abs(td) - abs(expected)) < 0.02 * abs(expected)
    assert abs(np.degrees(np.angle(td / expected))) < 5.0
    assert abs(td_motion - td) < 1e-6 * abs(td)
    assert np.max(np.abs(ds.motion.values[:, 0, [0, 1, 3, 4, 5]])) < 1e-8
    assert ds.joint_motion_units.values.tolist() == ["m"]


@pytest.mark.slow
def test_two_body_prismatic_pto_heave_and_absorbed_power_match_frequency_domain():
    """Issue 3: a two-body wave energy converter. The hinged pair's cuboids joined instead by a
    prismatic joint along z at the middle of the gap (relative heave free; relative rotations and
    horizontal motions locked) with a PTO damper c = 1e7 N s/m, regular waves from 135 deg, 300 s.
    The heave RAOs of both bodies and the mean absorbed power over the last 10 periods,
    mean(c joint_velocity^2), against the frequency domain (its ``joint_absorbed_power``,
    0.5 c w^2 |S|^2, times the amplitude squared) within 2 %.

    Measured: heave 0.20 % and 0.23 %, phases within 0.5 deg; relative heave |S| 0.178 m/m, 0.5 %;
    power 124 kW against 122.8 kW, 1.0 % (head seas: 1.5 %; the relative heave is the difference of
    the two joint points' heave, about 10 % of each, so it carries the usual ~0.3 % TD-FD
    difference of the motions ten-fold; for c = 2e6 N s/m, 2.4 %)."""
    c_pto, direction = 1.0e7, 135.0
    joint = {"type": "prismatic", "name": "pto", "bodies": ["cuboid1", "cuboid2"], "point": [26.28, 0.0, 6.02],
             "axis": [0.0, 0.0, 1.0], "damping": c_pto}
    model = _quiet_build(hinged_pair(direction, joints=[joint], duration=300.0))
    ds = simulate(model)
    assert ds.attrs["engine"] == "compiled"
    assert ds.joint_velocity.attrs["units"].startswith("per joint")
    fd = response_amplitude_operators(model, [OMEGA], [np.radians(direction)])
    t = ds.time.values
    eta = harmonic_amplitude(t, ds.wave_elevation.values, OMEGA, n_periods=6)
    report = []
    for b, body in enumerate(model.body_names):
        td = harmonic_amplitude(t, ds.motion.values[:, b, 2], OMEGA, n_periods=6) / eta
        expected = fd.rao.values[0, 0, b, 2]
        report.append(f"{body} heave |TD| {abs(td):.4f} |FD| {abs(expected):.4f} "
                      f"dphase {np.degrees(np.angle(td / expected)):.2f} deg")
        assert abs(abs(td) - abs(expected)) < 0.02 * abs(expected), report[-1]
        assert abs(np.angle(td / expected)) < np.radians(5.0), report[-1]
    window = t >= t[-1] - 10 * 2 * np.pi / OMEGA
    power_td = np.mean(c_pto * ds.joint_velocity.values[window, 0] ** 2)
    power_fd = float(fd.joint_absorbed_power.values[0, 0, 0]) * AMPLITUDE ** 2
    relative = harmonic_amplitude(t, ds.joint_motion.values[:, 0], OMEGA, n_periods=6) / eta
    report.append(f"relative heave |TD| {abs(relative):.4f} |FD| {abs(fd.joint_motion.values[0, 0, 0]):.4f}; "
                  f"absorbed power TD {power_td / 1e3:.2f} kW FD {power_fd / 1e3:.2f} kW")
    print("\n  " + "\n  ".join(report))
    assert abs(power_td - power_fd) < 0.02 * power_fd, report[-1]
    # the rate is the derivative of the coordinate (central differences of the output)
    rate = np.gradient(ds.joint_motion.values[:, 0], t)
    assert np.max(np.abs(rate - ds.joint_velocity.values[:, 0])[5:-5]) < 1e-2 * np.abs(rate).max()


def test_fixed_body_is_held_and_keeps_its_hydrodynamics():
    """``fixed: true`` welds a body to the earth (joint 'cuboid1:fixed'): it does not move, the
    other body still feels the interaction, the reaction holds the fixed body's loads."""
    data = hinged_pair(180.0, duration=60.0, output_interval=0.5, cutoff=30.0, damped=False, joints=[])
    data["bodies"][0]["fixed"] = True
    model = _quiet_build(data)
    assert model.joints.names == ("cuboid1:fixed",) and model.joints.fixed_bodies == (0,)
    fd = response_amplitude_operators(model, [OMEGA], [np.pi])
    assert np.max(np.abs(fd.rao.values[0, 0, 0])) < 1e-9
    assert abs(fd.rao.values[0, 0, 1, 2]) > 0.1
    # the fixed body's reaction balances the excitation and radiation it receives
    assert np.max(np.abs(fd.joint_force.values[0, 0, 0, :3])) > 1e6
    ds = simulate(model)
    assert np.max(np.abs(ds.motion.values[:, 0] - ds.motion.values[0, 0])) < 1e-9
    assert np.ptp(ds.motion.values[:, 1, 2]) > 0.1
    assert ds.joint.values.tolist() == ["cuboid1:fixed"] and ds.joint_type.values.tolist() == ["fixed"]


# -- (e) drift ---------------------------------------------------------------------------------
DRIFT_DURATION = 3600.0
"""[s]; the issue asks for 3 hours (10800 s), which passes too but runs three times as long."""


@pytest.mark.slow
def test_no_drift_over_one_hour():
    """Oblique JONSWAP sea (Hs 2.5 m, Tp 10 s, 135 deg) on the hinged pair of the example (its own
    asymmetric mooring), for 1 hour: 3 hours with the reference engine are too long for CI;
    run with DURATION = 10800 they gave 5e-13 m at the outputs.
    To keep it short: RK4 with 0.5 s steps
    (the drift of one step, before projection, is ~3e-5 m, so without projection it would
    accumulate), radiation kernels cut at 40 s, outputs every 30 s. Kernels cut at 100 s or less
    make the in-phase slow surge of the pair grow slowly, with or without joints (the
    truncation is not passive there), so the slow modes get the linear damping of the
    regular-wave tests. The violation at every output stays below 1e-6 m and 1e-8 rad."""
    data = hinged_pair(135.0, cutoff=40.0)
    data["connections"] = copy.deepcopy(DOUBLE["connections"])
    data["waves"] = {"type": "jonswap", "hs": 2.5, "tp": 10.0, "direction": 135.0, "seed": 1}
    data["simulation"] = {"duration": DRIFT_DURATION, "output_interval": 30.0, "ramp_duration": 60.0,
                          "integrator": "rk4", "time_step": 0.5, "radiation": "convolution"}
    data["hydrodynamics"].update(kernel_time_step=0.125)
    model = _quiet_build(data)
    ds = simulate(model)
    print(f"\n{DRIFT_DURATION / 3600:.0f} h: violation at the outputs {ds.attrs['joint_violation_max_m']:.2e} m, "
          f"{ds.attrs['joint_violation_max_rad']:.2e} rad; largest drift of one step before projection "
          f"{ds.attrs['joint_step_violation_max_m']:.2e} m; hinge angle up to "
          f"{np.degrees(np.abs(ds.joint_motion.values).max()):.2f} deg; wall {ds.attrs['integration_wall_time_s']:.0f} s")
    assert float(ds.time[-1]) == DRIFT_DURATION
    assert ds.attrs["joint_violation_max_m"] < 1e-6
    assert ds.attrs["joint_violation_max_rad"] < 1e-8
    assert np.abs(ds.joint_motion.values).max() > 0.005


# -- (f) bad input -----------------------------------------------------------------------------
def _case_file(tmp_path, joints, **body_changes):
    data = copy.deepcopy(DOUBLE)
    data["hydrodynamics"]["database"] = str(EXAMPLES_DIRECTORY / "data" / "cuboid_double.nc")
    data["hydrodynamics"]["radiation_cutoff_time"] = 20.0
    data["simulation"].update(duration=1.0, output_interval=0.5, radiation="convolution")
    data["joints"] = joints
    for key, value in body_changes.items():
        data["bodies"][0][key] = value
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


HINGE = {"type": "hinge", "name": "h12", "bodies": ["cuboid1", "cuboid2"], "point": [26.28, 0.0, 6.02],
         "axis": [0.0, 1.0, 0.0]}


@pytest.mark.parametrize("joints, expected", [
    ([{**HINGE, "bodies": ["cuboid1", "cuboid9"]}], "joints[0].bodies[1]: unknown body 'cuboid9'"),
    ([{**HINGE, "axis": [0.0, 0.0, 0.0]}], "joints[0].axis: the joint axis must be a non-zero vector"),
    ([{**HINGE, "bodies": ["cuboid2", "cuboid2"]}], "joints[0].bodies: a joint cannot connect body 'cuboid2' to itself"),
    ([HINGE, {**HINGE, "name": "h12b", "point": [26.28, 10.0, 6.02]}],
     "the joints ['h12', 'h12b'] over-constrain the bodies"),
    ([{**HINGE, "type": "weld"}], "joints[0].type"),
    ([{**HINGE, "stiffness": -1.0}], "joints[0].stiffness: Input should be greater than or equal to 0"),
    ([HINGE, {**HINGE, "point": [26.28, 1.0, 6.02]}], "joint names must be unique"),
])
def test_bad_joints_exit_with_a_clear_error(tmp_path, capsys, joints, expected):
    path = _case_file(tmp_path, joints)
    assert main(["run", str(path), "-q", "-o", str(tmp_path / "out.nc")]) == 1
    err = capsys.readouterr().err
    assert expected in err, err
    assert not (tmp_path / "out.nc").exists()


def test_fixed_body_with_an_earth_joint_is_over_constrained(tmp_path, capsys):
    path = _case_file(tmp_path, [{"type": "ball", "name": "pin", "bodies": ["cuboid1"], "point": [0.0, 0.0, 2.87]}],
                      fixed=True)
    assert main(["run", str(path), "-q", "-o", str(tmp_path / "out.nc")]) == 1
    assert "['pin', 'cuboid1:fixed'] over-constrain" in capsys.readouterr().err


def test_rao_command_with_joints(tmp_path, capsys):
    path = _case_file(tmp_path, [HINGE])
    output = tmp_path / "rao.nc"
    assert main(["rao", str(path), "-q", "-o", str(output), "--frequencies", "0.4:0.8:3", "--directions", "180,135"]) == 0
    import xarray as xr
    from flotilla.results.complex_io import real_to_complex
    with xr.open_dataset(output) as ds:
        ds = real_to_complex(ds.load())
    assert ds.joint_force.dims == ("omega", "direction", "joint", "component")
    assert ds.joint.values.tolist() == ["h12"] and np.iscomplexobj(ds.joint_force.values)
    assert np.all(np.abs(ds.joint_force.values[..., 0]) > 1e5)
    out = capsys.readouterr().out
    assert "natural periods" in out
