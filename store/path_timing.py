r"""Time-optimal timing of a fixed path under the torque limits, compiled (the adapted answer's minimum-time law).

The path is a piecewise cubic q(σ) over σ ∈ [0, σ_end] (an adapted answer's curve, σ its nominal
time). With s = σ / σ_end ∈ [0, 1] and the path speed ṡ, the joint motion is q̇ = q' ṡ and
q̈ = q' s̈ + q'' ṡ² (′ = d/ds), so the torque of eq. (9) is affine in (s̈, ṡ²)::

    τ = a(s) s̈ + b(s) ṡ² + c(s),   a = M q',   b = M q'' + C(q, q') q',   c = G(q),

evaluated from the one formula as a = τ(q, 0, q') − G, b = τ(q, q', q'') − G, c = τ(q, 0, 0).
On a grid s_0 = 0 < … < s_N = 1 (``sub`` equal steps inside each piece of the path, so that no
segment crosses a piece, and :data:`END_REFINE` times as many in the first and the last piece, where
the path's tangent vanishes) with x = ṡ² and a constant s̈ = u_k on segment k (x_{k+1} = x_k + 2 Δ_k u_k),
the limits |τ_i| ≤ τ_i,max (1 − μ) at both ends of every segment are linear in (u_k, x_k) (at s_{k+1}
through x_{k+1} = x_k + 2 Δ_k u_k: TOPP-RA's interpolation scheme, Pham & Pham 2018):

1. backward pass: X_N = 0 (rest at the goal) and X_k the largest x at s_k from which some feasible
   u reaches [0, X_{k+1}] (a two-variable linear program, solved by the bounds on u it implies);
2. forward pass: x_0 = 0 (rest at the start), then the largest feasible u_k each step (greedy),
   which keeps x_{k+1} ≤ X_{k+1};
3. the segment times Δt_k = 2 Δ_k / (ṡ_k + ṡ_{k+1}), and the motion as a piecewise polynomial in t:
   q(σ(t)) with σ = σ_end (s_k + ṡ_k τ + u_k τ² / 2) inside one cubic piece, a polynomial of degree 6.

The limits hold at the grid points; between them the caller checks and, where needed, slows the
whole motion down (:mod:`store.adapt`). :func:`time_path` returns 0 with the motion, or −1 where no
timing exists on the grid (a segment where the path cannot move, for instance gravity at a limit).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from r2opt.kernel_ops import eval_piece, torque, trig
from r2opt.kernel_params import PRM_G, PRM_L1, PRM_L2, PRM_M1, PRM_M2, PRM_TAU1_MAX, PRM_TAU2_MAX

__all__ = ["time_path", "path_duration", "DEGREE"]

#: degree of the timed motion's pieces: a cubic path of a quadratic time law
DEGREE = 6
#: the first and last pieces of the path get this many times the segments of the others
END_REFINE = 4
#: a row that does not bound s̈ (a ≈ 0) counts as met within this fraction of its limit (rounding of the passes)
_ROW_TOL = 1e-9


@nb.njit(cache=True, inline="always", error_model="numpy")
def _abc(prm, q1, q2, d1, d2, e1, e2):
    """(a1, a2, b1, b2, c1, c2) of the module docstring at path point q with q' = d, q'' = e."""
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    c1, c12, s2, c2 = trig(q1, q2)
    g1, g2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, 0.0, 0.0, 0.0, 0.0)
    a1, a2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, 0.0, 0.0, d1, d2)
    b1, b2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, d1, d2, e1, e2)
    return a1 - g1, a2 - g2, b1 - g1, b2 - g2, g1, g2


@nb.njit(cache=True, inline="always", error_model="numpy")
def _rows(A, B, Cc, AE, BE, CE, k, d, lim1, lim2, ra, rb, rc, rl):
    """The four limit rows of segment k in (u, x_k): each joint at s_k, and at s_{k+1} (on the segment's
    own piece: its left limit) where x_{k+1} = x_k + 2 d u (TOPP-RA's interpolation scheme): rows
    ra u + rb x + rc ∈ [−rl, rl]."""
    for i in range(2):
        lim = lim1 if i == 0 else lim2
        ra[i] = A[k, i]
        rb[i] = B[k, i]
        rc[i] = Cc[k, i]
        rl[i] = lim
        ra[2 + i] = AE[k, i] + 2.0 * d * BE[k, i]
        rb[2 + i] = BE[k, i]
        rc[2 + i] = CE[k, i]
        rl[2 + i] = lim


