r"""Compiled dense checks: :func:`r2opt.dense_figures` and the time-scaling bound in numba.

:func:`r2opt.dense_figures` (numpy) is the definition; this module computes the same figures on
the same points, compiled, for the store's build, which checks every pair's answers densely (a
numpy check costs about 1 ms a trajectory, this one a few µs). Equal to the reference to
round-off (tested).

* **The points.** The uniform grid t_j = j T/n (n = ⌈T/dt − 10⁻⁹⌉, as
  :meth:`r2opt.Trajectory.grid`) merged with the breakpoints, each point once, in order: the
  reference's ``union1d(grid, knots)``. The piece of a point is the one that starts at or before it
  (right-continuous, the last piece at T), as :class:`scipy.interpolate.PPoly` evaluates.
* **Run k times slower.** q_k(t) = q(t/k) has q̇_k = q̇/k and q̈_k = q̈/k²; figures of the scaled
  motion are taken at t_j·k, the same points of the path (what
  ``dense_figures(traj.time_scaled(k), arm, dt·k)`` samples), without building it.
* **The smallest slow-down.** With G(q) the gravity torque and d = τ − G at a point, the motion
  run k times slower has τ_k = G + d/k², so u = 1/k² must satisfy |G_i + d_i u| ≤ τ_i,max(1 − margin)
  at every point; the largest such u ∈ (0, 1] gives k (:func:`min_time_scale`). The bound also takes
  the left limits at the breakpoints, where q̈ of a C¹ curve jumps.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .arm import Arm
from .dense import FEASIBILITY_TOL, RANGE_SLACK, DenseFigures
from .kernel_ops import eval_piece, sincos, torque, trig
from .kernel_params import PRM_G, PRM_L1, PRM_L2, PRM_M1, PRM_M2, PRM_TAU1_MAX, PRM_TAU2_MAX, arm_params
from .spline import clamped_coefficients
from .trajectory import DEFAULT_DENSE_DT, Trajectory

__all__ = [
    "dense_figures_fast", "min_time_scale", "piece_bounds", "torques", "torque_bound", "string_peaks", "FIG_ROWS",
]  # fmt: skip

#: entries of the compiled scan's output vector, in order
FIG_ROWS = (
    "E_a",
    "peak_ratio1",
    "peak_ratio2",
    "tau1_peak",
    "tau2_peak",
    "t_peak1",
    "t_peak2",
    "excess_integral",
    "excess_max",
    "joint_range_ok",
    "u_bound",
)


@nb.njit(cache=True, error_model="numpy")
def _points(x, c, dt, k):
    """The dense points (module docstring): times t·k (N,), V (6, N) = q1, q2, q̇1, q̇2, q̈1, q̈2 run k
    times slower, and the piece of each point (N,)."""
    nk = x.shape[0]
    T = x[nk - 1]
    n = max(int(math.ceil(T / dt - 1e-9)), 1)
    step = T / n
    ik = 1.0 / k
    ik2 = ik * ik
    t_out = np.empty(n + 1 + nk)
    pieces = np.empty(n + 1 + nk, dtype=np.int64)
    V = np.empty((6, n + 1 + nk))
    v = np.empty(6)
    npts = 0
    jg = 0  # next grid index
    jk = 0  # next breakpoint index
    piece = 0
    last = nk - 2
    while jg <= n or jk < nk:
        tg = jg * step if jg < n else T
        tk = x[jk] if jk < nk else np.inf
        if jg <= n and tg < tk:
            t = tg
            jg += 1
        elif jg <= n and tg == tk:
            t = tg
            jg += 1
            jk += 1
        else:
            t = tk
            jk += 1
        t = min(max(t, 0.0), T)
        while piece < last and x[piece + 1] <= t:
            piece += 1
        eval_piece(c, piece, t - x[piece], v)
        t_out[npts] = t * k
        pieces[npts] = piece
        V[0, npts] = v[0]
        V[1, npts] = v[1]
        V[2, npts] = v[2] * ik
        V[3, npts] = v[3] * ik
        V[4, npts] = v[4] * ik2
        V[5, npts] = v[5] * ik2
        npts += 1
    out = np.empty((6, npts))  # exactly sized and C-contiguous, so the torque loop vectorises
    out[:, :] = V[:, :npts]
    return t_out[:npts].copy(), out, pieces[:npts].copy()


@nb.njit(inline="always")
def torque_at(l1, l2, m1, m2, g, q1, q2, v1, v2, a1, a2):
    """(τ1, τ2, G1, G2) at one state (q, q̇, q̈): eq. (9) and its gravity part τ(q, 0, 0), no allocation."""
    c1, c12, s2, c2 = trig(q1, q2)
    t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, v1, v2, a1, a2)
    g1, g2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, 0.0, 0.0, 0.0, 0.0)
    return t1, t2, g1, g2


@nb.njit(cache=True, error_model="numpy")
def torques(prm, V, gravity_too):
    """τ (2, N) along V (6, N: q1, q2, q̇1, q̇2, q̈1, q̈2), and G (2, N) = τ(q, 0, 0) if asked: eq. (9) in one
    branch-free loop (it vectorises). ``prm``: :func:`r2opt.kernel_params.arm_params` or longer."""
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    N = V.shape[1]
    tau = np.empty((2, N))
    G = np.empty((2, N if gravity_too else 0))
    q1, q2, v1, v2, a1, a2 = V[0], V[1], V[2], V[3], V[4], V[5]
    if gravity_too:
        for i in range(N):
            t1, t2, g1, g2 = torque_at(l1, l2, m1, m2, g, q1[i], q2[i], v1[i], v2[i], a1[i], a2[i])
            tau[0, i] = t1
            tau[1, i] = t2
            G[0, i] = g1
            G[1, i] = g2
    else:
        for i in range(N):
            s1, c1 = sincos(q1[i])
            s2, c2 = sincos(q2[i])
            t1, t2 = torque(l1, l2, m1, m2, g, c1, c1 * c2 - s1 * s2, s2, c2, v1[i], v2[i], a1[i], a2[i])
            tau[0, i] = t1
            tau[1, i] = t2
    return tau, G


@nb.njit(cache=True, error_model="numpy")
def _left_limits(x, c, prm, k):
    """τ and G at the end of every piece but the last, on that piece (its left limit at the next
    breakpoint, where q̈ of a C¹ curve jumps), run k times slower: (2, nk − 2) each."""
    nk = x.shape[0]
    W = np.empty((6, max(nk - 2, 0)))
    v = np.empty(6)
    for j in range(1, nk - 1):
        eval_piece(c, j - 1, x[j] - x[j - 1], v)
        W[0, j - 1] = v[0]
        W[1, j - 1] = v[1]
        W[2, j - 1] = v[2] / k
        W[3, j - 1] = v[3] / k
        W[4, j - 1] = v[4] / (k * k)
        W[5, j - 1] = v[5] / (k * k)
    return torques(prm, W, True)


@nb.njit(cache=True, error_model="numpy")
def piece_bounds(x, c, prm, dt, margin):
    """Per piece j the largest u with |G_i + (τ_i − G_i) u| ≤ τ_i,max (1 − margin) at its dense points
    and its left limit (module docstring; +inf where nothing binds, −1 where gravity alone breaks a
    limit). Running piece j alone u^(−1/2) times slower (faster where u > 1) meets the limits there."""
    tm1, tm2 = prm[PRM_TAU1_MAX], prm[PRM_TAU2_MAX]
    lim1 = tm1 * (1.0 - margin)
    lim2 = tm2 * (1.0 - margin)
    t, V, piece = _points(x, c, dt, 1.0)
    tau, G = torques(prm, V, True)
    u = np.full(x.shape[0] - 1, np.inf)
    for i in range(t.shape[0]):
        j = piece[i]
        u[j] = torque_bound(G[0, i], G[1, i], tau[0, i], tau[1, i], lim1, lim2, u[j])
    tl, Gl = _left_limits(x, c, prm, 1.0)
    for j in range(tl.shape[1]):
        u[j] = torque_bound(Gl[0, j], Gl[1, j], tl[0, j], tl[1, j], lim1, lim2, u[j])
    return u


@nb.njit(cache=True, error_model="numpy")
def _scan(x, c, prm, dt, k, want_bound, margin, res):
    """Figures of the piecewise polynomial (x, c) run k times slower (module docstring) into res.

    ``prm``: :func:`r2opt.kernel_params.arm_params`. Returns the number of points.
    """
    tm1, tm2 = prm[PRM_TAU1_MAX], prm[PRM_TAU2_MAX]
    t, V, _ = _points(x, c, dt, k)
    tau, G = torques(prm, V, want_bound)
    N = t.shape[0]
    e_int = 0.0
    x_int = 0.0
    x_max = 0.0
    pk1 = -1.0
    pk2 = -1.0
    tp1 = 0.0
    tp2 = 0.0
    tq1 = 0.0
    tq2 = 0.0
    range_ok = 1.0
    prev_p = 0.0
    prev_x = 0.0
    for i in range(N):
        t1 = tau[0, i]
        t2 = tau[1, i]
        if abs(V[0, i]) > np.pi + RANGE_SLACK or abs(V[1, i]) > np.pi + RANGE_SLACK:
            range_ok = 0.0
        r1 = abs(t1) / tm1
        r2 = abs(t2) / tm2
        if r1 > pk1:
            pk1 = r1
            tq1 = t1
            tp1 = t[i]
        if r2 > pk2:
            pk2 = r2
            tq2 = t2
            tp2 = t[i]
        p = abs(t1 * V[2, i]) + abs(t2 * V[3, i])
        ex = max(abs(t1) - tm1, 0.0) + max(abs(t2) - tm2, 0.0)
        x_max = max(x_max, ex)
        if i > 0:
            h = t[i] - t[i - 1]
            e_int += 0.5 * h * (p + prev_p)
            x_int += 0.5 * h * (ex + prev_x)
        prev_p = p
        prev_x = ex
    u = 1.0
    if want_bound:
        lim1 = tm1 * (1.0 - margin)
        lim2 = tm2 * (1.0 - margin)
        for i in range(N):
            u = torque_bound(G[0, i], G[1, i], tau[0, i], tau[1, i], lim1, lim2, u)
        tl, Gl = _left_limits(x, c, prm, k)
        for j in range(tl.shape[1]):
            u = torque_bound(Gl[0, j], Gl[1, j], tl[0, j], tl[1, j], lim1, lim2, u)
    res[0] = e_int
    res[1] = pk1
    res[2] = pk2
    res[3] = tq1
    res[4] = tq2
    res[5] = tp1
    res[6] = tp2
    res[7] = x_int
    res[8] = x_max
    res[9] = range_ok
    res[10] = u
    return N


@nb.njit(cache=True, error_model="numpy")
def string_peaks(x, q_start, q_goal, prm, dt):
    r"""Per interval of a GA string's motion, its dense peaks: an array (n, 4) of [ρ1, ρ2, max |q1|, max |q2|].

    The motion is r2opt's rule for a string (:func:`r2opt.string_trajectory`): the clamped cubic spline
    through q^0 = ``q_start``, q^1 … q^m, q^{m+1} = ``q_goal`` at t_j = j Δt, n = m + 1 intervals. Row j
    holds, over the points of :func:`r2opt.dense_figures_fast` (the 1 ms grid and the knots) inside
    interval j (its end included), the peak ratios ρ_i = max |τ_i(t)| / τ_i,max and the joints' largest
    |q_i|; ``prm``: :func:`r2opt.kernel_params.arm_params`.
    """
    m = (x.shape[0] - 1) // 2
    K = m + 2
    t = np.empty(K)
    Q = np.empty((K, 2))
    for j in range(K):
        t[j] = j * x[0]
    Q[0, 0], Q[0, 1] = q_start[0], q_start[1]
    Q[K - 1, 0], Q[K - 1, 1] = q_goal[0], q_goal[1]
    for j in range(1, K - 1):
        Q[j, 0] = x[2 * j - 1]
        Q[j, 1] = x[2 * j]
    c = np.empty((4, K - 1, 2))
    clamped_coefficients(t, Q, c)
    _, V, piece = _points(t, c, dt, 1.0)
    tau, _ = torques(prm, V, False)
    out = np.zeros((K - 1, 4))
    for i in range(V.shape[1]):
        j = piece[i]
        out[j, 0] = max(out[j, 0], abs(tau[0, i]) / prm[PRM_TAU1_MAX])
        out[j, 1] = max(out[j, 1], abs(tau[1, i]) / prm[PRM_TAU2_MAX])
        out[j, 2] = max(out[j, 2], abs(V[0, i]))
        out[j, 3] = max(out[j, 3], abs(V[1, i]))
        if j > 0 and i > 0 and piece[i - 1] == j - 1:  # a knot ends the interval before it too
            out[j - 1, 0] = max(out[j - 1, 0], abs(tau[0, i]) / prm[PRM_TAU1_MAX])
            out[j - 1, 1] = max(out[j - 1, 1], abs(tau[1, i]) / prm[PRM_TAU2_MAX])
    return out


@nb.njit(cache=True, inline="always", error_model="numpy")
def torque_bound(g1, g2, t1, t2, lim1, lim2, u):
    """u ← min(u, largest u' with |G_i + (τ_i − G_i) u'| ≤ lim_i); −1 when gravity alone breaks a limit."""
    if u < 0.0 or abs(g1) > lim1 or abs(g2) > lim2:
        return -1.0
    d1 = t1 - g1
    d2 = t2 - g2
    if d1 > 0.0:
        u = min(u, (lim1 - g1) / d1)
    elif d1 < 0.0:
        u = min(u, (lim1 + g1) / -d1)
    if d2 > 0.0:
        u = min(u, (lim2 - g2) / d2)
    elif d2 < 0.0:
        u = min(u, (lim2 + g2) / -d2)
    return u


def _run(traj: Trajectory, arm: Arm, dt: float, k: float, bound: bool, margin: float) -> np.ndarray:
    if not (dt > 0 and np.isfinite(dt)):
        raise ValueError(f"dt must be positive and finite, got {dt!r}")
    if not (k > 0 and np.isfinite(k)):
        raise ValueError(f"time-scaling factor must be positive and finite, got {k!r}")
    res = np.empty(len(FIG_ROWS))
    x = np.ascontiguousarray(traj.poly.x, dtype=float)
    c = np.ascontiguousarray(traj.poly.c, dtype=float)
    _scan(x, c, arm_params(arm), float(dt), float(k), bound, float(margin), res)
    return res


def _figures(res: np.ndarray, T: float, tol: float) -> DenseFigures:
    range_ok = bool(res[9] > 0.5)
    return DenseFigures(
        T=T,
        E_a=float(res[0]),
        peak_ratio1=float(res[1]),
        peak_ratio2=float(res[2]),
        tau1_peak=float(res[3]),
        tau2_peak=float(res[4]),
        t_peak1=float(res[5]),
        t_peak2=float(res[6]),
        excess_integral=float(res[7]),
        excess_max=float(res[8]),
        joint_range_ok=range_ok,
        feasible=bool(range_ok and res[1] <= 1.0 + tol and res[2] <= 1.0 + tol),
    )


def dense_figures_fast(
    traj: Trajectory, arm: Arm, dt: float = DEFAULT_DENSE_DT, tol: float = FEASIBILITY_TOL, scale: float = 1.0
) -> DenseFigures:
    """:func:`r2opt.dense_figures` of ``traj`` run ``scale`` times slower, compiled.

    Equal to ``dense_figures(traj.time_scaled(scale), arm, dt * scale, tol)`` to round-off (the
    same points of the path; module docstring), and to ``dense_figures(traj, arm, dt, tol)`` for
    ``scale = 1``.
    """
    res = _run(traj, arm, dt, scale, False, 0.0)
    return _figures(res, traj.duration * scale, tol)


def min_time_scale(
    traj: Trajectory, arm: Arm, dt: float = DEFAULT_DENSE_DT, margin: float = 0.0, tol: float = FEASIBILITY_TOL
) -> tuple[float, DenseFigures]:
    """Smallest k ≥ 1 with |τ_i| ≤ τ_i,max(1 − margin) at every dense point of ``traj`` run k times slower.

    Returns ``(k, figures of traj itself)`` (one scan gives both; ``tol`` as in
    :func:`r2opt.dense_figures`). The points are the dense grid
    of :func:`dense_figures_fast` and the left limits at the breakpoints (module docstring).

    Raises
    ------
    ValueError
        Where gravity alone breaks a limit: no slow-down makes the motion feasible.
    """
    res = _run(traj, arm, dt, 1.0, True, margin)
    u = float(res[10])
    if u <= 0.0:
        raise ValueError("gravity alone breaks the torque limits: no time scaling makes this motion feasible")
    k = 1.0 if u >= 1.0 else 1.0 / math.sqrt(u)
    return k, _figures(res, traj.duration, tol)
