r"""The IPOPT polisher: the GA's string problem as a smooth NLP, solved by IPOPT (CasADi ``nlpsol``).

The GA minimises the fitness f(x; q^0, q^n) of :func:`r2opt.evaluate_strings` over strings
``x = [Δt, q^1 … q^m]`` with Δt in ``dt_bounds`` and every angle in [−π, π]. This module states the
same problem as a smooth nonlinear program and hands it to IPOPT (CasADi ``nlpsol``), with the fixed
end configurations q^0 = q_start and q^n = q_goal as NLP *parameters*, so one solver serves every
problem of an arm and a fitness spec.

The transcription follows the rules of :mod:`r2opt.fitness` term by term, on CasADi symbols, and the
torques come from :func:`r2opt.dynamics.inverse_dynamics` (no second copy of the dynamics). Its three
non-smooth pieces are reformulated exactly:

* ``|·|`` in E_a = Σ_j Σ_i |g_ij|, g_ij = τ̄_i^j Δq_i^j: one slack e_ij per term with
  e_ij − g_ij ≥ 0 and e_ij + g_ij ≥ 0; the objective carries β1 Σ e_ij.
* ``max(0, |τ| − τ_max)`` in f_ot: one slack s_k per torque sample with s_k ≥ 0 (a bound),
  s_k − τ_k ≥ −τ_max and s_k + τ_k ≥ −τ_max; the objective carries β6 c Σ s_k
  (c = 1 for the paper's term, 1/(S+1) for the dense one).
* the Euclidean distances d_j = |p^j − p^{j−1}| of p̈ (sqrt is not differentiable at 0): one
  variable δ_j ≥ 0 per interval with the equality δ_j² − |p^j − p^{j−1}|² = 0, so δ_j = d_j
  exactly; ṗ = Σ d_j² uses |Δp_j|² directly.

With positive weights every slack is tight at a solution, so the NLP's optimum in x is the
fitness optimum and its objective value equals f. A slack whose weight is zero is left out.

The polish never ends worse than it started: the start string and IPOPT's answer are both scored
by :func:`r2opt.evaluate_strings`, and the start is kept unless the answer is strictly better
(:class:`ga.polish.PolisherBase`). IPOPT's return status, iteration count and time are reported in
:class:`ga.polish.PolishResult`; a failure is a status, never an exception. IPOPT runs with its
default single-threaded MUMPS solver and no randomness, so a polish is deterministic: the same start
gives the same answer bit for bit, whatever was solved before with the same :class:`Polisher`.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from r2opt import Arm, FitnessSpec, forward, inverse_dynamics, spline_stencil

from .base import PolisherBase

__all__ = ["PolishSettings", "Polisher", "fitness_function"]

log = logging.getLogger(__name__)

#: IPOPT options of every polish (the settings' ``ipopt_options`` override them)
_BASE_OPTIONS: dict[str, Any] = {
    "print_level": 0,
    "sb": "yes",
    "linear_solver": "mumps",
    "hessian_approximation": "exact",
    # IPOPT relaxes every bound by 1e-8 by default: the torque slacks would then sit 1e-8 τ_max
    # below |τ| − τ_max and IPOPT's objective would undercut f; 0 keeps the reformulation exact
    "bound_relax_factor": 0.0,
}


@dataclass(frozen=True)
class PolishSettings:
    """IPOPT settings of a polish.

    Parameters
    ----------
    max_iter : int
        IPOPT's iteration limit.
    tol : float
        IPOPT's (scaled) KKT tolerance ``tol``.
    acceptable_iter : int
        IPOPT's ``acceptable_iter``; 0 switches the "acceptable level" exit off, so a run either
        meets ``tol`` ("Solve_Succeeded") or reports why not.
    ipopt_options : mapping
        Further IPOPT options (``{"mu_strategy": "adaptive"}`` ...); they override the defaults.
    """

    max_iter: int = 200
    tol: float = 1e-10
    acceptable_iter: int = 0
    ipopt_options: Mapping[str, Any] = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        if not (isinstance(self.max_iter, int) and not isinstance(self.max_iter, bool) and self.max_iter >= 1):
            raise ValueError(f"PolishSettings.max_iter must be an integer >= 1, got {self.max_iter!r}")
        if not (isinstance(self.tol, (int, float)) and np.isfinite(self.tol) and self.tol > 0):
            raise ValueError(f"PolishSettings.tol must be a positive finite number, got {self.tol!r}")
        if not (isinstance(self.acceptable_iter, int) and self.acceptable_iter >= 0):
            raise ValueError(f"PolishSettings.acceptable_iter must be an integer >= 0, got {self.acceptable_iter!r}")
        if not isinstance(self.ipopt_options, Mapping):
            raise ValueError(f"PolishSettings.ipopt_options must be a mapping, got {type(self.ipopt_options)}")
        # a private copy, so that mutating the caller's dict cannot change a cached solver's key
        object.__setattr__(self, "ipopt_options", dict(self.ipopt_options))

    def options(self) -> dict[str, Any]:
        """The full IPOPT option dict (without the ``ipopt.`` prefix)."""
        opts = dict(_BASE_OPTIONS)
        opts.update(max_iter=self.max_iter, tol=self.tol, acceptable_iter=self.acceptable_iter)
        opts.update(self.ipopt_options)
        return opts


class _Layout:
    """Where each block sits in the NLP's decision vector z = [x, e, s, δ]."""

    def __init__(self, n_x: int, n_e: int, n_s: int, n_d: int) -> None:
        self.x = slice(0, n_x)
        self.e = slice(n_x, n_x + n_e)
        self.s = slice(n_x + n_e, n_x + n_e + n_s)
        self.d = slice(n_x + n_e + n_s, n_x + n_e + n_s + n_d)
        self.size = n_x + n_e + n_s + n_d