@nb.njit(cache=True, inline="always", error_model="numpy")
def _u_range(ra, rb, rc, rl, x):
    """(lo, hi) of u at x = ṡ² from the rows (lo > hi: none).

    A row with a ≈ 0 (the path's tangent vanishes there: a stationary knot of the Hermite curve) does not bound u;
    its x alone meets it, to :data:`_ROW_TOL` of its limit (the backward pass put x on its bound, and rounding
    may leave it a hair beyond), so it is skipped rather than taken for an empty range.
    """
    lo = -np.inf
    hi = np.inf
    for i in range(ra.shape[0]):
        a = ra[i]
        r_lo = -rl[i] - rc[i] - rb[i] * x
        r_hi = rl[i] - rc[i] - rb[i] * x
        if a > 1e-12:
            lo = max(lo, r_lo / a)
            hi = min(hi, r_hi / a)
        elif a < -1e-12:
            lo = max(lo, r_hi / a)
            hi = min(hi, r_lo / a)
        elif r_lo > _ROW_TOL * rl[i] or r_hi < -_ROW_TOL * rl[i]:
            return 1.0, -1.0
    return lo, hi


@nb.njit(cache=True, error_model="numpy")
def _x_max(ra, rb, rc, rl, d, X_next, al, be, ga, de):
    """The largest x ≥ 0 with a feasible u reaching [0, X_next] (−1 if none), from the linear bounds on u
    (each bound is affine in x, so feasibility in x is an interval); ``al … de`` (n + 1,) are scratch."""
    n = ra.shape[0]
    nl = 0
    nu = 0
    x_lo = 0.0
    x_hi = np.inf
    for i in range(n):
        a = ra[i]
        b = rb[i]
        c = rc[i]
        lim = rl[i]
        if abs(a) > 1e-12:
            p1 = -b / a
            lo0 = (-lim - c) / a
            hi0 = (lim - c) / a
            if a < 0.0:
                lo0, hi0 = hi0, lo0
            al[nl], be[nl] = lo0, p1
            ga[nu], de[nu] = hi0, p1
            nl += 1
            nu += 1
        elif abs(b) > 1e-12:  # −lim ≤ c + b x ≤ lim: bounds on x alone
            xa = (-lim - c) / b
            xb = (lim - c) / b
            if b < 0.0:
                xa, xb = xb, xa
            x_lo = max(x_lo, xa)
            x_hi = min(x_hi, xb)
        elif abs(c) > lim:
            return -1.0
    al[nl], be[nl] = 0.0, -1.0 / (2.0 * d)  # u ≥ −x / 2d
    nl += 1
    ga[nu], de[nu] = X_next / (2.0 * d), -1.0 / (2.0 * d)  # u ≤ (X_next − x) / 2d
    nu += 1
    for p in range(nl):
        for q in range(nu):
            cf = be[p] - de[q]  # α_p + β_p x ≤ γ_q + δ_q x  ⇔  (β_p − δ_q) x ≤ γ_q − α_p
            rhs = ga[q] - al[p]
            if cf > 1e-15:
                x_hi = min(x_hi, rhs / cf)
            elif cf < -1e-15:
                x_lo = max(x_lo, rhs / cf)
            elif rhs < -1e-12:
                return -1.0
    if x_lo > x_hi + 1e-12:
        return -1.0
    return x_hi


@nb.njit(cache=True, error_model="numpy")
def _time_law(x, c, prm, sub, margin):
    """(status, s (N + 1,), piece (N,), ṡ² (N + 1,), t (N + 1,)) of the fastest time law on the grid of the path
    (x, c): steps 1 and 2 of the module docstring and the grid points' times; status 0, or −1 without a timing."""
    P = x.shape[0] - 1
    sig_end = x[P]
    # the path's tangent vanishes at both ends (rest to rest): the end pieces get END_REFINE times the segments
    counts = np.empty(P, dtype=np.int64)
    N = 0
    for j in range(P):
        counts[j] = sub * END_REFINE if (j == 0 or j == P - 1) else sub
        N += counts[j]
    s = np.empty(N + 1)
    piece = np.empty(N, dtype=np.int64)
    A = np.empty((N, 2))
    B = np.empty((N, 2))
    Cc = np.empty((N, 2))
    AE = np.empty((N, 2))
    BE = np.empty((N, 2))
    CE = np.empty((N, 2))
    v = np.empty(6)
    k = 0
    for j in range(P):
        h = x[j + 1] - x[j]
        m = counts[j]
        for r in range(m):
            s[k] = (x[j] + h * r / m) / sig_end
            piece[k] = j
            eval_piece(c, j, h * r / m, v)
            A[k, 0], A[k, 1], B[k, 0], B[k, 1], Cc[k, 0], Cc[k, 1] = _abc(
                prm, v[0], v[1], v[2] * sig_end, v[3] * sig_end, v[4] * sig_end**2, v[5] * sig_end**2
            )
            if r == m - 1:  # the piece's end (its left limit; the next piece starts at its own right limit)
                eval_piece(c, j, h, v)
                AE[k, 0], AE[k, 1], BE[k, 0], BE[k, 1], CE[k, 0], CE[k, 1] = _abc(
                    prm, v[0], v[1], v[2] * sig_end, v[3] * sig_end, v[4] * sig_end**2, v[5] * sig_end**2
                )
            k += 1
    for k in range(N - 1):  # inside a piece a segment ends where the next one starts
        if piece[k + 1] == piece[k]:
            for i in range(2):
                AE[k, i], BE[k, i], CE[k, i] = A[k + 1, i], B[k + 1, i], Cc[k + 1, i]
    s[N] = 1.0
    lim1 = prm[PRM_TAU1_MAX] * (1.0 - margin)
    lim2 = prm[PRM_TAU2_MAX] * (1.0 - margin)
    X = np.empty(N + 1)
    X[N] = 0.0
    ra = np.empty(4)
    rb = np.empty(4)
    rc = np.empty(4)
    rl = np.empty(4)
    scratch = np.empty((4, 5))
    for k in range(N - 1, -1, -1):
        d = s[k + 1] - s[k]
        _rows(A, B, Cc, AE, BE, CE, k, d, lim1, lim2, ra, rb, rc, rl)
        X[k] = _x_max(ra, rb, rc, rl, d, X[k + 1], scratch[0], scratch[1], scratch[2], scratch[3])
        if X[k] < 0.0:
            return -1, s, piece, X, X
    xs = np.empty(N + 1)
    xs[0] = 0.0
    for k in range(N):
        d = s[k + 1] - s[k]
        _rows(A, B, Cc, AE, BE, CE, k, d, lim1, lim2, ra, rb, rc, rl)
        lo, hi = _u_range(ra, rb, rc, rl, xs[k])
        hi = min(hi, (X[k + 1] - xs[k]) / (2.0 * d))
        lo = max(lo, -xs[k] / (2.0 * d))
        u = hi if hi >= lo else lo
        xs[k + 1] = min(max(xs[k] + 2.0 * d * u, 0.0), X[k + 1])
    t = np.empty(N + 1)
    t[0] = 0.0
    for k in range(N):
        vs = math.sqrt(xs[k]) + math.sqrt(xs[k + 1])
        if vs <= 0.0:
            return -1, s, piece, X, X
        t[k + 1] = t[k] + 2.0 * (s[k + 1] - s[k]) / vs
        if not t[k + 1] > t[k]:  # a segment too short for its time to register (a tiny move, or not finite)
            return -1, s, piece, X, X
    return 0, s, piece, xs, t


