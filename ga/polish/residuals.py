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

from r2opt import Arm, FitnessSpec, spline_stencil
from r2opt.kernel import columns_from_strings, kernel_data
from r2opt.kernel_ops import sincos, spline_point, torque
from r2opt.kernel_params import (
    PRM_BETA1,
    PRM_BETA2,
    PRM_BETA3,
    PRM_BETA4,
    PRM_BETA5,
    PRM_DENSE,
    PRM_ENERGY,
    PRM_G,
    PRM_L1,
    PRM_L2,
    PRM_M1,
    PRM_M2,
    PRM_POINTS,
)

__all__ = ["ResidualData", "residual_data", "residual_columns", "residual_jacobian", "penalised_f"]


class ResidualData:
    """Packed constants of :func:`residual_columns` for one (arm, spec).

    ``prm`` (:mod:`r2opt.kernel_params`), ``amom``, ``coef`` are :class:`r2opt.kernel.KernelData`'s;
    ``w`` and ``lim`` (R,) the residuals' weights w_i and limits L_i; ``torque_samples`` K, the torque samples
    (rows 0 … 2K − 1).
    """

    __slots__ = ("prm", "amom", "coef", "w", "lim", "n_rows", "torque_samples", "spec", "W0", "W1", "W2")

    def __init__(self, arm: Arm, spec: FitnessSpec) -> None:
        kd = kernel_data(arm, spec)
        self.prm, self.amom, self.coef, self.spec = kd.prm, kd.amom, kd.coef, spec
        n, S = spec.n, spec.points_per_interval
        K = n * (S + 1) + 1 if spec.torque_term == "dense" else spec.m
        self.torque_samples = K  # the torque rows come first: 2K of them, joint-interleaved
        w_t = spec.beta[5] / (S + 1) if spec.torque_term == "dense" else spec.beta[5]
        n_e = 2 * n if spec.criterion == "energy" else 0
        self.n_rows = 2 * K + n_e
        self.w = np.concatenate([np.full(2 * K, w_t), np.full(n_e, spec.beta[0])])
        self.lim = np.concatenate([np.tile(np.asarray(arm.tau_max, dtype=float), K), np.zeros(n_e)])
        _, W0, W1, W2 = spline_stencil(n, S)  # the dense points' maps from knots (their order is the kernel's)
        self.W0, self.W1, self.W2 = (np.ascontiguousarray(a) for a in (W0, W1, W2))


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
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    b1, b2, b3, b4, b5 = prm[PRM_BETA1], prm[PRM_BETA2], prm[PRM_BETA3], prm[PRM_BETA4], prm[PRM_BETA5]
    energy = prm[PRM_ENERGY] != 0.0
    dense = prm[PRM_DENSE] != 0.0
    S = int(prm[PRM_POINTS])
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
                for i in range(N):
                    Qa1, Qa2, Qb1, Qb2 = Z[ra, i], Z[ra + 1, i], Z[rb, i], Z[rb + 1, i]
                    Ma1, Ma2, Mb1, Mb2 = M[ma, i], M[ma + 1, i], M[mb, i], M[mb + 1, i]
                    qq1, qq2, qd1, qd2, qdd1, qdd2 = spline_point(u, th, qa, qb, da, db, Qa1, Qa2, Qb1, Qb2,
                                                                  Ma1, Ma2, Mb1, Mb2, inv[i])  # fmt: skip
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


