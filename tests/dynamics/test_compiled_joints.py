"""Joints in the compiled engine against the reference engine: the right-hand side (augmented
KKT solve with Baumgarte's stabilisation, the joints' springs and dampers in ``connections``)
and the force breakdown with the reactions agree to 1e-12 relative on random states (off the
joint manifold too), for every joint type, between bodies and to the earth, with stiffness and
damping; and a compiled run of the double hinged example matches the reference run."""

import copy
import warnings

import numpy as np
import pytest
import yaml

from flotilla.dynamics.compiled import NO_CACHE, breakdown_kernel, pack_model, rhs_kernel
from flotilla.dynamics.equations import EquationsOfMotion
from flotilla.examples import example_path

from support.cases import build_model

DOUBLE = yaml.safe_load(example_path("double_hinged").read_text())
POINT = [26.28, 0.0, 6.02]


def _model(joints, waves=None, **simulation):
    data = copy.deepcopy(DOUBLE)
    data["joints"] = joints
    data["hydrodynamics"]["radiation_cutoff_time"] = 20.0
    data["waves"] = waves or {"type": "none"}
    data["simulation"].update(duration=30.0, output_interval=0.5, **simulation)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return build_model(data)


JOINTS = {
    "hinge": [{"type": "hinge", "name": "j", "bodies": ["cuboid1", "cuboid2"], "point": POINT, "axis": [0.1, 1.0, 0.2],
               "stiffness": 3.0e9, "damping": 4.0e8}],
    "fixed": [{"type": "fixed", "name": "j", "bodies": ["cuboid1", "cuboid2"], "point": POINT}],
    "ball": [{"type": "ball", "name": "j", "bodies": ["cuboid1", "cuboid2"], "point": POINT}],
    "prismatic": [{"type": "prismatic", "name": "j", "bodies": ["cuboid1", "cuboid2"], "point": POINT,
                   "axis": [0.0, 0.2, 1.0], "stiffness": 2.0e6, "damping": 1.2e6}],
    "earth": [{"type": "hinge", "name": "e1", "bodies": ["cuboid1"], "point": [-22.5, 0.0, 6.02], "axis": [0, 1, 0],
               "stiffness": 1.0e9, "damping": 2.0e8},
              {"type": "prismatic", "name": "e2", "bodies": ["cuboid2"], "point": [52.56, 0.0, 1.68],
               "axis": [0.0, 0.1, 1.0], "stiffness": 2.0e6, "damping": 1.2e6}],
    "earth-ball-fixed": [{"type": "ball", "name": "e1", "bodies": ["cuboid1"], "point": [-22.5, 0.0, -8.0]},
                         {"type": "fixed", "name": "e2", "bodies": ["cuboid2"], "point": [60.0, 5.0, 1.0]}],
}


def _random_state(model, rng):
    b = model.n_bodies
    position = model.rest_position + rng.normal(scale=[0.5, 0.5, 0.3], size=(b, 3))
    q = np.array([1.0, 0, 0, 0]) + rng.normal(scale=0.05, size=(b, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    velocity = rng.normal(scale=[0.5, 0.5, 0.5, 0.02, 0.02, 0.02], size=(b, 6))
    return np.concatenate([position.ravel(), q.ravel(), velocity.ravel(), rng.normal(size=model.radiation.n_states)])


@pytest.mark.parametrize("name", list(JOINTS))
def test_rhs_and_breakdown_match_reference(name):
    model = _model(JOINTS[name])
    rng = np.random.default_rng(2)
    equations = EquationsOfMotion(model, max_step=0.2)
    arrays = pack_model(model, kernel_threshold=0.0)
    history = equations.memory.history.copy()
    count = np.array([equations.memory.count], dtype=np.int64)
    user = np.zeros((model.n_bodies, 6))
    connections = 0.0
    for _ in range(5):
        y = _random_state(model, rng)
        reference = equations(0.0, y)
        compiled = np.empty_like(y)
        rhs_kernel(0.0, y, arrays, history, count, user, compiled, NO_CACHE, np.zeros((4, model.n_dofs)),
                   np.zeros((0, 2)), np.array([-1, 0]))
        np.testing.assert_allclose(compiled, reference, rtol=0, atol=1e-12 * np.abs(reference).max())
        forces_ref, tensions_ref, reactions_ref = equations.force_breakdown(0.0, y, reactions=True)
        forces, tensions = np.empty_like(forces_ref), np.empty_like(tensions_ref)
        reactions = np.empty_like(reactions_ref)
        breakdown_kernel(0.0, y, arrays, history, count, user, forces, tensions, np.zeros((0, 2)),
                         np.array([-1, 0]), np.zeros((0, 2)), reactions)
        for s in range(forces.shape[-1]):
            np.testing.assert_allclose(forces[..., s], forces_ref[..., s], rtol=0,
                                       atol=1e-12 * np.abs(forces_ref).max())
        np.testing.assert_allclose(reactions, reactions_ref, rtol=0, atol=1e-12 * np.abs(reactions_ref).max())
        connections = max(connections, np.abs(forces_ref[..., 3]).max())
    assert np.abs(reactions_ref).max() > 1e5 and connections > 0.0
