"""One cache root for every cached computation (flotilla.cache)."""

from pathlib import Path

from flotilla.cache import cache_folder, cache_root
from flotilla.hydro.bem import default_cache_dir


def test_cache_root_from_the_environment(monkeypatch, tmp_path):
    monkeypatch.delenv("FLOTILLA_CACHE", raising=False)
    assert cache_root() == Path.home() / ".cache" / "flotilla"
    monkeypatch.setenv("FLOTILLA_CACHE", str(tmp_path))
    assert cache_folder("state_space") == tmp_path / "state_space"
    assert default_cache_dir() == tmp_path / "bem"
    monkeypatch.setenv("FLOTILLA_CACHE", "")
    assert cache_root() is None and cache_folder("bem") is None and default_cache_dir() is None
