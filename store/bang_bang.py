r"""Minimum-time motions whose torques switch between their limits (bang-bang), found by shooting, compiled.

The minimum-time motions of the arm between two rests hold each joint's torque at one of its limits
nearly all the way (most of the compare study's references: 83–99 % of the time within 3 % of τ_max),
switching up to three times per joint. A bang-bang motion is fixed by the sign of each joint's first arc, its
switching instants and the duration T::

    τ_i(t) = σ_i τ_i,max (1 − μ) (−1)^{#{switches of joint i before t}},   z = (t^1_1 … t^1_n1, t^2_1 … t^2_n2, T),

and the arm's forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)) (eq. 9 solved for q̈, integrated by the
classical Runge–Kutta method with steps of at most ``h`` that end at every switch) carry it from rest at
q_A to a state x(T; z). The shooting equations ask for rest at q_B::

    F(z) = (q(T) − q_B, (q̇(T) − 0) / 10) = 0      (4 equations; the factor 10 [1/s] weighs rates as angles).

With n1 + n2 = 3 the unknowns are 4 and :func:`solve` solves F = 0 by damped Gauss–Newton steps
Δz = −Jᵀ (J Jᵀ + λ I)⁻¹ F (J by forward differences). With more switches the solutions form a
manifold, on which it then lowers T: a step along −P e_T (P = I − Jᵀ (J Jᵀ)⁻¹ J, the projection on the
null space of J), then Gauss–Newton back onto F = 0, halving the step until T falls. The start is
rarely close enough for Newton's method: it is first scaled in time by the κ of :data:`_KAPPA` whose motion
ends nearest the goal, then the equations are followed from the state it reaches:
F_λ(z) = x(T; z) − ((1 − λ) x(T0; z0) + λ x_B), λ from 0 to 1 in adaptive steps (a homotopy).

The torque limits then hold by construction (|τ_i| = τ_i,max (1 − μ) between the switches); the joint
range is the caller's to check (:meth:`store.Planner.refine` checks the motion densely). The motion is returned as the quintic Hermite curve through the integrator's states
(q, q̇, q̈ at both ends of every step): C¹ with q̈ exact at the steps, jumping only at the switches.
"""

from __future__ import annotations

import logging
import math

import numba as nb
import numpy as np
from scipy.interpolate import PPoly

from r2opt.kernel_ops import torque, trig
from r2opt.kernel_params import PRM_G, PRM_L1, PRM_L2, PRM_M1, PRM_M2, PRM_TAU1_MAX, PRM_TAU2_MAX

from .adapt import HEADER, _write_motion

__all__ = [
    "solve",
    "settle",
    "motion",
    "lobes",
    "search",
    "answer_array",
    "CURVE_BANG_BANG",
    "STRUCTURES",
    "OK",
    "ERR_START",
    "ERR_HOMOTOPY",
    "NOT_MOVING",
    "ERR_SETTLE",
    "ERR_LINALG",
    "MAX_DURATION",
    "STATUS",
]

logger = logging.getLogger(__name__)

#: F = 0 met: the motion rests at the goal to ``tol`` [rad]
OK = 0
#: the start's switching instants are not ordered inside [0, T0] at any of its time scales
ERR_START = 1
#: the homotopy's step fell below :data:`_MIN_STEP` before λ = 1 (no motion of this structure found)
ERR_HOMOTOPY = 2
#: the answer holds the arm (T = 0): nothing to shoot
NOT_MOVING = 3
#: structures were solved at the search's step, but none again at the motion's (:func:`settle`)
ERR_SETTLE = 4
#: a linear solve of the search failed (numpy's LinAlgError; reported, never raised out of :func:`search`)
ERR_LINALG = 5
#: the status names by code
STATUS = ("Solve_Succeeded", "Bad_Start", "Homotopy_Failed", "Not_Moving", "Settle_Failed", "Linear_Algebra_Error")
#: the longest motion the search considers [s] (the integration's cost grows with T; a start drifting past it fails)
MAX_DURATION = 60.0

