"""``simulation.start_from``: the one function that applies it, for whoever starts from a
model (the engines, the frequency domain, the ``equilibrium`` command).

``model.compile.compile_case`` returns the model at rest (its initial state as the case gives
it); :func:`apply_start` returns it unchanged for ``start_from: rest`` and, for ``start_from:
equilibrium``, a copy whose initial state is the static equilibrium (``statics.equilibrium``)
plus the bodies' ``initial_conditions.displacement``, with the equilibrium in
``model.equilibrium``. Applying it twice changes nothing.
"""

from __future__ import annotations

from ..errors import CaseFileError, FlotillaError


def apply_start(model):
    """``model`` (a ``model.model.Model``) as its run starts (module docstring)."""
    if model.settings.start_from != "equilibrium" or model.equilibrium is not None:
        return model
    from .equilibrium import start_from_equilibrium
    try:
        return start_from_equilibrium(model, model.start_offset)
    except FlotillaError as exc:
        raise CaseFileError("simulation.start_from", f"equilibrium: {exc}", show_value=False) from None
