"""Compiled building blocks of r2opt's kernels, for any numba code that needs them.

* :func:`torque` — eq. (9) compiled from its one source, :func:`r2opt.dynamics.torque_from_trig`;
* :func:`sincos` — a branch-free (vectorisable) sin/cos;
* :func:`trig` — the trigonometric arguments of :func:`torque` at a configuration;
* :func:`spline_point` — q, q̇, q̈ at one point of a clamped-spline interval from its knots and moments;
* :func:`eval_piece` — q, q', q'' of one piece of a piecewise polynomial's coefficient table.

Each is ``inline="always"``: a caller compiles it into its own loop. The packed parameter vector
the kernels take is :mod:`r2opt.kernel_params`.
"""

from __future__ import annotations

import math

import numba as nb

from .dynamics import torque_from_trig

__all__ = ["sincos", "trig", "torque", "spline_point", "eval_piece"]

#: eq. (9) compiled from the one source, :func:`r2opt.dynamics.torque_from_trig`
torque = nb.njit(inline="always")(torque_from_trig)

# Cody–Waite split of π/2 (fdlibm) and the fdlibm kernel polynomials on [−π/4, π/4]
_TWO_OVER_PI = 6.36619772367581382433e-01
_PIO2_1 = 1.57079632673412561417e00
_PIO2_1T = 6.07710050650619224932e-11
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


@nb.njit(inline="always")
def sincos(x):
    """(sin x, cos x) for moderate |x| (≲ 1e5), branch-free so that loops over it vectorise."""
    k = math.floor(x * _TWO_OVER_PI + 0.5)
    r = (x - k * _PIO2_1) - k * _PIO2_1T
    z = r * r
    sr = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    cr = 1.0 - 0.5 * z + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6)))))
    kq = k - 4.0 * math.floor(k * 0.25)  # quadrant 0 … 3
    odd = (kq == 1.0) | (kq == 3.0)
    a = cr if odd else sr
    b = sr if odd else cr
    s = a if kq < 2.0 else -a
    c = b if (kq == 0.0) | (kq == 3.0) else -b
    return s, c


@nb.njit(inline="always")
def trig(q1, q2):
    """(cos q1, cos(q1 + q2), sin q2, cos q2): the arguments of :func:`torque` at the configuration (q1, q2)."""
    s1, c1 = sincos(q1)
    s2, c2 = sincos(q2)
    return c1, c1 * c2 - s1 * s2, s2, c2


@nb.njit(inline="always")
def spline_point(u, th, qa, qb, da, db, Qa1, Qa2, Qb1, Qb2, Ma1, Ma2, Mb1, Mb2, iv):
    """(q1, q2, q̇1, q̇2, q̈1, q̈2) at one point θ of a clamped-spline interval (:mod:`r2opt.kernel`'s formulas).

    ``u, th, qa, qb, da, db`` are the point's weights (1−θ, θ, ((1−θ)³−(1−θ))/6, (θ³−θ)/6,
    −(3(1−θ)²−1)/6, (3θ²−1)/6), Q and M the interval's knot values and moments per joint, iv = 1/Δt.
    """
    q1 = u * Qa1 + th * Qb1 + qa * Ma1 + qb * Mb1
    q2 = u * Qa2 + th * Qb2 + qa * Ma2 + qb * Mb2
    qd1 = ((Qb1 - Qa1) + da * Ma1 + db * Mb1) * iv
    qd2 = ((Qb2 - Qa2) + da * Ma2 + db * Mb2) * iv
    qdd1 = (u * Ma1 + th * Mb1) * (iv * iv)
    qdd2 = (u * Ma2 + th * Mb2) * (iv * iv)
    return q1, q2, qd1, qd2, qdd1, qdd2


@nb.njit(cache=True, inline="always", error_model="numpy")
def eval_piece(c, i, tau, out):
    """q, q', q'' of piece i at local time tau into out (6,): Horner on the coefficient table.

    ``c`` is a :class:`scipy.interpolate.PPoly` coefficient table (k, pieces, 2), highest power
    first: q(τ) = Σ_r c[r, i] τ^(k−1−r); out = (q1, q2, q1', q2', q1'', q2'').
    """
    k = c.shape[0]
    if k == 4:  # cubic pieces (splines, collocation): the common case, unrolled
        for j in range(2):
            a0 = c[0, i, j]
            a1 = c[1, i, j]
            a2 = c[2, i, j]
            out[j] = ((a0 * tau + a1) * tau + a2) * tau + c[3, i, j]
            out[2 + j] = (3.0 * a0 * tau + 2.0 * a1) * tau + a2
            out[4 + j] = 6.0 * a0 * tau + 2.0 * a1
        return
    for j in range(2):
        p0 = 0.0
        p1 = 0.0
        p2 = 0.0
        for r in range(k):
            a = c[r, i, j]
            p2 = p2 * tau + p1
            p1 = p1 * tau + p0
            p0 = p0 * tau + a
        out[j] = p0
        out[2 + j] = p1
        out[4 + j] = 2.0 * p2