#: the rates' weight in F [s] (module docstring)
_RATE_WEIGHT = 0.1
#: the smallest homotopy step before giving up
_MIN_STEP = 1.0 / 16.0
#: Gauss–Newton iterations per homotopy step
_GN_ITER = 8
#: projected steps of the T descent
_DESCENT_ITER = 25
#: time scales of the start tried before the homotopy (:func:`solve`)
_KAPPA = np.linspace(0.8, 1.02, 12)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _accel(prm, q1, q2, d1, d2, t1, t2):
    """q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)) from eq. (9): M's columns are τ(q, 0, e_j) without gravity."""
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    c1, c12, s2, c2 = trig(q1, q2)
    h1, h2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, d1, d2, 0.0, 0.0)
    a11, a21 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, 0.0, 0.0, 1.0, 0.0)  # g = 0: M's columns
    a12, a22 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, 0.0, 0.0, 0.0, 1.0)
    r1 = t1 - h1
    r2 = t2 - h2
    det = a11 * a22 - a12 * a21
    return (a22 * r1 - a12 * r2) / det, (a11 * r2 - a21 * r1) / det


@nb.njit(cache=True, error_model="numpy")
def _events(z, n1, s1, s2, lim1, lim2, ev, u1, u2):
    """The arcs of z (module docstring): instants ev[0 … m] (0, the switches merged, T) and the torques u on
    each; returns m, or −1 where a joint's switches are not ordered inside [0, T]."""
    n2 = z.shape[0] - 1 - n1
    T = z[z.shape[0] - 1]
    if not 0.0 < T <= MAX_DURATION:  # a NaN fails too
        return -1
    prev = 0.0
    for j in range(n1):
        if z[j] < prev or z[j] > T:
            return -1
        prev = z[j]
    prev = 0.0
    for j in range(n2):
        if z[n1 + j] < prev or z[n1 + j] > T:
            return -1
        prev = z[n1 + j]
    a = 0
    b = 0
    m = 0
    ev[0] = 0.0
    v1 = s1 * lim1
    v2 = s2 * lim2
    while a < n1 or b < n2:
        if b >= n2 or (a < n1 and z[a] <= z[n1 + b]):
            t = z[a]
            sw = 1
            a += 1
        else:
            t = z[n1 + b]
            sw = 2
            b += 1
        u1[m] = v1
        u2[m] = v2
        m += 1
        ev[m] = t
        if sw == 1:
            v1 = -v1
        else:
            v2 = -v2
    u1[m] = v1
    u2[m] = v2
    m += 1
    ev[m] = T
    return m


@nb.njit(cache=True, inline="always", error_model="numpy")
def _rk4(prm, q1, q2, d1, d2, a, b, s):
    """One classical Runge–Kutta step of length s under the torques (a, b): the state after it."""
    k1a, k1b = _accel(prm, q1, q2, d1, d2, a, b)
    k2a, k2b = _accel(prm, q1 + 0.5 * s * d1, q2 + 0.5 * s * d2, d1 + 0.5 * s * k1a, d2 + 0.5 * s * k1b, a, b)
    k3a, k3b = _accel(
        prm, q1 + 0.5 * s * d1 + 0.25 * s * s * k1a, q2 + 0.5 * s * d2 + 0.25 * s * s * k1b,
        d1 + 0.5 * s * k2a, d2 + 0.5 * s * k2b, a, b,
    )  # fmt: skip
    k4a, k4b = _accel(
        prm, q1 + s * d1 + 0.5 * s * s * k2a, q2 + s * d2 + 0.5 * s * s * k2b, d1 + s * k3a, d2 + s * k3b, a, b
    )
    n1 = q1 + s * d1 + s * s / 6.0 * (k1a + k2a + k3a)
    n2 = q2 + s * d2 + s * s / 6.0 * (k1b + k2b + k3b)
    e1 = d1 + s / 6.0 * (k1a + 2.0 * k2a + 2.0 * k3a + k4a)
    e2 = d2 + s / 6.0 * (k1b + 2.0 * k2b + 2.0 * k3b + k4b)
    return n1, n2, e1, e2


@nb.njit(cache=True, inline="always", error_model="numpy")
def _arc_steps(dt, h):
    """Steps of an arc of length dt > 0: ⌈dt / h⌉, at least one."""
    return max(1, int(math.ceil(dt / h)))


@nb.njit(cache=True, error_model="numpy")
def _steps(ev, m, h):
    """Steps of all the arcs ev[0 … m] (an arc of no length has none)."""
    n = 0
    for k in range(m):
        dt = ev[k + 1] - ev[k]
        if dt > 0.0:
            n += _arc_steps(dt, h)
    return n


