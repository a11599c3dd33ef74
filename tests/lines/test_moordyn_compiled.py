"""MoorDyn in the compiled engine (``lines.moordyn_native``): MoorDyn's C API called from the
stepping loop after every accepted step, with the reference engine's coupling.

- the native coupling step equals ``MoorDynSystem.step`` exactly (same MoorDyn input, same
  random body motions through large rotations, two MoorDyn instances);
- both engines agree on the MoorDyn examples (short runs): the motions, the forces by source and
  the line tensions; the tolerance is stated in each test;
- numba's cache holds no address: a second process loads the engine from the cache and runs;
- a MoorDyn failure in the loop raises the reference engine's MoorDynError.
"""

from __future__ import annotations

import copy
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from support.paths import optional_module

optional_module("moordyn")

from flotilla.conventions import quaternion_to_matrix  # noqa: E402
from flotilla.engines import choose  # noqa: E402
from flotilla.errors import MoorDynError  # noqa: E402
from flotilla.examples import example_path  # noqa: E402
from flotilla.kinematics import Kinematics  # noqa: E402
from flotilla.lines import moordyn_native  # noqa: E402
from flotilla.lines.moordyn_coupling import MoorDynSystem, line_count  # noqa: E402
from flotilla.simulate import simulate  # noqa: E402

from support.cases import build_model  # noqa: E402

CUBOID = yaml.safe_load(example_path("cuboid_moordyn").read_text())
BARGE = yaml.safe_load(example_path("barge_spread_moordyn").read_text())


def _case(example: dict, moordyn: dict | None = None, **simulation) -> dict:
    data = copy.deepcopy(example)
    data["simulation"].update(simulation)
    data["moordyn"].update(moordyn or {})
    return data


def _kinematics(y: np.ndarray) -> Kinematics:
    return Kinematics(y[0:3].reshape(1, 3), quaternion_to_matrix(y[3:7].reshape(1, 4)), y[7:13].reshape(1, 6))


def _assert_close(fast, ref, variable: str, tolerance: float) -> None:
    a, b = fast[variable].values, ref[variable].values
    assert a.shape == b.shape, variable
    scale = np.abs(b).max()
    assert scale > 0.0, variable
    np.testing.assert_allclose(a, b, rtol=0.0, atol=tolerance * scale, err_msg=variable)


def test_native_step_equals_the_python_coupling_exactly(tmp_path):
    """Two MoorDyn instances of the cuboid's chains, one advanced by ``MoorDynSystem.step`` (the
    moordyn wrapper), one by the compiled ``couple_step`` through the C API, along the same
    random path whose rotation reaches 120 deg (MoorDyn's angles unwrap through +-180 deg):
    the loads and the line tensions are the same numbers (bitwise), and the clock too."""
    path = tmp_path / "cuboid_moordyn.dat"      # MoorDyn writes its outputs beside its input
    path.write_text((example_path("cuboid_moordyn").parent / CUBOID["moordyn"]["input_file"]).read_text())
    coupling = build_model(_case(CUBOID, duration=1.0)).moordyn
    assert line_count(coupling) == 4
    y = np.zeros(13)
    y[2], y[3] = 2.87, 1.0
    rng = np.random.default_rng(3)
    with MoorDynSystem(path) as python, MoorDynSystem(path) as native:
        python.initialise(0.0, _kinematics(y))
        native.initialise(0.0, _kinematics(y))
        arrays, state = moordyn_native.pack(coupling), moordyn_native.new_state(coupling, 1)
        moordyn_native.attach(state, native)
        tensions = np.zeros((4, 2))
        axis = np.array([0.3, -0.4, 1.0]) / np.linalg.norm([0.3, -0.4, 1.0])
        for k in range(1, 41):
            angle = np.radians(3.0 * k)         # to 120 deg about a tilted axis, plus noise
            y = y.copy()
            y[0:3] += rng.normal(scale=0.05, size=3)
            q = np.concatenate([[np.cos(angle / 2)], np.sin(angle / 2) * axis]) + rng.normal(scale=1e-3, size=4)
            y[3:7] = q / np.linalg.norm(q)
            expected = python.step(0.1 * k, _kinematics(y))
            assert moordyn_native.couple_step(arrays, state, 0.1 * k, y, 1) == 0
            np.testing.assert_array_equal(state.force, expected)
            assert moordyn_native.line_tensions(state, tensions) == 0
            np.testing.assert_array_equal(tensions[:, 0], python.fairlead_tensions())
            np.testing.assert_allclose(tensions[:, 1], python.anchor_tensions(), rtol=1e-15)
        np.testing.assert_array_equal(state.x, python.positions)
        assert np.abs(python.positions[0, 3:]).max() > 1.0      # the angles went far from zero
        moordyn_native.detach(state, native)
        assert native.time == python.time
        np.testing.assert_array_equal(native.force, python.force)


