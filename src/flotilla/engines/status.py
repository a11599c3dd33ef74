"""One table of what a run's stop means, for both engines (as scipy's ``solve_ivp`` keeps one
``MESSAGES`` table): the compiled stepping loop returns these codes
(``dynamics.stepping``), the reference engine's own checks use the same ones.
"""

from __future__ import annotations

from ..dynamics.stepping import (CAPSIZED, FINISHED, LINE_FAILED, MOORDYN_FAILED, NOT_FINITE, RUNNING,
                                 STEP_TOO_SMALL, TOO_MANY_STEPS)
from ..dynamics.tilt import tilt_message

MESSAGES: dict[int, str] = {
    RUNNING: "the run stopped at the end of a chunk",
    FINISHED: "the run reached the end of the simulation",
    STEP_TOO_SMALL: ("the step size fell below min_step = {min_step:.3g} s (the solution may be singular, "
                     "discontinuous or unstable)"),
    NOT_FINITE: "the state is no longer finite (numerical instability)",
    CAPSIZED: "{tilt}",
    TOO_MANY_STEPS: "the maximum number of steps ({max_steps}) was reached",
    LINE_FAILED: "a mooring line could not be solved",
    MOORDYN_FAILED: "a call to MoorDyn failed",
}
"""Message of each status code; ``{min_step}``, ``{max_steps}`` and ``{tilt}`` are filled by
:func:`message`."""


def message(status: int, *, min_step: float = 0.0, max_steps: int = 0, rotation=None) -> str:
    """The message of ``status`` (``rotation`` (3, 3): the capsized body's, for its angles)."""
    if status not in MESSAGES:
        return f"the integrator stopped with status {status}"
    return MESSAGES[status].format(min_step=min_step, max_steps=max_steps, tilt=tilt_message(rotation))
