r"""Compiled sampling of a cubic joint motion at control instants: q, q̇, q̈ and the feed-forward torque.

A motion is the piecewise cubic of a :class:`scipy.interpolate.PPoly` coefficient table ``c``
(4, n, 2) over breakpoints ``x`` (n + 1,), highest power first. At an instant t (clipped to
[x_0, x_n]) the piece is the last one that starts at or before t (right-continuous, the last piece
at x_n, as PPoly evaluates); with τ = t − x_j and piece coefficients (a, b, s, y) per joint::

    q = ((a τ + b) τ + s) τ + y,   q̇ = (3 a τ + 2 b) τ + s,   q̈ = 6 a τ + 2 b,

and the torque is eq. (9), τ = M(q) q̈ + C(q, q̇) q̇ + G(q), from its one source
(:func:`r2opt.dynamics.torque_from_trig`). A motion of zero duration (all breakpoints 0) is the arm
held at ``c[3, 0]``: q̇ = q̈ = 0 and τ = G(q).

One row of the output holds ``SAMPLE_FIELDS``: t, q1, q2, q̇1, q̇2, q̈1, q̈2, τ1, τ2.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from .kernel_ops import eval_piece, sincos, torque
from .kernel_params import PRM_G, PRM_L1, PRM_L2, PRM_M1, PRM_M2

__all__ = ["SAMPLE_FIELDS", "sample_into", "sample_one"]

#: the columns of a sample row, in order
SAMPLE_FIELDS: tuple[str, ...] = ("t", "q1", "q2", "qd1", "qd2", "qdd1", "qdd2", "tau1", "tau2")


@nb.njit(cache=True, inline="always", error_model="numpy")
def _piece(x, t):
    """(piece index, local time) of instant t, clipped to [x_0, x_n] (bisection)."""
    n = x.shape[0] - 1
    if t <= x[0]:
        return 0, 0.0
    if t >= x[n]:
        return n - 1, x[n] - x[n - 1]
    lo = 0
    hi = n
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if x[mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo, t - x[lo]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _piece_after(x, t, j):
    """:func:`_piece` of instant t, walking forward from piece ``j`` where t lies at or after its start (instants in
    increasing order, as an export asks for them: O(1) a step instead of a bisection); bisection otherwise."""
    n = x.shape[0] - 1
    if j < 0 or t <= x[0] or t >= x[n] or t < x[j]:
        return _piece(x, t)
    while x[j + 1] <= t:
        j += 1
    return j, t - x[j]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _row(x, c, prm, t, v, out, r, j0):
    """Row ``r`` of ``out`` at instant t (its piece searched forward from piece ``j0``, by bisection where ``j0`` < 0);
    returns the piece."""
    j, tau = _piece_after(x, t, j0)
    eval_piece(c, j, tau, v)
    s1, c1 = sincos(v[0])
    s2, c2 = sincos(v[1])
    t1, t2 = torque(
        prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G],
        c1, c1 * c2 - s1 * s2, s2, c2, v[2], v[3], v[4], v[5],
    )  # fmt: skip
    out[r, 0] = t
    for k in range(6):
        out[r, 1 + k] = v[k]
    out[r, 7] = t1
    out[r, 8] = t2
    return j


@nb.njit(cache=True, error_model="numpy")
def sample_into(x, c, prm, t, out):
    """Fill ``out`` (N, 9) with the rows of :data:`SAMPLE_FIELDS` at the instants ``t`` (N,).

    ``x``, ``c``: the motion's breakpoints and cubic coefficient table (module docstring);
    ``prm``: :func:`r2opt.kernel_params.arm_params` (or the whole kernel vector).
    """
    v = np.empty(6)
    j = 0
    for r in range(t.shape[0]):
        j = _row(x, c, prm, t[r], v, out, r, j)


@nb.njit(cache=True, error_model="numpy")
def sample_one(x, c, prm, t):
    """The row of :data:`SAMPLE_FIELDS` at one instant t, as a tuple (t, q1, q2, q̇1, q̇2, q̈1, q̈2, τ1, τ2)."""
    v = np.empty(6)
    out = np.empty((1, 9))
    _row(x, c, prm, t, v, out, 0, -1)
    return (out[0, 0], out[0, 1], out[0, 2], out[0, 3], out[0, 4], out[0, 5], out[0, 6], out[0, 7], out[0, 8])