@nb.njit(inline="always")
def _torque_partials(l1, l2, m1, m2, g, s1, c1, s2, c2, v1, v2, a1, a2):
    """τ of eq. (9) and its partials in (q1, q2, v1, v2, a1, a2), all from the one formula.

    Returns (τ1, τ2, then ∂τ1/∂(q1, q2, v1, v2, a1, a2), then the same for τ2). No second copy of
    the dynamics: :func:`r2opt.dynamics.torque_from_trig` is affine in a and in each of cos q1,
    cos(q1+q2), sin q2, cos q2 separately, and (at a = 0, g = 0) a quadratic form in v without a linear
    term, so differences of it at unit steps are its exact partials; the chain rule through
    ∂cos q1/∂q1 = −sin q1, ∂cos(q1+q2)/∂q = −sin(q1+q2), ∂sin q2/∂q2 = cos q2, ∂cos q2/∂q2 = −sin q2
    gives those in q.
    """
    c12 = c1 * c2 - s1 * s2
    s12 = s1 * c2 + c1 * s2
    t1, t2 = torque(l1, l2, m1, m2, g, c1, c12, s2, c2, v1, v2, a1, a2)
    # ∂/∂a: the mass matrix's columns (no gravity, no velocity)
    ta11, ta21 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, 0.0, 0.0, 1.0, 0.0)
    ta12, ta22 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, 0.0, 0.0, 0.0, 1.0)
    # ∂/∂v: exact central differences of the quadratic form
    p1, p2 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, v1 + 1.0, v2, 0.0, 0.0)
    q1, q2 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, v1 - 1.0, v2, 0.0, 0.0)
    tv11, tv21 = 0.5 * (p1 - q1), 0.5 * (p2 - q2)
    p1, p2 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, v1, v2 + 1.0, 0.0, 0.0)
    q1, q2 = torque(l1, l2, m1, m2, 0.0, c1, c12, s2, c2, v1, v2 - 1.0, 0.0, 0.0)
    tv12, tv22 = 0.5 * (p1 - q1), 0.5 * (p2 - q2)
    # ∂/∂(cos q1, cos(q1+q2), sin q2, cos q2): differences between 1 and 0 of an affine function
    p1, p2 = torque(l1, l2, m1, m2, g, 1.0, c12, s2, c2, v1, v2, a1, a2)
    q1, q2 = torque(l1, l2, m1, m2, g, 0.0, c12, s2, c2, v1, v2, a1, a2)
    dc1_1, dc1_2 = p1 - q1, p2 - q2
    p1, p2 = torque(l1, l2, m1, m2, g, c1, 1.0, s2, c2, v1, v2, a1, a2)
    q1, q2 = torque(l1, l2, m1, m2, g, c1, 0.0, s2, c2, v1, v2, a1, a2)
    dc12_1, dc12_2 = p1 - q1, p2 - q2
    p1, p2 = torque(l1, l2, m1, m2, g, c1, c12, 1.0, c2, v1, v2, a1, a2)
    q1, q2 = torque(l1, l2, m1, m2, g, c1, c12, 0.0, c2, v1, v2, a1, a2)
    ds2_1, ds2_2 = p1 - q1, p2 - q2
    p1, p2 = torque(l1, l2, m1, m2, g, c1, c12, s2, 1.0, v1, v2, a1, a2)
    q1, q2 = torque(l1, l2, m1, m2, g, c1, c12, s2, 0.0, v1, v2, a1, a2)
    dcc2_1, dcc2_2 = p1 - q1, p2 - q2
    t1_q1 = -dc1_1 * s1 - dc12_1 * s12
    t2_q1 = -dc1_2 * s1 - dc12_2 * s12
    t1_q2 = -dc12_1 * s12 + ds2_1 * c2 - dcc2_1 * s2
    t2_q2 = -dc12_2 * s12 + ds2_2 * c2 - dcc2_2 * s2
    return (t1, t2, t1_q1, t1_q2, tv11, tv12, ta11, ta12, t2_q1, t2_q2, tv21, tv22, ta21, ta22)


