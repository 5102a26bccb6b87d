r"""The compiled fitness kernels: :mod:`r2opt.fitness`'s rules in numba, strings as columns.

This is the same fitness as :func:`r2opt.evaluate_strings` (the readable reference; every rule is
stated there), equal to it to round-off on the same strings (tested), arranged for speed:

* **Strings as columns.** A population is an array ``Z`` of shape (3 + 2n, N), one string per
  column, with the fixed ends inside: row 0 is Δt, rows 1 + 2j and 2 + 2j hold (q1, q2)^j for
  j = 0 … n (q^0 = start and q^n = goal repeated in every column). Inner loops run over the
  columns with straight-line arithmetic, so LLVM vectorises them across strings.
* **Angle-sum identities.** Per configuration only sin/cos of q1 and q2 are evaluated;
  cos(q1+q2) = c1 c2 − s1 s2 and sin(q1+q2) = s1 c2 + c1 s2 (kinematics and torques).
* **A vectorisable sin/cos** (:func:`r2opt.kernel_ops.sincos`): Cody–Waite reduction by π/2 and
  the fdlibm minimax polynomials on [−π/4, π/4], branch-free quadrant selection (≤ 2.3e-16 off
  libm on [−30, 30], tested).
* **Unrolled for m = 7.** :func:`r2opt._kernel_n8.base_n8` is generated source
  (:mod:`r2opt._kernel_source`): the whole string in local variables, one store per string.
* **The dense torque term from spline moments** (:func:`dense_excess`). The clamped cubic spline
  through Q has second derivatives M = A Q at the knots (A read off :func:`r2opt.spline_stencil`);
  inside interval j, at θ ∈ [0, 1] (s = j + θ, in units of Δt)::

      q(θ)   = (1−θ) Q_j + θ Q_{j+1} + [((1−θ)³ − (1−θ)) M_j + (θ³ − θ) M_{j+1}] / 6
      q'(θ)  = Q_{j+1} − Q_j + [−(3(1−θ)² − 1) M_j + (3θ² − 1) M_{j+1}] / 6
      q''(θ) = (1−θ) M_j + θ M_{j+1},          q̇ = q'/Δt,  q̈ = q''/Δt²

  which is the spline :func:`r2opt.evaluate_strings` evaluates through its stencil.
* Torques come from :func:`r2opt.dynamics.torque_from_trig`, compiled (no second copy).

:func:`fitness_f` is the GA's hot path (f only); :func:`fitness_loops` is the general loop kernel
(any m and S) that also returns the six parts, T and E_a; :func:`evaluate_strings_fast` and
:func:`fitness_fast` are numpy-facing wrappers for tests and benchmarks.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from ._kernel_n8 import base_n8, moments_n8
from .arm import Arm
from .fitness import FitnessBreakdown, FitnessSpec, spline_stencil
from .kernel_ops import sincos, spline_point, torque
from .kernel_params import (
    PRM_BETA1,
    PRM_BETA2,
    PRM_BETA3,
    PRM_BETA4,
    PRM_BETA5,
    PRM_BETA6,
    PRM_DENSE,
    PRM_ENERGY,
    PRM_G,
    PRM_L1,
    PRM_L2,
    PRM_M1,
    PRM_M2,
    PRM_POINTS,
    PRM_TAU1_MAX,
    PRM_TAU2_MAX,
    kernel_params,
)

__all__ = [
    "OUT_ROWS",
    "KernelData",
    "Scratch",
    "kernel_data",
    "sincos",
    "torque",
    "fitness_f",
    "fitness_loops",
    "dense_excess",
    "columns_from_strings",
    "evaluate_strings_fast",
    "fitness_fast",
]

#: rows of :func:`fitness_loops`' output, in order
OUT_ROWS: tuple[str, ...] = ("f", "f_mc", "qd", "qdd", "pd", "pdd", "f_ot", "T", "E_a")


def moment_matrix(n: int, S: int) -> np.ndarray:
    """A (n+1, n+1): second derivatives (per unit knot spacing) of the clamped spline at the knots,
    M = A Q, read off :func:`r2opt.spline_stencil` (the reference's own spline)."""
    _, _, _, W2 = spline_stencil(n, S)
    per = S + 1
    return np.ascontiguousarray(W2[[j * per for j in range(n)] + [W2.shape[0] - 1]])


def dense_weights(S: int) -> np.ndarray:
    """(6, S+2): per θ_t = t/(S+1), t = 0 … S, and θ = 1, the weights
    (1−θ, θ, ((1−θ)³−(1−θ))/6, (θ³−θ)/6, −(3(1−θ)²−1)/6, (3θ²−1)/6) of the formulas above."""
    per = S + 1
    th = np.concatenate([np.arange(per) / per, [1.0]])
    u = 1.0 - th
    w = np.stack([u, th, (u**3 - u) / 6.0, (th**3 - th) / 6.0, -(3.0 * u * u - 1.0) / 6.0, (3.0 * th * th - 1.0) / 6.0])
    return np.ascontiguousarray(w)


class KernelData:
    """Everything the kernel needs besides the strings: packed parameters and spline tables.

    ``prm`` = [l1, l2, m1, m2, g, τ1max, τ2max, β1 … β6, energy?, dense?, S]
    (:func:`r2opt.kernel_params.kernel_params`; the kernels read it by the names of that module);
    ``amom`` (n+1, n+1) maps knot values to spline moments M = A Q (in units of Δt);
    ``coef`` (6, S+2): per dense point θ_t = t/(S+1), t = 0 … S, and θ = 1 (the end point), the
    weights (1−θ, θ, ((1−θ)³−(1−θ))/6, (θ³−θ)/6, −(3(1−θ)²−1)/6, (3θ²−1)/6).
    """

    __slots__ = ("prm", "amom", "coef", "n", "spec")

    def __init__(self, arm: Arm, spec: FitnessSpec) -> None:
        n, S = spec.n, spec.points_per_interval
        self.n, self.spec = n, spec
        self.prm = kernel_params(arm, spec)
        self.amom = moment_matrix(n, S)
        self.coef = dense_weights(S)


_CACHE: dict = {}


def kernel_data(arm: Arm, spec: FitnessSpec) -> KernelData:
    """Cached :class:`KernelData` per (arm, spec)."""
    key = (arm, spec)
    kd = _CACHE.get(key)
    if kd is None:
        kd = _CACHE[key] = KernelData(arm, spec)
    return kd


def work_rows(n: int) -> int:
    """Rows of the kernel's scratch array for n intervals."""
    return 20 + 6 * (n + 1)


@nb.njit(cache=True)
def fitness_loops(Z, i0, i1, prm, amom, coef, out, work):
    """The loop kernel: any n and S; per-configuration state in the scratch rows of ``work``.

    ``work`` is scratch of at least (:func:`work_rows` (n), N). Columns outside [i0, i1) are
    left untouched.
    """
    n = (Z.shape[0] - 1) // 2 - 1
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    t1m, t2m = prm[PRM_TAU1_MAX], prm[PRM_TAU2_MAX]
    energy = prm[PRM_ENERGY] != 0.0
    dense = prm[PRM_DENSE] != 0.0
    S = int(prm[PRM_POINTS])
    inv = work[0]
    aE, aqd, aqdd, apd, apdd, aot = work[1], work[2], work[3], work[4], work[5], work[6]
    pt1, pt2, ppx, ppy, pdist = work[7], work[8], work[9], work[10], work[11]
    # trig of every configuration, kept for the dense term: rows 20 + 4j … 20 + 4j + 3
    tb = 20
    mb = 20 + 4 * (n + 1)  # spline moments: rows mb + 2j, mb + 2j + 1

    # the fixed ends: one sin/cos each, shared by all columns
    s1a, c1a = sincos(Z[1, i0])
    s2a, c2a = sincos(Z[2, i0])
    s1b, c1b = sincos(Z[1 + 2 * n, i0])
    s2b, c2b = sincos(Z[2 + 2 * n, i0])
    c12a, s12a = c1a * c2a - s1a * s2a, s1a * c2a + c1a * s2a
    pxa, pya = l1 * c1a + l2 * c12a, l1 * s1a + l2 * s12a

    # j = 0: rest, w = 0, a^0 = v^1 / Δt
    for i in range(i0, i1):
        iv = 1.0 / Z[0, i]
        inv[i] = iv
        a1 = (Z[3, i] - Z[1, i]) * iv * iv
        a2 = (Z[4, i] - Z[2, i]) * iv * iv
        t1, t2 = torque(l1, l2, m1, m2, g, c1a, c12a, s2a, c2a, 0.0, 0.0, a1, a2)
        pt1[i], pt2[i] = t1, t2
        ppx[i], ppy[i] = pxa, pya
        pdist[i] = 0.0
        aE[i] = 0.0
        aqd[i] = 0.0
        aqdd[i] = a1 * a1 + a2 * a2
        apd[i] = 0.0
        apdd[i] = 0.0
        aot[i] = 0.0
        work[tb, i], work[tb + 1, i], work[tb + 2, i], work[tb + 3, i] = s1a, c1a, s2a, c2a

    # j = 1 … n
    for j in range(1, n + 1):
        r, rp = 1 + 2 * j, 2 * j - 1
        rn = r + 2 if j < n else r
        inner = 1.0 if j < n else 0.0
        pm = 1.0 if j >= 2 else 0.0
        last = j == n
        for i in range(i0, i1):
            iv = inv[i]
            q1, q2 = Z[r, i], Z[r + 1, i]
            dq1, dq2 = q1 - Z[rp, i], q2 - Z[rp + 1, i]
            vi1, vi2 = dq1 * iv, dq2 * iv
            vo1, vo2 = (Z[rn, i] - q1) * iv, (Z[rn + 1, i] - q2) * iv
            w1, w2 = 0.5 * (vi1 + vo1) * inner, 0.5 * (vi2 + vo2) * inner
            a1, a2 = (vo1 - vi1) * iv, (vo2 - vi2) * iv
            if last:
                s1, c1, s2, c2 = s1b, c1b, s2b, c2b
            else:
                s1, c1 = sincos(q1)
                s2, c2 = sincos(q2)
            c12 = c1 * c2 - s1 * s2
            s12 = s1 * c2 + c1 * s2
            t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, w1, w2, a1, a2)
            aE[i] += abs(0.5 * (pt1[i] + t1) * dq1) + abs(0.5 * (pt2[i] + t2) * dq2)
            aqd[i] += vi1 * vi1 + vi2 * vi2
            aqdd[i] += a1 * a1 + a2 * a2
            px, py = l1 * c1 + l2 * c12, l1 * s1 + l2 * s12
            dx, dy = px - ppx[i], py - ppy[i]
            d = math.sqrt(dx * dx + dy * dy)
            apd[i] += d * d
            dd = d - pdist[i]
            apdd[i] += dd * dd * pm
            aot[i] += (max(abs(t1) - t1m, 0.0) + max(abs(t2) - t2m, 0.0)) * inner
            pt1[i], pt2[i], ppx[i], ppy[i], pdist[i] = t1, t2, px, py, d
            k = tb + 4 * j
            work[k, i], work[k + 1, i], work[k + 2, i], work[k + 3, i] = s1, c1, s2, c2

    if dense:
        # spline moments M_j = Σ_r A[j, r] Q_r for both joints
        for j in range(n + 1):
            for jt in range(2):
                row = mb + 2 * j + jt
                for i in range(i0, i1):
                    work[row, i] = 0.0
                for rr in range(n + 1):
                    a = amom[j, rr]
                    if a != 0.0:
                        src = 1 + 2 * rr + jt
                        for i in range(i0, i1):
                            work[row, i] += a * Z[src, i]
        for i in range(i0, i1):
            aot[i] = 0.0
        for j in range(n + 1):
            jj = j if j < n else n - 1  # interval of the point; the end point is θ = 1 of the last
            ra, rb = 1 + 2 * jj, 3 + 2 * jj
            ma, mbb = mb + 2 * jj, mb + 2 * jj + 2
            tmax = S + 1 if j < n else 1
            for t in range(tmax):
                ti = t if j < n else S + 1
                u, th, qa, qb, da, db = coef[0, ti], coef[1, ti], coef[2, ti], coef[3, ti], coef[4, ti], coef[5, ti]
                knot = t == 0
                k = tb + 4 * j
                for i in range(i0, i1):
                    iv = inv[i]
                    Qa1, Qa2, Qb1, Qb2 = Z[ra, i], Z[ra + 1, i], Z[rb, i], Z[rb + 1, i]
                    Ma1, Ma2, Mb1, Mb2 = work[ma, i], work[ma + 1, i], work[mbb, i], work[mbb + 1, i]
                    qd1 = ((Qb1 - Qa1) + da * Ma1 + db * Mb1) * iv
                    qd2 = ((Qb2 - Qa2) + da * Ma2 + db * Mb2) * iv
                    qdd1 = (u * Ma1 + th * Mb1) * (iv * iv)
                    qdd2 = (u * Ma2 + th * Mb2) * (iv * iv)
                    if knot:
                        s1, c1, s2, c2 = work[k, i], work[k + 1, i], work[k + 2, i], work[k + 3, i]
                    else:
                        s1, c1 = sincos(u * Qa1 + th * Qb1 + qa * Ma1 + qb * Mb1)
                        s2, c2 = sincos(u * Qa2 + th * Qb2 + qa * Ma2 + qb * Mb2)
                    c12 = c1 * c2 - s1 * s2
                    t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, qd1, qd2, qdd1, qdd2)
                    aot[i] += max(abs(t1) - t1m, 0.0) + max(abs(t2) - t2m, 0.0)
        sc = 1.0 / (S + 1)
        for i in range(i0, i1):
            aot[i] *= sc

    b1, b2, b3 = prm[PRM_BETA1], prm[PRM_BETA2], prm[PRM_BETA3]
    b4, b5, b6 = prm[PRM_BETA4], prm[PRM_BETA5], prm[PRM_BETA6]
    for i in range(i0, i1):
        T = n * Z[0, i]
        fmc = aE[i] if energy else T
        out[0, i] = b1 * fmc + b2 * aqd[i] + b3 * aqdd[i] + b4 * apd[i] + b5 * apdd[i] + b6 * aot[i]
        out[1, i] = fmc
        out[2, i] = aqd[i]
        out[3, i] = aqdd[i]
        out[4, i] = apd[i]
        out[5, i] = apdd[i]
        out[6, i] = aot[i]
        out[7, i] = T
        out[8, i] = aE[i]


