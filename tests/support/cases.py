"""Shared builders for tests: the Space@Sea cuboid case as a dict, its model."""

from __future__ import annotations

import contextlib
import hashlib
import copy
import os
from pathlib import Path

import numpy as np
import yaml

from flotilla.case.load import LoadedCase, validate_case_data
from flotilla.examples import EXAMPLES_DIRECTORY, example_path
from flotilla.model.compile import compile_case

from .paths import RUN_FOLDER_VARIABLE

try:
    import fcntl
except ImportError:                     # not POSIX: no lock, workers may fit the same twice
    fcntl = None

TC1 = yaml.safe_load(example_path("tc1").read_text())


def cuboid_case(**changes) -> dict:
    """The TC1 case as a dict (deep copy); keyword arguments replace top-level sections."""
    data = copy.deepcopy(TC1)
    data.update(changes)
    return data


@contextlib.contextmanager
def fit_lock(data: dict):
    """Hold the test run's lock of this case's hydrodynamics and bodies while a case that may fit
    a state-space realisation compiles, so that xdist workers asking for the same fit make it
    once: the second waits and reads the first's entry from the run's FLOTILLA_CACHE
    (tests/conftest.py); workers compiling other cases do not wait."""
    radiation = (data.get("simulation") or {}).get("radiation", "auto")
    folder = os.environ.get(RUN_FOLDER_VARIABLE)
    if fcntl is None or folder is None or radiation == "convolution" or not data.get("hydrodynamics"):
        yield
        return
    # one lock per hydrodynamic set-up: only workers that would make the same fit wait for each other
    key = hashlib.sha256(yaml.safe_dump([data.get("hydrodynamics"), data.get("bodies"), radiation],
                                        sort_keys=True).encode()).hexdigest()[:16]
    with open(Path(folder) / f"state-space-fit-{key}.lock", "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def build_model(data: dict, *, database=None):
    """Validate and compile a case dict; relative paths resolve against the examples folder."""
    case = validate_case_data(data, "<test>")
    loaded = LoadedCase(case, Path(EXAMPLES_DIRECTORY), yaml.safe_dump(data), "<test>")
    with fit_lock(data):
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
