"""The first run on a machine whose numba cache lacks the compiled engine's kernels.

Compiling the kernels takes minutes, once per installation (and again after an upgrade of
flotilla or numba); every later run loads them in about a second. A ``flotilla run`` that finds
them missing does not make the user wait for that compile:

1. it starts ``flotilla compile`` in a background process of its own session (it keeps going if
   the run ends first or is interrupted, and writes the kernels to numba's cache for every later
   run), unless another process is compiling them already (the machine-wide compile lock,
   :func:`flotilla.jit.compiling`);
2. meanwhile the run goes on the reference engine (numpy: the same equations, integrator and
   results, agreeing with the compiled engine to the integrator's tolerance;
   ``tests/dynamics/test_compiled.py``), so its first simulated seconds come within seconds;
3. if the kernels are ready while the reference run still has more than
   :data:`RESTART_MARGIN` seconds to go (estimated from its pace so far), the reference run is
   dropped and the case runs again from t = 0 on the compiled engine, which then overtakes it.

The engine that produced the results is the results' ``engine`` attribute. ``FLOTILLA_FIRST_RUN
=wait`` in the environment keeps the former behaviour: compile in the foreground, then run on the
compiled engine (progress shown meanwhile). Only the command line does this; ``simulate`` from
Python always runs the engine it is given.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from ..errors import KernelsReady
from . import choose
from .common import Progress

ENVIRONMENT_VARIABLE = "FLOTILLA_FIRST_RUN"
"""``background`` (the default: the behaviour of the module docstring) or ``wait``."""

RESTART_MARGIN = 10.0
"""Wall time [s] the reference run must still have to go, when the kernels are ready, for the run
to restart on the compiled engine."""

CHECK_INTERVAL = 0.5
"""Wall time [s] between two looks at whether the background compile has finished."""

LOG_NAME = "flotilla-background-compile.log"
"""The background compile's output, in the temporary folder."""


def wanted(model, engine: str = "auto") -> bool:
    """True if a command-line run of ``model`` with ``engine`` should go on the reference engine
    while the kernels compile: the engine would be the compiled one, its kernels are not in
    numba's cache, and the environment does not say ``wait``."""
    if os.environ.get(ENVIRONMENT_VARIABLE, "background").strip().lower() == "wait":
        return False
    if engine != "auto" or choose(model, engine) != "compiled":
        return False
    from ..jit import kernels_cached
    from .compiled import ENTRY_KERNELS
    return not kernels_cached(*ENTRY_KERNELS)


def log_path() -> Path:
    """Where the background compile writes its output."""
    return Path(tempfile.gettempdir()) / LOG_NAME


def start_compile() -> subprocess.Popen | None:
    """Start ``flotilla compile`` in a background process (its own session, output to
    :func:`log_path`); None if another process is compiling the kernels already."""
    from ..jit import compile_in_progress
    from .compiled import ENTRY_KERNELS
    if compile_in_progress(*ENTRY_KERNELS):
        return None
    with open(log_path(), "w") as log:
        process = subprocess.Popen([sys.executable, "-m", "flotilla.cli", "compile"], stdin=subprocess.DEVNULL,
                                   stdout=log, stderr=subprocess.STDOUT, start_new_session=True)
    _STARTED.append(process)
    return process


_STARTED: list[subprocess.Popen] = []
"""The background compiles this process started, held to its end (the process is not waited
for: it outlives a run that ends first)."""


PROGRESS_LINE = "compiled functions: "
"""The start of the lines ``flotilla compile`` writes to its log, without a terminal, as numba
compiles (the count follows)."""


def compiled_so_far(log: Path) -> int:
    """The last count of compiled functions in the background compile's log (0 if none)."""
    try:
        with open(log, "rb") as handle:
            handle.seek(0, os.SEEK_END)
            handle.seek(max(0, handle.tell() - 256))
            tail = handle.read().decode("utf-8", "replace")
    except OSError:
        return 0
    counts = [line[len(PROGRESS_LINE):] for line in tail.splitlines() if line.startswith(PROGRESS_LINE)]
    return int(counts[-1]) if counts and counts[-1].strip().isdigit() else 0


@dataclass
class CompileWatch:
    """Whether the kernels compiled in the background are ready: the background process (None
    if another process compiles them) has exited and the cache holds them."""

    process: subprocess.Popen | None
    last_check: float = field(default=0.0)
    ready: bool = False
    compiled_functions: int = 0
    """How many functions the background compile reports compiled so far (its log)."""

    def check(self) -> bool:
        """True once the kernels are ready (looked at every :data:`CHECK_INTERVAL` seconds)."""
        if self.ready:
            return True
        now = time.perf_counter()
        if now - self.last_check < CHECK_INTERVAL:
            return False
        self.last_check = now
        if self.process is not None and self.process.poll() is None:
            self.compiled_functions = compiled_so_far(log_path())
            return False
        self.ready = self._cached()
        return self.ready

    def failed(self) -> bool:
        """True if the background process has exited with an error."""
        return self.process is not None and self.process.poll() not in (None, 0)

    def _cached(self) -> bool:
        from ..jit import compile_in_progress, kernels_cached
        from .compiled import ENTRY_KERNELS
        return not compile_in_progress(*ENTRY_KERNELS) and kernels_cached(*ENTRY_KERNELS)


def run_while_compiling(model, watch: CompileWatch, run: Callable[[str, Callable[[Progress], None]], object],
                        progress: Callable[[Progress], None] | None = None, note: Callable[[str], None] = print):
    """The results of ``model``: ``run(engine, progress)`` on the reference engine, or, if
    ``watch`` says the kernels are ready while the reference run has more than
    :data:`RESTART_MARGIN` seconds to go, on the compiled engine from the start. ``run`` must
    leave nothing behind when :class:`KernelsReady` interrupts it (the command line discards the
    results file it was streaming). ``note`` receives the messages for the user."""
    started = time.perf_counter()

    def reference_progress(p: Progress) -> None:
        if progress is not None:
            progress(p)
        if p.stage != "simulating" or p.time <= 0.0 or not watch.check():
            return
        elapsed = time.perf_counter() - started
        remaining = elapsed * (p.duration - p.time) / p.time
        if remaining > RESTART_MARGIN:
            raise KernelsReady

    try:
        return run("reference", reference_progress)
    except KernelsReady:
        note("flotilla: the compiled kernels are ready: the run starts again on the compiled engine")
        return run("compiled", progress)


__all__ = ["CompileWatch", "KernelsReady", "RESTART_MARGIN", "log_path", "run_while_compiling", "start_compile",
           "wanted"]
