"""Static equilibrium of a compiled model and its linearised stiffness (``flotilla equilibrium``)."""

from .equilibrium import Equilibrium, StaticForces, find_equilibrium, start_from_equilibrium, stiffness_matrices
from .start import apply_start

__all__ = ["apply_start", "Equilibrium", "StaticForces", "find_equilibrium", "start_from_equilibrium", "stiffness_matrices"]
