"""The force kinds of the equations of motion, registered once for both engines.

Each kind of applied force is one module that holds, side by side:

- a numpy reference function (the reference engine, :mod:`flotilla.dynamics.equations`);
- ``pack``: the kind's part of the immutable compiled model, a namedtuple of arrays
  (``springs.pack(model.springs) -> SpringArrays``);
- ``new_state``: the kind's part of the run state (work arrays, warm starts, flags), a
  namedtuple of arrays or an empty array;
- a compiled kernel with the kinds' one signature
  ``accumulate(arrays, state, t, position, rotation, velocity, out)``: adds the kind's
  generalised force at time t [s] to ``out`` (B, 6) [N, N m] (about the CoGs, global axes) from
  the positions (B, 3) [m], rotations (B, 3, 3) and velocities (B, 6) [m/s, rad/s], and
  allocates nothing (the right-hand side is compiled without reference counting,
  :mod:`flotilla.dynamics.compiled`).

:data:`FORCE_KINDS` lists them in the order they are summed, each with the force source
(:data:`FORCE_SOURCES`) it adds to. :data:`ForceArrays` and :data:`ForceStates` (the
namedtuples of the compiled model's and of the run state's parts, one field per kind) are built
from it; :func:`accumulate_forces` is the compiled sum of the kernels.

How to add a force kind ``wind``:

1. write ``forces/wind.py``: the numpy reference ``wind_force(model, t, kinematics)``, ``pack``,
   ``new_state`` and the compiled ``accumulate_wind`` with the signature above (tested against
   the reference, e.g. as ``tests/forces/test_springs.py``);
2. register it here: one :class:`ForceKind` entry in :data:`FORCE_KINDS` and its call in
   :func:`accumulate_forces` (numba cannot loop over functions of different types, so the
   compiled sum names each kernel; ``tests/dynamics/test_registry.py`` checks that the two agree).

Nothing else changes: both engines, the packing of the model and the run state follow the
registry. Radiation (memory and state space) and the user force are sources with their own
treatment (the memory enters the left-hand side, the user force is a Python call).
"""

from __future__ import annotations

from collections import namedtuple
from typing import Callable, NamedTuple

import numpy as np
from numba import njit

from ..constraints import joint_kernels
from ..constraints.joints import joint_actuator_force
from ..forces import (ballast, current_and_wind, damping, excitation_grid, fenders, hawsers, hydrostatic, springs,
                      thrusters, wave_drift_damping)
from ..forces import splash_zone
from ..forces.excitation import excitation_force

from ..lines.catenary_force import accumulate_catenary, catenary_forces
from ..lines.catenary_force import new_state as new_catenary_state
from ..lines.catenary_force import pack as pack_catenary
from ..lines import moordyn_native

FORCE_SOURCES: tuple[str, ...] = ("hydrostatic", "radiation", "excitation", "connections", "damping", "user",
                                   "drift", "sum_frequency", "current", "wind", "thrusters", "splash_zone")
"""Names of the force contributions in ``force(time, body, dof, source)``, in the order of the
last axis of every force array (B, 6, N_SOURCES)."""

N_SOURCES = len(FORCE_SOURCES)
HYDROSTATIC, RADIATION, EXCITATION, CONNECTIONS, DAMPING, USER, DRIFT, SUM_FREQUENCY, CURRENT, WIND, THRUSTERS = (
    FORCE_SOURCES.index(name) for name in ("hydrostatic", "radiation", "excitation", "connections", "damping", "user",
                                           "drift", "sum_frequency", "current", "wind", "thrusters"))
SPLASH_ZONE = FORCE_SOURCES.index("splash_zone")
"""Indices of the sources in :data:`FORCE_SOURCES` (the only place they are written)."""


class ForceKind(NamedTuple):
    """One registered force kind (module docstring).

    name: field of :data:`ForceArrays` / :data:`ForceStates`; source: its entry of
    :data:`FORCE_SOURCES`; pack(model) and new_state(model) from a
    :class:`~flotilla.model.model.Model`; reference(model, t, kinematics, run) -> (B, 6) [N, N m]
    the numpy form (``run``: the reference engine's mutable state, with ``broken`` and
    ``line_warm_start``); kernel: the compiled form.
    """

    name: str
    source: str
    pack: Callable
    new_state: Callable
    reference: Callable
    kernel: Callable


