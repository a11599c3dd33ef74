"""Profile of the compiled right-hand side: each piece called in a numba loop on a real model's
arrays (the benchmark cases), in microseconds per call, beside the whole ``rhs_kernel`` and the
stepping loop's cost per right-hand-side evaluation in a short run.

Usage: python benchmarks/profile_rhs.py [--case cuboid|iea15|triple] [--radiation state_space|convolution]
       [--calls 100000] [--duration 300] [--flows]

``--flows`` adds the current, the gusty wind and the hull-load tables of ``iea15_semi.with_flows``
(any case: the first body gets the tables).

The state is the case's start perturbed by small random motions, the convolution history random
velocities of 0.3 m/s (rad/s) filling the whole kernel length, t = 1000 s. Times are CPU time of
this process (``time.process_time``), so that other users of a shared machine distort them less
than wall time.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import yaml
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))

from flotilla.case.load import LoadedCase, validate_case_data  # noqa: E402
from flotilla.dynamics import compiled as C  # noqa: E402
from flotilla.record_reference import RecordReference  # noqa: E402
from flotilla.dynamics import stepping  # noqa: E402
from flotilla.dynamics.registry import HYDROSTATIC  # noqa: E402
from flotilla.kinematics import StateLayout  # noqa: E402
from flotilla.examples import EXAMPLES_DIRECTORY  # noqa: E402
from flotilla.forces.current_and_wind import accumulate_flow_load  # noqa: E402
from flotilla.forces.damping import accumulate_damping  # noqa: E402
from flotilla.forces.excitation_grid import evaluate_window  # noqa: E402
from flotilla.forces.hydrostatic import accumulate_hydrostatic  # noqa: E402
from flotilla.forces.springs import accumulate_springs  # noqa: E402
from flotilla.model.compile import compile_case  # noqa: E402
from flotilla.radiation.convolution import (append_history_kernel, convolution_state,  # noqa: E402
                                            history_cache_kernel, memory_integral_cached, restart_far_field)
from flotilla.simulate import simulate  # noqa: E402


def build(name: str, radiation: str, duration: float, flows: bool = False):
    if name == "cuboid":
        import cuboid_jonswap
        data = cuboid_jonswap.case(duration, "rkv65", radiation)
    elif name == "iea15":
        import iea15_semi
        data = iea15_semi.case(duration, radiation)
    elif name.startswith("grid"):                # grid8, grid16: hinged modules with full interaction
        import module_grid
        data = module_grid.case(int(name[4:]), True, radiation, duration)
    else:
        import triple_hinged
        data = triple_hinged.case(duration, radiation)
    if flows:
        import iea15_semi
        with_flows = iea15_semi.with_flows({**data, "bodies": data["bodies"][:1]})
        data = {**with_flows, "bodies": with_flows["bodies"] + data["bodies"][1:]}
    case = validate_case_data(data, name)
    return compile_case(LoadedCase(case, Path(EXAMPLES_DIRECTORY), yaml.safe_dump(data), name), progress=False)


@njit
def _loop_rhs(calls, y, m, s, dy):
    for i in range(calls):
        C.rhs_kernel(1000.0 + 1e-4 * i, y, m, s, dy, True)


@njit
def _loop_kinematics(calls, y, m, position, rotation, velocity):
    for i in range(calls):
        C._kinematics(m.n_bodies, y, position, rotation, velocity)


@njit
def _loop_sources(calls, m, s, position, rotation, velocity, forces):
    for i in range(calls):
        C._sources(m, s, 1000.0 + 1e-4 * i, position, rotation, velocity, True, forces)


@njit
def _loop_excitation(calls, m, s, out):
    ex, window = m.forces.excitation, s.forces.excitation
    for i in range(calls):
        evaluate_window(window.values, window.derivatives, window.first[0], ex.n_intervals, ex.time_step,
                        1000.0 + 1e-4 * i, out)


@njit
def _loop_hydrostatic(calls, m, s, position, rotation, velocity, out):
    for i in range(calls):
        accumulate_hydrostatic(m.forces.hydrostatic, s.forces.hydrostatic, 0.0, position, rotation, velocity, out)


@njit
def _loop_springs(calls, m, s, position, rotation, velocity, out):
    for i in range(calls):
        accumulate_springs(m.forces.springs, s.forces.springs, 0.0, position, rotation, velocity, out)


@njit
def _loop_damping(calls, m, s, position, rotation, velocity, out):
    for i in range(calls):
        accumulate_damping(m.forces.damping, s.forces.damping, 0.0, position, rotation, velocity, out)


@njit
def _loop_flows(calls, m, s, position, rotation, velocity, out):
    for i in range(calls):
        accumulate_flow_load(m.forces.current, s.forces.current, 1000.0 + 1e-4 * i, position, rotation, velocity, out)
        accumulate_flow_load(m.forces.wind, s.forces.wind, 1000.0 + 1e-4 * i, position, rotation, velocity, out)


@njit
def _loop_convolution(calls, m, memory, cache, velocity, mu):
    nu = velocity.ravel()
    for i in range(calls):
        memory_integral_cached(m.radiation.convolution, memory, 1000.0, 0.2, cache, 1000.0 + 1e-6 * i, nu, mu)


@njit
def _loop_history_cache(calls, m, memory, cache):
    for i in range(calls):
        history_cache_kernel(m.radiation.convolution, memory, 1000.0, 0.2, cache)


@njit
def _loop_append(calls, m, memory, y, f):
    """Extend the history by one step of 0.2 s (4 samples) and the far blocks it completes."""
    b_count = m.n_bodies
    vel = slice(7 * b_count, 13 * b_count)
    conv = m.radiation.convolution
    for i in range(calls):
        t0 = (memory.count[0] - 1) * conv.time_step
        append_history_kernel(conv, memory, t0, y[vel], f[vel], t0 + 0.2, y[vel], f[vel])


@njit
def _loop_project(calls, m, y, before):
    for i in range(calls):
        C.project_model(m, y, before)


@njit
def _loop_state_space(calls, m, y, mu, dy):
    b_count = m.n_bodies
    for i in range(calls):
        C._state_space_output(m.radiation.state_space, y, 13 * b_count, mu)
        C._state_space_derivative(m.radiation.state_space, y, b_count, dy)


@njit
def _loop_accelerations(calls, m, w, position, rotation, velocity, applied, mu):
    for i in range(calls):
        C._accelerations(m, w, position, rotation, velocity, applied, mu)


@njit
def _loop_breakdown(calls, y, m, s, forces, tensions, line_tension, reactions):
    for i in range(calls):
        C.breakdown_kernel(1000.0 + 1e-4 * i, y, m, s, forces, tensions, line_tension, reactions)


def timed(label, calls, function, *args):
    function(1, *args)                       # compile
    started = time.process_time()
    function(calls, *args)
    per_call = (time.process_time() - started) / calls * 1e6
    print(f"| {label} | {per_call:.3f} |")
    return per_call


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--case", default="cuboid", choices=["cuboid", "iea15", "triple", "grid4", "grid8", "grid16"])
    parser.add_argument("--radiation", default="state_space", choices=["state_space", "convolution"])
    parser.add_argument("--calls", type=int, default=100_000)
    parser.add_argument("--duration", type=float, default=300.0)
    parser.add_argument("--flows", action="store_true")
    args = parser.parse_args()
    model = build(args.case, args.radiation, max(args.duration, 1100.0), args.flows)
    m = RecordReference(C.pack_model(model))      # the kernels take the records by address
    b = model.n_bodies
    n = model.n_dofs
    layout = StateLayout(b, model.radiation.n_states)
    rng = np.random.default_rng(1)
    y = layout.pack(model.initial_position, model.initial_quaternion, model.initial_velocity)
    y[layout.position] += rng.normal(scale=0.3, size=3 * b)
    y[layout.velocity] += rng.normal(scale=0.1, size=6 * b)
    y[layout.extra] = rng.normal(scale=1e-3, size=layout.n_extra)
    q = y[layout.quaternion].reshape(b, 4)
    q[:, 1:] += rng.normal(scale=0.01, size=(b, 3))
    q /= np.linalg.norm(q, axis=1)[:, None]
    history = rng.normal(scale=0.3, size=(C.history_capacity(model, 1.0, m), n))
    count = np.array([int(1000.0 / model.radiation.time_step) + 1], dtype=np.int64)
    conv = m.radiation.convolution
    state = RecordReference(C.new_run_state(model, m, y, max_step=1.0)._replace(
        memory=convolution_state(conv, history, count)))
    restart_far_field(conv, state.memory)
    state.step_cache[:] = (1.0 if m.radiation.has_convolution else 0.0, 1000.0, 0.2)
    cache = state.history_cache
    dy = np.zeros_like(y)
    position, rotation, velocity = np.empty((b, 3)), np.empty((b, 3, 3)), np.empty((b, 6))
    C._kinematics(b, y, position, rotation, velocity)
    forces = np.zeros((b, 6, C.N_SOURCES))
    mu = np.zeros(n)
    tensions = np.zeros(model.springs.count)
    line_tension = np.zeros((model.catenaries.count, 2))
    rows = m.joints.offsets[-1]
    calls = args.calls
    print(f"{args.case}, {args.radiation}: {b} bodies, {layout.n_extra} radiation states, "
          f"{conv.rows.shape[0]} convolved entries ({conv.near.shape[1] - 2} near lags, far blocks of "
          f"{list(conv.level_block)} x {list(conv.level_parts)}), {rows} joint rows")
    print("| piece | us per call |\n|---|---|")
    total = timed("rhs_kernel (whole)", calls, _loop_rhs, y, m, state, dy)
    timed("  _kinematics", calls, _loop_kinematics, y, m, position, rotation, velocity)
    timed("  _sources (all but state space)", calls, _loop_sources, m, state, position, rotation, velocity, forces)
    timed("    evaluate_window (excitation)", calls, _loop_excitation, m, state, np.empty(n))
    timed("    accumulate_hydrostatic", calls, _loop_hydrostatic, m, state, position, rotation, velocity,
          forces[:, :, HYDROSTATIC].copy())
    timed("    accumulate_springs", calls, _loop_springs, m, state, position, rotation, velocity, np.zeros((b, 6)))
    timed("    accumulate_damping", calls, _loop_damping, m, state, position, rotation, velocity, np.zeros((b, 6)))
    timed("    accumulate_flow_load (current and wind)", calls, _loop_flows, m, state, position, rotation, velocity,
          np.zeros((b, 6)))
    if m.radiation.has_convolution:
        timed("    memory_integral_cached (per stage)", calls, _loop_convolution, m, state.memory, cache,
              velocity, mu)
        timed("  history_cache_kernel (per step)", max(1, calls // 10), _loop_history_cache, m, state.memory,
              cache)
    timed("  state-space output and derivative", calls, _loop_state_space, m, y, mu, dy)
    timed("  _accelerations", calls, _loop_accelerations, m, state, position, rotation, velocity,
          np.ones(n) * 1e5, mu)
    timed("breakdown_kernel (per output)", max(1, calls // 10), _loop_breakdown, y, m, state, forces, tensions,
          line_tension, np.zeros((model.joints.count, 6)))
    if m.radiation.has_convolution:
        grown = np.zeros((C.history_capacity(model, 1.0, m) + 40 * calls, n))
        grown[:history.shape[0]] = history
        timed("append_history_kernel + far blocks (per 0.2 s step)", max(1, calls // 10), _loop_append, m,
              convolution_state(conv, grown, count.copy()), y, dy)
    if rows:
        timed("project_model (per accepted step)", max(1, calls // 10), _loop_project, m, y.copy(), np.zeros(2))
    short = build(args.case, args.radiation, args.duration, args.flows)
    simulate(short)                             # warm
    wall = 0.0
    advance = stepping.advance

    def timed_advance(*arguments):
        nonlocal wall
        started = time.process_time()
        status = advance(*arguments)
        wall += time.process_time() - started
        return status

    stepping.advance = timed_advance
    ds = simulate(short)
    stepping.advance = advance
    evaluations = ds.attrs["integrator_rhs_evaluations"]
    steps = ds.attrs["integrator_steps"]
    print(f"| stepping loop, {args.duration:.0f} s run: per rhs evaluation | {wall / evaluations * 1e6:.3f} |")
    print(f"| stepping loop: per accepted step ({steps} steps, {evaluations / steps:.2f} rhs per step) | "
          f"{wall / steps * 1e6:.3f} |")
    print(f"overhead of the loop beyond rhs_kernel: {(wall / evaluations * 1e6 - total):.3f} us per rhs; "
          f"real-time factor {args.duration / wall:,.0f}")


if __name__ == "__main__":
    main()
