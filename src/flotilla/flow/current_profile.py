"""The current's speed against depth: ``U(z) = U_surface * factor(z)``.

The profile is a table of rows ``[z, factor]`` (z [m] <= 0, ordered in z), interpolated linearly
and held constant above its first and below its last row; no table means a uniform current
(factor 1 at every depth).
"""

from __future__ import annotations

import numpy as np


def profile_factor(profile, z) -> np.ndarray:
    """The factor at heights ``z`` [m] (array-like) of ``profile`` (rows [z, factor], or None)."""
    z = np.asarray(z, dtype=float)
    if profile is None or len(profile) == 0:
        return np.ones(z.shape)
    rows = np.array(profile, dtype=float)
    order = np.argsort(rows[:, 0])
    return np.interp(z, rows[order, 0], rows[order, 1])