@nb.njit(cache=True, error_model="numpy")
def _integrate(prm, qa1, qa2, ev, u1, u2, m, h, x, states, arcs, steps):
    """The arcs ev[0 … m] under the torques u integrated from rest at q_A, the final state into x; where ``states``
    has rows, the state at the start and after every step into them (q1, q2, q̇1, q̇2, t), each step's arc into
    ``arcs`` and its length into ``steps``."""
    q1, q2, d1, d2 = qa1, qa2, 0.0, 0.0
    record = states.shape[0] > 0
    p = 0
    if record:
        states[0, 0], states[0, 1], states[0, 2], states[0, 3], states[0, 4] = q1, q2, d1, d2, ev[0]
    for k in range(m):
        dt = ev[k + 1] - ev[k]
        if dt <= 0.0:
            continue
        n = _arc_steps(dt, h)
        s = dt / n
        for j in range(n):
            q1, q2, d1, d2 = _rk4(prm, q1, q2, d1, d2, u1[k], u2[k], s)
            if record:
                arcs[p] = k
                steps[p] = s
                p += 1
                states[p, 0], states[p, 1], states[p, 2], states[p, 3] = q1, q2, d1, d2
                states[p, 4] = ev[k] + (j + 1) * s
    x[0], x[1], x[2], x[3] = q1, q2, d1, d2


@nb.njit(cache=True, error_model="numpy")
def _shoot(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, x, ev, u1, u2):
    """x(T; z) into x (q1, q2, q̇1, q̇2) from rest at q_A; False where z's switches are not ordered."""
    m = _events(z, n1, s1, s2, lim1, lim2, ev, u1, u2)
    if m < 0:
        return False
    _integrate(prm, qa1, qa2, ev, u1, u2, m, h, x, np.empty((0, 5)), np.empty(0, np.int64), np.empty(0))
    return True


@nb.njit(cache=True, error_model="numpy")
def _residual(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, ev, u1, u2):
    """F(z) against the target state (module docstring); False where z is not ordered."""
    if not _shoot(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, F, ev, u1, u2):
        return False
    for i in range(4):
        F[i] -= target[i]
    F[2] *= _RATE_WEIGHT
    F[3] *= _RATE_WEIGHT
    return True


@nb.njit(cache=True, error_model="numpy")
def _jacobian(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, J, ev, u1, u2):
    """J = ∂F/∂z by forward differences (a step of 1e-7 T); False where a perturbed z is not ordered."""
    nz = z.shape[0]
    Fp = np.empty(4)
    zp = z.copy()
    d = 1e-7 * max(z[nz - 1], 1e-3)
    for j in range(nz):
        zp[j] = z[j] + d
        if not _residual(prm, qa1, qa2, zp, n1, s1, s2, lim1, lim2, h, target, Fp, ev, u1, u2):
            zp[j] = z[j] - d
            if not _residual(prm, qa1, qa2, zp, n1, s1, s2, lim1, lim2, h, target, Fp, ev, u1, u2):
                return False
            for i in range(4):
                J[i, j] = (F[i] - Fp[i]) / d
        else:
            for i in range(4):
                J[i, j] = (Fp[i] - F[i]) / d
        zp[j] = z[j]
    return True


@nb.njit(cache=True, error_model="numpy")
def _norm(F):
    """max |F_i|, infinite where an entry is not finite (a NaN must not pass for a small residual)."""
    r = 0.0
    for i in range(4):
        a = abs(F[i])
        if not a <= r:  # a NaN fails every comparison
            r = a if a == a else np.inf
    return r


@nb.njit(cache=True, error_model="numpy")
def _finite(A):
    """True where every entry of the 2-D array A is finite."""
    for i in range(A.shape[0]):
        for j in range(A.shape[1]):
            if not np.isfinite(A[i, j]):
                return False
    return True


