"""The tilt rule of both engines: a floating body whose roll or pitch exceeds :data:`MAX_TILT`
has capsized or gone unstable (linear hydrostatics no longer apply), so the run stops.

Watched are the bodies with hydrostatic stiffness that are not fixed structures (a body welded
to the earth, ``constraints.joints.JointModel.fixed_bodies``, holds any tilt it is given):
:func:`watched_bodies`. :func:`exceeds_tilt` is compiled and used by the reference engine too,
:func:`tilt_message` words the failure for both.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..conventions import euler_angles

MAX_TILT = float(np.radians(60.0))
"""[rad] largest roll or pitch of a watched body."""


def watched_bodies(model) -> np.ndarray:
    """(B,) bool: the bodies of ``model`` (a ``model.model.Model``) whose tilt is checked."""
    watched = np.array([bool(np.any(k)) for k in model.hydrostatics.stiffness], dtype=np.bool_).reshape(-1)
    for body in model.joints.fixed_bodies:
        watched[body] = False
    return np.ascontiguousarray(watched)


@njit(cache=True)
def exceeds_tilt(rotation):
    """True if the roll or pitch of the rotation matrix (3, 3) exceeds :data:`MAX_TILT`."""
    roll, pitch, _ = euler_angles(rotation)
    return abs(roll) > MAX_TILT or abs(pitch) > MAX_TILT


def tilt_message(rotation: np.ndarray | None = None) -> str:
    """The words of a capsize failure (with the angles of ``rotation`` (3, 3) when given)."""
    limit = f"{np.degrees(MAX_TILT):.0f} deg"
    if rotation is None:
        return (f"roll or pitch exceeds {limit}: the body capsized or the motion went unstable "
                "(linear hydrostatics no longer apply)")
    roll, pitch, _ = euler_angles(np.ascontiguousarray(rotation, dtype=float))
    return (f"roll {np.degrees(roll):.1f} deg, pitch {np.degrees(pitch):.1f} deg exceed {limit}: the body capsized "
            "or the motion went unstable (linear hydrostatics no longer apply)")
