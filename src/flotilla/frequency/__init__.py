"""Frequency-domain solution of the linearised model: RAOs, natural frequencies, free decay."""

from .linear import (LinearSystem, free_decay, mooring_stiffness, natural_frequencies,
                     response_amplitude_operators, stiffness_matrix)

__all__ = ["LinearSystem", "free_decay", "mooring_stiffness", "natural_frequencies",
           "response_amplitude_operators", "stiffness_matrix"]