@nb.njit(cache=True, error_model="numpy")
def _gauss_newton(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, tol, ev, u1, u2):
    """Damped Gauss–Newton (minimum-norm steps) on F(z) = 0 in place; True when max |F| ≤ tol."""
    nz = z.shape[0]
    F = np.empty(4)
    Ft = np.empty(4)
    J = np.empty((4, nz))
    zt = np.empty(nz)
    if not _residual(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, ev, u1, u2):
        return False
    r = _norm(F)
    lam = 1e-12
    for _ in range(_GN_ITER):
        if r <= tol:
            return True
        if not _jacobian(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, J, ev, u1, u2):
            return False
        A = J @ J.T
        scale = 0.0
        for i in range(4):
            scale = max(scale, A[i, i])
        if not _finite(A) or not scale > 0.0:
            return False
        tried = False
        for _ in range(8):
            B = A.copy()
            for i in range(4):
                B[i, i] += lam * scale
            y = np.linalg.solve(B, F)
            step = J.T @ y
            for j in range(nz):
                zt[j] = z[j] - step[j]
            if _residual(prm, qa1, qa2, zt, n1, s1, s2, lim1, lim2, h, target, Ft, ev, u1, u2):
                rt = _norm(Ft)
                if rt < r:
                    z[:] = zt
                    F[:] = Ft
                    r = rt
                    lam = max(lam / 10.0, 1e-14)
                    tried = True
                    break
            lam = lam * 100.0 if lam > 0.0 else 1e-8
        if not tried:
            return False
    return r <= tol


@nb.njit(cache=True, error_model="numpy")
def _descent(J):
    """d = −P e_T = −e_T + Jᵀ (J Jᵀ)⁻¹ J e_T, P the projection on the null space of J (4 × nz): the direction in
    which T falls fastest while F stays 0 to first order (J d = 0); empty where J Jᵀ is singular or not finite."""
    nz = J.shape[1]
    A = J @ J.T
    if not _finite(A) or abs(np.linalg.det(A)) <= 1e-300:
        return np.empty(0)
    d = J.T @ np.linalg.solve(A, J[:, nz - 1])
    d[nz - 1] -= 1.0
    return d


@nb.njit(cache=True, error_model="numpy")
def _descend(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, tol, ev, u1, u2):
    """Lower T on the manifold F = 0 (n1 + n2 > 3; module docstring), in place."""
    nz = z.shape[0]
    F = np.empty(4)
    J = np.empty((4, nz))
    zt = np.empty(nz)
    alpha = 0.05 * z[nz - 1]
    for _ in range(_DESCENT_ITER):
        if not _residual(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, ev, u1, u2):
            return
        if not _jacobian(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, target, F, J, ev, u1, u2):
            return
        d = _descent(J)
        if d.shape[0] == 0:
            return
        dn = 0.0
        for j in range(nz):
            dn = max(dn, abs(d[j]))
        if dn < 1e-9:
            return
        moved = False
        while alpha > 1e-4 * z[nz - 1]:
            for j in range(nz):
                zt[j] = z[j] + alpha * d[j] / dn
            if _gauss_newton(prm, qa1, qa2, zt, n1, s1, s2, lim1, lim2, h, target, tol, ev, u1, u2) and (
                zt[nz - 1] < z[nz - 1]
            ):
                z[:] = zt
                moved = True
                alpha *= 1.5
                break
            alpha *= 0.5
        if not moved:
            return


@nb.njit(cache=True, error_model="numpy")
def _arrays(prm, margin, nz):
    """The torque levels τ_i,max (1 − μ) and the arc arrays (instants, torques) of an unknown vector of nz entries."""
    m = nz + 2
    return prm[PRM_TAU1_MAX] * (1.0 - margin), prm[PRM_TAU2_MAX] * (1.0 - margin), np.empty(m), np.empty(m), np.empty(m)