@nb.njit(cache=True, error_model="numpy")
def residual_jacobian(x, qs, qg, prm, W0, W1, W2, C, gphi, J, Q, T):
    """Φ, the residuals c (into ``C``) and their exact derivatives in x (``gphi``, ``J`` (R, L)) of one string.

    Returns Φ. ``Q`` (n+1, 2) and ``T`` (n+1, 14) are scratch (knots; node torques with partials).
    The dense points' q, q̇Δt, q̈Δt² are W0 Q, W1 Q, W2 Q (:func:`r2opt.spline_stencil`, the kernel's
    own spline), so ∂τ_k/∂Q_r = τ_q W0[k, r] + τ_v W1[k, r]/Δt + τ_a W2[k, r]/Δt² per joint, and
    q̇ ∝ 1/Δt, q̈ ∝ 1/Δt² give ∂τ_k/∂Δt = −(τ_v·v + 2 τ_a·a)/Δt. Node j has v = (Q_j − Q_{j−1})/Δt in
    and out, w = ½(v_in + v_out) inside, a = (v_out − v_in)/Δt.
    """
    L = x.size
    n = (L - 1) // 2 + 1
    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    b1, b2, b3, b4, b5 = prm[PRM_BETA1], prm[PRM_BETA2], prm[PRM_BETA3], prm[PRM_BETA4], prm[PRM_BETA5]
    energy = prm[PRM_ENERGY] != 0.0
    dense = prm[PRM_DENSE] != 0.0
    node_rows = energy or not dense
    dt = x[0]
    iv = 1.0 / dt
    iv2 = iv * iv
    Q[0, 0], Q[0, 1] = qs[0], qs[1]
    for j in range(1, n):
        Q[j, 0], Q[j, 1] = x[1 + 2 * (j - 1)], x[2 + 2 * (j - 1)]
    Q[n, 0], Q[n, 1] = qg[0], qg[1]
    R = C.shape[0]
    for k in range(L):
        gphi[k] = 0.0
    for i in range(R):
        for k in range(L):
            J[i, k] = 0.0

    # ---- nodes: torques with partials (T rows), the smooth part and its gradient
    qd = 0.0
    qdd = 0.0
    pd = 0.0
    pdd = 0.0
    dprev = 0.0
    gd_prev0, gd_prev1, gd_prev2, gd_prev3 = 0.0, 0.0, 0.0, 0.0  # ∂d_{j-1}/∂(Q_{j-2}, Q_{j-1}) (2 joints each)
    pxp, pyp = 0.0, 0.0
    jx_p1, jx_p2, jy_p1, jy_p2 = 0.0, 0.0, 0.0, 0.0  # ∂p_{j-1}/∂q of the previous node
    for j in range(n + 1):
        has_in = 1.0 if j > 0 else 0.0
        has_out = 1.0 if j < n else 0.0
        inner = has_in * has_out
        q1, q2 = Q[j, 0], Q[j, 1]
        vi1 = (q1 - Q[j - 1, 0]) * iv if j > 0 else 0.0
        vi2 = (q2 - Q[j - 1, 1]) * iv if j > 0 else 0.0
        vo1 = (Q[j + 1, 0] - q1) * iv if j < n else 0.0
        vo2 = (Q[j + 1, 1] - q2) * iv if j < n else 0.0
        w1, w2 = 0.5 * (vi1 + vo1) * inner, 0.5 * (vi2 + vo2) * inner
        a1, a2 = (vo1 - vi1) * iv, (vo2 - vi2) * iv
        s1, c1 = sincos(q1)
        s2, c2 = sincos(q2)
        if node_rows:  # the node torques enter only the paper's f_ot and E_a, never Φ
            r = _torque_partials(l1, l2, m1, m2, g, s1, c1, s2, c2, w1, w2, a1, a2)
            for p in range(14):
                T[j, p] = r[p]
        # q̇ = Σ|v_in|², q̈ = Σ|a|²: gradients in the knots (fixed ends drop out below)
        qd += vi1 * vi1 + vi2 * vi2
        qdd += a1 * a1 + a2 * a2
        if j > 0:  # ∂|v_in|²/∂Q_j = 2 v_in/Δt, ∂/∂Q_{j−1} = −2 v_in/Δt
            _add_q(gphi, n, j, 0, b2 * 2.0 * vi1 * iv)
            _add_q(gphi, n, j, 1, b2 * 2.0 * vi2 * iv)
            _add_q(gphi, n, j - 1, 0, -b2 * 2.0 * vi1 * iv)
            _add_q(gphi, n, j - 1, 1, -b2 * 2.0 * vi2 * iv)
        # a = (Q_{j+1} − Q_j)·out/Δt² − (Q_j − Q_{j−1})·in/Δt²
        for jt in range(2):
            aj = a1 if jt == 0 else a2
            gq = b3 * 2.0 * aj * iv2
            if j < n:
                _add_q(gphi, n, j + 1, jt, gq)
            if j > 0:
                _add_q(gphi, n, j - 1, jt, gq)
            _add_q(gphi, n, j, jt, -gq * (has_in + has_out))
        # ṗ = Σ d_j², p̈ = Σ (d_j − d_{j−1})²
        c12 = c1 * c2 - s1 * s2
        s12 = s1 * c2 + c1 * s2
        px, py = l1 * c1 + l2 * c12, l1 * s1 + l2 * s12
        jx1, jx2 = -l1 * s1 - l2 * s12, -l2 * s12
        jy1, jy2 = l1 * c1 + l2 * c12, l2 * c12
        if j > 0:
            dx, dy = px - pxp, py - pyp
            d = math.sqrt(dx * dx + dy * dy)
            pd += d * d
            # ∂d²: 2(Δp)·∂p_j and −2(Δp)·∂p_{j−1}
            _add_q(gphi, n, j, 0, b4 * 2.0 * (dx * jx1 + dy * jy1))
            _add_q(gphi, n, j, 1, b4 * 2.0 * (dx * jx2 + dy * jy2))
            _add_q(gphi, n, j - 1, 0, -b4 * 2.0 * (dx * jx_p1 + dy * jy_p1))
            _add_q(gphi, n, j - 1, 1, -b4 * 2.0 * (dx * jx_p2 + dy * jy_p2))
            if d > 0.0:
                gd0 = -(dx * jx_p1 + dy * jy_p1) / d  # ∂d_j/∂Q_{j−1}
                gd1 = -(dx * jx_p2 + dy * jy_p2) / d
                gd2 = (dx * jx1 + dy * jy1) / d  # ∂d_j/∂Q_j
                gd3 = (dx * jx2 + dy * jy2) / d
            else:
                gd0, gd1, gd2, gd3 = 0.0, 0.0, 0.0, 0.0
            if j >= 2:
                dd = d - dprev
                pdd += dd * dd
                f = b5 * 2.0 * dd
                # d_j depends on Q_{j−1}, Q_j; d_{j−1} on Q_{j−2}, Q_{j−1}
                _add_q(gphi, n, j - 1, 0, f * (gd0 - gd_prev2))
                _add_q(gphi, n, j - 1, 1, f * (gd1 - gd_prev3))
                _add_q(gphi, n, j, 0, f * gd2)
                _add_q(gphi, n, j, 1, f * gd3)
                _add_q(gphi, n, j - 2, 0, -f * gd_prev0)
                _add_q(gphi, n, j - 2, 1, -f * gd_prev1)
            dprev = d
            gd_prev0, gd_prev1, gd_prev2, gd_prev3 = gd0, gd1, gd2, gd3
        pxp, pyp = px, py
        jx_p1, jx_p2, jy_p1, jy_p2 = jx1, jx2, jy1, jy2
    phi = (0.0 if energy else b1 * n * dt) + b2 * qd + b3 * qdd + b4 * pd + b5 * pdd
    gphi[0] = (0.0 if energy else b1 * n) - 2.0 * b2 * qd * iv - 4.0 * b3 * qdd * iv

    # ---- residual rows
    row = 0
    if dense:
        K = W0.shape[0]
        for k in range(K):
            q1 = 0.0
            q2 = 0.0
            p1 = 0.0
            p2 = 0.0
            r1 = 0.0
            r2 = 0.0
            for rr in range(n + 1):
                q1 += W0[k, rr] * Q[rr, 0]
                q2 += W0[k, rr] * Q[rr, 1]
                p1 += W1[k, rr] * Q[rr, 0]
                p2 += W1[k, rr] * Q[rr, 1]
                r1 += W2[k, rr] * Q[rr, 0]
                r2 += W2[k, rr] * Q[rr, 1]
            v1, v2, a1, a2 = p1 * iv, p2 * iv, r1 * iv2, r2 * iv2
            s1, c1 = sincos(q1)
            s2, c2 = sincos(q2)
            t = _torque_partials(l1, l2, m1, m2, g, s1, c1, s2, c2, v1, v2, a1, a2)
            for jt in range(2):
                o = 2 + 6 * jt
                tq1, tq2, tv1, tv2, ta1, ta2 = t[o], t[o + 1], t[o + 2], t[o + 3], t[o + 4], t[o + 5]
                C[row + jt] = t[jt]
                J[row + jt, 0] = -(tv1 * v1 + tv2 * v2 + 2.0 * (ta1 * a1 + ta2 * a2)) * iv
                for rr in range(1, n):
                    col = 1 + 2 * (rr - 1)
                    J[row + jt, col] = tq1 * W0[k, rr] + tv1 * W1[k, rr] * iv + ta1 * W2[k, rr] * iv2
                    J[row + jt, col + 1] = tq2 * W0[k, rr] + tv2 * W1[k, rr] * iv + ta2 * W2[k, rr] * iv2
            row += 2
    else:
        for j in range(1, n):
            for jt in range(2):
                C[row + jt] = T[j, jt]
                _node_torque_row(J, row + jt, T, j, jt, n, Q, iv, 1.0)
            row += 2
    if energy:
        for j in range(1, n + 1):
            for jt in range(2):
                dq = Q[j, jt] - Q[j - 1, jt]
                tm = 0.5 * (T[j - 1, jt] + T[j, jt])
                C[row + jt] = tm * dq
                _node_torque_row(J, row + jt, T, j - 1, jt, n, Q, iv, 0.5 * dq)
                _node_torque_row(J, row + jt, T, j, jt, n, Q, iv, 0.5 * dq)
                if j < n:
                    J[row + jt, 1 + 2 * (j - 1) + jt] += tm
                if j > 1:
                    J[row + jt, 1 + 2 * (j - 2) + jt] -= tm
            row += 2
    return phi


