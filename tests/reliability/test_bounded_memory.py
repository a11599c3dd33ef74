"""Memory that does not grow with the duration (docs/reliability.md, "Results written while the
run goes"): the grids of the loads synthesised in time are held a window of whole blocks at a time
(``forces.excitation_grid.GridWindow``), with the numbers of the whole grid bit for bit; the
incident-wave record is synthesised a chunk at a time (``engines.common.WaveRecord``); the
compiled engine's records (``pack_model``, ``new_run_state``) are the same size for a 3-hour and
a 10-day run; a compiled run whose window slides gives the results of one holding the whole grid.

References: the whole grid of ``excitation_grid.synthesise`` and its ``evaluate_grid``, the
whole record of ``engines.common.wave_record``; tolerance 0 (the same operations on the same
numbers)."""

import dataclasses

import numpy as np
import pytest

import flotilla.forces.excitation_grid as eg
from flotilla.dynamics.compiled import new_run_state, pack_model
from flotilla.dynamics.equations import initial_state
from flotilla.engines.common import WaveRecord, output_grid, wave_record
from flotilla.record_reference import RecordReference
from flotilla.waves import irregular_wave

from support.cases import build_model, cuboid_case

THREE_HOURS = 10800.0


def _jonswap(n_dof: int = 6, duration: float = THREE_HOURS, seed: int = 1):
    waves = irregular_wave("jonswap", hs=2.5, tp=10.0, direction=np.pi, seed=seed, repeat_period=duration,
                           depth=np.inf, g=9.81)
    rng = np.random.default_rng(seed)
    scale = 10.0 ** rng.uniform(4, 9, size=n_dof)
    amplitudes = waves.complex_amplitudes()[:, None] * scale * (rng.normal(size=(waves.omega.size, n_dof))
                                                                + 1j * rng.normal(size=(waves.omega.size, n_dof)))
    return waves.omega, amplitudes


@pytest.mark.parametrize("components", ["taylor", "direct"])
def test_a_sliding_window_holds_the_numbers_of_the_whole_grid(components):
    if components == "taylor":          # thousands of components: segments of 16,384 rows
        omega, amplitudes = _jonswap()
        t_end = THREE_HOURS
    else:                               # 500 components, 36,000 rows: time chunks of 4,194 rows of the direct sum
        rng = np.random.default_rng(2)
        omega = rng.uniform(-2.5, 2.5, 500)
        amplitudes = 1e5 * (rng.normal(size=(500, 2)) + 1j * rng.normal(size=(500, 2)))
        t_end = 2000.0
    model = type("Part", (), {"omega": omega, "amplitudes": amplitudes, "ramp_duration": 0.0})()
    grid = eg.synthesise(omega, amplitudes, t_end)
    state = eg.new_state(model, t_end, longest_step=2.0)
    window = eg.GridWindow(model, t_end, state)
    synthesis = window.synthesis
    assert synthesis.method == components
    assert synthesis.n_blocks >= 3 and state.values.shape[0] < grid.values.shape[0]   # it must slide
    np.testing.assert_array_equal(state.values, grid.values[:state.values.shape[0]])
    rng = np.random.default_rng(5)
    out_window, out_grid = np.zeros(grid.n_dofs), np.zeros(grid.n_dofs)
    times = np.sort(np.concatenate([rng.uniform(0.0, t_end + 0.5, 300),
                                    (np.arange(synthesis.n_blocks) * synthesis.block_rows - 1) * grid.time_step,
                                    [t_end, t_end + 0.9]]))
    times = times[times >= 0.0]
    for t in times:
        reach = window.cover(t)
        assert t <= reach
        first = int(state.first[0])
        assert first % synthesis.block_rows == 0
        np.testing.assert_array_equal(state.values[:min(state.values.shape[0], grid.values.shape[0] - first)],
                                      grid.values[first:first + state.values.shape[0]])
        eg.evaluate_window(state.values, state.derivatives, first, grid.n_intervals, grid.time_step, t, out_window)
        eg.evaluate_grid(grid.values, grid.derivatives, grid.time_step, t, out_grid)
        np.testing.assert_array_equal(out_window, out_grid)
    assert int(state.first[0]) + state.values.shape[0] >= grid.values.shape[0]        # it reached the end