@nb.njit(cache=True, error_model="numpy")
def solve(prm, qa1, qa2, qb1, qb2, z0, n1, s1, s2, margin, h, tol):
    """The bang-bang motion of the structure (n1, s1, s2) from rest at q_A to rest at q_B, started at z0.

    Parameters
    ----------
    prm : ndarray
        The arm's packed parameters (:func:`r2opt.kernel_params.arm_params`).
    qa1, qa2, qb1, qb2 : float
        The end configurations [rad].
    z0 : ndarray (n1 + n2 + 1,)
        The start: joint 1's switching instants, joint 2's, then T [s] (each joint's ordered in [0, T]).
    n1 : int
        Joint 1's switches.
    s1, s2 : float
        ±1, the sign of each joint's first arc.
    margin : float
        μ: the torques are ±τ_i,max (1 − μ).
    h : float
        The integrator's longest step [s].
    tol : float
        The end's tolerance, max |F| [rad].

    Returns
    -------
    (status, z)
        :data:`OK` with z the solution (T = z[−1] lowered on its manifold where n1 + n2 > 3), or an error code
        (:data:`STATUS`) with z where the search stopped.
    """
    nz = z0.shape[0]
    z = z0.copy()
    lim1, lim2, ev, u1, u2 = _arrays(prm, margin, nz)
    x0 = np.empty(4)
    goal = np.array([qb1, qb2, 0.0, 0.0])
    # the start scaled in time by the κ of _KAPPA that lands nearest the goal (the bang-bang torques move the arm
    # faster than the motion the start's instants come from)
    best = np.inf
    kbest = 1.0
    zk = np.empty(nz)
    for j in range(_KAPPA.shape[0]):
        for i in range(nz):
            zk[i] = z0[i] * _KAPPA[j]
        if _residual(prm, qa1, qa2, zk, n1, s1, s2, lim1, lim2, h, goal, x0, ev, u1, u2):
            r = abs(x0[0]) + abs(x0[1]) + abs(x0[2]) + abs(x0[3])
            if r < best:
                best = r
                kbest = _KAPPA[j]
    if best == np.inf:
        return ERR_START, z
    for i in range(nz):
        z[i] = z0[i] * kbest
    _shoot(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, x0, ev, u1, u2)
    target = np.empty(4)
    lam = 0.0
    step = 0.25
    zt = np.empty(nz)
    while lam < 1.0:
        l2 = min(1.0, lam + step)
        for i in range(4):
            target[i] = (1.0 - l2) * x0[i] + l2 * goal[i]
        zt[:] = z
        if _gauss_newton(prm, qa1, qa2, zt, n1, s1, s2, lim1, lim2, h, target, tol if l2 >= 1.0 else 1e-7,
                         ev, u1, u2) and zt[nz - 1] > 0.0:  # fmt: skip
            z[:] = zt
            lam = l2
            step = min(0.5, 1.5 * step)
        else:
            step *= 0.5
            if step < _MIN_STEP:
                return ERR_HOMOTOPY, z
    if nz > 4:
        _descend(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, goal, tol, ev, u1, u2)
    return OK, z


@nb.njit(cache=True, error_model="numpy")
def settle(prm, qa1, qa2, qb1, qb2, z, n1, s1, s2, margin, h, tol):
    """z solved again (Gauss–Newton from z, in place) at the integrator's step h: True where F = 0 to ``tol``."""
    nz = z.shape[0]
    lim1, lim2, ev, u1, u2 = _arrays(prm, margin, nz)
    goal = np.array([qb1, qb2, 0.0, 0.0])
    return _gauss_newton(prm, qa1, qa2, z, n1, s1, s2, lim1, lim2, h, goal, tol, ev, u1, u2)


@nb.njit(cache=True, error_model="numpy")
def motion(prm, qa1, qa2, qb1, qb2, z, n1, s1, s2, margin, h):
    """The motion of the solution z (module docstring) as a piecewise quintic: (breaks, coef (6, pieces, 2)) in
    :class:`scipy.interpolate.PPoly`'s layout, its last state set to rest exactly at q_B."""
    nz = z.shape[0]
    lim1, lim2, ev, u1, u2 = _arrays(prm, margin, nz)
    m = _events(z, n1, s1, s2, lim1, lim2, ev, u1, u2)
    n = _steps(ev, m, h)
    X = np.empty((n + 1, 5))
    arcs = np.empty(n, np.int64)
    steps = np.empty(n)
    _integrate(prm, qa1, qa2, ev, u1, u2, m, h, np.empty(4), X, arcs, steps)
    X[n, 0], X[n, 1], X[n, 2], X[n, 3] = qb1, qb2, 0.0, 0.0  # the end: exactly at rest at q_B
    breaks = np.empty(n + 1)
    coef = np.empty((6, n, 2))
    breaks[0] = 0.0
    for p in range(n):
        k = arcs[p]
        s = steps[p]
        a = _accel(prm, X[p, 0], X[p, 1], X[p, 2], X[p, 3], u1[k], u2[k])
        b = _accel(prm, X[p + 1, 0], X[p + 1, 1], X[p + 1, 2], X[p + 1, 3], u1[k], u2[k])
        for i in range(2):
            p0, v0, c0 = X[p, i], X[p, 2 + i], a[i]
            p1, v1, c1 = X[p + 1, i], X[p + 1, 2 + i], b[i]
            dp = p1 - p0
            coef[5, p, i] = p0
            coef[4, p, i] = v0
            coef[3, p, i] = 0.5 * c0
            coef[2, p, i] = (20.0 * dp - (8.0 * v1 + 12.0 * v0) * s - (3.0 * c0 - c1) * s * s) / (2.0 * s**3)
            coef[1, p, i] = (-30.0 * dp + (14.0 * v1 + 16.0 * v0) * s + (3.0 * c0 - 2.0 * c1) * s * s) / (2.0 * s**4)
            coef[0, p, i] = (12.0 * dp - 6.0 * (v1 + v0) * s + (c1 - c0) * s * s) / (2.0 * s**5)
        breaks[p + 1] = X[p + 1, 4]
    breaks[n] = z[nz - 1]
    return breaks, coef