def test_moordyn_cases_share_the_compiled_signature_of_every_case():
    """The MoorDyn records have the same numba types whatever the case (a model without MoorDyn
    carries a zero instance and empty arrays): no second compile of the stepping loop."""
    import numba
    from flotilla.dynamics.compiled import new_run_state, pack_model
    from flotilla.dynamics.equations import initial_state
    from support.cases import cuboid_case

    def signature(model):
        compiled = pack_model(model)
        run = new_run_state(model, compiled, initial_state(model)[0], max_step=0.2)
        return numba.typeof(compiled), numba.typeof(run)

    plain = signature(build_model(cuboid_case(simulation={"duration": 20.0})))
    assert signature(build_model(_case(CUBOID, duration=1.0))) == plain
    assert signature(build_model(_case(BARGE, duration=1.0))) == plain


def test_auto_picks_the_compiled_engine_for_moordyn():
    model = build_model(_case(CUBOID, duration=1.0))
    assert choose(model) == "compiled"
    assert choose(model, "reference") == "reference"


def test_engines_agree_on_cuboid_moordyn():
    """The cuboid on its four MoorDyn chains, 20 s of the example's regular wave (its ramp): the
    same coupling on both engines, so the same steps and the same MoorDyn calls; they differ
    only by the rounding of two implementations of the right-hand side (numpy and the compiled
    kernels), which the adaptive step control and MoorDyn carry on. 1e-7 of each variable's
    largest value (the cuboid_catenary engines agree to 1e-6 of the tension; measured here:
    motions 1e-10, forces and tensions 1e-9)."""
    model = build_model(_case(CUBOID, duration=20.0))
    ref = simulate(model, engine="reference")
    fast = simulate(model, engine="compiled")
    assert fast.attrs["engine"] == "compiled"
    assert fast.attrs["integrator_steps"] == ref.attrs["integrator_steps"]
    assert list(fast.line.values) == list(ref.line.values) == [f"moordyn_line{k}" for k in range(1, 5)]
    for variable in ("motion", "velocity", "force", "line_tension"):
        _assert_close(fast, ref, variable, 1e-7)
    assert np.abs(fast.force.sel(source="connections").values).max() > 1e6     # the chains pull


def test_engines_agree_on_barge_spread_moordyn_over_a_short_window():
    """The barge's four grounded chains (lines described in the case, settled 5 s with the body
    held), 5 s of JONSWAP, fixed steps of the coupling interval (rk4, 0.1 s) so that both engines
    call MoorDyn at the same times. The two engines' models differ at about 1e-7 (the compiled
    one drops the radiation kernel's entries below 1e-3 of the largest, ``pack_model``), and these
    chains amplify that: where a node meets the seabed, a 1e-10 m difference of the fairlead
    path gives a tension spike at that output (measured: the largest difference 1e-2 of the
    largest tension, at 12 of 51 outputs above 1e-5; the case is chaotic at 1e-1 over its
    300 s). So: the motions at 1e-4 of their largest value (measured 4e-6), the tensions at
    1e-5 at the median output (measured 3e-7) and 5e-2 at every output."""
    model = build_model(_case(BARGE, {"settle_time": 5.0}, duration=5.0, output_interval=0.1, integrator="rk4",
                              time_step=0.1))
    ref = simulate(model, engine="reference")
    fast = simulate(model, engine="compiled")
    assert list(fast.line.values) == ["chain1", "chain2", "chain3", "chain4"]
    _assert_close(fast, ref, "motion", 1e-4)
    tension = ref.line_tension.values
    difference = np.abs(fast.line_tension.values - tension).max(axis=(1, 2)) / np.abs(tension).max()
    assert np.median(difference) <= 1e-5
    assert difference.max() <= 5e-2


