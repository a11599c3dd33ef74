"""Results streamed to disk while a run goes (``results.stream``, ``simulate(output=...)``):
the streamed file holds exactly the in-memory results (every variable bit for bit), a run that
stops leaves ``<stem>.partial.nc`` equal to the in-memory partial results, a run killed with
SIGKILL half-way leaves a readable ``<stem>.running.nc`` of the outputs written, and the memory a
run holds no longer grows with its duration."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import tracemalloc
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from flotilla.errors import SimulationError
from flotilla.model.compile import compile_case
from flotilla.results.dataset import write_netcdf
from flotilla.results.stream import ResultsStream
from flotilla.simulate import simulate

from support.examples_data import example_data, loaded, quick

pytestmark = pytest.mark.filterwarnings("ignore::flotilla.errors.RadiationWarning",
                                        "ignore::flotilla.errors.PhysicsWarning")
ROWS = 7          # outputs per chunk: many chunks in a short run
VOLATILE = {"created", "integration_wall_time_s", "real_time_factor"}   # differ from run to run


def _model(name: str, duration: float, interval: float = 0.1, **simulation):
    data = quick(example_data(name), duration=duration)
    data["simulation"].update(output_interval=interval, **simulation)
    if name == "tc1":
        data["hydrodynamics"]["radiation_cutoff_time"] = 30.0
    return compile_case(loaded(name, data), progress=False)


def _assert_identical(expected: xr.Dataset, streamed: xr.Dataset) -> None:
    """Every variable and coordinate of ``expected`` bit for bit in ``streamed``, the same
    attributes but the volatile ones."""
    assert set(expected.variables) == set(streamed.variables)
    for name in expected.variables:
        a, b = expected[name].values, streamed[name].values
        assert a.shape == b.shape and a.dtype.kind == b.dtype.kind, name
        same = np.array_equal(a, b, equal_nan=True) if a.dtype.kind == "f" else np.array_equal(a, b)
        assert same, f"{name} differs"
    differing = {key for key in set(expected.attrs) | set(streamed.attrs)
                 if key not in VOLATILE and str(expected.attrs.get(key)) != str(streamed.attrs.get(key))}
    assert not differing


@pytest.mark.parametrize("name, engine, duration", [
    ("tc1", "compiled", 10.0),            # waves, radiation
    ("tc1", "reference", 5.0),
    ("double_hinged", "compiled", 10.0),  # joints (the violation maxima over chunks)
    ("barge_quay", "compiled", 20.0),     # fenders, hawsers, events
    ("cuboid_dp", "compiled", 10.0),      # sampled controllers: stops at every sample
])
def test_streamed_file_equals_the_in_memory_results(tmp_path, name, engine, duration):
    model = _model(name, duration)
    in_memory = simulate(model, engine=engine)
    written = xr.open_dataset(write_netcdf(in_memory, tmp_path / "memory.nc")).load()
    stream = ResultsStream(tmp_path / "streamed.nc", rows=ROWS)
    streamed = simulate(model, engine=engine, output=stream).load()
    assert stream.chunks > 5 and stream.final_path == tmp_path / "streamed.nc"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["memory.nc", "streamed.nc"]   # no running file left
    assert streamed.attrs["status"] == "completed" and streamed.sizes["time"] == in_memory.sizes["time"]
    _assert_identical(written, streamed)
    for variable in ("motion", "force", "wave_elevation"):       # and the in-memory arrays themselves
        assert np.array_equal(in_memory[variable].values, streamed[variable].values)


def _capsizing_model(duration: float = 20.0):
    data = quick(example_data("tc1"), duration=duration)
    data["simulation"]["output_interval"] = 0.02
    data["hydrodynamics"]["radiation_cutoff_time"] = 30.0
    data["bodies"][0]["initial_conditions"] = {"velocity": [0.0, 0.0, 0.0, 45.0, 0.0, 0.0]}
    return compile_case(loaded("tc1", data), progress=False)


@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_stopped_streamed_run_leaves_the_partial_file(tmp_path, engine):
    model = _capsizing_model()
    with pytest.raises(SimulationError) as in_memory:
        simulate(model, engine=engine)
    stream = ResultsStream(tmp_path / "out.nc", rows=ROWS)
    with pytest.raises(SimulationError) as streamed:
        simulate(model, engine=engine, output=stream)
    partial = tmp_path / "out.partial.nc"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.partial.nc"]     # no results file, no running one
    assert Path(streamed.value.results.encoding["source"]) == partial
    results = xr.open_dataset(partial).load()
    assert results.attrs["status"] == "failed" and results.attrs["stop_body"] == "cuboid"
    assert stream.chunks >= 4                           # several chunks before the stop
    expected = xr.open_dataset(write_netcdf(in_memory.value.results, tmp_path / "memory.nc")).load()
    _assert_identical(expected, results)


KILLED = textwrap.dedent("""
    import os, signal, sys, warnings
    sys.path.insert(0, sys.argv[1])
    warnings.simplefilter("ignore")
    from support.examples_data import example_data, loaded, quick
    from flotilla.model.compile import compile_case
    from flotilla.results.stream import ResultsStream
    from flotilla.simulate import simulate
    data = quick(example_data("tc1"), duration=10.0)
    data["simulation"]["output_interval"] = 0.1
    data["hydrodynamics"]["radiation_cutoff_time"] = 30.0
    model = compile_case(loaded("tc1", data), progress=False)
    def kill_half_way(progress):
        if progress.time > 5.0:
            os.kill(os.getpid(), signal.SIGKILL)        # no handler, no clean-up: as a batch system's kill -9
    simulate(model, engine="reference", progress=kill_half_way, output=ResultsStream(sys.argv[2], rows=7))