@nb.njit(cache=True, error_model="numpy")
def time_path(x, c, prm, sub, margin):
    """(status, breakpoints (n + 1,), coefficients (DEGREE + 1, n, 2)) of the fastest timing of the path (x, c).

    ``x``, ``c``: breakpoints (from 0) and cubic coefficient table (4, P, 2) of the path q(σ);
    ``sub`` grid segments per piece; ``margin`` μ. Module docstring; status 0, or −1 without a timing.
    """
    status, s, piece, xs, t = _time_law(x, c, prm, sub, margin)
    if status != 0:
        return -1, np.empty(0), np.empty((DEGREE + 1, 0, 2))
    N = piece.shape[0]
    sig_end = x[x.shape[0] - 1]
    out = np.zeros((DEGREE + 1, N, 2))
    e = np.empty(7)  # ascending coefficients of one composition
    sq = np.empty(5)  # the square of the time law's quadratic
    for k in range(N):
        j = piece[k]
        # σ(τ) − x_j = σ0 + w1 τ + w2 τ², in the piece's local time
        dt = t[k + 1] - t[k]
        sd0 = math.sqrt(xs[k])
        acc = (math.sqrt(xs[k + 1]) - sd0) / dt  # constant s̈ of the segment, from its end speeds
        s0 = s[k] * sig_end - x[j]
        w1 = sd0 * sig_end
        w2 = 0.5 * acc * sig_end
        for i in range(2):
            # p(σ) = c0 σ³ + c1 σ² + c2 σ + c3 (PPoly order) composed with the quadratic
            c0 = c[0, j, i]
            c1 = c[1, j, i]
            c2 = c[2, j, i]
            c3 = c[3, j, i]
            # powers of the quadratic: q1 = [s0, w1, w2] (ascending), q2 = q1², q3 = q1³
            e[:] = 0.0
            e[0] += c3
            e[0] += c2 * s0
            e[1] += c2 * w1
            e[2] += c2 * w2
            sq[0] = s0 * s0
            sq[1] = 2.0 * s0 * w1
            sq[2] = w1 * w1 + 2.0 * s0 * w2
            sq[3] = 2.0 * w1 * w2
            sq[4] = w2 * w2
            for r in range(5):
                e[r] += c1 * sq[r]
            # cube = square × quadratic
            for r in range(5):
                e[r] += c0 * sq[r] * s0
                e[r + 1] += c0 * sq[r] * w1
                e[r + 2] += c0 * sq[r] * w2
            for r in range(7):
                out[DEGREE - r, k, i] = e[r]
    return 0, t, out


@nb.njit(cache=True, error_model="numpy")
def path_duration(x, c, prm, sub, margin):
    """The duration of :func:`time_path`'s timing of the path (x, c) (steps 1 and 2 only, no motion built), +inf
    without a timing: the estimate by which the adapted answer's candidates are ranked on a coarse grid."""
    status, _, _, _, t = _time_law(x, c, prm, sub, margin)
    return t[t.shape[0] - 1] if status == 0 else np.inf
