"""Forward and inverse kinematics, reachability and the Jacobian of the 2R arm.

Equations (q1 from +x, q2 relative to link 1)::

    elbow  e = l1 (cos q1, sin q1)
    tip    p = e + l2 (cos(q1+q2), sin(q1+q2))
    J      = [[-l1 s1 - l2 s12, -l2 s12],
              [ l1 c1 + l2 c12,  l2 c12]]
    IK     c2 = (x² + y² − l1² − l2²) / (2 l1 l2),  q2 = ± arccos c2,
           q1 = atan2(y, x) − atan2(l2 sin q2, l1 + l2 cos q2)

All functions take numpy arrays with any leading batch shape (last axis of length 2); ``forward``
and ``elbow`` also take CasADi symbols.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _backend as B
from .arm import Arm

__all__ = [
    "forward",
    "elbow",
    "jacobian",
    "inverse",
    "reachable",
    "wrap_angle",
    "check_point",
    "as_point",
]

#: relative slack on the workspace radii, so that a point on the boundary is reachable
_REACH_TOL = 1e-12


#: angles within this of −π are put on π by :func:`wrap_angle` (and the planner's compiled twin): the seam of
#: ]−π, π], where two evaluations of one configuration that differ by an ulp (numpy's and the C library's atan2
#: round differently) would otherwise land 2π apart
SEAM = 1e-12


def wrap_angle(a: np.ndarray | float) -> np.ndarray:
    """Map angles into ]−π, π]: ``a − 2π ceil((a − π) / 2π)``.

    The subtraction can round one ulp outside the interval (to π + ulp or to −π); those values, and any within
    :data:`SEAM` of −π, are put on π, the interval's closed end, so that a configuration on the seam has one
    representation whatever rounding computed it.
    """
    a = np.asarray(a, dtype=float)
    r = a - 2.0 * np.pi * np.ceil((a - np.pi) / (2.0 * np.pi))
    return np.where(r <= -np.pi + SEAM, np.pi, np.minimum(r, np.pi))


def elbow(arm: Arm, q: Any) -> Any:
    """Cartesian position of the elbow (tip of link 1), shape ``(..., 2)``."""
    q1, _ = B.split2(q)
    return B.stack2(arm.l1 * B.cos(q1), arm.l1 * B.sin(q1), q)


def forward(arm: Arm, q: Any) -> Any:
    """Cartesian position of the end effector p(q), shape ``(..., 2)``."""
    q1, q2 = B.split2(q)
    q12 = q1 + q2
    x = arm.l1 * B.cos(q1) + arm.l2 * B.cos(q12)
    y = arm.l1 * B.sin(q1) + arm.l2 * B.sin(q12)
    return B.stack2(x, y, q)


def jacobian(arm: Arm, q: np.ndarray) -> np.ndarray:
    """Jacobian ∂p/∂q, shape ``(..., 2, 2)`` (rows x, y; columns q1, q2)."""
    q = np.asarray(q, dtype=float)
    q1, q2 = B.split2(q)
    s1, c1 = np.sin(q1), np.cos(q1)
    s12, c12 = np.sin(q1 + q2), np.cos(q1 + q2)
    j = np.empty(q.shape[:-1] + (2, 2))
    j[..., 0, 0] = -arm.l1 * s1 - arm.l2 * s12
    j[..., 0, 1] = -arm.l2 * s12
    j[..., 1, 0] = arm.l1 * c1 + arm.l2 * c12
    j[..., 1, 1] = arm.l2 * c12
    return j


def reachable(arm: Arm, p: np.ndarray) -> np.ndarray:
    """True where the point lies in the annulus |l1 − l2| ≤ |p| ≤ l1 + l2 (boundary included)."""
    p = np.asarray(p, dtype=float)
    r = np.hypot(p[..., 0], p[..., 1])
    outer = arm.reach * (1.0 + _REACH_TOL)
    inner = arm.inner_reach * (1.0 - _REACH_TOL) - _REACH_TOL
    return np.isfinite(r) & (r <= outer) & (r >= inner)


def check_point(arm: Arm, p: np.ndarray, what: str = "point") -> np.ndarray:
    """Validate Cartesian point(s): finite and reachable, else ``ValueError`` naming the first bad one."""
    p = np.asarray(p, dtype=float)
    if p.shape[-1:] != (2,):
        raise ValueError(f"{what} must have a last axis (x, y) of length 2, got shape {p.shape}")
    flat = p.reshape(-1, 2)
    bad = ~np.isfinite(flat).all(axis=1)
    if bad.any():
        x, y = (float(v) for v in flat[bad.argmax()])
        raise ValueError(f"{what} ({x}, {y}) is not finite (NaN or inf)")
    ok = reachable(arm, flat)
    if not ok.all():
        x, y = flat[(~ok).argmax()]
        raise ValueError(
            f"{what} ({float(x)!r}, {float(y)!r}) is out of reach: |p| = {float(np.hypot(x, y))!r} m, "
            f"the arm reaches {arm.inner_reach:.6g} ≤ |p| ≤ {arm.reach:.6g} m"
        )
    return p


def as_pair(p: Any, what: str = "point", names: str = "two numbers (x, y)") -> tuple[float, float]:
    """Two numbers as two floats; anything else (three of them, text) is a ``ValueError`` saying ``what`` must be
    ``names``."""
    if type(p) is tuple and len(p) == 2 and type(p[0]) is float and type(p[1]) is float:
        return p  # the common case of a real-time query, without a numpy round trip
    if (isinstance(p, (tuple, list)) and any(isinstance(v, (bool, np.bool_)) for v in p)) or (
        isinstance(p, np.ndarray) and p.dtype == bool
    ):
        raise ValueError(f"{what} must be {names}, got booleans: {p!r}")
    try:
        a = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be {names}, got {p!r}") from None
    if a.shape != (2,):
        raise ValueError(f"{what} must be {names}, got shape {a.shape}: {p!r}")
    return float(a[0]), float(a[1])


def as_point(p: Any, what: str = "point") -> tuple[float, float]:
    """One Cartesian point (x, y) as two floats; anything else (three coordinates, text) is a ``ValueError``."""
    return as_pair(p, what)


def inverse(arm: Arm, p: np.ndarray, branch: int = 1) -> np.ndarray:
    """Joint configuration(s) that put the tip at ``p``.

    Parameters
    ----------
    p : array (..., 2)
        Cartesian point(s); each must be finite and reachable (``ValueError`` otherwise).
    branch : {+1, −1}
        Elbow branch: +1 gives q2 ≥ 0 (the default of docs/design.md), −1 gives q2 ≤ 0.

    Returns
    -------
    q : array (..., 2) with both angles in ]−π, π].
    """
    if isinstance(branch, (bool, np.bool_)) or branch not in (1, -1):
        raise ValueError(f"branch must be +1 (q2 >= 0) or -1 (q2 <= 0), got {branch!r}")
    p = check_point(arm, p)
    x, y = p[..., 0], p[..., 1]
    c2 = (x * x + y * y - arm.l1**2 - arm.l2**2) / (2.0 * arm.l1 * arm.l2)
    q2 = branch * np.arccos(np.clip(c2, -1.0, 1.0))
    q1 = np.arctan2(y, x) - np.arctan2(arm.l2 * np.sin(q2), arm.l1 + arm.l2 * np.cos(q2))
    # the folded arm (q2 = ±π) is the same configuration on both branches: report it as +π
    return np.stack([wrap_angle(q1), wrap_angle(q2)], axis=-1)