def test_a_time_outside_the_window_gives_nan_not_a_wrong_force():
    omega, amplitudes = _jonswap(n_dof=2)
    model = type("Part", (), {"omega": omega, "amplitudes": amplitudes, "ramp_duration": 0.0})()
    state = eg.new_state(model, THREE_HOURS)
    window = eg.GridWindow(model, THREE_HOURS, state)
    window.cover(5000.0)
    out = np.zeros(2)
    dt = window.synthesis.time_step
    eg.evaluate_window(state.values, state.derivatives, int(state.first[0]), window.synthesis.n_intervals, dt,
                       float(state.first[0]) * dt - 1.0, out)          # before the window
    assert np.all(np.isnan(out))
    eg.evaluate_window(state.values, state.derivatives, int(state.first[0]), window.synthesis.n_intervals, dt,
                       window.end_time() + 2.0 * dt, out)              # past its end
    assert np.all(np.isnan(out))


def test_the_wave_record_in_chunks_is_the_whole_record():
    from flotilla.model.model import SimulationSettings
    waves = irregular_wave("jonswap", hs=2.0, tp=9.0, direction=0.0, seed=4, repeat_period=20000.0, depth=np.inf,
                           g=9.81)
    settings = SimulationSettings(duration=20000.0, output_interval=0.1, ramp_duration=0.0, integrator="rkv65",
                                  rtol=1e-6, atol=1e-8, time_step=None, max_step=None)
    whole = wave_record(waves, settings)
    record = WaveRecord(waves, settings)
    assert record.synthesis.n_blocks >= 4
    chunks = []
    first = 0
    while first < whole.size:               # chunks of 1,000 outputs, as a stream writes them
        count = min(1000, whole.size - first)
        chunks.append(record.rows(first, count))
        assert len(record._blocks) <= WaveRecord.KEPT_BLOCKS
        first += count
    np.testing.assert_array_equal(np.concatenate(chunks), whole)
    assert whole.size == output_grid(settings).size


def _held_bytes(record) -> int:
    """Bytes of every array reachable from a record (namedtuples, references, arrays)."""
    if isinstance(record, RecordReference):
        return _held_bytes(record.value)
    if isinstance(record, np.ndarray):
        return record.nbytes
    if isinstance(record, tuple):
        return sum(_held_bytes(item) for item in record)
    return 0


@pytest.fixture(scope="module")
def jonswap_model():
    simulation = {"duration": THREE_HOURS, "output_interval": 0.5, "radiation": "convolution"}
    return build_model(cuboid_case(simulation=simulation, waves={"type": "jonswap", "hs": 2.5, "tp": 10.0,
                                                                 "direction": 180.0, "seed": 1}))


def test_the_compiled_records_do_not_grow_with_the_duration(jonswap_model):
    sizes = {}
    for duration in (THREE_HOURS, 10 * 86400.0):
        settings = dataclasses.replace(jonswap_model.settings, duration=duration)
        model = dataclasses.replace(jonswap_model, settings=settings)
        compiled = pack_model(model)
        run = new_run_state(model, compiled, initial_state(model)[0], max_step=2.0)
        sizes[duration] = (_held_bytes(compiled), _held_bytes(run))
        window = run.forces.excitation.values
        assert compiled.forces.excitation.n_intervals + 1 > window.shape[0]          # a window, not the grid
    assert sizes[THREE_HOURS] == sizes[10 * 86400.0]


def _small_blocks(monkeypatch, rows: int) -> None:
    """Grids of the Taylor-FFT method in segments of ``rows`` rows (both runs compared alike)."""
    monkeypatch.setattr(eg, "SEGMENT_FFT_LENGTH", rows)
    monkeypatch.setattr(eg, "DIRECT_MAX_COMPONENTS", 0)
    monkeypatch.setattr(eg, "DIRECT_LIMIT", 0)


