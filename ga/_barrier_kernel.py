r"""The string problem as a smooth part plus penalised residuals, compiled (the barrier polish's functions).

f of :func:`r2opt.evaluate_strings` is split as

    f(x) = Φ(x) + Σ_i w_i · max(0, |c_i(x)| − L_i)

with the smooth part Φ = β1 T [time only] + β2 q̇ + β3 q̈ + β4 ṗ + β5 p̈ and the residuals c_i:

* torque samples (rows 0 … 2K−1, joint-interleaved): the paper's f_ot samples τ at the string's own
  configurations j = 1 … m (K = m, w = β6); the dense one at the clamped spline's n(S+1)+1 points
  (K = n(S+1)+1, w = β6/(S+1)); L_i = τ_max of the row's joint;
* energy terms (minimum energy only, rows 2K … 2K+2n−1): g_jk = ½(τ_k^{j−1} + τ_k^j) Δq_k^j with
  L = 0 and w = β1, so that w |g| sums to β1 E_a.

The rules and their order are those of :func:`r2opt.kernel.fitness_loops` (tested equal to f).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numba as nb
import numpy as np

from r2opt._kernel_ops import sincos, torque
from r2opt.arm import Arm
from r2opt.fitness import FitnessSpec
from r2opt.kernel import kernel_data

__all__ = ["ResidualData", "residual_data", "residual_columns", "penalised_f"]


class ResidualData:
    """Packed constants of :func:`residual_columns` for one (arm, spec).

    ``prm``, ``amom``, ``coef`` are :class:`r2opt.kernel.KernelData`'s; ``w`` and ``lim`` (R,) the
    residuals' weights w_i and limits L_i.
    """

    __slots__ = ("prm", "amom", "coef", "w", "lim", "n_torque", "n_rows", "spec")

    def __init__(self, arm: Arm, spec: FitnessSpec) -> None:
        kd = kernel_data(arm, spec)
        self.prm, self.amom, self.coef, self.spec = kd.prm, kd.amom, kd.coef, spec
        n, S = spec.n, spec.points_per_interval
        K = n * (S + 1) + 1 if spec.torque_term == "dense" else spec.m
        w_t = spec.beta[5] / (S + 1) if spec.torque_term == "dense" else spec.beta[5]
        n_e = 2 * n if spec.criterion == "energy" else 0
        self.n_torque, self.n_rows = 2 * K, 2 * K + n_e
        self.w = np.concatenate([np.full(2 * K, w_t), np.full(n_e, spec.beta[0])])
        self.lim = np.concatenate([np.tile(np.asarray(arm.tau_max, dtype=float), K), np.zeros(n_e)])


@lru_cache(maxsize=32)
def residual_data(arm: Arm, spec: FitnessSpec) -> ResidualData:
    """Cached :class:`ResidualData` per (arm, spec)."""
    return ResidualData(arm, spec)


@nb.njit(cache=True, error_model="numpy")
def residual_columns(Z, N, prm, amom, coef, phi, C, M, nt, W):
    """Φ and the residuals c of the first ``N`` columns of ``Z`` (the kernel's column layout).

    ``phi`` (≥ N,), ``C`` (R, ≥ N) receive Φ and c; ``M`` (2(n+1), ≥ N), ``nt`` (2(n+1), ≥ N) and
    ``W`` (8, ≥ N) are scratch (spline moments, node torques, per-column sums). Every inner loop
    runs over the columns with straight-line arithmetic, so that it vectorises.
    """
    n = (Z.shape[0] - 1) // 2 - 1
    l1, l2, m1, m2, g = prm[0], prm[1], prm[2], prm[3], prm[4]
    b1, b2, b3, b4, b5 = prm[7], prm[8], prm[9], prm[10], prm[11]
    energy = prm[13] != 0.0
    dense = prm[14] != 0.0
    S = int(prm[15])
    inv, aqd, aqdd, apd, apdd, pxp, pyp, dprev = W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7]
    for i in range(N):
        inv[i] = 1.0 / Z[0, i]
        aqd[i] = 0.0
        aqdd[i] = 0.0
        apd[i] = 0.0
        apdd[i] = 0.0
        dprev[i] = 0.0
        pxp[i] = 0.0
        pyp[i] = 0.0
    for j in range(n + 1):
        r = 1 + 2 * j
        has_in = 1.0 if j > 0 else 0.0
        has_out = 1.0 if j < n else 0.0
        inner = has_in * has_out
        rp = r - 2 if j > 0 else r
        rn = r + 2 if j < n else r
        pm = 1.0 if j >= 2 else 0.0
        for i in range(N):
            iv = inv[i]
            q1, q2 = Z[r, i], Z[r + 1, i]
            vi1, vi2 = (q1 - Z[rp, i]) * iv, (q2 - Z[rp + 1, i]) * iv
            vo1, vo2 = (Z[rn, i] - q1) * iv, (Z[rn + 1, i] - q2) * iv
            w1, w2 = 0.5 * (vi1 + vo1) * inner, 0.5 * (vi2 + vo2) * inner
            a1, a2 = (vo1 - vi1) * iv, (vo2 - vi2) * iv
            s1, c1 = sincos(q1)
            s2, c2 = sincos(q2)
            c12 = c1 * c2 - s1 * s2
            s12 = s1 * c2 + c1 * s2
            t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, w1, w2, a1, a2)
            nt[2 * j, i] = t1
            nt[2 * j + 1, i] = t2
            aqdd[i] += a1 * a1 + a2 * a2
            aqd[i] += vi1 * vi1 + vi2 * vi2
            px, py = l1 * c1 + l2 * c12, l1 * s1 + l2 * s12
            dx, dy = (px - pxp[i]) * has_in, (py - pyp[i]) * has_in
            d = math.sqrt(dx * dx + dy * dy)
            apd[i] += d * d
            dd = d - dprev[i]
            apdd[i] += dd * dd * pm
            dprev[i] = d
            pxp[i] = px
            pyp[i] = py
    tb = 0.0 if energy else b1 * n
    for i in range(N):
        phi[i] = tb * Z[0, i] + b2 * aqd[i] + b3 * aqdd[i] + b4 * apd[i] + b5 * apdd[i]
    row = 0
    if dense:
        for j in range(n + 1):
            for jt in range(2):
                mrow = 2 * j + jt
                for i in range(N):
                    M[mrow, i] = 0.0
                for rr in range(n + 1):
                    a = amom[j, rr]
                    if a != 0.0:
                        src = 1 + 2 * rr + jt
                        for i in range(N):
                            M[mrow, i] += a * Z[src, i]
        for j in range(n + 1):
            jj = j if j < n else n - 1
            ra, rb, ma, mb = 1 + 2 * jj, 3 + 2 * jj, 2 * jj, 2 * jj + 2
            for t in range(S + 1 if j < n else 1):
                ti = t if j < n else S + 1
                u, th, qa, qb, da, db = coef[0, ti], coef[1, ti], coef[2, ti], coef[3, ti], coef[4, ti], coef[5, ti]
                knot = 1.0 if t == 0 else 0.0  # a knot: the node's own configuration
                kr = 1 + 2 * j
                for i in range(N):
                    iv = inv[i]
                    Qa1, Qa2, Qb1, Qb2 = Z[ra, i], Z[ra + 1, i], Z[rb, i], Z[rb + 1, i]
                    Ma1, Ma2, Mb1, Mb2 = M[ma, i], M[ma + 1, i], M[mb, i], M[mb + 1, i]
                    qq1 = knot * Z[kr, i] + (1.0 - knot) * (u * Qa1 + th * Qb1 + qa * Ma1 + qb * Mb1)
                    qq2 = knot * Z[kr + 1, i] + (1.0 - knot) * (u * Qa2 + th * Qb2 + qa * Ma2 + qb * Mb2)
                    qd1 = ((Qb1 - Qa1) + da * Ma1 + db * Mb1) * iv
                    qd2 = ((Qb2 - Qa2) + da * Ma2 + db * Mb2) * iv
                    qdd1 = (u * Ma1 + th * Mb1) * (iv * iv)
                    qdd2 = (u * Ma2 + th * Mb2) * (iv * iv)
                    s1, c1 = sincos(qq1)
                    s2, c2 = sincos(qq2)
                    c12 = c1 * c2 - s1 * s2
                    t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, qd1, qd2, qdd1, qdd2)
                    C[row, i] = t1
                    C[row + 1, i] = t2
                row += 2
    else:
        for j in range(1, n):
            for i in range(N):
                C[row, i] = nt[2 * j, i]
                C[row + 1, i] = nt[2 * j + 1, i]
            row += 2
    if energy:
        for j in range(1, n + 1):
            r = 1 + 2 * j
            for i in range(N):
                C[row, i] = 0.5 * (nt[2 * j - 2, i] + nt[2 * j, i]) * (Z[r, i] - Z[r - 2, i])
                C[row + 1, i] = 0.5 * (nt[2 * j - 1, i] + nt[2 * j + 1, i]) * (Z[r + 1, i] - Z[r - 1, i])
            row += 2


def penalised_f(x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, rd: ResidualData) -> float:
    """f(x) = Φ + Σ w_i max(0, |c_i| − L_i) of one string (for the tests: equals evaluate_strings' f)."""
    from r2opt.kernel import columns_from_strings

    Z = columns_from_strings(np.asarray(x, dtype=float)[None], q_start, q_goal)
    n = rd.spec.n
    phi, C = np.empty(1), np.empty((rd.n_rows, 1))
    scratch = np.empty((2 * (n + 1), 1))
    residual_columns(Z, 1, rd.prm, rd.amom, rd.coef, phi, C, scratch, scratch.copy(), np.empty((8, 1)))
    return float(phi[0] + rd.w @ np.maximum(np.abs(C[:, 0]) - rd.lim, 0.0))