@nb.njit(cache=True, error_model="numpy")
def lobes(t, tau, n):
    """The n switching instants of one joint's bang-bang start from its torque samples τ(t): the instants where τ
    changes sign, its lobes (the stretches of one sign) merged, the lightest (∫ |τ| dt) first, until n + 1 remain.

    Returns (σ, switches): the sign of the first lobe and the n instants; switches of length < n where the samples
    have fewer lobes (the caller adds short arcs)."""
    N = t.shape[0]
    b = np.empty(N + 1)
    sg = np.empty(N + 1)
    w = np.empty(N + 1)
    nl = 0
    b[0] = t[0]
    cur = 1.0 if tau[0] >= 0.0 else -1.0
    sg[0] = cur
    w[0] = 0.0
    for k in range(1, N):
        s = 1.0 if tau[k] >= 0.0 else -1.0
        dt = t[k] - t[k - 1]
        if s != cur:
            nl += 1
            b[nl] = 0.5 * (t[k] + t[k - 1])
            sg[nl] = s
            w[nl] = 0.0
            cur = s
        w[nl] += 0.5 * dt * (abs(tau[k]) + abs(tau[k - 1]))
    nl += 1  # lobes 0 … nl − 1, lobe j from b[j] to b[j + 1]
    b[nl] = t[N - 1]
    while nl > n + 1:
        k = 0
        for j in range(1, nl):
            if w[j] < w[k]:
                k = j
        if nl == n + 2 and 0 < k < nl - 1:  # an inner merge would leave n lobes: the lighter end lobe goes
            k = 0 if w[0] <= w[nl - 1] else nl - 1
        if k == 0:  # the first lobe joins the second
            w[1] += w[0]
            for j in range(nl - 1):
                w[j] = w[j + 1]
                sg[j] = sg[j + 1]
            for j in range(1, nl):
                b[j] = b[j + 1]
            nl -= 1
        elif k == nl - 1:  # the last lobe joins the one before
            w[nl - 2] += w[nl - 1]
            b[nl - 1] = b[nl]
            nl -= 1
        else:  # an inner lobe and its two neighbours (of the other sign) become one lobe
            w[k - 1] += w[k] + w[k + 1]
            for j in range(k, nl - 2):
                w[j] = w[j + 2]
                sg[j] = sg[j + 2]
            for j in range(k, nl - 1):
                b[j] = b[j + 2]
            nl -= 2
    out = np.empty(nl - 1)
    for j in range(nl - 1):
        out[j] = b[j + 1]
    return sg[0], out


#: the integrator's step while :func:`search` compares the structures [s]
SEARCH_STEP = 0.04
#: the integrator's step of the motion returned [s]
STEP = 0.004
#: the motion's end: max |F| [rad]
TOL = 1e-11
#: torque samples of the answer whose lobes start the search
SAMPLES = 401
#: the answer array's ``curve`` of a bang-bang motion (beside :data:`store.adapt.CURVE_SPLINE`, ``CURVE_HERMITE``)
CURVE_BANG_BANG = 2
#: the structures (n1, n2) tried by :func:`search`, fewest unknowns first
STRUCTURES = ((1, 2), (2, 1), (2, 2), (3, 1), (3, 2))