def _sliding_and_whole(model, monkeypatch):
    """The compiled run of ``model`` with the default windows, then with windows holding the
    whole grids (``window_blocks`` patched); how often the windows moved in each, and how many
    calls of the stepping loop stopped early at a window's end (exact stops planned among them)."""
    from flotilla.engines import compiled as engine
    counts = {"moves": 0, "early": 0, "early_exact": 0}
    cover, grid_stop = eg.GridWindow.cover, engine._grid_stop

    def counted_cover(self, t):
        before = int(self.state.first[0])
        reach = cover(self, t)
        counts["moves"] += int(self.state.first[0]) != before
        return reach

    def counted_stop(windows, t, stop, exact, longest_step):
        chosen = grid_stop(windows, t, stop, exact, longest_step)
        if chosen[0] < stop:
            counts["early"] += 1
            counts["early_exact"] += bool(exact)
        return chosen

    monkeypatch.setattr(eg.GridWindow, "cover", counted_cover)
    monkeypatch.setattr(engine, "_grid_stop", counted_stop)
    sliding = engine.run(model)
    moved = dict(counts)
    monkeypatch.setattr(eg, "window_blocks", lambda synthesis, longest_step: synthesis.n_blocks + 1)
    counts.update(moves=0, early=0, early_exact=0)
    whole = engine.run(model)
    assert counts == {"moves": 0, "early": 0, "early_exact": 0}
    return sliding, whole, moved


def test_a_compiled_run_whose_window_moves_equals_one_with_the_whole_grid(jonswap_model, monkeypatch):
    # 600 s in segments of 64 rows (3.6 s): the window of 2 segments moves about 160 times, and
    # the loop's calls (progress chunks of 30 s planned) stop early at its end
    from flotilla.engines import compiled as engine
    _small_blocks(monkeypatch, 64)
    monkeypatch.setattr(engine, "CHUNKS", 20)
    model = dataclasses.replace(jonswap_model, settings=dataclasses.replace(jonswap_model.settings, duration=600.0))
    sliding, whole, moved = _sliding_and_whole(model, monkeypatch)
    assert moved["moves"] >= 100 and moved["early"] >= 10
    for name in ("motion", "velocity", "force", "wave_elevation"):
        np.testing.assert_array_equal(sliding[name].values, whole[name].values, err_msg=name)
    assert sliding.attrs["integrator_steps"] == whole.attrs["integrator_steps"]


def test_a_sampled_run_whose_window_moves_equals_one_with_the_whole_grid(monkeypatch):
    # cuboid_dp (every call of the loop ends exactly at a sample of the DP controller, here every
    # 1 s) for 200 s at 0.05 s outputs (steps up to 0.2 s) in segments of 8 rows (0.45 s): the
    # window of 3 segments moves at about every grid block and, when a sample is past its end,
    # the call stops at its end without cutting a step
    from flotilla.model.compile import compile_case
    from support.examples_data import example_data, loaded, quick
    _small_blocks(monkeypatch, 8)
    data = quick(example_data("cuboid_dp"), duration=200.0)
    data["simulation"].update(ramp_duration=20.0, output_interval=0.05)
    data["dynamic_positioning"][0]["control_interval"] = 1.0
    model = compile_case(loaded("cuboid_dp", data), progress=False)
    sliding, whole, moved = _sliding_and_whole(model, monkeypatch)
    assert moved["moves"] >= 100 and moved["early_exact"] >= 10
    for name in ("motion", "velocity", "force", "thrust"):
        np.testing.assert_array_equal(sliding[name].values, whole[name].values, err_msg=name)
    assert sliding.attrs["integrator_steps"] == whole.attrs["integrator_steps"]


def test_the_reference_integrator_keeps_no_output_when_the_run_streams(tmp_path, monkeypatch):
    from flotilla.engines import reference
    from flotilla.model.compile import compile_case
    from flotilla.results.stream import ResultsStream
    from support.examples_data import example_data, loaded, quick
    model = compile_case(loaded("tc1", quick(example_data("tc1"), duration=6.0)), progress=False)
    kept = []
    integrate = reference.integrate

    def recorded(*args, **kwargs):
        result = integrate(*args, **kwargs)
        kept.append(result.y.shape[0])
        return result

    monkeypatch.setattr(reference, "integrate", recorded)
    streamed = reference.run(model, stream=ResultsStream(tmp_path / "out.nc", rows=5))
    in_memory = reference.run(model)
    assert kept == [0, in_memory.sizes["time"]]
    np.testing.assert_array_equal(streamed["motion"].values, in_memory["motion"].values)
