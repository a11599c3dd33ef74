"""Catenary lines on bodies: the force and moment from each line's 2-D solution, equal and
opposite end forces, mirror symmetry, the compiled kernel against the numpy reference, warm
starts, and the errors."""

import math
import time
import warnings

import numpy as np
import pytest

from flotilla.conventions import rotation_matrix_from_euler
from flotilla.kinematics import Kinematics
from flotilla.lines import LineError, LineSegment, solve_catenary
from flotilla.lines.catenary_force import (
    CatenaryLine,
    CatenaryLineModel,
    accumulate_catenary,
    new_state,
    pack,
    solve_lines,
    catenary_force,
    catenary_forces,
)

CHAIN = (LineSegment(850.0, 1100.0, 7.5e8),)
DEPTH = 200.0


def _kinematics(positions, eulers):
    rotation = np.stack([rotation_matrix_from_euler(*e) for e in eulers])
    return Kinematics(np.array(positions, dtype=float), rotation, np.zeros((len(positions), 6)))


def _spread(n=3, friction=0.5, radius=820.0, fairlead_radius=20.0, heading=0.0):
    lines = []
    for k in range(n):
        a = heading + 2.0 * math.pi * k / n
        c, s = math.cos(a), math.sin(a)
        lines.append(CatenaryLine(f"line{k}", 0, (fairlead_radius * c, fairlead_radius * s, -14.0),
                                  (radius * c, radius * s, -DEPTH), CHAIN, friction=friction))
    return lines


def _mixed_model():
    """Two bodies: a chain spread with friction, a raised anchor, a chain-clump-polyester line,
    a buoyant hose, and a hawser between the bodies."""
    lines = _spread(3)
    lines.append(CatenaryLine("raised", 0, (0.0, -20.0, -10.0), (0.0, -300.0, -150.0),
                              (LineSegment(330.0, 800.0, 5e8),), seabed_z=-DEPTH, seabed_contact=False))
    lines.append(CatenaryLine("composite", 1, (10.0, 0.0, -5.0), (900.0, 60.0, -DEPTH),
                              (LineSegment(300.0, 1100.0, 7.5e8, 40e3), LineSegment(500.0, 80.0, 1.5e8)),
                              friction=0.4))
    lines.append(CatenaryLine("hose", 1, (-5.0, 5.0, -8.0), (60.0, 320.0, -DEPTH),
                              (LineSegment(400.0, -200.0, 5e7),)))
    lines.append(CatenaryLine("hawser", 0, (25.0, 0.0, 2.0), (-30.0, 0.0, 2.0),
                              (LineSegment(60.0, 150.0, 5e7),), anchor_body=1))
    return CatenaryLineModel.from_lines(lines, n_bodies=2)


MIXED_POSES = ([[3.0, -2.0, 0.5], [85.0, 4.0, -0.3]], [(0.05, -0.03, 0.2), (-0.02, 0.04, -0.1)])


def test_force_and_moment_from_the_line_solution():
    model = CatenaryLineModel.from_lines(_spread(1))
    kin = _kinematics([[4.0, 1.0, 0.3]], [(0.1, -0.05, 0.4)])
    forces, fairlead_tension, anchor_tension = catenary_forces(model, kin)
    fairlead = kin.position[0] + kin.rotation[0] @ model.fairlead[0]
    delta = fairlead - model.anchor[0]
    span = math.hypot(delta[0], delta[1])
    line = solve_catenary(span, delta[2], 850.0, 1100.0, 7.5e8, friction=0.5)
    unit = np.array([delta[0] / span, delta[1] / span, 0.0])
    force = -line.horizontal_force * unit - np.array([0.0, 0.0, line.vertical_force])
    np.testing.assert_allclose(forces[0, :3], force, rtol=1e-12)
    np.testing.assert_allclose(forces[0, 3:], np.cross(fairlead - kin.position[0], force), rtol=1e-10)
    assert fairlead_tension[0] == pytest.approx(line.fairlead_tension, rel=1e-12)
    assert anchor_tension[0] == pytest.approx(line.anchor_tension, rel=1e-12)


