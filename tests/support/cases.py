"""Shared builders for tests: the Space@Sea cuboid case as a dict, its model."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import yaml

from flotilla.case.load import LoadedCase, validate_case_data
from flotilla.examples import EXAMPLES_DIRECTORY, example_path
from flotilla.model.compile import compile_case

TC1 = yaml.safe_load(example_path("tc1").read_text())


def cuboid_case(**changes) -> dict:
    """The TC1 case as a dict (deep copy); keyword arguments replace top-level sections."""
    data = copy.deepcopy(TC1)
    data.update(changes)
    return data


def build_model(data: dict, *, database=None):
    """Validate and compile a case dict; relative paths resolve against the examples folder."""
    case = validate_case_data(data, "<test>")
    loaded = LoadedCase(case, Path(EXAMPLES_DIRECTORY), yaml.safe_dump(data), "<test>")
    return compile_case(loaded, database=database, progress=False)


def critical_damping(model, dof: int, omega: float) -> float:
    """2 sqrt(K (M + A(w))) of one DOF of the model (uncoupled estimate)."""
    from flotilla.frequency.linear import LinearSystem, hydro_coefficients
    system = LinearSystem.of(model)
    A, _ = hydro_coefficients(model, omega)
    return 2.0 * np.sqrt(system.stiffness[dof, dof] * (system.mass[dof, dof] + A[dof, dof]))




def random_state(model, rng, position_scale=(1.0, 1.0, 0.3), rotation_scale=0.05,
                 velocity_scale=(0.5, 0.5, 0.5, 0.02, 0.02, 0.02)) -> np.ndarray:
    """A random state vector of the model near rest (positions, unit quaternions, velocities,
    then standard-normal extra states, e.g. state-space radiation)."""
    b = model.n_bodies
    position = model.rest_position + rng.normal(scale=position_scale, size=(b, 3))
    q = np.array([1.0, 0, 0, 0]) + rng.normal(scale=rotation_scale, size=(b, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    velocity = rng.normal(scale=velocity_scale, size=(b, 6))
    return np.concatenate([position.ravel(), q.ravel(), velocity.ravel(), rng.normal(size=model.radiation.n_states)])
