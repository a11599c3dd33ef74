"""The compiled joint kernels (constraints/joint_kernels.py) against the numpy reference
(constraints/joints.py) on random states, to 1e-12 relative: J, Q, phi, the free coordinates,
the actuators' force, the reactions, every joint type between bodies and to the earth, with
stiffness and damping; and the compiled projection (dynamics.compiled.project_kernel) against
``joints.project_state``."""

import numpy as np
import pytest

from flotilla.constraints.joint_kernels import (accumulate_joint_actuators, joint_arrays, joint_motion_kernel, new_state,
                                                joint_reactions, joint_terms, split_norms_kernel)
from flotilla.constraints.joints import (BALL, FIXED, HINGE, PRISMATIC, JointModel, constraint_terms, frame_of_axis,
                                         joint_actuator_force, joint_motion, project_state, reaction_on_second_body,
                                         split_norms)
from flotilla.conventions import quaternion_to_matrix
from flotilla.kinematics import Kinematics, StateLayout

REST = np.array([[0.0, 0.0, 2.87], [52.56, 0.0, 1.68], [105.12, 3.0, 1.9]])
KINDS = [(k, earth) for earth in (False, True) for k in (HINGE, FIXED, BALL, PRISMATIC)]


def _joints(specs, n_bodies=3):
    """JointModel of (kind, body_a, body_b, point, axis, stiffness, damping) tuples."""
    cols = {key: [] for key in ("kind", "body_a", "body_b", "local_a", "local_b", "frame", "stiffness", "damping")}
    for kind, a, b, point, axis, k, c in specs:
        point = np.asarray(point, dtype=float)
        cols["kind"].append(kind)
        cols["body_a"].append(a)
        cols["body_b"].append(b)
        cols["local_a"].append(point if a < 0 else point - REST[a])
        cols["local_b"].append(point - REST[b])
        cols["frame"].append(frame_of_axis(axis) if kind in (HINGE, PRISMATIC) else np.eye(3))
        cols["stiffness"].append(k)
        cols["damping"].append(c)
    frames = np.array(cols["frame"])
    return JointModel(names=tuple(f"j{i}" for i in range(len(specs))), kind=np.array(cols["kind"]),
                      body_a=np.array(cols["body_a"]), body_b=np.array(cols["body_b"]),
                      local_a=np.array(cols["local_a"]), local_b=np.array(cols["local_b"]), frame_a=frames,
                      frame_b=frames, stiffness=np.array(cols["stiffness"], dtype=float),
                      damping=np.array(cols["damping"], dtype=float), baumgarte_alpha=0.3, baumgarte_beta=0.3)


def _single(kind, earth):
    """One joint of each type, to body 0 or to the earth, on body 1, with a spring and damper."""
    return _joints([(kind, -1 if earth else 0, 1, [26.28, 3.0, 6.02], [0.3, 1.0, -0.2], 2.0e8, 3.0e7)], n_bodies=2)


ALL = _joints([(kind, (-1 if earth else (j % 2)), 1 + (j % 2), [26.28 + 10 * j, 3.0 - j, 6.02], [0.3, 1.0, -0.2 + 0.1 * j],
                1e8 * (j % 3), 2e7 * ((j + 1) % 3)) for j, (kind, earth) in enumerate(KINDS)])


def _random_kinematics(rng, n_bodies, scale=0.3):
    position = REST[:n_bodies] + scale * rng.normal(size=(n_bodies, 3))
    q = np.hstack([np.ones((n_bodies, 1)), scale * rng.normal(size=(n_bodies, 3))])
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    velocity = rng.normal(size=(n_bodies, 6)) * np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1])
    return position, q, Kinematics(position, quaternion_to_matrix(q), velocity)


def _close(compiled, reference):
    np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12 * max(np.abs(reference).max(), 1e-300))


@pytest.mark.parametrize("joints", [ALL] + [_single(k, e) for k, e in KINDS],
                         ids=["all"] + [f"{('hinge', 'fixed', 'ball', 'prismatic')[k]}{'-earth' if e else ''}"
                                        for k, e in KINDS])
def test_kernels_match_numpy_reference(joints):
    rng = np.random.default_rng(7)
    jt = joint_arrays(joints)
    work = new_state(joints)
    n_bodies = int(max(joints.body_b.max(), joints.body_a.max())) + 1
    m = joints.n_rows
    for _ in range(10):
        _, _, kin = _random_kinematics(rng, n_bodies)
        J_ref, Q_ref, phi_ref = constraint_terms(joints, kin)
        J, Q, phi = np.full((m, 6 * n_bodies), np.nan), np.empty(m), np.empty(m)
        joint_terms(jt, work, kin.position, kin.rotation, kin.velocity, J, Q, phi)
        _close(J, J_ref)
        _close(Q, Q_ref)
        _close(phi, phi_ref)
        norms = np.empty(2)
        split_norms_kernel(jt, phi, norms)
        _close(norms, np.array(split_norms(joints, phi_ref)))
        value, rate = np.empty(joints.count), np.empty(joints.count)
        joint_motion_kernel(jt, work, kin.position, kin.rotation, kin.velocity, value, rate)
        value_ref, rate_ref = joint_motion(joints, kin)
        _close(value, value_ref)
        _close(rate, rate_ref)
        force = np.zeros((n_bodies, 6))
        accumulate_joint_actuators(jt, work, kin.position, kin.rotation, kin.velocity, force)
        _close(force, joint_actuator_force(joints, kin))
        lam = rng.normal(size=m) * 1e6
        reaction = np.empty((joints.count, 6))
        joint_reactions(jt, work, kin.rotation, J, lam, reaction)
        _close(reaction, reaction_on_second_body(joints, kin, lam))
    assert np.any(force != 0.0) == bool(np.isin(joints.kind, [HINGE, PRISMATIC]).any())


@pytest.mark.parametrize("kind, earth", KINDS)
def test_projection_kernel_matches_numpy_reference(kind, earth):
    """From states 0.05 off the joint, the compiled projection gives the numpy reference's state
    to 1e-12 (positions, quaternions, velocities) and the same violation before projection."""
    from flotilla.dynamics.compiled import project_kernel
    joints = _single(kind, earth)
    rng = np.random.default_rng(11 + kind)
    layout = StateLayout(2)
    jt = joint_arrays(joints)
    weight = np.diag(np.tile([1.0e7, 1.0e7, 1.0e7, 3.0e9, 3.0e9, 3.0e9], 2)) + 1e6 * np.ones((12, 12))
    for _ in range(5):
        position, q, kin = _random_kinematics(rng, 2, scale=0.05)
        y = layout.pack(position, q, kin.velocity)
        reference, phi0 = project_state(joints, layout, y, weight)
        compiled = y.copy()
        before = np.empty(2)
        project_kernel(jt, 2, compiled, weight, before)
        np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
        _close(before, np.array(split_norms(joints, phi0)))
        J, _, phi = constraint_terms(joints, layout.kinematics(compiled))
        # J nu is left at ~|dx| |nu| / L: the velocities use the Jacobian before the last small step
        assert np.max(np.abs(phi)) < 1e-11 and np.max(np.abs(J @ compiled[layout.velocity])) < 1e-7