def test_body_and_anchor_forces_are_equal_and_opposite_but_for_the_weight():
    # a hawser between two bodies, suspended: the two end forces and the weight balance
    hawser = CatenaryLine("hawser", 0, (25.0, 3.0, 2.0), (-30.0, -2.0, 6.0), (LineSegment(62.0, 150.0, 5e7),),
                          anchor_body=1)
    model = CatenaryLineModel.from_lines([hawser], n_bodies=2)
    kin = _kinematics([[0.0, 0.0, 0.0], [85.0, 4.0, -0.3]], [(0.05, -0.03, 0.2), (-0.02, 0.04, -0.1)])
    forces, _, _ = catenary_force(model, kin, model.new_warm_start())
    np.testing.assert_allclose(forces[0, :3] + forces[1, :3], [0.0, 0.0, -150.0 * 62.0], atol=1e-8)
    assert np.all(np.abs(forces[:, 0]) > 1e3)                         # a taut-ish hawser
    # an earth anchor without friction: the anchor reaction balances the body's horizontal pull
    model = CatenaryLineModel.from_lines(_spread(1, friction=0.0))
    kin = _kinematics([[4.0, 1.0, 0.3]], [(0.0, 0.0, 0.0)])
    forces, fairlead_tension, anchor_tension = catenary_forces(model, kin)
    horizontal = math.hypot(forces[0, 0], forces[0, 1])
    # anchor on the seabed with touchdown: H_A = H and V_A = 0
    assert anchor_tension[0] == pytest.approx(horizontal, rel=1e-12)
    assert fairlead_tension[0] == pytest.approx(math.hypot(horizontal, forces[0, 2]), rel=1e-12)


def test_mirrored_lines_give_mirrored_forces():
    model = _mixed_model()
    mirror = np.array([1.0, -1.0, 1.0])
    lines = []
    for i, name in enumerate(model.names):
        a, b = model.segment_start[i], model.segment_start[i + 1]
        segments = tuple(LineSegment(*v) for v in zip(model.length[a:b], model.weight[a:b],
                                                      model.stiffness[a:b], model.joint_load[a:b]))
        lines.append(CatenaryLine(name, int(model.body[i]), model.fairlead[i] * mirror,
                                  model.anchor[i] * mirror, segments, anchor_body=int(model.anchor_body[i]),
                                  seabed_z=float(model.seabed_z[i]),
                                  seabed_contact=bool(model.on_seabed[i]),
                                  friction=float(model.friction[i])))
    mirrored = CatenaryLineModel.from_lines(lines, n_bodies=2)
    np.testing.assert_array_equal(mirrored.on_seabed, model.on_seabed)
    positions, eulers = MIXED_POSES
    kin = _kinematics(positions, eulers)
    # mirror y -> -y: roll and yaw change sign
    kin_m = _kinematics(np.array(positions) * mirror, [(-r, p, -y) for r, p, y in eulers])
    f = catenary_forces(model, kin)[0]
    g = catenary_forces(mirrored, kin_m)[0]
    np.testing.assert_allclose(g, f * np.array([1, -1, 1, -1, 1, -1]), rtol=1e-9, atol=1e-6)


def test_symmetric_spread_has_no_horizontal_force_at_rest():
    model = CatenaryLineModel.from_lines(_spread(3, heading=0.3))
    forces, tension, _ = catenary_forces(model, _kinematics([[0.0, 0.0, 0.0]], [(0.0, 0.0, 0.0)]))
    scale = tension.max()
    np.testing.assert_allclose(forces[0, [0, 1, 5]], 0.0, atol=1e-9 * scale)
    assert forces[0, 2] < 0.0
    np.testing.assert_allclose(tension, tension[0], rtol=1e-12)
    # an offset surge is resisted
    offset = catenary_forces(model, _kinematics([[10.0, 0.0, 0.0]], [(0.0, 0.0, 0.0)]))[0]
    assert offset[0, 0] < -1e4


def test_kernel_equals_reference():
    model = _mixed_model()
    rng = np.random.default_rng(3)
    warm = model.new_warm_start()
    for trial in range(20):
        positions = np.array(MIXED_POSES[0]) + rng.normal(scale=[3.0, 3.0, 0.5], size=(2, 3))
        eulers = [tuple(rng.normal(scale=0.05, size=3)) for _ in range(2)]
        kin = _kinematics(positions, eulers)
        reference_warm = warm.copy()
        f, ft, fa = catenary_forces(model, kin, reference_warm)
        out = np.zeros((2, 6))
        state = new_state(model)._replace(warm_start=warm)
        accumulate_catenary(pack(model), state, 0.0, kin.position, kin.rotation, np.zeros((2, 6)), out)
        assert tuple(state.error) == (-1, 0)
        ft_k, fa_k = state.tension[:, 0], state.tension[:, 1]
        scale = np.abs(f).max()
        np.testing.assert_allclose(out, f, rtol=1e-12, atol=1e-12 * scale)
        np.testing.assert_allclose(ft_k, ft, rtol=1e-12)
        np.testing.assert_allclose(fa_k, fa, rtol=1e-12, atol=1e-12 * ft.max())
        np.testing.assert_allclose(warm, reference_warm, rtol=1e-12)