def test_a_second_process_loads_the_engine_from_the_cache_and_runs():
    """numba's cache of the compiled engine holds no address of MoorDyn (they are run-time
    values): a second process, with the same cache, loads ``advance`` from it (no compile) and
    runs a MoorDyn case to the same results as this process."""
    data = _case(CUBOID, duration=2.0, output_interval=0.5)
    here = simulate(build_model(data), engine="compiled")
    script = (
        "import sys, yaml, numpy as np\n"
        "from support.cases import build_model\n"
        "from flotilla.dynamics import stepping\n"
        "from flotilla.simulate import simulate\n"
        "ds = simulate(build_model(yaml.safe_load(sys.stdin.read())), engine='compiled')\n"
        "stats = stepping.advance.stats\n"
        "print(sum(stats.cache_hits.values()), sum(stats.cache_misses.values()))\n"
        "np.save(sys.argv[1], ds.line_tension.values)\n")
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"flotilla-moordyn-cache-{os.getpid()}.npy"
    tests = Path(__file__).resolve().parents[1]
    environment = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tests)] + sys.path))
    done = subprocess.run([sys.executable, "-c", script, str(out)], input=yaml.safe_dump(data), text=True,
                          capture_output=True, env=environment, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    hits, misses = (int(v) for v in done.stdout.split()[-2:])
    assert (hits, misses) == (1, 0)
    try:
        np.testing.assert_array_equal(np.load(out), here.line_tension.values)
    finally:
        out.unlink(missing_ok=True)


FAIL_AT = 1.0
"""[s] MoorDyn's time from which the injected faults below fail every step."""


def _step_fault(kind: str):
    """A stand-in for ``MoorDyn_Step`` (a C function pointer for the compiled engine) and for the
    wrapper's ``moordyn.Step`` (the reference engine) that calls MoorDyn until its time reaches
    :data:`FAIL_AT`, then fails as MoorDyn does: ``kind`` "error" an error code (the wrapper:
    its RuntimeError), "nan" non-finite loads."""
    import ctypes
    import moordyn
    real_step = moordyn.Step
    native = ctypes.CDLL(__import__("cmoordyn").__file__).MoorDyn_Step
    native.restype, native.argtypes = ctypes.c_int, [ctypes.c_void_p] * 6
    double_pointer = ctypes.POINTER(ctypes.c_double)

    def c_step(system, x, xd, f, t, dt):
        if ctypes.cast(t, double_pointer)[0] < FAIL_AT:
            return native(system, x, xd, f, t, dt)
        if kind == "error":
            return -1
        code = native(system, x, xd, f, t, dt)
        ctypes.cast(f, double_pointer)[0] = float("nan")
        return code

    def python_step(instance, x, v, t, dt):
        if t < FAIL_AT:
            return real_step(instance, x, v, t, dt)
        if kind == "error":
            raise RuntimeError("MoorDyn reported an error integrating")
        return (float("nan"),) + tuple(real_step(instance, x, v, t, dt))[1:]

    callback = ctypes.CFUNCTYPE(ctypes.c_int, *[ctypes.c_void_p] * 6)(c_step)
    return callback, python_step


@pytest.mark.parametrize("kind", ["error", "nan"])
def test_a_moordyn_failure_in_the_loop_raises_the_reference_engines_error(monkeypatch, kind):
    """MoorDyn fails mid-run (an injected fault from t = 1 s: an error code, or non-finite
    loads): both engines raise the same MoorDynError (what failed, when, MoorDyn's input)."""
    import ctypes
    import moordyn
    model = build_model(_case(CUBOID, duration=2.0))
    callback, python_step = _step_fault(kind)
    functions = moordyn_native.native_functions()
    monkeypatch.setattr(moordyn_native, "native_functions",
                        lambda: (ctypes.cast(callback, ctypes.c_void_p).value,) + functions[1:])
    monkeypatch.setattr(moordyn, "Step", python_step)
    messages = {}
    for engine in ("reference", "compiled"):
        with pytest.raises(MoorDynError, match="MoorDyn failed to") as info:
            simulate(model, engine=engine)
        # the MoorDyn input is written to a new temporary folder for each run
        messages[engine] = re.sub(r"\(input file [^)]*\)", "(input file)", str(info.value))
    assert messages["compiled"] == messages["reference"]
    if kind == "error":
        found = re.match(r"MoorDyn failed to advance from t = ([0-9.]+) s to ([0-9.]+) s \(input file\): MoorDyn "
                         r"reported an error integrating", messages["compiled"])
        assert found, messages["compiled"]
        started, ended = float(found.group(1)), float(found.group(2))   # the first step from t >= 1 s
        assert FAIL_AT <= started < FAIL_AT + 0.1 + 1e-9 and started < ended <= started + 0.1 + 1e-9
    else:
        assert messages["compiled"].startswith("MoorDyn failed to loads (input file): MoorDyn returned (6,) "
                                               "values with non-finite entries"), messages["compiled"]


def test_moordyn_blowing_up_in_the_compiled_loop_quotes_moordyn():
    """The barge with MoorDyn's time step far above its stability limit (dtM 0.1 s for chain
    segments whose axial period is about 0.04 s): the line dynamics blow up a few seconds into the
    run; the compiled engine stops with MoorDyn's own diagnosis (the reference engine too, but
    it takes minutes with the tiny steps the blow-up forces)."""
    model = build_model(_case(BARGE, {"settle_time": 0.0, "options": {"dtM": 0.1}}, duration=10.0))
    with pytest.raises(MoorDynError, match="MoorDyn failed to advance from t = ") as info, \
            warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)      # its static solve fails too
        simulate(model, engine="compiled")
    assert "NaN" in str(info.value)
    started = float(re.search(r"from t = ([0-9.eE+-]+) s", str(info.value)).group(1))
    assert 0.5 < started < 10.0