@nb.njit(cache=True, error_model="numpy")
def spline_moments(Z, i0, i1, amom, M):
    """M (2(n+1), N): spline moments M_j = Σ_r A[j, r] Q_r of both joints (row 2j + joint)."""
    n = (Z.shape[0] - 1) // 2 - 1
    if n == 8:
        moments_n8(Z, i0, i1, amom, M)
        return
    for j in range(n + 1):
        for jt in range(2):
            row = 2 * j + jt
            for i in range(i0, i1):
                M[row, i] = 0.0
            for r in range(n + 1):
                a = amom[j, r]
                src = 1 + 2 * r + jt
                for i in range(i0, i1):
                    M[row, i] += a * Z[src, i]


@nb.njit(cache=True, error_model="numpy")
def dense_excess(Z, i0, i1, prm, amom, coef, M, E, out):
    """Add β6 · (dense f_ot) of columns i0 … i1−1 to ``out``.

    ``M`` (2(n+1), N) and ``E`` (n(S+1)+1, N) are scratch: one vectorised loop per dense point
    stores that point's torque excess into its row of E (a loop that accumulates into an array
    instead does not vectorise), then the rows are summed per string.
    """
    n = (Z.shape[0] - 1) // 2 - 1
    t1m, t2m = prm[PRM_TAU1_MAX], prm[PRM_TAU2_MAX]
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    S = int(prm[PRM_POINTS])
    spline_moments(Z, i0, i1, amom, M)
    p = 0
    for j in range(n + 1):
        jj = j if j < n else n - 1  # the end point is θ = 1 of the last interval
        ra, rb, ma, mb = 1 + 2 * jj, 3 + 2 * jj, 2 * jj, 2 * jj + 2
        for t in range(S + 1 if j < n else 1):
            ti = t if j < n else S + 1
            u, th, qa, qb, da, db = coef[0, ti], coef[1, ti], coef[2, ti], coef[3, ti], coef[4, ti], coef[5, ti]
            for i in range(i0, i1):
                iv = 1.0 / Z[0, i]
                Qa1, Qa2, Qb1, Qb2 = Z[ra, i], Z[ra + 1, i], Z[rb, i], Z[rb + 1, i]
                Ma1, Ma2, Mb1, Mb2 = M[ma, i], M[ma + 1, i], M[mb, i], M[mb + 1, i]
                q1, q2, qd1, qd2, qdd1, qdd2 = spline_point(u, th, qa, qb, da, db, Qa1, Qa2, Qb1, Qb2,
                                                            Ma1, Ma2, Mb1, Mb2, iv)  # fmt: skip
                s1, c1 = sincos(q1)
                s2, c2 = sincos(q2)
                c12 = c1 * c2 - s1 * s2
                t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, qd1, qd2, qdd1, qdd2)
                E[p, i] = max(abs(t1) - t1m, 0.0) + max(abs(t2) - t2m, 0.0)
            p += 1
    sc = prm[PRM_BETA6] / (S + 1)
    for i in range(i0, i1):
        acc = 0.0
        for k in range(p):
            acc += E[k, i]
        out[i] += sc * acc