def test_warm_start_gives_the_cold_solution():
    model = _mixed_model()
    kin = _kinematics(*MIXED_POSES)
    cold = catenary_forces(model, kin)[0]
    warm = model.new_warm_start()
    catenary_force(model, _kinematics(np.array(MIXED_POSES[0]) + 0.5, MIXED_POSES[1]), warm)
    assert np.all(warm[:, 0] > 0.0)
    again = catenary_force(model, kin, warm)[0]
    np.testing.assert_allclose(again, cold, rtol=1e-8, atol=1e-8 * np.abs(cold).max())


def test_unreachable_fairlead_names_the_line():
    model = _mixed_model()
    far = _kinematics([[3.0, -2.0, 0.5], [400.0, 4.0, -0.3]], MIXED_POSES[1])   # the hawser snaps
    with pytest.raises(LineError, match="mooring line 'hawser': cannot reach its fairlead"):
        catenary_forces(model, far)
    with pytest.raises(LineError, match="mooring line 'hawser': cannot reach its fairlead") as info:
        catenary_force(model, far, model.new_warm_start())
    assert info.value.line == "hawser"


@pytest.mark.parametrize("segment, message", [
    (LineSegment(0.0, 1100.0, 7.5e8), "unstretched length must be positive"),
    (LineSegment(-850.0, 1100.0, 7.5e8), "unstretched length must be positive"),
    (LineSegment(850.0, 1100.0, 0.0), "axial stiffness EA must be positive"),
    (LineSegment(850.0, 1100.0, -7.5e8), "axial stiffness EA must be positive"),
])
def test_invalid_line_properties_raise_value_error(segment, message):
    line = CatenaryLine("bad", 0, (0.0, 0.0, 0.0), (800.0, 0.0, -DEPTH), (segment,))
    with pytest.raises(ValueError, match=f"mooring line 'bad': {message}"):
        CatenaryLineModel.from_lines([line])
    good = CatenaryLineModel.from_lines(_spread(1))
    fields = {name: getattr(good, name) for name in good.__dataclass_fields__}
    fields.update(names=("bad",), length=np.array([segment.length]), stiffness=np.array([segment.stiffness]))
    with pytest.raises(ValueError, match=message):
        CatenaryLineModel(**fields)


def test_model_checks_and_seabed_handling():
    with pytest.raises(ValueError, match="'deep': the anchor is 5 m below the seabed"):
        CatenaryLineModel.from_lines([CatenaryLine("deep", 0, (0, 0, 0), (800.0, 0, -205.0), CHAIN,
                                                   seabed_z=-DEPTH)])
    with pytest.raises(ValueError, match="fairlead body index 3 is not one of the 2 bodies"):
        CatenaryLineModel.from_lines([CatenaryLine("x", 3, (0, 0, 0), (800.0, 0, -DEPTH), CHAIN)], n_bodies=2)
    with pytest.warns(UserWarning, match="'raised': its anchor is 50 m above the seabed"):
        model = CatenaryLineModel.from_lines([CatenaryLine("raised", 0, (0, 0, 0), (300.0, 0, -150.0),
                                                           CHAIN, seabed_z=-DEPTH)])
    assert not model.on_seabed[0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        model = _mixed_model()
    np.testing.assert_array_equal(model.on_seabed, [True, True, True, False, True, True, False])
    with pytest.raises(ValueError):
        model.length[0] = 1.0                               # the model is read-only
    # a fairlead dragged below the seabed of its line
    sunk = _kinematics([[0.0, 0.0, -190.0]], [(0.0, 0.0, 0.0)])
    single = CatenaryLineModel.from_lines(_spread(1))
    with pytest.raises(LineError, match="'line0': the fairlead is .* below the seabed"):
        catenary_force(single, sunk, single.new_warm_start())


def test_kernel_time_per_line():
    model = CatenaryLineModel.from_lines(_spread(8), n_bodies=1)
    kin = _kinematics([[0.0, 0.0, 0.0]], [(0.0, 0.0, 0.0)])
    warm = model.new_warm_start()
    out = np.zeros((1, 6))
    tension = np.zeros((model.count, 2))
    arguments = pack(model)
    position = kin.position.copy()
    points = np.zeros((2, 3))
    solve_lines(arguments, position, kin.rotation, out, tension, warm, points)
    steps = 2000
    start = time.perf_counter()
    for step in range(steps):
        position[0, 0] = 5.0 * math.sin(2e-3 * step)          # a slow surge
        solve_lines(arguments, position, kin.rotation, out, tension, warm, points)
    per_line = (time.perf_counter() - start) / steps / model.count * 1e6
    print(f"solve_lines: {per_line:.2f} us per line (warm start, called from Python)")
    assert per_line < 50.0
