"""Static equilibrium of a compiled model and its linearised stiffness (``flotilla equilibrium``)."""

from .equilibrium import Equilibrium, StaticForces, find_equilibrium, start_from_equilibrium, stiffness_matrices

__all__ = ["Equilibrium", "StaticForces", "find_equilibrium", "start_from_equilibrium", "stiffness_matrices"]