class Scratch:
    """Scratch arrays of the kernels for populations of up to N strings of n intervals."""

    __slots__ = ("M", "E", "parts", "work")

    def __init__(self, n: int, N: int, S: int = 3) -> None:
        self.M = np.empty((2 * (n + 1), N))
        self.E = np.empty((n * (S + 1) + 1, N))
        self.parts = np.empty((9, N))
        self.work = np.empty((work_rows(n), N))


@nb.njit(cache=True)
def fitness_f(Z, i0, i1, prm, amom, coef, out, M, E, parts, work):
    """f of the strings in columns i0 … i1−1 of ``Z`` (R, N) into ``out`` (N,): the GA's hot path.

    n = 8 (m = 7) runs the unrolled kernel :func:`r2opt._kernel_n8.base_n8` plus
    :func:`dense_excess`; any other n the loop kernel :func:`fitness_loops`.
    """
    n = (Z.shape[0] - 1) // 2 - 1
    if n == 8:
        base_n8(Z, i0, i1, prm, out)
        if prm[PRM_DENSE] != 0.0:
            dense_excess(Z, i0, i1, prm, amom, coef, M, E, out)
    else:
        fitness_loops(Z, i0, i1, prm, amom, coef, parts, work)
        for i in range(i0, i1):
            out[i] = parts[0, i]