FORCE_KINDS: tuple[ForceKind, ...] = (
    ForceKind("hydrostatic", "hydrostatic", lambda model: hydrostatic.pack(model.hydrostatics),
              lambda model: hydrostatic.new_state(model.hydrostatics),
              lambda model, t, kinematics, run: hydrostatic.hydrostatic_force(model.hydrostatics, kinematics),
              hydrostatic.accumulate_hydrostatic),
    ForceKind("excitation", "excitation",
              lambda model: excitation_grid.pack(model.excitation,
                                                 excitation_grid.grid_end(model.settings)),
              lambda model: excitation_grid.new_state(model.excitation,
                                                      excitation_grid.grid_end(model.settings),
                                                      excitation_grid.step_bound(model.settings)),
              lambda model, t, kinematics, run: excitation_force(model.excitation, t).reshape(-1, 6),
              excitation_grid.accumulate_excitation),
    ForceKind("springs", "connections", lambda model: springs.pack(model.springs),
              lambda model: springs.new_state(model.springs),
              lambda model, t, kinematics, run: springs.spring_force(model.springs, kinematics),
              springs.accumulate_springs),
    ForceKind("joints", "connections", lambda model: joint_kernels.joint_arrays(model.joints),
              lambda model: joint_kernels.new_state(model.joints),
              lambda model, t, kinematics, run: joint_actuator_force(model.joints, kinematics),
              joint_kernels.accumulate_joints),
    ForceKind("hawsers", "connections", lambda model: hawsers.pack(model.hawsers),
              lambda model: hawsers.new_state(model.hawsers),
              lambda model, t, kinematics, run: hawsers.hawser_force(model.hawsers, kinematics, run.broken, t),
              hawsers.accumulate_hawsers),
    ForceKind("fenders", "connections", lambda model: fenders.pack(model.fenders),
              lambda model: fenders.new_state(model.fenders),
              lambda model, t, kinematics, run: fenders.fender_forces(model.fenders, kinematics)[0],
              fenders.accumulate_fenders),
    ForceKind("damping", "damping", lambda model: damping.pack(model.damping),
              lambda model: damping.new_state(model.damping),
              lambda model, t, kinematics, run: damping.damping_force(model.damping, kinematics),
              damping.accumulate_damping),
    ForceKind("catenary", "connections", lambda model: pack_catenary(model.catenaries),
              lambda model: new_catenary_state(model.catenaries),
              lambda model, t, kinematics, run: catenary_forces(model.catenaries, kinematics, run.line_warm_start)[0],
              accumulate_catenary),
    # second-order wave loads: series of harmonics like the first-order excitation, on its grid kernel
    ForceKind("drift", "drift",
              lambda model: excitation_grid.pack(model.second_order_loads.drift,
                                                 excitation_grid.grid_end(model.settings)),
              lambda model: excitation_grid.new_state(model.second_order_loads.drift,
                                                      excitation_grid.grid_end(model.settings),
                                                      excitation_grid.step_bound(model.settings)),
              lambda model, t, kinematics, run: excitation_force(model.second_order_loads.drift, t).reshape(-1, 6),
              excitation_grid.accumulate_excitation),
    ForceKind("sum_frequency", "sum_frequency",
              lambda model: excitation_grid.pack(model.second_order_loads.sum_frequency,
                                                 excitation_grid.grid_end(model.settings)),
              lambda model: excitation_grid.new_state(model.second_order_loads.sum_frequency,
                                                      excitation_grid.grid_end(model.settings),
                                                      excitation_grid.step_bound(model.settings)),
              lambda model, t, kinematics, run: excitation_force(model.second_order_loads.sum_frequency,
                                                                 t).reshape(-1, 6),
              excitation_grid.accumulate_excitation),
    # the mean drift's dependence on the slow velocity through the water (Aranha)
    ForceKind("drift_damping", "drift", lambda model: wave_drift_damping.pack(model.second_order_loads.drift_damping_model),
              lambda model: wave_drift_damping.new_state(model.second_order_loads.drift_damping_model),
              lambda model, t, kinematics, run: wave_drift_damping.drift_damping_force(
                  model.second_order_loads.drift_damping_model, kinematics),
              wave_drift_damping.accumulate_drift_damping),
    # hull loads of the current and the wind: one kernel, one record type, two flows
    ForceKind("current", "current", lambda model: current_and_wind.pack(model.current_loads),
              lambda model: current_and_wind.new_state(model.current_loads),
              lambda model, t, kinematics, run: current_and_wind.flow_load(model.current_loads, t, kinematics),
              current_and_wind.accumulate_flow_load),
    ForceKind("wind", "wind", lambda model: current_and_wind.pack(model.wind_loads),
              lambda model: current_and_wind.new_state(model.wind_loads),
              lambda model, t, kinematics, run: current_and_wind.flow_load(model.wind_loads, t, kinematics),
              current_and_wind.accumulate_flow_load),
    # loads held between the samples of the sampled controllers (flotilla.control): the thrusters
    ForceKind("thrusters", "thrusters", lambda model: thrusters.pack(model.thrusters),
              lambda model: thrusters.new_state(model.thrusters),
              lambda model, t, kinematics, run: thrusters.thruster_force(model.thrusters, run.thruster_force,
                                                                         kinematics),
              thrusters.accumulate_thrusters),
    # the change of weight of ballast tanks (forces.ballast): part of the weight, with the buoyancy
    ForceKind("ballast", "hydrostatic", lambda model: ballast.pack(model.ballast),
              lambda model: ballast.new_state(model.ballast),
              lambda model, t, kinematics, run: ballast.ballast_force(model.ballast, t, kinematics),
              ballast.accumulate_ballast),
    # loads through the splash zone (forces.splash_zone): their added mass is in the mass matrix
    ForceKind("splash_zone", "splash_zone", lambda model: splash_zone.pack(model.splash_zone),
              lambda model: splash_zone.new_state(model.splash_zone),
              lambda model, t, kinematics, run: splash_zone.splash_zone_force(model.splash_zone, t, kinematics),
              splash_zone.accumulate_splash_zone),
    # MoorDyn's line loads, held over a step and updated after it (lines.moordyn_native); last, as
    # the reference engine added them to the connections
    ForceKind("moordyn", "connections", lambda model: moordyn_native.pack(model.moordyn),
              lambda model: moordyn_native.new_state(model.moordyn, model.n_bodies),
              lambda model, t, kinematics, run: moordyn_native.held_force(model.n_bodies, run),
              moordyn_native.accumulate_moordyn),
)
"""The registered force kinds, in the order they are summed (module docstring)."""