def _vec(ca, *parts):
    return ca.vertcat(*parts) if parts else ca.SX(0, 1)


def _transcribe(arm: Arm, spec: FitnessSpec, x, qs, qg):
    """The fitness pieces of :mod:`r2opt.fitness` on CasADi symbols (same rules, same order).

    Returns a dict of SX expressions: ``T``, ``qd``, ``qdd``, ``pd`` (scalars), ``g_abs``
    (terms whose absolute values sum to E_a), ``dp2`` (|Δp_j|², j = 1 … n), ``tau`` (torque
    samples of f_ot, stacked) with ``tau_lim`` (their limits, numpy) and ``ot_scale`` (c).
    """
    import casadi as ca

    m, n = spec.m, spec.n
    dt = x[0]
    Q = [qs] + [x[1 + 2 * j : 3 + 2 * j] for j in range(m)] + [qg]  # q^0 … q^n, 2x1 each
    zero = ca.SX.zeros(2, 1)
    dQ = [Q[j] - Q[j - 1] for j in range(1, n + 1)]  # Δq^1 … Δq^n
    v = [dq / dt for dq in dQ]  # v^1 … v^n
    vpad = [zero] + v + [zero]  # v^0 … v^{n+1}
    a = [(vpad[j + 1] - vpad[j]) / dt for j in range(n + 1)]  # a^0 … a^n
    w = [zero] + [0.5 * (vpad[j] + vpad[j + 1]) for j in range(1, n)] + [zero]
    tau = [inverse_dynamics(arm, Q[j], w[j], a[j]) for j in range(n + 1)]

    out: dict[str, Any] = {"T": n * dt}
    out["g_abs"] = ca.vertcat(*[0.5 * (tau[j - 1] + tau[j]) * dQ[j - 1] for j in range(1, n + 1)])
    out["qd"] = ca.sum1(ca.vertcat(*[ca.sumsqr(vj) for vj in v]))
    out["qdd"] = ca.sum1(ca.vertcat(*[ca.sumsqr(aj) for aj in a]))
    P = [forward(arm, qj) for qj in Q]
    out["dp2"] = ca.vertcat(*[ca.sumsqr(P[j] - P[j - 1]) for j in range(1, n + 1)])
    out["pd"] = ca.sum1(out["dp2"])

    tau_max = np.array(arm.tau_max, dtype=float)
    if spec.torque_term == "paper":
        samples = tau[1:-1]  # j = 1 … m
        out["ot_scale"] = 1.0
    else:
        _, W0, W1, W2 = spline_stencil(n, spec.points_per_interval)
        Qm = ca.horzcat(*Q).T  # (n+1) x 2
        qk, qdk, qddk = ca.mtimes(ca.DM(W0), Qm), ca.mtimes(ca.DM(W1), Qm) / dt, ca.mtimes(ca.DM(W2), Qm) / (dt * dt)
        samples = [inverse_dynamics(arm, qk[k, :].T, qdk[k, :].T, qddk[k, :].T) for k in range(W0.shape[0])]
        out["ot_scale"] = 1.0 / (spec.points_per_interval + 1)
    out["tau"] = ca.vertcat(*samples)
    out["tau_lim"] = np.tile(tau_max, len(samples))
    return out


