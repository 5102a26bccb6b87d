r"""Local polish of GA strings by IPOPT on the very same string problem (the memetic GA's last stage).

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
by :func:`r2opt.evaluate_strings`, and the start is kept unless the answer is strictly better.
IPOPT's return status, iteration count and time are reported in :class:`PolishResult`; a failure is
a status, never an exception. IPOPT runs with its default single-threaded MUMPS solver and no
randomness, so a polish is deterministic: the same start gives the same answer bit for bit, whatever
was solved before with the same :class:`Polisher`.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from r2opt import Arm, FitnessSpec, evaluate_strings, inverse_dynamics, spline_stencil
from r2opt.kinematics import forward

__all__ = [
    "PolishSettings",
    "PolishResult",
    "Polisher",
    "get_polisher",
    "polisher_settings",
    "PolisherBase",
    "polish",
    "multistart_strings",
    "multistart",
    "SUCCESS_STATUS",
    "fitness_function",
]

log = logging.getLogger(__name__)

#: IPOPT's return status for a point that meets its KKT tolerance
SUCCESS_STATUS = "Solve_Succeeded"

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


@dataclass(frozen=True)
class PolishResult:
    """Outcome of one polish.

    Attributes
    ----------
    x : array (1 + 2m,)
        The string kept: IPOPT's answer if it scores strictly better than the start, else the start.
    f_before, f_after : float
        f of :func:`r2opt.evaluate_strings` at the start and at ``x`` (f_after ≤ f_before always).
    iterations : int
        IPOPT iterations.
    time : float
        Wall time of the whole polish [s] (solver call and both evaluations).
    status : str
        IPOPT's return status ("Solve_Succeeded", "Maximum_Iterations_Exceeded", ...), or
        "Invalid_Start" / "Exception: ..." if IPOPT could not be run.
    success : bool
        True when IPOPT reached its KKT tolerance (status "Solve_Succeeded").
    f_solver : float
        f of IPOPT's own answer (NaN if there is none); above f_before when the start was kept.
    improved : bool
        True when IPOPT's answer replaced the start.
    f_nlp : float
        IPOPT's own objective value at its answer (NaN if none); equal to f_solver when the
        slacks are tight, i.e. at any solution with positive weights.
    """

    x: np.ndarray
    f_before: float
    f_after: float
    iterations: int
    time: float
    status: str
    success: bool
    f_solver: float = float("nan")
    improved: bool = False
    f_nlp: float = float("nan")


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
    Q = [qs] + [x[1 + 2 * j : 3 + 2 * j] for j in range(m)] + [qg]     # q^0 … q^n, 2x1 each
    zero = ca.SX.zeros(2, 1)
    dQ = [Q[j] - Q[j - 1] for j in range(1, n + 1)]                   # Δq^1 … Δq^n
    v = [dq / dt for dq in dQ]                                        # v^1 … v^n
    vpad = [zero] + v + [zero]                                        # v^0 … v^{n+1}
    a = [(vpad[j + 1] - vpad[j]) / dt for j in range(n + 1)]          # a^0 … a^n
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
        samples = tau[1:-1]                                           # j = 1 … m
        out["ot_scale"] = 1.0
    else:
        _, W0, W1, W2 = spline_stencil(n, spec.points_per_interval)
        Qm = ca.horzcat(*Q).T                                         # (n+1) x 2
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


class PolisherBase:
    """What every polisher shares: input checks, the score by :func:`r2opt.evaluate_strings`, the
    "never worse than the start" rule and the batch form. A subclass calls :meth:`_setup` and implements
    :meth:`_solve`.
    """

    arm: Arm
    spec: FitnessSpec
    dt_bounds: tuple[float, float]
    _x_lo: np.ndarray
    _x_hi: np.ndarray
    #: whether lo == hi (a fixed Δt) is allowed; an interior-point box needs a width
    fixed_dt_ok: bool = True

    def _setup(self, arm: Arm, spec: FitnessSpec, dt_bounds: tuple[float, float], settings) -> None:
        """Check ``dt_bounds`` and set ``arm``, ``spec``, ``dt_bounds``, ``settings`` and the string's box."""
        lo, hi = (float(b) for b in dt_bounds)
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo and (lo <= hi if self.fixed_dt_ok else lo < hi)):
            rule = "0 < lo <= hi" if self.fixed_dt_ok else "0 < lo < hi"
            raise ValueError(f"dt_bounds must be finite with {rule}, got {dt_bounds!r}")
        self.arm, self.spec, self.dt_bounds, self.settings = arm, spec, (lo, hi), settings
        self._x_lo, self._x_hi = self._box()

    def _solve(self, x: np.ndarray, p: np.ndarray) -> tuple[str, int, np.ndarray | None, float]:
        """Run the solver from string ``x`` with ends ``p`` = [q_start, q_goal]:
        ``(status, iterations, answer or None, solver's objective or NaN)``; never raises for a solver failure."""
        raise NotImplementedError

    def _box(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.dt_bounds
        n_angles = self.spec.string_length - 1
        return np.array([lo] + [-np.pi] * n_angles), np.array([hi] + [np.pi] * n_angles)

    # ------------------------------------------------------------------ helpers
    def _check(self, x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.spec.string_length,):
            raise ValueError(f"a string must have shape ({self.spec.string_length},) for m = {self.spec.m}, got {x.shape}")
        if not np.isfinite(x).all():
            raise ValueError("the string to polish has NaN or inf entries")
        p = np.concatenate([np.asarray(q_start, dtype=float).reshape(-1), np.asarray(q_goal, dtype=float).reshape(-1)])
        if p.shape != (4,):
            raise ValueError("q_start and q_goal must be configurations of shape (2,)")
        if not np.isfinite(p).all():
            raise ValueError("q_start or q_goal has NaN or inf entries")
        tol = 1e-9
        bad = (x < self._x_lo - tol) | (x > self._x_hi + tol)
        if bad.any():
            i = int(bad.argmax())
            what = "Δt" if i == 0 else f"angle x[{i}]"
            raise ValueError(
                f"the string's {what} = {x[i]:.6g} lies outside its bounds [{self._x_lo[i]:.6g}, {self._x_hi[i]:.6g}]"
            )
        return np.clip(x, self._x_lo, self._x_hi), p

    # ------------------------------------------------------------------ API
    def polish(self, x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> PolishResult:
        """Polish one string ``x`` (1 + 2m,) of the problem q_start → q_goal (configurations).

        Returns a :class:`PolishResult`; the solver's failures are its status, never an exception.
        Bad input (wrong size, NaN, a string outside its bounds) is a ``ValueError``.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.spec.string_length,):
            raise ValueError(f"a string must have shape ({self.spec.string_length},) for m = {self.spec.m}, got {x.shape}")
        return self.polish_many(x[None], q_start, q_goal)[0]

    def polish_many(self, X: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> list[PolishResult]:
        """Polish P strings ``X`` (P, 1 + 2m) of P problems ``q_start``, ``q_goal`` (P, 2) or (2,).

        One solver for all: each call swaps the problem's ends, nothing is rebuilt. The starts and
        the answers are scored by one vectorised :func:`r2opt.evaluate_strings` call each; a
        result's ``time`` is its solve plus its share of the two scorings.
        """
        X = np.asarray(X, dtype=float)
        if X.ndim != 2:
            raise ValueError(f"X must have shape (P, {self.spec.string_length}), got {X.shape}")
        P = X.shape[0]
        try:
            qs = np.broadcast_to(np.asarray(q_start, dtype=float), (P, 2))
            qg = np.broadcast_to(np.asarray(q_goal, dtype=float), (P, 2))
        except ValueError as exc:
            raise ValueError(f"q_start and q_goal must have shape ({P}, 2) or (2,): {exc}") from None
        if P == 0:
            return []
        t0 = time.perf_counter()
        checked = [self._check(X[i], qs[i], qg[i]) for i in range(P)]
        Xc = np.stack([x for x, _ in checked])
        ends = np.stack([p for _, p in checked])
        f_before = np.asarray(evaluate_strings(Xc, ends[:, :2], ends[:, 2:], self.arm, self.spec).f, dtype=float)
        shared = (time.perf_counter() - t0) / P
        solved, solve_time = [], np.zeros(P)
        for i in range(P):
            t1 = time.perf_counter()
            status, iterations, x_new, f_nlp = "Invalid_Start", 0, None, float("nan")
            if np.isfinite(f_before[i]):
                status, iterations, x_new, f_nlp = self._solve(Xc[i], ends[i])
            if x_new is not None:
                x_new = np.clip(np.asarray(x_new, dtype=float), self._x_lo, self._x_hi)
                if not np.isfinite(x_new).all():
                    x_new = None
            solved.append((status, iterations, x_new, f_nlp))
            solve_time[i] = time.perf_counter() - t1
        t2 = time.perf_counter()
        has = [i for i in range(P) if solved[i][2] is not None]
        f_solver = np.full(P, np.nan)
        if has:
            Xn = np.stack([solved[i][2] for i in has])
            f_solver[has] = evaluate_strings(Xn, ends[has, :2], ends[has, 2:], self.arm, self.spec).f
        shared += (time.perf_counter() - t2) / P
        out = []
        for i in range(P):
            status, iterations, x_new, f_nlp = solved[i]
            improved = bool(np.isfinite(f_solver[i]) and f_solver[i] < f_before[i])
            if status != SUCCESS_STATUS:
                log.debug("polish ended with status %s after %d iterations", status, iterations)
            out.append(PolishResult(
                x=x_new if improved else Xc[i].copy(),
                f_before=float(f_before[i]),
                f_after=float(f_solver[i] if improved else f_before[i]),
                iterations=iterations,
                time=float(solve_time[i] + shared),
                status=status,
                success=status == SUCCESS_STATUS,
                f_solver=float(f_solver[i]),
                improved=improved,
                f_nlp=f_nlp,
            ))  # fmt: skip
        return out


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
            sol = self._solver(x0=self._start_point(x, p), p=p, lbx=self._lbz, ubx=self._ubz, lbg=self._lbg, ubg=self._ubg)
        except RuntimeError as exc:  # CasADi raises on errors it cannot turn into a status
            log.warning("IPOPT polish failed: %s", exc)
            return f"Exception: {exc}", 0, None, float("nan")
        stats = self._solver.stats()
        z = np.asarray(sol["x"], dtype=float).ravel()
        return str(stats.get("return_status", "unknown")), int(stats.get("iter_count", 0)), z[self._layout.x], float(sol["f"])

    def __repr__(self) -> str:
        return f"Polisher({self.arm!r}, {self.spec!r}, dt_bounds={self.dt_bounds}, settings={self.settings!r})"


def polisher_settings(name: str):
    """The default settings of the polisher called ``name`` (:data:`ga.settings.POLISHERS`):
    "barrier" → :class:`ga.barrier.BarrierSettings`, "ipopt" → :class:`PolishSettings`."""
    from .barrier import BarrierSettings

    table = {"barrier": BarrierSettings, "ipopt": PolishSettings}
    if name not in table:
        raise ValueError(f"unknown polisher {name!r}; choose one of {sorted(table)}")
    return table[name]()


@lru_cache(maxsize=32)
def _cached_polisher(arm: Arm, spec: FitnessSpec, dt_bounds: tuple[float, float], settings) -> PolisherBase:
    from .barrier import BarrierPolisher, BarrierSettings

    classes = {PolishSettings: Polisher, BarrierSettings: BarrierPolisher}
    cls = classes.get(type(settings))
    if cls is None:
        raise ValueError(f"settings must be a PolishSettings or a BarrierSettings, got {type(settings).__name__}")
    return cls(arm, spec, dt_bounds, settings)


def get_polisher(
    arm: Arm = Arm(),
    spec: FitnessSpec = FitnessSpec(),
    dt_bounds: tuple[float, float] = (0.05, 1.6),
    settings=None,
) -> PolisherBase:
    """The process's one polisher for these arguments (built on first use, then cached).

    ``settings`` picks the solver: a :class:`ga.barrier.BarrierSettings` (the default, None) the
    compiled barrier method, a :class:`PolishSettings` IPOPT.
    """
    from .barrier import BarrierSettings

    if settings is None:
        settings = polisher_settings("barrier")
    if not isinstance(settings, (PolishSettings, BarrierSettings)):
        raise ValueError(f"settings must be a PolishSettings or a BarrierSettings, got {type(settings).__name__}")
    return _cached_polisher(arm, spec, tuple(float(b) for b in dt_bounds), settings)


def polish(
    x: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    arm: Arm = Arm(),
    spec: FitnessSpec = FitnessSpec(),
    **kw: Any,
) -> PolishResult:
    """Polish one string with the cached polisher; ``kw`` are ``dt_bounds`` and ``settings``."""
    unknown = set(kw) - {"dt_bounds", "settings"}
    if unknown:
        raise ValueError(f"unknown polish argument(s): {sorted(unknown)}")
    return get_polisher(arm, spec, **kw).polish(x, q_start, q_goal)


def multistart_strings(
    rng: np.random.Generator,
    n_random: int,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    m: int = 7,
    dt_bounds: tuple[float, float] = (0.05, 1.6),
    n_lines: int = 6,
) -> np.ndarray:
    """Start strings for a multi-start polish, shape (n_lines + n_random, 1 + 2m).

    ``n_lines`` straight lines in joint space q^j = q^0 + (j/n)(q^n − q^0) with Δt geometrically
    spaced over ``dt_bounds``, then ``n_random`` strings drawn like the GA's initial population
    (Δt uniform in ``dt_bounds``, angles uniform in [−π, π]) from ``rng``.
    """
    if n_random < 0 or n_lines < 0 or n_random + n_lines == 0:
        raise ValueError(f"need at least one start string, got n_random={n_random}, n_lines={n_lines}")
    from .solver import joint_line

    inner = joint_line(q_start, q_goal, m)
    lines = [np.r_[dt, inner] for dt in np.geomspace(dt_bounds[0], dt_bounds[1], n_lines)] if n_lines else []
    rand = np.concatenate(
        [rng.uniform(dt_bounds[0], dt_bounds[1], (n_random, 1)), rng.uniform(-np.pi, np.pi, (n_random, 2 * m))], axis=1
    )
    return np.vstack(lines + [rand])


def multistart(
    polisher: PolisherBase,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    rng: np.random.Generator,
    n_random: int = 40,
    n_lines: int = 6,
) -> tuple[PolishResult, list[PolishResult]]:
    """Polish many start strings (:func:`multistart_strings`) and keep the best: a proxy of f's global optimum.

    Returns ``(best, all_results)``; the best is the lowest f_after (the first of equals).
    """
    X = multistart_strings(
        rng, n_random, q_start, q_goal, polisher.spec.m, polisher.dt_bounds, n_lines
    )
    results = polisher.polish_many(X, q_start, q_goal)
    best = min(results, key=lambda r: r.f_after)
    return best, results