ForceArrays = namedtuple("ForceArrays", [kind.name for kind in FORCE_KINDS])
"""The force kinds' parts of the compiled model, one field per kind (:func:`pack_forces`)."""

ForceStates = namedtuple("ForceStates", [kind.name for kind in FORCE_KINDS])
"""The force kinds' parts of the run state, one field per kind (:func:`new_force_states`)."""


def pack_forces(model) -> ForceArrays:
    """Every kind's part of the compiled model of ``model``."""
    return ForceArrays(*(kind.pack(model) for kind in FORCE_KINDS))


def new_force_states(model) -> ForceStates:
    """Every kind's fresh run state for ``model``."""
    return ForceStates(*(kind.new_state(model) for kind in FORCE_KINDS))


def reference_forces(model, t: float, kinematics, run) -> dict[str, np.ndarray]:
    """The registered forces of the reference engine summed by source: {source: (B, 6) [N, N m]}
    for every source a kind adds to (in the registry's order of summation)."""
    out: dict[str, np.ndarray] = {}
    for kind in FORCE_KINDS:
        force = kind.reference(model, t, kinematics, run)
        out[kind.source] = force if kind.source not in out else out[kind.source] + force
    return out


@njit(cache=True)
def accumulate_forces(arrays, states, t, position, rotation, velocity, forces):
    """Every registered kernel added to its source's column of ``forces`` (B, 6, N_SOURCES)
    [N, N m], in :data:`FORCE_KINDS` order; ``arrays`` :data:`ForceArrays`, ``states``
    :data:`ForceStates`."""
    # every field first, before any call (reference-count pruning, ``dynamics.compiled``)
    a_hydrostatic, a_excitation, a_springs, a_joints = arrays.hydrostatic, arrays.excitation, arrays.springs, \
        arrays.joints
    a_hawsers, a_fenders, a_damping, a_catenary = arrays.hawsers, arrays.fenders, arrays.damping, arrays.catenary
    a_drift, a_sum_frequency = arrays.drift, arrays.sum_frequency
    s_hydrostatic, s_excitation, s_springs, s_joints = states.hydrostatic, states.excitation, states.springs, \
        states.joints
    s_hawsers, s_fenders, s_damping, s_catenary = states.hawsers, states.fenders, states.damping, states.catenary
    s_drift, s_sum_frequency = states.drift, states.sum_frequency
    a_current, a_wind, s_current, s_wind = arrays.current, arrays.wind, states.current, states.wind
    a_drift_damping, s_drift_damping = arrays.drift_damping, states.drift_damping
    a_ballast, s_ballast = arrays.ballast, states.ballast
    a_splash_zone, s_splash_zone, f_splash_zone = arrays.splash_zone, states.splash_zone, forces[:, :, SPLASH_ZONE]
    f_hydrostatic, f_excitation = forces[:, :, HYDROSTATIC], forces[:, :, EXCITATION]
    f_connections, f_damping = forces[:, :, CONNECTIONS], forces[:, :, DAMPING]
    f_drift, f_sum_frequency = forces[:, :, DRIFT], forces[:, :, SUM_FREQUENCY]
    f_current, f_wind = forces[:, :, CURRENT], forces[:, :, WIND]
    a_thrusters, s_thrusters, f_thrusters = arrays.thrusters, states.thrusters, forces[:, :, THRUSTERS]
    a_moordyn, s_moordyn = arrays.moordyn, states.moordyn
    hydrostatic.accumulate_hydrostatic(a_hydrostatic, s_hydrostatic, t, position, rotation, velocity, f_hydrostatic)
    excitation_grid.accumulate_excitation(a_excitation, s_excitation, t, position, rotation, velocity, f_excitation)
    springs.accumulate_springs(a_springs, s_springs, t, position, rotation, velocity, f_connections)
    joint_kernels.accumulate_joints(a_joints, s_joints, t, position, rotation, velocity, f_connections)
    hawsers.accumulate_hawsers(a_hawsers, s_hawsers, t, position, rotation, velocity, f_connections)
    fenders.accumulate_fenders(a_fenders, s_fenders, t, position, rotation, velocity, f_connections)
    damping.accumulate_damping(a_damping, s_damping, t, position, rotation, velocity, f_damping)
    accumulate_catenary(a_catenary, s_catenary, t, position, rotation, velocity, f_connections)
    excitation_grid.accumulate_excitation(a_drift, s_drift, t, position, rotation, velocity, f_drift)
    excitation_grid.accumulate_excitation(a_sum_frequency, s_sum_frequency, t, position, rotation, velocity,
                                          f_sum_frequency)
    wave_drift_damping.accumulate_drift_damping(a_drift_damping, s_drift_damping, t, position, rotation, velocity,
                                                f_drift)
    current_and_wind.accumulate_flow_load(a_current, s_current, t, position, rotation, velocity, f_current)
    current_and_wind.accumulate_flow_load(a_wind, s_wind, t, position, rotation, velocity, f_wind)
    thrusters.accumulate_thrusters(a_thrusters, s_thrusters, t, position, rotation, velocity, f_thrusters)
    ballast.accumulate_ballast(a_ballast, s_ballast, t, position, rotation, velocity, f_hydrostatic)
    splash_zone.accumulate_splash_zone(a_splash_zone, s_splash_zone, t, position, rotation, velocity, f_splash_zone)
    moordyn_native.accumulate_moordyn(a_moordyn, s_moordyn, t, position, rotation, velocity, f_connections)
