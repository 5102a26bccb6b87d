r"""A compiled primal–dual barrier method for the polish (the string problem's own small NLP).

The problem (:mod:`ga.polish.residuals`): over the string x (box lo ≤ x ≤ hi) and one slack u_i per
residual,

    min  Φ(x) + Σ_i w_i u_i
    s.t. s_ai = u_i − c_i(x) + L_i ≥ 0,   s_bi = u_i + c_i(x) + L_i ≥ 0,   s_ci = u_i ≥ 0,
         l = x − lo ≥ 0,   r = hi − x ≥ 0,

whose optimum in x is f's: u_i = max(0, |c_i| − L_i) at a solution. It is the NLP of
:class:`ga.polish.Polisher` less the ripple's distance variables (p̈ uses d_j = |Δp_j| directly).

Method (feasible interior point, a small cousin of IPOPT's):

* barrier ψ_μ = Φ + wᵀu − μ Σ ln(all slacks); the slacks are functions of (x, u), kept > 0;
* the primal–dual Newton step with Σ = Z S⁻¹ and a damped-BFGS B ≈ ∇²ₓₓ of the Lagrangian
  Φ + Σ (z_a − z_b)_i c_i. Each u_i enters one 1×1 block, which is eliminated, so the linear system
  is the dense (L × L) condensed matrix  B + Σ_i D_i ∇c_i ∇c_iᵀ + diag(z_l/l + z_r/r)  with
  D_i = [(Σ_a + Σ_b) Σ_c + 4 Σ_a Σ_b] / (Σ_a + Σ_b + Σ_c), solved by Cholesky;
* B starts at I, scaled after the first step by yᵀy / sᵀy (Shanno–Phua); Powell's damping keeps it
  positive definite; a step in x is at most ``max_step`` in the ∞-norm;
* fraction to the boundary τ = max(0.99, 1 − μ) on the linearised slacks (one primal step) and on
  each multiplier on its own (a common dual step let one multiplier hold all the others back long
  after the primal had converged), then an
  Armijo backtracking on ψ_μ at the true slacks; at a trial point each u_i is raised to at least its
  barrier optimum for the trial's c_i (ψ is convex in u_i, so this only lowers ψ, and a trial point
  is never infeasible: a torque sample that moves by more than its slack's linear prediction no
  longer cuts the step); duals kept within [μ/(κ s), κ μ/s], κ = 10¹⁰;
* μ ← max(tol/10, min(0.2 μ, μ^1.5)) when the barrier error is below 10 μ (IPOPT's monotone rule);
* exact first derivatives of Φ and c (:func:`ga.polish.residuals.residual_jacobian`).

Status codes: 0 converged (error ≤ tol), 1 iteration limit, 2 line search failed, 3 non-finite values.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from .residuals import residual_columns, residual_jacobian

__all__ = [
    "barrier_solve", "slack_floor", "STATUS", "OPTION_ROWS",
    "OPT_MAX_ITER", "OPT_TOL", "OPT_MU_INIT", "OPT_BOUND_PUSH", "OPT_MAX_STEP",
]  # fmt: skip

#: status code → name (IPOPT's names where they mean the same)
STATUS: dict[int, str] = {
    0: "Solve_Succeeded",
    1: "Maximum_Iterations_Exceeded",
    2: "Search_Direction_Becomes_Too_Small",
    3: "Invalid_Number_Detected",
}

#: the entries of the ``opt`` vector of :func:`barrier_solve`, in order (the fields of :class:`ga.polish.BarrierSettings`)
OPTION_ROWS: tuple[str, ...] = ("max_iter", "tol", "mu_init", "bound_push", "max_step")
OPT_MAX_ITER = 0  #: iteration limit (a float holding an integer)
OPT_TOL = 1  #: tolerance of the dual infeasibility and the complementarity
OPT_MU_INIT = 2  #: initial barrier parameter μ
OPT_BOUND_PUSH = 3  #: relative push of the start inside its box (IPOPT's κ1)
OPT_MAX_STEP = 4  #: largest step in x per iteration (∞-norm)


@nb.njit(cache=True, error_model="numpy")
def _evaluate(x, qs, qg, Z, phi, C, M, nt, W, prm, amom, coef):
    """Φ and c of the one string x (column 0 of the kernel's layout), no derivatives."""
    L = x.size
    n = (L - 1) // 2 + 1
    Z[0, 0] = x[0]
    Z[1, 0], Z[2, 0] = qs[0], qs[1]
    for k in range(1, L):
        Z[2 + k, 0] = x[k]
    Z[1 + 2 * n, 0], Z[2 + 2 * n, 0] = qg[0], qg[1]
    residual_columns(Z, 1, prm, amom, coef, phi, C, M, nt, W)


@nb.njit(cache=True, error_model="numpy")
def slack_floor(c, lim, w, mu):
    """argmin_u  w u − μ [ln(u − c + L) + ln(u + c + L) + ln u]: the slack's barrier optimum at x.

    φ'(u) = w − μ Σ_k 1/(u − a_k) is increasing and concave, so Newton from the left of the root
    (u = max a_k + μ/w, where φ' ≤ 0) climbs to it without overshooting.
    """
    a1, a2 = c - lim, -c - lim
    m = max(a1, a2, 0.0)
    u = m + mu / w
    for _ in range(60):
        t1, t2, t3 = u - a1, u - a2, u
        g = w - mu * (1.0 / t1 + 1.0 / t2 + 1.0 / t3)
        h = mu * (1.0 / (t1 * t1) + 1.0 / (t2 * t2) + 1.0 / (t3 * t3))
        step = -g / h
        u += step
        if step <= 1e-15 * (u - m):
            break
    return u


@nb.njit(cache=True, error_model="numpy")
def _slacks(c, u, lim, sa, sb):
    for i in range(c.size):
        sa[i] = u[i] - c[i] + lim[i]
        sb[i] = u[i] + c[i] + lim[i]


@nb.njit(cache=True, error_model="numpy")
def _psi(phi, u, w, sa, sb, x, lo, hi, mu):
    """ψ_μ; +inf when a slack is not positive."""
    v = phi
    for i in range(u.size):
        if sa[i] <= 0.0 or sb[i] <= 0.0 or u[i] <= 0.0:
            return np.inf
        v += w[i] * u[i] - mu * (math.log(sa[i]) + math.log(sb[i]) + math.log(u[i]))
    for k in range(x.size):
        l, r = x[k] - lo[k], hi[k] - x[k]
        if l <= 0.0 or r <= 0.0:
            return np.inf
        v -= mu * (math.log(l) + math.log(r))
    return v


@nb.njit(cache=True, error_model="numpy")
def _errors(gphi, J, w, za, zb, zc, zl, zr, sa, sb, u, x, lo, hi, mu, lag):
    """(dual infeasibility, complementarity error at μ); ``lag`` receives ∇ₓ of the Lagrangian."""
    L, R = gphi.size, w.size
    for k in range(L):
        lag[k] = gphi[k] - zl[k] + zr[k]
    for i in range(R):
        lam = za[i] - zb[i]
        if lam != 0.0:
            for k in range(L):
                lag[k] += lam * J[i, k]
    du = 0.0
    for k in range(L):
        du = max(du, abs(lag[k]))
    cp = 0.0
    for i in range(R):
        du = max(du, abs(w[i] - za[i] - zb[i] - zc[i]))
        cp = max(cp, abs(sa[i] * za[i] - mu), abs(sb[i] * zb[i] - mu), abs(u[i] * zc[i] - mu))
    for k in range(L):
        cp = max(cp, abs((x[k] - lo[k]) * zl[k] - mu), abs((hi[k] - x[k]) * zr[k] - mu))
    return du, cp


@nb.njit(cache=True, error_model="numpy")
def _cholesky_solve(K, b, out):
    """Solve K out = b for symmetric positive definite K (overwritten by its factor); False if not PD."""
    n = b.size
    for j in range(n):
        s = K[j, j]
        for p in range(j):
            s -= K[j, p] * K[j, p]
        if not s > 0.0:
            return False
        d = math.sqrt(s)
        K[j, j] = d
        for i in range(j + 1, n):
            t = K[i, j]
            for p in range(j):
                t -= K[i, p] * K[j, p]
            K[i, j] = t / d
    for i in range(n):
        t = b[i]
        for p in range(i):
            t -= K[i, p] * out[p]
        out[i] = t / K[i, i]
    for i in range(n - 1, -1, -1):
        t = out[i]
        for p in range(i + 1, n):
            t -= K[p, i] * out[p]
        out[i] = t / K[i, i]
    return True


@nb.njit(cache=True, error_model="numpy")
def _step_to_boundary(s, ds, tau):
    a = 1.0
    for i in range(s.size):
        if ds[i] < 0.0:
            a = min(a, -tau * s[i] / ds[i])
    return a


@nb.njit(cache=True, error_model="numpy")
def _dual_step(z, dz, tau):
    """The step of one multiplier: full, or to the fraction τ of its distance to zero."""
    return min(1.0, -tau * z / dz) if dz < 0.0 else 1.0


@nb.njit(cache=True, error_model="numpy")
def _clamp_duals(z, s, mu):
    kap = 1e10
    for i in range(z.size):
        lo_, hi_ = mu / (kap * s[i]), kap * mu / s[i]
        z[i] = min(max(z[i], lo_), hi_)


@nb.njit(cache=True, error_model="numpy")
def barrier_solve(x0, qs, qg, lo, hi, prm, amom, coef, W0, W1, W2, w, lim, opt, x_out):
    """Polish the string ``x0`` of q_start = ``qs`` → q_goal = ``qg``; the answer goes to ``x_out``.

    ``opt`` holds :data:`OPTION_ROWS`. Returns ``(status, iterations, objective Φ + wᵀu at the answer)``.
    """
    L = x0.size
    n = (L - 1) // 2 + 1
    R = w.size
    max_iter, tol, mu = int(opt[OPT_MAX_ITER]), opt[OPT_TOL], opt[OPT_MU_INIT]
    push, max_step = opt[OPT_BOUND_PUSH], opt[OPT_MAX_STEP]
    Z = np.empty((1 + 2 * (n + 1), 1))
    phi = np.empty(1)
    C = np.empty((R, 1))
    M = np.empty((2 * (n + 1), 1))
    nt = np.empty((2 * (n + 1), 1))
    W = np.empty((8, 1))
    Qs = np.empty((n + 1, 2))
    Ts = np.empty((n + 1, 14))
    gphi, gphi_old, lag = np.empty(L), np.empty(L), np.empty(L)
    J, J_old = np.empty((R, L)), np.empty((R, L))
    c = np.empty(R)

    x = x0.copy()
    for k in range(L):  # IPOPT's bound push
        p = min(push * max(1.0, abs(lo[k]), abs(hi[k])), 0.5 * push * (hi[k] - lo[k]))
        x[k] = min(max(x[k], lo[k] + p), hi[k] - p)

    ph = residual_jacobian(x, qs, qg, prm, W0, W1, W2, c, gphi, J, Qs, Ts)
    u = np.empty(R)
    for i in range(R):
        u[i] = slack_floor(c[i], lim[i], w[i], mu)
    sa, sb = np.empty(R), np.empty(R)
    _slacks(c, u, lim, sa, sb)
    za, zb, zc = np.empty(R), np.empty(R), np.empty(R)
    for i in range(R):
        za[i] = zb[i] = zc[i] = w[i] / 3.0
    zl, zr = np.empty(L), np.empty(L)
    for k in range(L):
        zl[k] = mu / (x[k] - lo[k])
        zr[k] = mu / (hi[k] - x[k])
    B = np.eye(L)
    K = np.empty((L, L))
    rhs, dx = np.empty(L), np.empty(L)
    du, dsa, dsb = np.empty(R), np.empty(R), np.empty(R)
    dza, dzb, dzc = np.empty(R), np.empty(R), np.empty(R)
    dl, dr, dzl, dzr = np.empty(L), np.empty(L), np.empty(L), np.empty(L)
    xt, ut, sat, sbt = np.empty(L), np.empty(R), np.empty(R), np.empty(R)
    Bs, yv = np.empty(L), np.empty(L)
    G = np.empty(R)

    status = 1
    it = 0
    first = True
    while it < max_iter:
        if not (math.isfinite(ph) and np.isfinite(c).all() and np.isfinite(J).all()):
            status = 3
            break
        d_inf, cp0 = _errors(gphi, J, w, za, zb, zc, zl, zr, sa, sb, u, x, lo, hi, 0.0, lag)
        if max(d_inf, cp0) <= tol:
            status = 0
            break
        while True:  # IPOPT's monotone μ update, possibly several times
            d_inf, cpm = _errors(gphi, J, w, za, zb, zc, zl, zr, sa, sb, u, x, lo, hi, mu, lag)
            if max(d_inf, cpm) > 10.0 * mu or mu <= tol / 10.0:
                break
            mu = max(tol / 10.0, min(0.2 * mu, mu**1.5))
        tau = max(0.99, 1.0 - mu)

        # the condensed Newton system
        for a in range(L):
            for b in range(L):
                K[a, b] = B[a, b]
        for k in range(L):
            l, r = x[k] - lo[k], hi[k] - x[k]
            K[k, k] += zl[k] / l + zr[k] / r
            rhs[k] = -(gphi[k] - mu / l + mu / r)
        for i in range(R):
            Sa, Sb, Sc = za[i] / sa[i], zb[i] / sb[i], zc[i] / u[i]
            Huu = Sa + Sb + Sc
            Di = ((Sa + Sb) * Sc + 4.0 * Sa * Sb) / Huu
            gu = w[i] - mu * (1.0 / sa[i] + 1.0 / sb[i] + 1.0 / u[i])
            G[i] = gu
            coefx = -(mu / sa[i] - mu / sb[i]) + (Sb - Sa) * gu / Huu
            for a in range(L):
                Ja = J[i, a]
                rhs[a] += coefx * Ja
                if Ja != 0.0:
                    for b in range(a + 1):
                        K[a, b] += Di * Ja * J[i, b]
        for a in range(L):
            for b in range(a + 1, L):
                K[a, b] = K[b, a]
        if not _cholesky_solve(K, rhs, dx):
            for a in range(L):  # B lost definiteness to round-off: restart it
                for b in range(L):
                    B[a, b] = 1.0 if a == b else 0.0
            it += 1
            continue
        for i in range(R):
            Sa, Sb, Sc = za[i] / sa[i], zb[i] / sb[i], zc[i] / u[i]
            Jd = 0.0
            for a in range(L):
                Jd += J[i, a] * dx[a]
            du[i] = -(G[i] + (Sb - Sa) * Jd) / (Sa + Sb + Sc)
            dsa[i] = du[i] - Jd
            dsb[i] = du[i] + Jd
            dza[i] = mu / sa[i] - za[i] - Sa * dsa[i]
            dzb[i] = mu / sb[i] - zb[i] - Sb * dsb[i]
            dzc[i] = mu / u[i] - zc[i] - Sc * du[i]
        for k in range(L):
            l, r = x[k] - lo[k], hi[k] - x[k]
            dl[k], dr[k] = dx[k], -dx[k]
            dzl[k] = mu / l - zl[k] - zl[k] / l * dl[k]
            dzr[k] = mu / r - zr[k] - zr[k] / r * dr[k]
        xl = x - lo
        xr = hi - x
        amax = min(_step_to_boundary(sa, dsa, tau), _step_to_boundary(sb, dsb, tau), _step_to_boundary(u, du, tau),
                   _step_to_boundary(xl, dl, tau), _step_to_boundary(xr, dr, tau))  # fmt: skip

        # a step in x of at most max_step (∞-norm): BFGS's first steps, on B = I, can be huge
        big = 0.0
        for k in range(L):
            big = max(big, abs(dx[k]))
        if big * amax > max_step:
            amax = max_step / big

        # Armijo backtracking on ψ_μ at the true slacks
        psi0 = _psi(ph, u, w, sa, sb, x, lo, hi, mu)
        # directional derivative of ψ along (dx, du)
        slope = 0.0
        for k in range(L):
            slope += (gphi[k] - mu / (x[k] - lo[k]) + mu / (hi[k] - x[k])) * dx[k]
        for i in range(R):
            Jd = dsb[i] - du[i]
            slope += G[i] * du[i] + (mu / sa[i] - mu / sb[i]) * Jd
        alpha = amax
        accepted = False
        for _ in range(40):
            for k in range(L):
                xt[k] = x[k] + alpha * dx[k]
            _evaluate(xt, qs, qg, Z, phi, C, M, nt, W, prm, amom, coef)
            for i in range(R):
                # ψ is convex in each u_i: raising a slack to its barrier optimum can only lower ψ,
                # and it keeps every trial point strictly feasible
                ut[i] = max(u[i] + alpha * du[i], slack_floor(C[i, 0], lim[i], w[i], mu))
            _slacks(C[:, 0], ut, lim, sat, sbt)
            psi1 = _psi(phi[0], ut, w, sat, sbt, xt, lo, hi, mu)
            if psi1 <= psi0 + 1e-4 * alpha * slope or (
                abs(psi1 - psi0) <= 1e-15 * max(1.0, abs(psi0)) and psi1 < np.inf
            ):
                accepted = True
                break
            alpha *= 0.5
        if not accepted:
            status = 2
            break

        for k in range(L):
            x[k] = xt[k]
            zl[k] += _dual_step(zl[k], dzl[k], tau) * dzl[k]
            zr[k] += _dual_step(zr[k], dzr[k], tau) * dzr[k]
        for i in range(R):
            u[i] = ut[i]
            za[i] += _dual_step(za[i], dza[i], tau) * dza[i]
            zb[i] += _dual_step(zb[i], dzb[i], tau) * dzb[i]
            zc[i] += _dual_step(zc[i], dzc[i], tau) * dzc[i]
        gphi_old[:] = gphi
        J_old[:, :] = J
        ph = residual_jacobian(x, qs, qg, prm, W0, W1, W2, c, gphi, J, Qs, Ts)
        _slacks(c, u, lim, sa, sb)
        _clamp_duals(za, sa, mu)
        _clamp_duals(zb, sb, mu)
        _clamp_duals(zc, u, mu)
        _clamp_duals(zl, x - lo, mu)
        _clamp_duals(zr, hi - x, mu)

        # damped BFGS on the Lagrangian Φ + Σ (z_a − z_b) c in x
        sBs = 0.0
        sy = 0.0
        for a in range(L):
            t = 0.0
            for b in range(L):
                t += B[a, b] * (alpha * dx[b])
            Bs[a] = t
            y = gphi[a] - gphi_old[a]
            for i in range(R):
                lam = za[i] - zb[i]
                if lam != 0.0:
                    y += lam * (J[i, a] - J_old[i, a])
            yv[a] = y
        for a in range(L):
            sBs += alpha * dx[a] * Bs[a]
            sy += alpha * dx[a] * yv[a]
        if first and sy > 0.0:  # Shanno–Phua: scale B0 = I to the curvature seen on the first step
            yy = 0.0
            for a in range(L):
                yy += yv[a] * yv[a]
            sc = yy / sy
            for a in range(L):
                Bs[a] *= sc
                for b in range(L):
                    B[a, b] *= sc
            sBs *= sc
        first = False
        if sBs > 0.0:
            if sy < 0.2 * sBs:
                th = 0.8 * sBs / (sBs - sy)
                for a in range(L):
                    yv[a] = th * yv[a] + (1.0 - th) * Bs[a]
                sy = th * sy + (1.0 - th) * sBs
            if sy > 0.0:
                for a in range(L):
                    for b in range(L):
                        B[a, b] += -Bs[a] * Bs[b] / sBs + yv[a] * yv[b] / sy
        it += 1
    for k in range(L):
        x_out[k] = x[k]
    obj = ph
    for i in range(R):
        obj += w[i] * u[i]
    return status, it, obj
