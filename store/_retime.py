r"""Per-interval time scaling of the smoothed reconstruction: the loop, compiled.

The smoothed reconstruction is the clamped cubic spline through K knot configurations q_0 … q_{K−1}
at times t_0 = 0 < t_1 < … (:mod:`store.reconstruct`). One uniform factor k (the smallest that makes the whole motion feasible)
slows the whole motion down by its worst point; on the default arm the worst point is often one
instant where link 2 is near horizontal (0.1 Nm above gravity at joint 2), and everything else is
then needlessly slow. Here every knot interval j gets its own duration h_j:

1. start from the uniform answer, h_j = k·s (s the unscaled knot step), which is feasible;
2. for the spline through (t(h), q): per interval the bound u_j of :func:`r2opt.dense_fast.piece_bounds`
   (the interval run u_j^(−1/2) times slower alone would meet the limits there), on a coarse grid of
   ``points`` instants (the final answer is checked at the full dense step);
3. the whole curve run u_min^(−1/2) times slower (u_min = min_j u_j) meets every limit at every
   dense point (τ_k = G + (τ − G)/k², exact): a candidate, kept if it is the shortest so far and the
   spline stays inside the joint range (|q| ≤ π − 10⁻⁶ at 64 fixed fractions of every interval, the
   test of :func:`store.reconstruct.smooth_curve`);
4. h_j ← h_j · clip(u_j, 10⁻⁴, 4)^(−1/4) — a damped step of each interval towards its own limit —
   and repeat from 2, ``iterations`` times.

The intervals are coupled through the spline, so this is a heuristic, not an optimum: it only ever
keeps a candidate shorter than the uniform answer, and the caller checks the result densely once
more (:func:`store.reconstruct.retime_knots`). Deterministic: plain arithmetic, no randomness.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from r2opt.dense_fast import piece_bounds
from r2opt.kernel_ops import eval_piece
from r2opt.spline import clamped_coefficients

__all__ = ["retime_loop", "knot_times", "fill_knot_times"]

_RANGE_POINTS = 64
_RANGE_MARGIN = 1e-6


@nb.njit(cache=True, error_model="numpy")
def fill_knot_times(step, factors, out):
    """out[0] = 0, out[j+1] = out[j] + factors_j · step: the knot times of per-interval factors (the one
    rule of build and query; in place, so a query allocates nothing for it)."""
    out[0] = 0.0
    for j in range(factors.shape[0]):
        out[j + 1] = out[j] + factors[j] * step


@nb.njit(cache=True, error_model="numpy")
def knot_times(step, factors):
    """:func:`fill_knot_times` into a new array (K,)."""
    t = np.empty(factors.shape[0] + 1)
    fill_knot_times(step, factors, t)
    return t


@nb.njit(cache=True, error_model="numpy")
def _in_range(x, c):
    v = np.empty(6)
    lim = np.pi - _RANGE_MARGIN
    for j in range(x.shape[0] - 1):
        h = x[j + 1] - x[j]
        for r in range(_RANGE_POINTS + 1):
            eval_piece(c, j, h * (r / _RANGE_POINTS), v)
            if abs(v[0]) > lim or abs(v[1]) > lim:
                return False
    return True


@nb.njit(cache=True, error_model="numpy")
def retime_loop(q, step, k0, prm, points, margin, iterations):
    """Per-interval factors f (K−1,) of the shortest candidate found (module docstring), f_j = h_j / step.

    The bounds are taken at ``points`` instants of each candidate (a coarse check: the caller checks
    the result at the full dense step).
    """
    K = q.shape[0]
    h = np.full(K - 1, k0 * step)
    best = h.copy()
    best_T = h.sum()
    c = np.empty((4, K - 1, 2))
    t = np.empty(K)
    for _ in range(iterations):
        fill_knot_times(1.0, h, t)
        clamped_coefficients(t, q, c)
        u = piece_bounds(t, c, prm, t[K - 1] / points, margin)
        umin = np.inf
        for j in range(K - 1):
            umin = min(umin, u[j])
        if umin <= 0.0:  # gravity alone breaks a limit: nothing to gain
            break
        if umin < np.inf and _in_range(t, c):
            kg = 1.0 / math.sqrt(umin)
            T = h.sum() * kg
            if T < best_T:
                best_T = T
                for j in range(K - 1):
                    best[j] = h[j] * kg
        for j in range(K - 1):
            uj = min(max(u[j], 1e-4), 4.0)
            h[j] *= uj**-0.25
    return best / step
