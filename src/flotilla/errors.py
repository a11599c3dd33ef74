"""The exception and warning classes of Flotilla, in one place.

Every error caused by a user's input derives from :class:`FlotillaError`; the command-line
interface prints its message (no traceback) and exits non-zero. Programming errors are left
as ordinary Python exceptions. The one exception of another kind, :class:`RunInterrupted`, is a
``KeyboardInterrupt`` that carries a run's results so far (it must not be caught as an error).

Every warning derives from :class:`FlotillaWarning` (a ``UserWarning``), so that
``warnings.simplefilter("error", FlotillaWarning)`` turns all of them into errors. Those that
say a result may be physically doubtful derive from :class:`PhysicsWarning`, one class per kind
of doubt, so that a caller can silence or escalate one kind alone.
"""

from __future__ import annotations


class FlotillaError(Exception):
    """Base class of every error a user can cause or act upon."""


class CaseFileError(FlotillaError):
    """An invalid case file: names the field's path, the value, and what was expected."""

    def __init__(self, path: str, message: str, value: object = None, *, show_value: bool = True):
        self.path = path
        self.value = value
        text = f"{path}: {message}" if path else message
        if show_value and value is not None:
            text += f" (got {value!r})"
        super().__init__(text)


class HydroDataError(FlotillaError):
    """A hydrodynamic database that is missing, unreadable, inconsistent, or too narrow."""


class OutOfRangeError(HydroDataError):
    """A frequency or direction outside the range covered by the hydrodynamic database."""


class BEMError(FlotillaError):
    """A failure of the boundary-element computation (Capytaine)."""


class ModelError(FlotillaError):
    """A case that is valid on its own but cannot be compiled into a consistent model."""


class SimulationError(FlotillaError):
    """A time-domain run that failed numerically: says when, which body, and why."""

    def __init__(self, message: str, *, time: float | None = None, body: str | None = None):
        self.time = time
        self.body = body
        self.reason = message
        self.results = None
        """The results up to the stop (an ``xarray.Dataset`` whose ``status`` attribute says why),
        set by the engine that stopped; None before."""
        parts = []
        if time is not None:
            parts.append(f"at t = {time:.6g} s")
        if body is not None:
            parts.append(f"body '{body}'")
        prefix = ("Simulation stopped " + ", ".join(parts) + ": ") if parts else "Simulation stopped: "
        super().__init__(prefix + message)


class RunInterrupted(KeyboardInterrupt):
    """A run interrupted by Ctrl-C (SIGINT) or, under ``flotilla run``, SIGTERM: still a
    ``KeyboardInterrupt`` (so it stops whoever does not catch it), holding the ``results`` up to
    ``time`` [s] (an ``xarray.Dataset`` with ``status: interrupted``)."""

    def __init__(self, time: float, results=None):
        self.time = time
        self.results = results
        super().__init__(f"run interrupted at t = {time:.6g} s")


class KernelsReady(FlotillaError):
    """Raised by ``flotilla run``'s progress callback in a reference run made while the compiled
    kernels compile in the background (``engines.first_run``): they are ready, and the run starts
    again on the compiled engine. Not an error: the command line catches it."""


class IntegrationError(FlotillaError):
    """The integrator could not proceed (step size below the minimum, non-finite state)."""

    def __init__(self, message: str, *, time: float):
        self.time = time
        super().__init__(message)


class LineError(FlotillaError):
    """A mooring line that cannot be solved: it cannot reach its fairlead, the fairlead is
    below the seabed, or the catenary iteration did not converge. Names the line."""

    def __init__(self, message: str, *, line: str | None = None, status: int | None = None):
        self.line = line
        self.status = status
        super().__init__(f"mooring line '{line}': {message}" if line is not None else message)


class LineInputError(LineError, ValueError):
    """Invalid line properties (non-positive length or stiffness, non-finite weight...)."""


class MoorDynError(FlotillaError):
    """MoorDyn could not read its input file, initialise, or advance: names the file and the
    operation, and quotes MoorDyn's own messages when there are any."""


# -- warnings ---------------------------------------------------------------------------------

class FlotillaWarning(UserWarning):
    """Base class of every warning Flotilla issues."""


class PhysicsWarning(FlotillaWarning):
    """The results may be physically doubtful; base class of the kinds below."""


class HydroDataWarning(PhysicsWarning):
    """A hydrodynamic database lacks or contradicts some data (a missing file or field, periods
    in one file only, a value that differs between files) and a stated assumption takes its
    place (zero coefficients, deep water, the reference point at the origin...)."""


class RadiationWarning(PhysicsWarning):
    """The radiation model is of doubtful accuracy: kernels that do not rebuild B(w) within the
    tolerance at their cut-off, negative diagonal damping in the database, or an
    infinite-frequency added mass other than the one asked for."""


class MassBalanceWarning(PhysicsWarning):
    """A floating body's mass differs from its displaced mass: it is not in equilibrium at its
    given draft and heaves to another mean position."""


class PlacementWarning(PhysicsWarning):
    """Interacting bodies are not where the BEM computation placed them, so the excitation
    phases and the coupling coefficients belong to other positions."""


class WaveSpectrumWarning(PhysicsWarning):
    """A wave spectrum is truncated to the hydrodynamic database's frequencies and a noticeable
    part of its energy is left out."""


class MooringWarning(PhysicsWarning):
    """A mooring line is modelled otherwise than its input suggests (an anchor above the seabed
    makes a line asked to rest on the seabed a suspended one)."""


class MoorDynInitialConditionWarning(MooringWarning, RuntimeWarning):
    """MoorDyn's static initial condition did not converge: the initial line loads are
    unreliable. Also a ``RuntimeWarning``, the class it was issued as before."""


class LeftOutWarning(FlotillaWarning):
    """A part of the model is left out of an analysis that cannot include it (MoorDyn lines in
    the static equilibrium or the frequency-domain model)."""


class TruncatedResultsWarning(FlotillaWarning):
    """The results hold only part of what happened (more events than the event log holds)."""


class PlausibilityWarning(PhysicsWarning):
    """A magnitude of the case is doubtful against the others (a centre of gravity outside its
    body, a radius of gyration large against its size, outputs of several GB):
    ``model.plausibility``."""