def fitness_function(arm: Arm, spec: FitnessSpec):
    """The transcribed fitness as a CasADi Function ``f(x, q_start, q_goal) -> f`` (non-smooth form).

    It evaluates the same expressions the NLP is built from, with ``fabs`` and ``fmax`` in place
    of the slacks and ``sqrt`` for d_j; the tests check it against :func:`r2opt.evaluate_strings`.
    """
    import casadi as ca

    x = ca.SX.sym("x", spec.string_length)
    qs, qg = ca.SX.sym("qs", 2), ca.SX.sym("qg", 2)
    t = _transcribe(arm, spec, x, qs, qg)
    beta = spec.beta
    E_a = ca.sum1(ca.fabs(t["g_abs"]))
    d = ca.sqrt(t["dp2"])
    pdd = ca.sumsqr(d[1:] - d[:-1]) if spec.n > 1 else 0.0
    f_ot = t["ot_scale"] * ca.sum1(ca.fmax(ca.fabs(t["tau"]) - ca.DM(t["tau_lim"]), 0.0))
    f_mc = t["T"] if spec.criterion == "time" else E_a
    f = beta[0] * f_mc + beta[1] * t["qd"] + beta[2] * t["qdd"] + beta[3] * t["pd"] + beta[4] * pdd + beta[5] * f_ot
    return ca.Function("fitness", [x, qs, qg], [f], ["x", "q_start", "q_goal"], ["f"])


