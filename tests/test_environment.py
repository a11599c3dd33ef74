"""The environment that ``tests/conftest.py`` gives each run: its own empty flotilla cache and,
under CI, its own empty numba cache, set before numba was imported."""

import os
from pathlib import Path

from support.paths import RUN_FOLDER_VARIABLE, under_ci


def _run_folder() -> Path:
    folder = Path(os.environ[RUN_FOLDER_VARIABLE])
    assert folder.is_dir()
    return folder


def test_flotilla_cache_is_the_runs_own():
    from flotilla.cache import cache_root
    if os.environ.get("FLOTILLA_TEST_CACHE") and not under_ci():
        assert cache_root() == Path(os.environ["FLOTILLA_TEST_CACHE"]).resolve()
    else:
        assert cache_root() == _run_folder() / "flotilla-cache"


def test_numba_cache_is_the_runs_own_under_ci():
    import numba
    if under_ci():
        assert Path(numba.config.CACHE_DIR) == _run_folder() / "numba-cache"
    else:
        assert os.environ.get("NUMBA_CACHE_DIR", "") == numba.config.CACHE_DIR
