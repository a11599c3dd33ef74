"""Where the tests find the shared data (real WAMIT outputs): ``shared/data`` beside the
repository (as laid out for CI), else the workplace's ``/work/shared/data``. Under CI
(``CI=true``) missing data fail the test instead of skipping it."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[2]
CANDIDATES = (REPOSITORY.parent / "shared" / "data", Path("/work/shared/data"))
RUN_FOLDER_VARIABLE = "FLOTILLA_TEST_RUN_FOLDER"
"""Environment variable naming the test run's temporary folder (set by ``tests/conftest.py``)."""


def under_ci() -> bool:
    """True when the suite runs under continuous integration (``CI=true``)."""
    return os.environ.get("CI", "").lower() == "true"


def shared_data(*parts: str) -> Path:
    """Path of a file or folder of the shared data; skip (fail under CI) when absent."""
    for root in CANDIDATES:
        path = root.joinpath(*parts)
        if path.exists() or Path(str(path) + ".1").exists():
            return path
    message = f"shared data {'/'.join(parts)} not found in {[str(c) for c in CANDIDATES]}"
    if under_ci():
        pytest.fail(message)
    pytest.skip(message)


def find_shared(*parts: str) -> Path:
    """The shared-data path (first candidate that exists, else the CI location)."""
    for root in CANDIDATES:
        path = root.joinpath(*parts)
        if path.exists() or Path(str(path) + ".1").exists() or Path(str(path) + ".out").exists():
            return path
    return CANDIDATES[0].joinpath(*parts)


def needs(path: Path, suffix: str = "", what: str = "shared data"):
    """A mark skipping a test whose data file ``path + suffix`` is missing, except under CI,
    where the test runs (and fails on the missing file)."""
    if Path(str(path) + suffix).exists() or under_ci():
        return pytest.mark.usefixtures()
    return pytest.mark.skip(reason=f"{what} not available at {path}{suffix}")


def optional_module(name: str):
    """Import the optional package ``name`` (one of the ``test`` extras of pyproject.toml); skip
    the calling test or module when it is not installed, except under CI, where the ImportError
    fails it (CI installs the extras, so a missing one is a broken set-up)."""
    if under_ci():
        import importlib
        return importlib.import_module(name)
    return pytest.importorskip(name)