""")


@pytest.mark.skipif(os.name != "posix", reason="SIGKILL")
def test_killed_run_leaves_a_readable_running_file(tmp_path):
    tests = Path(__file__).resolve().parents[1]
    environment = {**os.environ, "PYTHONPATH": os.pathsep.join([str(Path(__import__("flotilla").__file__).parents[1]),
                                                               os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", KILLED, str(tests), str(tmp_path / "out.nc")], env=environment,
                          capture_output=True, text=True)
    assert done.returncode == -signal.SIGKILL, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.running.nc"]
    with xr.open_dataset(tmp_path / "out.running.nc") as running:
        running = running.load()
    assert running.attrs["status"] == "running"
    n = running.sizes["time"]          # whole chunks: all the outputs but those of the last steps
    assert 3.0 < float(running.time[-1]) <= 5.0 + 1e-9
    np.testing.assert_array_equal(running.time.values, np.arange(n) * 0.1)
    expected = simulate(_model("tc1", 10.0), engine="reference")
    for name in ("motion", "velocity", "force", "wave_elevation"):
        assert np.array_equal(running[name].values, expected[name].values[:n]), name


def _peak_bytes(model, output: Path | None) -> int:
    tracemalloc.start()
    try:
        results = simulate(model, engine="compiled", output=None if output is None else ResultsStream(output, rows=100))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    if output is not None:
        results.close()
    return peak


def test_streamed_memory_does_not_grow_with_the_duration(tmp_path):
    """The peak memory traced during a run (tracemalloc: numpy's arrays) of tc1 for 300 and
    2,500 outputs, per added output. Held in memory, the run keeps the states (13 floats), the
    force breakdown (6 x 11) and the assembled results of every output; streamed in chunks
    (here of 100 outputs) it keeps what grows with so short a duration whatever the outputs: the
    excitation's time grid (a window of two blocks of it, ``forces.excitation_grid.GridWindow``,
    here the whole grid), the output grid and the incident wave record (about 150 bytes per output
    for one body; tests/reliability/test_bounded_memory.py: none of them grows past its blocks)."""
    short, long = (_model("tc1", duration, interval=0.1) for duration in (30.0, 250.0))
    _peak_bytes(short, None), _peak_bytes(short, tmp_path / "warm.nc")       # one-time imports and caches
    added = long.settings.duration / 0.1 - short.settings.duration / 0.1
    in_memory = -(_peak_bytes(short, None) - _peak_bytes(long, None)) / added
    streamed = -(_peak_bytes(short, tmp_path / "short.nc") - _peak_bytes(long, tmp_path / "long.nc")) / added
    print(f"bytes per output: in memory {in_memory:.0f}, streamed {streamed:.1f}")
    records = 8 * (13 + 6 * 11)          # the states and the force breakdown of one output (float64)
    assert in_memory - streamed > 0.8 * records
    assert streamed < 200.0 and streamed < in_memory / 2
