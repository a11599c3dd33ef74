"""Flotilla's on-disk cache: one root for every cached computation.

``$FLOTILLA_CACHE`` if set (an empty value turns caching off), else ``~/.cache/flotilla``.
Sub-folders: ``bem/`` (Capytaine databases, ``flotilla.hydro.bem``), ``state_space/`` (fitted
radiation realisations, ``flotilla.radiation.state_space``). Entries are named by a hash of
every input, so a stale entry is never read; deleting the folder is always safe.
"""

from __future__ import annotations

import os
from pathlib import Path


def cache_root() -> Path | None:
    """The cache root, or None when caching is turned off (``FLOTILLA_CACHE=``)."""
    value = os.environ.get("FLOTILLA_CACHE")
    if value is None:
        return Path.home() / ".cache" / "flotilla"
    return Path(value).expanduser() if value else None


def cache_folder(name: str) -> Path | None:
    """The sub-folder ``name`` of the cache root (not created), or None when caching is off."""
    root = cache_root()
    return None if root is None else root / name