def columns_from_strings(x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> np.ndarray:
    """Z (R, N) of strings x (N, 1 + 2m) with their fixed ends (one problem)."""
    x = np.asarray(x, dtype=float)
    N, L = x.shape
    n = (L - 1) // 2 + 1
    Z = np.empty((1 + 2 * (n + 1), N))
    Z[0] = x[:, 0]
    Z[1:3] = np.asarray(q_start, dtype=float).reshape(2, 1)
    Z[3 : 1 + 2 * n] = x[:, 1:].T
    Z[1 + 2 * n : 3 + 2 * n] = np.asarray(q_goal, dtype=float).reshape(2, 1)
    return Z


def _problems(x, q_start, q_goal, spec):
    x = np.asarray(x, dtype=float)
    if x.shape[-1] != spec.string_length:
        raise ValueError(f"strings of length {x.shape[-1]} do not match m = {spec.m} (need {spec.string_length})")
    if x.ndim not in (2, 3):
        raise ValueError(f"x must be (N, 1 + 2m) or (P, N, 1 + 2m), got shape {x.shape}")
    x3 = x if x.ndim == 3 else x[None]
    qs = np.broadcast_to(np.asarray(q_start, dtype=float), (x3.shape[0], 2))
    qg = np.broadcast_to(np.asarray(q_goal, dtype=float), (x3.shape[0], 2))
    return x, x3, qs, qg


def evaluate_strings_fast(
    x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, arm: Arm, spec: FitnessSpec = FitnessSpec()
) -> FitnessBreakdown:
    """:func:`r2opt.evaluate_strings` through the loop kernel :func:`fitness_loops`, all parts.

    ``x`` is (N, 1 + 2m) for one (q_start, q_goal) pair or (P, N, 1 + 2m) with (P, 2) ends.
    """
    x, x3, qs, qg = _problems(x, q_start, q_goal, spec)
    kd = kernel_data(arm, spec)
    P, N, _ = x3.shape
    res = np.empty((P, 9, N))
    work = np.empty((work_rows(spec.n), N))
    for p in range(P):
        fitness_loops(columns_from_strings(x3[p], qs[p], qg[p]), 0, N, kd.prm, kd.amom, kd.coef, res[p], work)
    rows = [res[:, k, :].reshape(x.shape[:-1]) for k in range(9)]
    return FitnessBreakdown(*rows)


def fitness_fast(
    x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, arm: Arm, spec: FitnessSpec = FitnessSpec()
) -> np.ndarray:
    """f of strings through the GA's hot path :func:`fitness_f` (shapes as :func:`evaluate_strings_fast`)."""
    x, x3, qs, qg = _problems(x, q_start, q_goal, spec)
    kd = kernel_data(arm, spec)
    P, N, _ = x3.shape
    sc = Scratch(spec.n, N, spec.points_per_interval)
    f = np.empty((P, N))
    for p in range(P):
        Z = columns_from_strings(x3[p], qs[p], qg[p])
        fitness_f(Z, 0, N, kd.prm, kd.amom, kd.coef, f[p], sc.M, sc.E, sc.parts, sc.work)
    return f.reshape(x.shape[:-1])
