"""Dynamic mooring lines through MoorDyn v2: input writer, kinematic convention, coupling.

Reference for the static tests: the elastic catenary of a line partly resting on a frictionless
seabed (MoorDyn's default has no seabed friction), solved here from its two closure equations
(Jonkman 2007, NREL/TP-500-41958, with the friction coefficient zero)::

    X = (L - Ls) + H/w asinh(w Ls / H) + H L / EA
    Z = H/w (sqrt(1 + (w Ls / H)^2) - 1) + w Ls^2 / (2 EA)

for the horizontal tension H and the suspended length Ls; the fairlead carries (H, w Ls).
MoorPy's catenary, when importable, is used as a second, independent reference.
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from support.paths import optional_module

optional_module("moordyn")

from scipy.optimize import fsolve  # noqa: E402

from flotilla.conventions import rotation_matrix_from_euler  # noqa: E402
from flotilla.kinematics import Kinematics  # noqa: E402
from flotilla.errors import FlotillaError  # noqa: E402
from flotilla.lines.moordyn_coupling import (  # noqa: E402
    MoorDynError,
    MoorDynSystem,
    moordyn_angle_rate_matrix,
    moordyn_angles,
    moordyn_rotation_matrix,
)
from flotilla.lines.moordyn_input import write_moordyn_input  # noqa: E402

DEPTH = 100.0
RHO, G = 1025.0, 9.81
DIAMETER, MASS, EA = 0.1, 100.0, 1.0e9
LENGTH = 420.0
ANCHOR = np.array([-400.0, 0.0, -DEPTH])
W = (MASS - RHO * math.pi / 4 * DIAMETER ** 2) * G  # weight in water [N/m]

CHAIN = dict(name="chain", diameter=DIAMETER, mass_per_length=MASS, ea=EA, damping=-1.0,
             can=1.0, cat=0.0, cdn=1.2, cdt=0.2)


def write_single(path, fairlead=(-10.0, 0.0, -5.0), segments=20, anchor=ANCHOR):
    return write_moordyn_input(
        path, water_depth=DEPTH, line_types=[CHAIN],
        points=[dict(id=1, type="fixed", position=tuple(anchor)),
                dict(id=2, type="coupled", position=tuple(fairlead), body=1)],
        lines=[dict(id=1, type="chain", point_a=1, point_b=2, length=LENGTH, segments=segments)],
        options={"dtM": 0.002, "rhoW": RHO, "g": G}, coupled_bodies=["platform"])


def kinematics(position=(0.0, 0.0, 0.0), rotation=None, velocity=None) -> Kinematics:
    return Kinematics(np.array([position], dtype=float),
                      (np.eye(3) if rotation is None else np.asarray(rotation, float))[None],
                      np.zeros((1, 6)) if velocity is None else np.array([velocity], float))


def catenary(span: float, height: float) -> tuple[float, float]:
    """(H, V) [N] at the fairlead of the test chain, frictionless seabed, elastic."""

    def residual(u):
        h, ls = np.exp(u[0]), u[1]
        x = (LENGTH - ls) + h / W * np.arcsinh(W * ls / h) + h * LENGTH / EA
        z = h / W * (np.sqrt(1.0 + (W * ls / h) ** 2) - 1.0) + W * ls ** 2 / (2.0 * EA)
        return [x - span, z - height]

    (log_h, ls), info, ier, msg = fsolve(residual, [np.log(1e5), 0.5 * LENGTH], full_output=True)
    assert ier == 1, msg
    assert 0.0 < ls < LENGTH  # part of the line rests on the seabed
    h, v = float(np.exp(log_h)), float(W * ls)
    try:
        from moorpy.Catenary import catenary as moorpy_catenary
    except Exception:  # pragma: no cover - moorpy not installed
        return h, v
    _, _, hb, vb, _ = moorpy_catenary(span, height, LENGTH, EA, W, CB=0)
    assert abs(hb) == pytest.approx(h, rel=1e-4) and abs(vb) == pytest.approx(v, rel=1e-4)
    return h, v


def settle(system: MoorDynSystem, kin: Kinematics, seconds: float, interval: float = 1.0):
    t = system.time
    for _ in range(int(round(seconds / interval))):
        t += interval
        force = system.step(t, kin)
    return force


def move(system: MoorDynSystem, start, end, seconds: float, interval: float = 0.5):
    """Smooth (cosine) ramp of the CoG from ``start`` to ``end``."""
    start, end = np.asarray(start, float), np.asarray(end, float)
    t0 = system.time
    n = int(round(seconds / interval))
    for k in range(1, n + 1):
        s = 0.5 - 0.5 * math.cos(math.pi * k / n)
        system.step(t0 + k * interval, kinematics(start + s * (end - start)))
    return kinematics(end)


# ---------------------------------------------------------------------------------------------
# Kinematic convention
# ---------------------------------------------------------------------------------------------

def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def test_moordyn_angles_round_trip_and_sequence():
    rng = np.random.default_rng(4)
    for _ in range(50):
        a, b, c = rng.uniform(-3, 3), rng.uniform(-1.5, 1.5), rng.uniform(-3, 3)
        R = moordyn_rotation_matrix([a, b, c])
        np.testing.assert_allclose(R, _rx(a) @ _ry(b) @ _rz(c), atol=1e-14)
        np.testing.assert_allclose(moordyn_rotation_matrix(moordyn_angles(R)), R, atol=1e-12)
        S = rotation_matrix_from_euler(a, b, c)  # Flotilla's Rz Ry Rx
        np.testing.assert_allclose(moordyn_rotation_matrix(moordyn_angles(S)), S, atol=1e-12)


def test_moordyn_angles_unwrap_through_180_degrees():
    R = _rz(math.radians(190.0))
    assert moordyn_angles(R)[2] == pytest.approx(math.radians(-170.0))
    unwrapped = moordyn_angles(R, previous=[0.0, 0.0, math.radians(170.0)])
    assert unwrapped[2] == pytest.approx(math.radians(190.0))


def test_angle_rate_matrix_maps_rates_to_global_angular_velocity():
    angles = np.array([0.3, -0.4, 1.1])
    rates = np.array([0.02, -0.03, 0.05])
    h = 1e-6
    R0 = moordyn_rotation_matrix(angles)
    R1 = moordyn_rotation_matrix(angles + h * rates)
    W_ = (R1 - R0) / h @ R0.T  # skew(omega)
    omega = np.array([W_[2, 1], W_[0, 2], W_[1, 0]])
    np.testing.assert_allclose(moordyn_angle_rate_matrix(angles) @ rates, omega, atol=1e-7)


@pytest.mark.parametrize("euler", [(0.0, 0.0, math.pi / 2), (0.1, 0.2, 1.3), (-0.25, 0.15, -2.9)])
def test_rotated_body_places_fairlead_where_flotilla_puts_it(tmp_path, euler):
    """MoorDyn's fairlead node = CoG + S r_local with Flotilla's S (checks the Euler mapping:
    passing Flotilla's roll/pitch/yaw directly would misplace it by metres)."""
    local = np.array([-10.0, 0.0, -5.0])
    S = rotation_matrix_from_euler(*euler)
    cog = np.array([3.0, -2.0, 1.0])
    with MoorDynSystem(write_single(tmp_path / "rot.dat", fairlead=local, segments=10)) as md:
        force = md.initialise(0.0, kinematics(cog, S))
        np.testing.assert_allclose(md.line_node_positions(1)[-1], cog + S @ local, atol=1e-9)
        np.testing.assert_allclose(md.line_node_positions(1)[0], ANCHOR, atol=1e-9)
        arm = S @ local
        np.testing.assert_allclose(force[0, 3:], np.cross(arm, force[0, :3]),
                                   rtol=1e-9, atol=1e-6 * np.linalg.norm(force[0, :3]))
        # the force pulls the fairlead towards the anchor
        assert np.dot(force[0, :3], ANCHOR - (cog + arm)) > 0.0


def test_yaw_90_degrees_moves_fairlead_and_turns_the_force(tmp_path):
    local = np.array([-10.0, 0.0, -5.0])
    path = write_single(tmp_path / "yaw.dat", fairlead=local, segments=10)
    with MoorDynSystem(path) as md:
        force = md.initialise(0.0, kinematics(rotation=_rz(math.pi / 2)))
        fairlead = md.line_node_positions(1)[-1]
        np.testing.assert_allclose(fairlead, [0.0, -10.0, -5.0], atol=1e-9)
        # line from (0, -10) to the anchor (-400, 0): pull mostly along -x, slightly +y
        direction = (ANCHOR - fairlead)[:2] / np.linalg.norm((ANCHOR - fairlead)[:2])
        horizontal = force[0, :2]
        np.testing.assert_allclose(horizontal / np.linalg.norm(horizontal), direction, atol=1e-6)
        assert force[0, 1] > 0.0


def test_rotation_through_180_degrees_is_continuous(tmp_path):
    """Yaw from 170 to 190 deg in 0.1-s steps: the fairlead ends where it should at every step
    and the line load stays smooth (a wrap of yaw from +180 to -180 deg inside a step would
    swing the fairlead round the body within 0.1 s)."""
    local = np.array([-2.0, 0.0, -5.0])
    path = write_single(tmp_path / "turn.dat", fairlead=local, segments=10,
                        anchor=(-390.0, 0.0, -DEPTH))
    with MoorDynSystem(path) as md:
        md.initialise(0.0, kinematics(rotation=_rz(math.radians(170.0))))
        reference = md.fairlead_tensions()[0]
        t = 0.0
        for yaw in np.linspace(170.0, 190.0, 21)[1:]:
            t += 0.1
            R = _rz(math.radians(yaw))
            md.step(t, kinematics(rotation=R))
            np.testing.assert_allclose(md.line_node_positions(1)[-1], R @ local, atol=1e-9)
            assert md.fairlead_tensions()[0] == pytest.approx(reference, rel=0.05)


def test_native_extrapolating_step_uses_angle_rates(tmp_path):
    """forces(t, dt, kin): MoorDyn moves the body with the given velocities; the angular
    velocity is converted to MoorDyn's angle rates (E^-1 omega), so the fairlead follows the
    true rotation to second order."""
    local = np.array([-10.0, 0.0, -5.0])
    S = rotation_matrix_from_euler(0.3, 0.2, 0.4)
    omega = np.array([0.0, 0.0, 0.05])
    v = np.array([0.2, -0.1, 0.05])
    dt = 0.01
    with MoorDynSystem(write_single(tmp_path / "ext.dat", fairlead=local, segments=10)) as md:
        md.initialise(0.0, kinematics(rotation=S))
        md.forces(0.0, dt, kinematics(rotation=S, velocity=[*v, *omega]))
        assert md.time == pytest.approx(dt)
        angle = np.linalg.norm(omega) * dt
        expected = v * dt + _rz(angle) @ S @ local  # exact rigid motion (omega along z)
        np.testing.assert_allclose(md.line_node_positions(1)[-1], expected, atol=1e-5)
        with pytest.raises(MoorDynError, match="current time"):
            md.forces(0.0, dt, kinematics(rotation=S))


# ---------------------------------------------------------------------------------------------
# Statics against the catenary
# ---------------------------------------------------------------------------------------------

def test_static_fairlead_tension_matches_elastic_catenary(tmp_path):
    local = np.array([-10.0, 0.0, -5.0])
    with MoorDynSystem(write_single(tmp_path / "cat.dat", fairlead=local, segments=20)) as md:
        md.initialise(0.0, kinematics())
        assert md.initial_condition_residual is not None
        assert md.initial_condition_residual < 0.1  # MoorDyn's static solve converged
        force = settle(md, kinematics(), 200.0)
        fairlead = local
        span, height = fairlead[0] - ANCHOR[0], fairlead[2] - ANCHOR[2]
        h, v = catenary(span, height)
        tension = math.hypot(h, v)
        # force on the body = line tension at the fairlead (towards the anchor and down)
        assert force[0, 0] == pytest.approx(-h, rel=0.02)
        assert force[0, 2] == pytest.approx(-v, rel=0.02)
        assert abs(force[0, 1]) < 1e-6 * tension
        assert np.linalg.norm(force[0, :3]) == pytest.approx(tension, rel=0.02)
        # MoorDyn's FAIRTEN is the last segment's tension: the catenary half a segment lower
        dl = LENGTH / 20
        assert md.fairlead_tensions()[0] == pytest.approx(math.hypot(h, v - W * dl / 2), rel=0.02)
        # grounded end: tension H (no seabed friction)
        assert md.anchor_tensions()[0] == pytest.approx(h, rel=0.02)
        # moment about the CoG from the lever arm of the fairlead
        np.testing.assert_allclose(force[0, 3:], np.cross(fairlead, force[0, :3]), rtol=1e-9)


def test_horizontal_offset_gives_restoring_force_towards_anchor(tmp_path):
    local = np.array([-10.0, 0.0, -5.0])
    with MoorDynSystem(write_single(tmp_path / "off.dat", fairlead=local, segments=20)) as md:
        neutral = md.initialise(0.0, kinematics())[0]
        offset = np.array([10.0, 5.0, 0.0])
        kin = move(md, [0, 0, 0], offset, 20.0)
        force = settle(md, kin, 150.0)[0]
        fairlead = offset + local
        to_anchor = (ANCHOR - fairlead)[:2]
        span = np.linalg.norm(to_anchor)
        h, v = catenary(span, fairlead[2] - ANCHOR[2])
        # restoring: towards the anchor (-x, and -y because the body moved to +y), stiffer
        assert force[0] < neutral[0] < 0.0
        assert force[1] < 0.0
        np.testing.assert_allclose(force[:2], h * to_anchor / span, rtol=0.02,
                                   atol=0.02 * abs(force[0]))
        assert force[2] == pytest.approx(-v, rel=0.02)
        # moment about the CoG = lever arm (fairlead not at the CoG) x force, global axes
        arm = local
        np.testing.assert_allclose(force[3:], np.cross(arm, force[:3]), rtol=1e-9,
                                   atol=1e-9 * np.linalg.norm(force[:3]))
        assert force[4] < 0.0  # pitch moment of a fairlead aft and below the CoG pulled aft-down


def test_reference_point_offset_gives_the_same_loads_about_the_cog(tmp_path):
    """A MoorDyn body whose reference point is at the fairlead (point at local 0) with
    reference_offsets = fairlead offset must give the same loads about the CoG."""
    local = np.array([-10.0, 0.0, -5.0])
    S = rotation_matrix_from_euler(0.05, -0.1, 0.3)
    kin = kinematics([1.0, 2.0, 0.5], S)
    with MoorDynSystem(write_single(tmp_path / "a.dat", fairlead=local, segments=10)) as md:
        f_a = md.initialise(0.0, kin)
        p_a = md.line_node_positions(1)[-1]
    path = write_single(tmp_path / "b.dat", fairlead=(0.0, 0.0, 0.0), segments=10)
    with MoorDynSystem(path, reference_offsets=local) as md:
        f_b = md.initialise(0.0, kin)
        np.testing.assert_allclose(md.line_node_positions(1)[-1], p_a, atol=1e-9)
    np.testing.assert_allclose(f_b, f_a, rtol=1e-3, atol=1e-3 * np.abs(f_a).max())


def test_three_lines_symmetric_system_and_cost(tmp_path):
    """Three 120-deg lines: no net horizontal force or yaw moment at the neutral position; a
    surge offset is resisted (MoorDyn's cost per simulated second: benchmarks/components.py)."""
    radius_f, radius_a = 10.0, 410.0
    points, lines = [], []
    for k in range(3):
        angle = math.radians(180.0 + 120.0 * k)
        c, s = math.cos(angle), math.sin(angle)
        points.append(dict(id=2 * k + 1, type="fixed", position=(radius_a * c, radius_a * s, -DEPTH)))
        points.append(dict(id=2 * k + 2, type="coupled", position=(radius_f * c, radius_f * s, -5.0),
                           body=1))
        lines.append(dict(id=k + 1, type="chain", point_a=2 * k + 1, point_b=2 * k + 2,
                          length=LENGTH, segments=20))
    path = write_moordyn_input(tmp_path / "three.dat", water_depth=DEPTH, line_types=[CHAIN],
                               points=points, lines=lines, options={"dtM": 0.002},
                               coupled_bodies=1)
    with MoorDynSystem(path) as md:
        f0 = md.initialise(0.0, kinematics())[0]
        single_h = md.anchor_tensions()[0]
        assert np.all(np.abs(f0[[0, 1, 5]]) < 1e-3 * single_h * np.array([1, 1, radius_f]))
        t = 0.0
        for k in range(200):  # 20 s at a 0.1-s coupling interval, 2 m surge ramp
            t += 0.1
            f = md.step(t, kinematics([2.0 * min(t / 10.0, 1.0), 0.0, 0.0]))[0]
        assert f[0] < 0.0  # surge offset resisted


# ---------------------------------------------------------------------------------------------
# Errors
# ---------------------------------------------------------------------------------------------

def test_missing_file_raises_moordyn_error_naming_path(tmp_path):
    missing = tmp_path / "nowhere" / "lines.dat"
    with pytest.raises(MoorDynError, match="not found") as info:
        MoorDynSystem(missing)
    assert str(missing) in str(info.value)
    assert isinstance(info.value, FlotillaError)


def test_text_that_is_not_a_moordyn_file(tmp_path):
    path = tmp_path / "garbage.dat"
    path.write_text("hello\nthis is not a MoorDyn file\n")
    with pytest.raises(MoorDynError, match="no mooring lines"):
        MoorDynSystem(path)


def test_unterminated_last_section_is_caught_before_moordyn_crashes(tmp_path):
    """MoorDyn 2.7.2 reads past the end of the file (segfault) without a closing dashed line."""
    path = write_single(tmp_path / "cut.dat")
    text = path.read_text().rstrip().splitlines()
    assert "END" in text[-1]
    path.write_text("\n".join(text[:-1]) + "\n")
    with pytest.raises(MoorDynError, match="dashed"):
        MoorDynSystem(path)


def test_zero_segments_is_caught_before_moordyn_aborts(tmp_path):
    path = write_single(tmp_path / "zero.dat")
    path.write_text(path.read_text().replace("1  chain  1  2  420  20  -", "1  chain  1  2  420  0  -"))
    with pytest.raises(MoorDynError, match="NumSegs"):
        MoorDynSystem(path)


def test_zero_time_step_option_is_caught_before_moordyn_hangs(tmp_path):
    path = write_single(tmp_path / "dtm.dat")
    path.write_text(path.read_text().replace("0.002  dtM", "0  dtM"))
    with pytest.raises(MoorDynError, match="dtM"):
        MoorDynSystem(path)


def test_moordyn_parse_error_is_reported_with_its_message(tmp_path):
    path = write_single(tmp_path / "bad.dat")
    path.write_text(path.read_text().replace("1  chain  1  2", "1  rope  1  2"))
    with pytest.raises(MoorDynError) as info:
        MoorDynSystem(path)
    message = str(info.value)
    assert str(path) in message and "rope" in message


def test_coupled_points_are_rejected(tmp_path):
    path = write_single(tmp_path / "cpt.dat")
    path.write_text(path.read_text().replace("2  Body1", "2  Coupled"))
    with pytest.raises(MoorDynError, match="coupled"):
        MoorDynSystem(path)


def test_state_errors(tmp_path):
    path = write_single(tmp_path / "state.dat", segments=10)
    md = MoorDynSystem(path)
    with pytest.raises(MoorDynError, match="initialise"):
        md.step(1.0, kinematics())
    md.initialise(0.0, kinematics())
    md.step(0.5, kinematics())
    with pytest.raises(MoorDynError, match="cannot go back"):
        md.step(0.25, kinematics())
    two = Kinematics(np.zeros((2, 3)), np.repeat(np.eye(3)[None], 2, 0), np.zeros((2, 6)))
    with pytest.raises(MoorDynError, match="bodies"):
        md.step(1.0, two)
    with pytest.raises(MoorDynError, match="non-finite"):
        md.step(1.0, kinematics([np.nan, 0.0, 0.0]))
    np.testing.assert_array_equal(md.step(0.5, kinematics()), md.force)  # same time: no-op
    md.close()
    md.close()
    assert md.closed
    with pytest.raises(MoorDynError, match="closed"):
        md.step(1.0, kinematics())


def test_moordyn_numerical_failure_becomes_moordyn_error(tmp_path):
    """dtM far above the stability limit of the stiff chain makes MoorDyn's line dynamics blow
    up (NaN): reported as MoorDynError, and the system refuses further use."""
    path = write_single(tmp_path / "nan.dat", segments=10)
    path.write_text(path.read_text().replace("0.002  dtM", "0.1  dtM"))
    with MoorDynSystem(path) as md:
        with pytest.raises(MoorDynError, match="MoorDyn failed") as info, warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # its initial condition fails too
            md.initialise(0.0, kinematics())
            md.step(2.0, kinematics())
        assert str(path) in str(info.value)
        with pytest.raises(MoorDynError, match="failed earlier"):
            md.step(3.0, kinematics())


def test_initial_condition_report():
    from flotilla.lines.moordyn_coupling import _ic_residual
    assert _ic_residual("Remaining error after 26 s = 0.0111819 m/s2\nBest score") == \
        pytest.approx(0.0111819)
    assert _ic_residual("nothing here") is None


# ---------------------------------------------------------------------------------------------
# Writer validation
# ---------------------------------------------------------------------------------------------

def _valid():
    return dict(water_depth=DEPTH, line_types=[dict(CHAIN)],
                points=[dict(id=1, type="fixed", position=(-400.0, 0.0, -DEPTH)),
                        dict(id=2, type="coupled", position=(-10.0, 0.0, -5.0), body=1)],
                lines=[dict(id=1, type="chain", point_a=1, point_b=2, length=LENGTH, segments=20)],
                options={"dtM": 0.002}, coupled_bodies=1)


@pytest.mark.parametrize("change, message", [
    (lambda d: d.update(water_depth=-1.0), "water_depth"),
    (lambda d: d["line_types"][0].update(diameter=0.0), "diameter"),
    (lambda d: d["line_types"][0].update(ea=float("nan")), "ea"),
    (lambda d: d["line_types"][0].pop("cdn"), "missing"),
    (lambda d: d["line_types"][0].update(colour="red"), "unknown field"),
    (lambda d: d["line_types"].append(dict(CHAIN)), "duplicate"),
    (lambda d: d["points"][0].update(position=(-400.0, 0.0, -120.0)), "below the seabed"),
    (lambda d: d["points"][1].update(body=2), "does not exist"),
    (lambda d: d["points"][1].pop("body"), "needs 'body'"),
    (lambda d: d["points"][0].update(type="glued"), "unknown type"),
    (lambda d: d["points"][1].update(id=3), "ids must be"),
    (lambda d: d["lines"][0].update(type="rope"), "unknown line type"),
    (lambda d: d["lines"][0].update(point_b=7), "does not exist"),
    (lambda d: d["lines"][0].update(point_b=1), "same point"),
    (lambda d: d["lines"][0].update(segments=0), "segments"),
    (lambda d: d["lines"][0].update(segments=2.5), "integer"),
    (lambda d: d["lines"][0].update(length=-3.0), "length"),
    (lambda d: d.update(lines=[]), "at least one line"),
    (lambda d: d.update(options={"dtM": 0.0}), "dtM"),
    (lambda d: d.update(options={"dtm_typo": 1.0}), "unknown MoorDyn option"),
    (lambda d: d.update(options={"WtrDpth": 50.0}), "disagrees"),
])
def test_writer_rejects_invalid_descriptions(tmp_path, change, message):
    description = _valid()
    change(description)
    with pytest.raises(ValueError, match=message):
        write_moordyn_input(tmp_path / "x.dat", **description)
    assert not (tmp_path / "x.dat").exists()


def test_writer_output_is_read_by_moordyn_without_warnings(tmp_path):
    path = write_moordyn_input(tmp_path / "ok.dat", **_valid())
    text = path.read_text()
    assert text.rstrip().splitlines()[-1].startswith("---")
    assert "Coupled" in text and "Body1" in text and "WtrDpth" in text
    with MoorDynSystem(path) as md:
        assert md.n_lines == 1 and md.n_coupled_bodies == 1
        assert list(md.line_segments()) == [20]
        assert "Unrecognized" not in md.log_text() and "WRN" not in md.log_text()