@nb.njit(inline="always")
def _add_q(gphi, n, j, jt, v):
    """Add v to the gradient entry of knot j, joint jt (nothing for the fixed ends j = 0, n)."""
    if 0 < j < n:
        gphi[1 + 2 * (j - 1) + jt] += v


@nb.njit(inline="always")
def _node_torque_row(J, row, T, j, jt, n, Q, iv, scale):
    """Add scale · ∂τ_jt(node j)/∂x to J[row]: the node's w and a are linear in Q_{j−1}, Q_j, Q_{j+1}."""
    o = 2 + 6 * jt
    has_in = 1.0 if j > 0 else 0.0
    has_out = 1.0 if j < n else 0.0
    inner = has_in * has_out
    iv2 = iv * iv
    vi1 = (Q[j, 0] - Q[j - 1, 0]) * iv if j > 0 else 0.0
    vi2 = (Q[j, 1] - Q[j - 1, 1]) * iv if j > 0 else 0.0
    vo1 = (Q[j + 1, 0] - Q[j, 0]) * iv if j < n else 0.0
    vo2 = (Q[j + 1, 1] - Q[j, 1]) * iv if j < n else 0.0
    w1, w2 = 0.5 * (vi1 + vo1) * inner, 0.5 * (vi2 + vo2) * inner
    a1, a2 = (vo1 - vi1) * iv, (vo2 - vi2) * iv
    tq1, tq2, tv1, tv2, ta1, ta2 = T[j, o], T[j, o + 1], T[j, o + 2], T[j, o + 3], T[j, o + 4], T[j, o + 5]
    J[row, 0] += -scale * (tv1 * w1 + tv2 * w2 + 2.0 * (ta1 * a1 + ta2 * a2)) * iv  # w ∝ 1/Δt, a ∝ 1/Δt²
    for jj in range(j - 1, j + 2):
        if 0 < jj < n:
            col = 1 + 2 * (jj - 1)
            if jj == j:
                dw = 0.0
                da = -(has_in + has_out) * iv2
                J[row, col] += scale * tq1
                J[row, col + 1] += scale * tq2
            elif jj == j + 1:
                dw = 0.5 * inner * iv
                da = iv2
            else:
                dw = -0.5 * inner * iv
                da = iv2
            J[row, col] += scale * (tv1 * dw + ta1 * da)
            J[row, col + 1] += scale * (tv2 * dw + ta2 * da)


def penalised_f(x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, rd: ResidualData) -> float:
    """f(x) = Φ + Σ w_i max(0, |c_i| − L_i) of one string (for the tests: equals evaluate_strings' f)."""
    Z = columns_from_strings(np.asarray(x, dtype=float)[None], q_start, q_goal)
    n = rd.spec.n
    phi, C = np.empty(1), np.empty((rd.n_rows, 1))
    scratch = np.empty((2 * (n + 1), 1))
    residual_columns(Z, 1, rd.prm, rd.amom, rd.coef, phi, C, scratch, scratch.copy(), np.empty((8, 1)))
    return float(phi[0] + rd.w @ np.maximum(np.abs(C[:, 0]) - rd.lim, 0.0))