class Polisher(PolisherBase):
    """IPOPT on the string problem of one (arm, spec, Δt bounds, settings), built once.

    Parameters
    ----------
    arm : Arm
    spec : FitnessSpec
        Criterion, weights and torque term: the very f the GA minimises.
    dt_bounds : (float, float)
        Bounds of Δt [s] (the GA's, paper: 0.05 … 1.6).
    settings : PolishSettings

    Notes
    -----
    The NLP is  min_z  β1 f_MC + β2 q̇ + β3 q̈ + β4 ṗ + β5 Σ_j (δ_j − δ_{j−1})² + β6 c Σ_k s_k
    over z = [x, e, s, δ] with x in its box, s ≥ 0, δ ≥ 0 and the constraints of the module
    docstring; f_MC = T = nΔt or Σ e_ij.
    """

    def __init__(
        self,
        arm: Arm = Arm(),
        spec: FitnessSpec = FitnessSpec(),
        dt_bounds: tuple[float, float] = (0.05, 1.6),
        settings: PolishSettings = PolishSettings(),
    ) -> None:
        import casadi as ca

        self._setup(arm, spec, dt_bounds, settings)
        beta = spec.beta
        nx = spec.string_length

        x = ca.SX.sym("x", nx)
        p = ca.SX.sym("p", 4)
        qs, qg = p[0:2], p[2:4]
        t = _transcribe(arm, spec, x, qs, qg)

        use_e = spec.criterion == "energy" and beta[0] > 0.0
        use_s = beta[5] > 0.0
        use_d = beta[4] > 0.0 and spec.n > 1
        n_e = t["g_abs"].numel() if use_e else 0
        n_s = t["tau"].numel() if use_s else 0
        n_d = spec.n if use_d else 0
        lay = _Layout(nx, n_e, n_s, n_d)
        self._layout = lay
        e, s, dl = ca.SX.sym("e", n_e), ca.SX.sym("s", n_s), ca.SX.sym("d", n_d)
        z = ca.vertcat(x, e, s, dl)

        obj = beta[1] * t["qd"] + beta[2] * t["qdd"] + beta[3] * t["pd"]
        obj += beta[0] * (t["T"] if spec.criterion == "time" else (ca.sum1(e) if use_e else 0.0))
        if use_d:
            obj += beta[4] * ca.sumsqr(dl[1:] - dl[:-1])
        if use_s:
            obj += beta[5] * t["ot_scale"] * ca.sum1(s)

        g, lbg, ubg = [], [], []
        if use_e:
            g += [e - t["g_abs"], e + t["g_abs"]]
            lbg += [np.zeros(2 * n_e)]
            ubg += [np.full(2 * n_e, np.inf)]
        if use_s:
            lim = t["tau_lim"]
            g += [s - t["tau"], s + t["tau"]]
            lbg += [-lim, -lim]
            ubg += [np.full(n_s, np.inf)] * 2
        if use_d:
            g += [dl * dl - t["dp2"]]
            lbg += [np.zeros(n_d)]
            ubg += [np.zeros(n_d)]
        self._lbg = np.concatenate(lbg) if lbg else np.zeros(0)
        self._ubg = np.concatenate(ubg) if ubg else np.zeros(0)

        lbz = np.zeros(lay.size)
        ubz = np.full(lay.size, np.inf)
        lbz[lay.x], ubz[lay.x] = self._x_lo, self._x_hi
        self._lbz, self._ubz = lbz, ubz

        nlp = {"x": z, "p": p, "f": obj, "g": _vec(ca, *g)}
        opts = {"ipopt": settings.options(), "print_time": False, "error_on_fail": False}
        self._solver = ca.nlpsol("r2opt_polish", "ipopt", nlp, opts)
        # the NLP's objective and constraints as a plain function of (z, p), for the tests
        self._nlp_fg = ca.Function("nlp_fg", [z, p], [obj, nlp["g"]])
        # the slacks' tight values at a string, for IPOPT's start point
        self._aux = ca.Function("aux", [x, p], [t["g_abs"], t["tau"], t["dp2"]])
        self._tau_lim = t["tau_lim"]
        self._use = (use_e, use_s, use_d)
        log.debug("built polisher: %d variables, %d constraints (%s)", lay.size, len(self._lbg), spec)

    def _start_point(self, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        g_abs, tau, dp2 = (np.asarray(v, dtype=float).ravel() for v in self._aux(x, p))
        z0 = np.zeros(self._layout.size)
        z0[self._layout.x] = x
        use_e, use_s, use_d = self._use
        if use_e:
            z0[self._layout.e] = np.abs(g_abs)
        if use_s:
            z0[self._layout.s] = np.maximum(np.abs(tau) - self._tau_lim, 0.0)
        if use_d:
            z0[self._layout.d] = np.sqrt(dp2)
        return z0

    def _solve(self, x: np.ndarray, p: np.ndarray) -> tuple[str, int, np.ndarray | None, float]:
        try:
            sol = self._solver(
                x0=self._start_point(x, p), p=p, lbx=self._lbz, ubx=self._ubz, lbg=self._lbg, ubg=self._ubg
            )
        except RuntimeError as exc:  # CasADi raises on errors it cannot turn into a status
            log.warning("IPOPT polish failed: %s", exc)
            return f"Exception: {exc}", 0, None, float("nan")
        stats = self._solver.stats()
        z = np.asarray(sol["x"], dtype=float).ravel()
        return (
            str(stats.get("return_status", "unknown")),
            int(stats.get("iter_count", 0)),
            z[self._layout.x],
            float(sol["f"]),
        )

    def __repr__(self) -> str:
        return f"Polisher({self.arm!r}, {self.spec!r}, dt_bounds={self.dt_bounds}, settings={self.settings!r})"
