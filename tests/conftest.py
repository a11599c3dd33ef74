"""Environment of the whole test suite, set before any test module imports flotilla or numba.

pytest imports this file (the suite's root conftest) before it collects a test module, and
pytest-xdist starts its workers later still (at the session's start), as children that inherit
the controller's environment. So the controller sets, once per run:

- ``FLOTILLA_CACHE``: a fresh, empty folder, so no run reads a state-space fit or BEM result left
  by an earlier run or by another checkout (results must come from the code under test). The
  workers of one run share it, so tests that share a fit between themselves (the triple cuboid's,
  see ``tests/validation/test_state_space_radiation.py``) still fit it once per worker at most.
  For development only, ``FLOTILLA_TEST_CACHE=<folder>`` keeps a cache across runs instead; it
  is ignored under CI.
- under CI (``CI=true``), ``NUMBA_CACHE_DIR``: another fresh, empty folder, so every compiled
  kernel is compiled cold in CI (numba hides an allocation below a function compiled without
  reference counting when it finds that callee in its cache).
  ``tests/validation/test_compiled_kinds.py`` runs one case of every kernel kind through the
  compiled engine and, under CI, checks that numba wrote its cache into this folder.

Both folders live in one temporary folder that the controller removes when the run ends.

- ``FLOTILLA_FIRST_RUN=wait``: a ``flotilla run`` that a test starts on a cold numba cache
  compiles the kernels in the foreground (``flotilla.engines.first_run``), instead of going on the
  reference engine beside a background compile that would outlive the test;
  ``tests/cli/test_first_run.py`` sets it back where it tests that path.
"""

from __future__ import annotations

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

from support.paths import RUN_FOLDER_VARIABLE, under_ci


def _prepare_run_folder() -> Path | None:
    """Create the run's folders and set the environment (controller, or a run without xdist);
    None in an xdist worker, which inherited the controller's environment."""
    if os.environ.get("PYTEST_XDIST_WORKER"):
        return None
    folder = Path(tempfile.mkdtemp(prefix="flotilla-test-run-"))
    os.environ[RUN_FOLDER_VARIABLE] = str(folder)
    os.environ["FLOTILLA_FIRST_RUN"] = "wait"
    kept = os.environ.get("FLOTILLA_TEST_CACHE", "")
    if kept and not under_ci():
        Path(kept).mkdir(parents=True, exist_ok=True)
        os.environ["FLOTILLA_CACHE"] = str(Path(kept).resolve())
    else:
        cache = folder / "flotilla-cache"
        cache.mkdir()
        os.environ["FLOTILLA_CACHE"] = str(cache)
    if under_ci():
        if "numba" in sys.modules:
            shutil.rmtree(folder, ignore_errors=True)
            raise pytest.UsageError("numba was imported before tests/conftest.py could set "
                                    "NUMBA_CACHE_DIR (a plugin imports it?): the compiled kernels "
                                    "would not be compiled from an empty cache")
        numba_cache = folder / "numba-cache"
        numba_cache.mkdir()
        os.environ["NUMBA_CACHE_DIR"] = str(numba_cache)
    return folder


_RUN_FOLDER = _prepare_run_folder()


FIRST = ("tests/validation/test_state_space_radiation.py::test_triple_cuboid_realisation_is_stable_passive_and_within_target",)
"""Tests moved to the front of the run: the triple cuboid's state-space fit (minutes of one core,
no compiled kernel), so that one worker fits while the other compiles the kernels, instead of
waiting for that compile's lock (``flotilla.jit.compiling``)."""


def pytest_collection_modifyitems(config, items) -> None:
    """Put :data:`FIRST` first (the same order in every xdist worker)."""
    items.sort(key=lambda item: not item.nodeid.startswith(FIRST))


def pytest_report_header(config) -> list[str]:
    lines = [f"FLOTILLA_CACHE={os.environ.get('FLOTILLA_CACHE')}"]
    if under_ci():
        lines.append(f"NUMBA_CACHE_DIR={os.environ.get('NUMBA_CACHE_DIR')}")
    return lines


def pytest_unconfigure(config) -> None:
    """Remove the run's temporary folder (in the process that created it)."""
    if _RUN_FOLDER is not None:
        shutil.rmtree(_RUN_FOLDER, ignore_errors=True)
