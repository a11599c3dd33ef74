"""The first run on a machine without the compiled kernels (flotilla.engines.first_run): the run
goes on the reference engine while the kernels compile in the background, and moves to the
compiled engine from t = 0 if they are ready first; numba's cache index is read correctly; the
compile's progress is shown."""

from __future__ import annotations

import contextlib
import io
import os
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

from flotilla.case import load_case
from flotilla.cli import _ProgressBar, main
from flotilla.engines import first_run
from flotilla.engines.common import Progress
from flotilla.model.compile import compile_case
from flotilla.simulate import simulate

from .test_cli import quick_case_text


@pytest.fixture
def case_file(tmp_path):
    path = tmp_path / "quick.yaml"
    path.write_text(quick_case_text())
    return path


class _Watch(first_run.CompileWatch):
    """A background compile that is ready after ``after`` looks (never if None)."""

    def __init__(self, after: int | None):
        super().__init__(process=None)
        self.after, self.looks = after, 0

    def check(self) -> bool:
        self.looks += 1
        return self.after is not None and self.looks > self.after


def _run_cli(case_file, output, monkeypatch, watch) -> tuple[int, str]:
    """``flotilla run`` as on a cold cache (the kernels said missing, no process started)."""
    monkeypatch.setenv(first_run.ENVIRONMENT_VARIABLE, "background")
    monkeypatch.setattr(first_run, "wanted", lambda model, engine="auto": True)
    monkeypatch.setattr(first_run, "start_compile", lambda: None)
    monkeypatch.setattr(first_run, "CompileWatch", lambda process: watch)
    errors = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(errors):
        code = main(["run", str(case_file), "-q", "-o", str(output)])
    return code, errors.getvalue()


def test_a_run_without_kernels_goes_on_the_reference_engine(case_file, tmp_path, monkeypatch):
    output = tmp_path / "out.nc"
    code, errors = _run_cli(case_file, output, monkeypatch, _Watch(after=None))
    assert code == 0 and "compiling in the background" in errors
    with xr.open_dataset(output) as results:
        assert results.attrs["engine"] == "reference" and results.attrs["status"] == "completed"
        assert float(results.time[-1]) == 20.0 and np.isfinite(results.motion.values).all()
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out.nc", "quick.yaml"]


def test_kernels_ready_first_restart_the_run_on_the_compiled_engine(case_file, tmp_path, monkeypatch):
    monkeypatch.setattr(first_run, "RESTART_MARGIN", -1.0)       # restart whatever is left
    output = tmp_path / "out.nc"
    code, errors = _run_cli(case_file, output, monkeypatch, _Watch(after=3))
    assert code == 0 and "starts again on the compiled engine" in errors
    with xr.open_dataset(output) as results:
        assert results.attrs["engine"] == "compiled"
        compiled = simulate(compile_case(load_case(case_file)), engine="compiled")
        np.testing.assert_array_equal(results.motion.values, compiled.motion.values)
    assert sorted(path.name for path in tmp_path.iterdir()) == ["out.nc", "quick.yaml"]   # no running file


def test_a_reference_run_near_its_end_is_not_restarted(case_file, monkeypatch):
    """Ready kernels restart the run only if the reference run has more than the margin to go."""
    monkeypatch.setattr(first_run, "RESTART_MARGIN", 1e9)
    engines = []

    def run(engine, progress):
        engines.append(engine)
        return simulate(compile_case(load_case(case_file)), engine=engine, progress=progress)

    results = first_run.run_while_compiling(None, _Watch(after=0), run, note=lambda text: None)
    assert engines == ["reference"] and results.attrs["engine"] == "reference"


def test_wanted_only_for_the_compiled_engine_and_not_when_told_to_wait(case_file, monkeypatch):
    model = compile_case(load_case(case_file))
    monkeypatch.setattr("flotilla.jit.kernels_cached", lambda *entries: False)
    monkeypatch.setenv(first_run.ENVIRONMENT_VARIABLE, "background")
    assert first_run.wanted(model)
    assert not first_run.wanted(model, engine="compiled")        # asked for: compile in the foreground
    monkeypatch.setenv(first_run.ENVIRONMENT_VARIABLE, "wait")
    assert not first_run.wanted(model)


def test_numbas_cache_index_says_whether_the_kernels_are_compiled(case_file, tmp_path):
    """An empty cache (a fresh process) has none; the suite's cache has them once a compiled run
    has filled it (read through new dispatchers of the same functions, which load nothing)."""
    from numba import njit
    from flotilla.engines.compiled import ENTRY_KERNELS
    from flotilla.jit import kernels_cached
    simulate(compile_case(load_case(case_file)), engine="compiled")     # compiled or loaded: now in the cache
    fresh = [njit(cache=True)(entry.py_func) for entry in ENTRY_KERNELS]
    assert not any(entry.signatures for entry in fresh) and kernels_cached(*fresh)
    empty = tmp_path / "empty-numba-cache"
    empty.mkdir()
    probe = ("from flotilla.jit import kernels_cached\n"
             "from flotilla.engines.compiled import ENTRY_KERNELS\n"
             "print(kernels_cached(*ENTRY_KERNELS))")
    answer = subprocess.run([sys.executable, "-c", probe], env=dict(os.environ, NUMBA_CACHE_DIR=str(empty)),
                            capture_output=True, text=True, check=True)
    assert answer.stdout.strip() == "False"


def test_the_compile_shows_its_progress(capsys):
    from flotilla.jit import COLD_COMPILE_FUNCTIONS
    half = COLD_COMPILE_FUNCTIONS // 2
    bar = _ProgressBar(100.0, enabled=True)
    bar(Progress(0.0, 100.0, 0.0, stage="compiling", compiled_functions=half))
    share = round(100 * half / COLD_COMPILE_FUNCTIONS)
    assert 48 <= share <= 50
    assert f"compiling kernels, once per installation: {share} % ({half} functions)" in bar.bar.desc
    bar(Progress(0.0, 100.0, 0.0, stage="compiling", compiled_functions=10_000))
    assert ": 99 %" in bar.bar.desc                     # more than expected: never 100 % before the end
    bar(Progress(1.0, 100.0, 0.1))
    assert bar.bar.desc == "simulating"
    bar.close()


def test_the_background_compiles_progress_is_read_from_its_log(tmp_path):
    log = tmp_path / "compile.log"
    assert first_run.compiled_so_far(log) == 0                      # not written yet
    log.write_text("".join(f"{first_run.PROGRESS_LINE}{n}\n" for n in range(1, 200)) + "numba says something\n")
    assert first_run.compiled_so_far(log) == 199