def _start(t: np.ndarray, tau: np.ndarray, n: int) -> tuple[float, np.ndarray]:
    """One joint's first sign and n switching instants from its torque samples (:func:`lobes`); where the samples
    have fewer lobes, short arcs (1 % of T each) are added at the end, then at the start, in turn."""
    s0, sw = lobes(t, tau, n)
    T = float(t[-1])
    sw = list(sw)
    k = 0
    while len(sw) < n:
        if k % 2 == 0:
            sw.append(T * (1.0 - 0.01 * (k // 2 + 1)))
        else:
            sw.insert(0, T * 0.01 * (k // 2 + 1))
            s0 = -s0
        k += 1
    return float(s0), np.sort(np.asarray(sw, dtype=float))


def search(
    prm: np.ndarray,
    qa: np.ndarray,
    qb: np.ndarray,
    t: np.ndarray,
    tau: np.ndarray,
    margin: float,
    h: float,
    tol: float,
    structures=STRUCTURES,
    h_search: float = SEARCH_STEP,
) -> tuple[int, np.ndarray | None, int, float, float, int]:
    """The fastest bang-bang motion from q_A to q_B among ``structures``, each started from the torque samples
    ``tau`` (N, 2) at the instants ``t`` (N,) of a motion between the same ends (:func:`lobes`).

    Each structure is solved with the integrator's step ``h_search``; the fastest solution is then solved again
    at ``h`` (:func:`settle`; the next fastest where that fails). Returns (status, z, n1, s1, s2, tried):
    :data:`OK` and that solution, or the last structure's error code and ``None``.
    """
    found = []
    status = ERR_START
    qa1, qa2, qb1, qb2 = float(qa[0]), float(qa[1]), float(qb[0]), float(qb[1])
    for n1, n2 in structures:
        s1, w1 = _start(t, tau[:, 0], n1)
        s2, w2 = _start(t, tau[:, 1], n2)
        z0 = np.concatenate([w1, w2, [float(t[-1])]])
        try:
            status, z = solve(prm, qa1, qa2, qb1, qb2, z0, n1, s1, s2, margin, h_search, 1e-9)
        except np.linalg.LinAlgError as exc:  # guarded against in the solver; reported, not raised, where it happens
            logger.warning("bang-bang search, structure (%d, %d): %s", n1, n2, exc)
            status = ERR_LINALG
        if status == OK:
            found.append((float(z[-1]), len(found), z, n1, s1, s2))
    for _, _, z, n1, s1, s2 in sorted(found):
        try:
            settled = settle(prm, qa1, qa2, qb1, qb2, z, n1, s1, s2, margin, h, tol)
        except np.linalg.LinAlgError as exc:
            logger.warning("bang-bang search, settling structure (%d, %d): %s", n1, z.shape[0] - 1 - n1, exc)
            settled = False
        if settled:
            return OK, z, n1, s1, s2, len(structures)
    return (status if not found else ERR_SETTLE), None, 0, 0.0, 0.0, len(structures)


def answer_array(
    prm: np.ndarray, template: np.ndarray, K: int, qa: np.ndarray, qb: np.ndarray, z: np.ndarray,
    n1: int, s1: float, s2: float, margin: float, h: float = STEP,
) -> np.ndarray:  # fmt: skip
    """The answer array (:data:`store.adapt.HEADER` layout) of the bang-bang motion z between qa and qb.

    The header is ``template``'s (the answer refined) with T, the nominal step, the curve
    (:data:`CURVE_BANG_BANG`), the pieces, the order and the time scale (``template``'s times T over its T) set;
    the K knots are the motion at K equally spaced instants, the ends exactly qa and qb.
    """
    breaks, coef = motion(prm, float(qa[0]), float(qa[1]), float(qb[0]), float(qb[1]), z, n1, s1, s2, margin, h)
    T = float(breaks[-1])
    n = coef.shape[1]
    oh = len(HEADER)
    out = np.empty(oh + 3 * K + n + 1 + coef.shape[0] * n * 2)
    out[:oh] = template[:oh]
    T0 = float(template[HEADER.index("T")])
    out[HEADER.index("k")] = template[HEADER.index("k")] * (T / T0) if T0 > 0.0 else 1.0
    out[HEADER.index("T")] = T
    out[HEADER.index("nominal_dt")] = T / (K - 1)
    out[HEADER.index("curve")] = CURVE_BANG_BANG
    out[HEADER.index("path_timed")] = 0.0
    out[HEADER.index("candidates")] = 1.0
    out[HEADER.index("mirrored")] = 0.0
    out[HEADER.index("reversed")] = 0.0
    tk = np.linspace(0.0, T, K)
    out[oh : oh + K] = tk
    qk = PPoly(coef, breaks)(tk)
    qk[0] = qa
    qk[-1] = qb
    out[oh + K : oh + 3 * K] = qk.reshape(-1)
    _write_motion(out, K, breaks, coef)
    return out
