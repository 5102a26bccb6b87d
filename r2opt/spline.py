r"""The clamped cubic spline through samples, compiled: the coefficient table of
:meth:`r2opt.Trajectory.from_samples`.

With knots t_0 < … < t_{N−1}, values y_j, steps h_j = t_{j+1} − t_j and chord slopes
m_j = (y_{j+1} − y_j)/h_j, the knot slopes s_j solve (s_0 = s_{N−1} = 0, clamped)::

    h_j s_{j−1} + 2 (h_{j−1} + h_j) s_j + h_{j−1} s_{j+1} = 3 (h_j m_{j−1} + h_{j−1} m_j),   0 < j < N−1

(a diagonally dominant tridiagonal system, solved by the Thomas algorithm), and piece j is
y_j + s_j τ + c_1 τ² + c_0 τ³ with τ = t − t_j, c_0 = (s_j + s_{j+1} − 2 m_j)/h_j² and
c_1 = (m_j − s_j)/h_j − (s_j + s_{j+1} − 2 m_j)/h_j: the formulas of
:class:`scipy.interpolate.CubicSpline` with ``bc_type="clamped"``, equal to it to round-off (tested)
at a few µs instead of about 0.4 ms per spline.
"""

from __future__ import annotations

import numba as nb
import numpy as np

__all__ = ["clamped_spline", "clamped_coefficients"]


@nb.njit(cache=True)
def clamped_coefficients(t, y, c):
    """Fill ``c`` (4, n−1, 2) with the coefficients of the clamped spline (zero end slopes) through (t, y), as scipy.

    The compiled core of :func:`clamped_spline`, callable from numba code (no checks, no allocation of ``c``).
    """
    n = t.shape[0]
    dx = np.empty(n - 1)
    for i in range(n - 1):
        dx[i] = t[i + 1] - t[i]
    for j in range(2):
        slope = np.empty(n - 1)
        for i in range(n - 1):
            slope[i] = (y[i + 1, j] - y[i, j]) / dx[i]
        s = np.zeros(n)
        if n > 2:  # interior slopes: dx_i s_{i-1} + 2(dx_{i-1} + dx_i) s_i + dx_{i-1} s_{i+1} = rhs_i
            m = n - 2
            cp = np.empty(m)
            dp = np.empty(m)
            for r in range(m):
                i = r + 1
                a = dx[i]
                b = 2.0 * (dx[i - 1] + dx[i])
                cc = dx[i - 1]
                d = 3.0 * (dx[i] * slope[i - 1] + dx[i - 1] * slope[i])
                if r == 0:
                    cp[r] = cc / b
                    dp[r] = d / b
                else:
                    den = b - a * cp[r - 1]
                    cp[r] = cc / den
                    dp[r] = (d - a * dp[r - 1]) / den
            s[m] = dp[m - 1]
            for r in range(m - 2, -1, -1):
                s[r + 1] = dp[r] - cp[r] * s[r + 2]
        for i in range(n - 1):
            tt = (s[i] + s[i + 1] - 2.0 * slope[i]) / dx[i]
            c[0, i, j] = tt / dx[i]
            c[1, i, j] = (slope[i] - s[i]) / dx[i] - tt
            c[2, i, j] = s[i]
            c[3, i, j] = y[i, j]


def clamped_spline(t: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Coefficient table c (4, N−1, 2) of the clamped cubic spline through (t_j, q_j), q̇ = 0 at both ends.

    The :class:`scipy.interpolate.PPoly` layout (highest power first, local time t − t_j); equal
    to ``CubicSpline(t, q, bc_type="clamped").c`` to round-off. Needs N ≥ 2 strictly increasing t.
    """
    t = np.ascontiguousarray(t, dtype=float)
    q = np.ascontiguousarray(q, dtype=float)
    if t.ndim != 1 or q.shape != (len(t), 2) or len(t) < 2:
        raise ValueError(f"clamped_spline needs t (N,) and q (N, 2) with N >= 2, got {t.shape}, {q.shape}")
    c = np.empty((4, len(t) - 1, 2))
    clamped_coefficients(t, q, c)
    return c
