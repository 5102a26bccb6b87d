r"""Direct collocation of the continuous rest-to-rest problem with CasADi/IPOPT.

Problem (free final time T, N uniform intervals, h = T/N)::

    minimise    T                                   (criterion "time")
           or   E = ∫_0^T Σ_i |τ_i q̇_i| dt          (criterion "energy")
    subject to  the transcription of :mod:`baselines.transcription` (states q, q̇; piecewise-linear q̈)
                τ = τ(q, q̇, q̈) by eq. (9) (:func:`r2opt.torque_from_trig`, the one formula)
                |τ_i| ≤ τ_i,max at K points of every interval and at the last node
                q(0) = q_start, q(T) = q_goal, q̇(0) = q̇(T) = 0      (rest to rest)
                −π ≤ q_k ≤ π at the nodes,  T_min ≤ T ≤ T_max (= 8 × 1.6 s, the GA's bound)

The energy is split exactly into positive and negative power with slacks, p⁺ − p⁻ = τ_i q̇_i,
p± ≥ 0, and integrated by composite Simpson on the interval ends and midpoints (both on the exact
cubic) with P panels per interval: E ≈ Σ_k h Σ_j w_j Σ_i p_i(t_k + σ_j h), σ_j = j/(2P),
w = (1, 4, 2, 4, …, 4, 1)/(6P), p = p⁺ + p⁻ (= |τ_i q̇_i| at the optimum). With a single panel
(ends and midpoint only) the optimiser found motions whose power vanished at those points and not
between them (dense energy 16 % above the node energy on a cell pair); more panels close that gap.

Why this transcription: the interpolant is a cubic in q whose q̈ is linear, so the torque the
dense scorer computes from it is the torque the NLP constrained — there is no second state
interpolant (as in Hermite–Simpson, where q̇ is not the derivative of q) and no gap between
"solver torque" and "trajectory torque" other than the limit being checked at K points per
interval. The NLP is built once (``nlpsol``, SX) per (arm, criterion, settings); the end
configurations are its parameters and a warm start is only an initial point.

Cold initial guess: the straight joint line q_start → q_goal on the cubic smoothstep time law
s(σ) = 3σ² − 2σ³ (σ = t/T_guess), which is exactly representable by the transcription (its q̈ is
linear in t); slacks from its powers.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Literal

import numpy as np

from r2opt import Arm, DenseFigures, Trajectory, dense_figures, inverse, potential_energy, torque_from_trig
from r2opt.kinematics import check_point

from . import solvers as sv
from . import transcription as tr

__all__ = ["CollocationSettings", "Collocation", "CollocationResult", "SolveStage", "collocate", "cold_guess"]

logger = logging.getLogger(__name__)

Criterion = Literal["time", "energy"]
CRITERIA = ("time", "energy")
SCHEMES = ("linear-acceleration",)

_DEFAULT_IPOPT: dict[str, Any] = {
    "tol": 1e-8,
    "acceptable_tol": 1e-6,
    "max_iter": 3000,
    "print_level": 0,
    "sb": "yes",
    "mu_strategy": "adaptive",
}
#: options added for a warm-started solve: none by default. Measured on the paper's query, a
#: smaller μ_init / bound_push (monotone or adaptive) or another μ oracle made a primal-only warm
#: start take as many or more iterations than the defaults (docs/baselines.md).
_DEFAULT_WARM_IPOPT: dict[str, Any] = {}
#: options added for a solve given multipliers (``Collocation.solve(..., duals=...)``): IPOPT
#: starts from them (``warm_start_init_point``) with a small barrier parameter and pushes, so the
#: start is not pushed back into the interior it already left.
_DEFAULT_DUAL_IPOPT: dict[str, Any] = {
    "warm_start_init_point": "yes",
    "mu_init": 1e-6,
    "warm_start_bound_push": 1e-9,
    "warm_start_bound_frac": 1e-9,
    "warm_start_slack_bound_push": 1e-9,
    "warm_start_slack_bound_frac": 1e-9,
    "warm_start_mult_bound_push": 1e-9,
}
WARM_SOLVERS = tuple(sv.SOLVERS)


def _freeze(options: Mapping[str, Any] | tuple | None) -> tuple[tuple[str, Any], ...]:
    return sv.freeze(options, "IPOPT option")


@dataclass(frozen=True)
class CollocationSettings:
    """Settings of one collocation NLP (hashable: the NLP is cached per arm, criterion, settings).

    Parameters
    ----------
    intervals : int
        N, uniform intervals.
    scheme : "linear-acceleration"
        The transcription (:mod:`baselines.transcription`); the only one implemented.
    torque_points : int
        K, instants per interval where |τ_i| ≤ τ_i,max is imposed (σ = 0, 1/K, …), plus the last node.
    energy_panels : int
        P, Simpson panels per interval for the energy integral (points σ = j/(2P), nodes included).
    T_min, T_max : float
        Bounds of the free final time [s]; T_max = 8 × 1.6 = 12.8 s like the GA's strings.
    T_guess : float
        Duration of the cold initial guess [s].
    joint_limit : float
        |q_i| ≤ joint_limit at the nodes (π: the joints' range).
    ipopt : dict
        IPOPT options on top of the defaults (tol 1e-8, max_iter 3000, adaptive μ, silent).
    warm_ipopt : dict
        Options added when a warm start is given (none by default: see ``_DEFAULT_WARM_IPOPT``).
    warm_solver : "ipopt" | "sqp" | "blocksqp"
        The solver of a warm-started solve (cold solves are always IPOPT's): ``"sqp"`` is CasADi's
        ``sqpmethod`` with the exact Hessian and qpOASES, ``"blocksqp"`` blockSQP with the exact
        Hessian, a filter line search and convexified fallback QPs (:mod:`baselines.solvers`).
    sqp : dict
        sqpmethod options on top of :data:`baselines.solvers.DEFAULT_SQP` (nested dicts allowed,
        e.g. ``{"qpsol_options": {...}}`` replaces the QP solver's options).
    sqp_fallback : bool
        A failed SQP (either kind) solve continues with IPOPT (warm options) from the SQP's last iterate (from
        the warm start itself if that iterate violates the constraints more than the warm start
        does: a diverged SQP iterate cost IPOPT 3000 iterations on the energy NLP); the result
        records both stages.
    dual_ipopt : dict
        Options added when multipliers are given (``duals=``); ``_DEFAULT_DUAL_IPOPT`` if None.
    blocksqp : dict
        blocksqp options on top of :data:`baselines.solvers.DEFAULT_BLOCKSQP`.
    sqp_fresh : bool
        Build the SQP solver anew for every warm solve (its build time, ~0.5 s, is in
        ``solve_time``). CasADi's qpOASES interface hot-starts every QP from the previous one's
        working set, also across solves, so without this a solve's outcome depends on the solve
        before it (measured: the same start converging after one history and diverging after
        another); with it, a result depends on its inputs only.
    """

    intervals: int = 40
    scheme: str = "linear-acceleration"
    torque_points: int = 6
    energy_panels: int = 2
    T_min: float = 0.4
    T_max: float = 12.8
    T_guess: float = 2.0
    joint_limit: float = math.pi
    ipopt: Any = field(default_factory=tuple)
    warm_ipopt: Any = None
    warm_solver: str = "ipopt"
    sqp: Any = field(default_factory=tuple)
    sqp_fallback: bool = True
    dual_ipopt: Any = None
    blocksqp: Any = field(default_factory=tuple)
    sqp_fresh: bool = True

    def __post_init__(self) -> None:
        if not (isinstance(self.intervals, int) and self.intervals >= 2):
            raise ValueError(f"intervals must be an integer >= 2, got {self.intervals!r}")
        if self.scheme not in SCHEMES:
            raise ValueError(f"scheme must be one of {SCHEMES}, got {self.scheme!r}")
        tr.check_fractions(self.torque_points)
        tr.simpson_rule(self.energy_panels)
        for name in ("T_min", "T_max", "T_guess", "joint_limit"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"CollocationSettings.{name} must be a positive finite number, got {v!r}")
        if not self.T_min < self.T_max:
            raise ValueError(f"T_min ({self.T_min}) must be below T_max ({self.T_max})")
        object.__setattr__(self, "ipopt", _freeze(dict(_DEFAULT_IPOPT) | dict(_freeze(self.ipopt))))
        warm = _DEFAULT_WARM_IPOPT if self.warm_ipopt is None else self.warm_ipopt
        object.__setattr__(self, "warm_ipopt", _freeze(warm))
        if self.warm_solver not in WARM_SOLVERS:
            raise ValueError(f"warm_solver must be one of {WARM_SOLVERS}, got {self.warm_solver!r}")
        if not isinstance(self.sqp_fallback, bool):
            raise ValueError(f"sqp_fallback must be True or False, got {self.sqp_fallback!r}")
        if not isinstance(self.sqp_fresh, bool):
            raise ValueError(f"sqp_fresh must be True or False, got {self.sqp_fresh!r}")
        sqp = sv.freeze(sv.DEFAULT_SQP, "SQP option", nested=True)
        object.__setattr__(self, "sqp", sv.freeze(dict(sqp) | dict(sv.freeze(self.sqp, "SQP option", nested=True)),
                                                  "SQP option", nested=True))
        blk = sv.freeze(sv.DEFAULT_BLOCKSQP, "blocksqp option", nested=True)
        object.__setattr__(self, "blocksqp", sv.freeze(
            dict(blk) | dict(sv.freeze(self.blocksqp, "blocksqp option", nested=True)), "blocksqp option", nested=True))
        dual = _DEFAULT_DUAL_IPOPT if self.dual_ipopt is None else self.dual_ipopt
        object.__setattr__(self, "dual_ipopt", _freeze(dual))

    def ipopt_options(self, warm: bool = False, duals: bool = False) -> dict[str, Any]:
        """The IPOPT options of a cold (or warm-started, or multiplier-started) solve."""
        opts = dict(self.ipopt)
        if warm:
            opts.update(dict(self.warm_ipopt))
        if duals:
            opts.update(dict(self.dual_ipopt))
        return opts

    def solver_options(self, kind: str, warm: bool = False, duals: bool = False) -> dict[str, Any]:
        """The options of solver ``kind`` ("ipopt" | "sqp" | "blocksqp") for a cold or warm solve."""
        if kind == "sqp":
            return sv.thaw(self.sqp)
        if kind == "blocksqp":
            return sv.thaw(self.blocksqp)
        return self.ipopt_options(warm, duals)


@dataclass(frozen=True)
class CollocationResult:
    """What one collocation solve gives.

    Attributes
    ----------
    trajectory : Trajectory or None
        The transcription's own cubic (``None`` only if IPOPT returned non-finite values).
    objective : float
        IPOPT's objective: T [s] or the Simpson energy E [J].
    figures : DenseFigures or None
        :func:`r2opt.dense_figures` of the trajectory (1 ms resampling).
    status : str
        IPOPT's return status (``"Solve_Succeeded"``, ``"Infeasible_Problem_Detected"``, …).
    success : bool
        IPOPT's own success flag.
    iterations : int
    solve_time : float
        Wall time of :meth:`Collocation.solve` without the dense scoring [s].
    solver_time : float
        CasADi/IPOPT's own ``t_wall_total`` [s].
    node_energy : float
        Composite-Simpson energy of |τ_i q̇_i| at the quadrature points (both criteria).
    node_peak_ratio : float
        max |τ_i|/τ_i,max over the torque check points (what the NLP saw).
    criterion, warm : str, bool
    q_start, q_goal : arrays (2,)
    starts : int
        Solves behind this result (1, or the number of starts of :meth:`Collocation.solve_best`).
    total_solve_time : float
        Wall time of all of them [s] (the ``solve_time`` for a single solve).
    solver : str
        Who solved it: ``"ipopt"``, ``"sqp"``, ``"blocksqp"``, or ``"sqp+ipopt"`` /
        ``"blocksqp+ipopt"`` (a failed SQP continued by IPOPT).
    stages : tuple of SolveStage
        Every solver run of this solve, in order, with its own status and iterations;
        ``status``/``success`` are the last stage's, ``iterations`` and ``solver_time`` their sums.
    qp_solves : int
        QPs solved by the SQP stages (one per SQP iteration, plus any the line search needs).
    lam_x, lam_g : arrays or None
        The multipliers of the bounds and constraints at the result (to start a nearby solve).
    """

    trajectory: Trajectory | None
    objective: float
    figures: DenseFigures | None
    status: str
    success: bool
    iterations: int
    solve_time: float
    solver_time: float
    node_energy: float
    node_peak_ratio: float
    criterion: str
    warm: bool
    q_start: np.ndarray
    q_goal: np.ndarray
    starts: int = 1
    total_solve_time: float = float("nan")
    solver: str = "ipopt"
    stages: tuple = ()
    qp_solves: int = 0
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None


@dataclass(frozen=True)
class SolveStage:
    """One solver run inside a solve: ``solver`` ("ipopt" | "sqp" | "blocksqp"), its own return status,
    success flag, iterations (IPOPT's or SQP iterations), CasADi's ``t_wall_total`` [s] and the QPs
    it solved (SQP only)."""

    solver: str
    status: str
    success: bool
    iterations: int
    solver_time: float
    qp_solves: int = 0


def _check_configuration(q: Any, what: str, limit: float) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape != (2,):
        raise ValueError(f"{what} must be a joint configuration of shape (2,), got shape {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"{what} {tuple(q)} is not finite (NaN or inf)")
    if np.any(np.abs(q) > limit + 1e-12):
        raise ValueError(f"{what} {tuple(q)} lies outside the joint range [-{limit:.6g}, {limit:.6g}]")
    return q


def cold_guess(q_start: np.ndarray, q_goal: np.ndarray, T: float, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Node values of the cold guess: the joint line on s(σ) = 3σ² − 2σ³ over T (module docstring)."""
    sigma = np.linspace(0.0, 1.0, n + 1)[:, None]
    dq = (np.asarray(q_goal, float) - np.asarray(q_start, float))[None, :]
    q = q_start + dq * (3 * sigma**2 - 2 * sigma**3)
    qd = dq * (6 * sigma - 6 * sigma**2) / T
    qdd = dq * (6 - 12 * sigma) / T**2
    return q, qd, qdd


class Collocation:
    """The collocation NLP for one (arm, criterion, settings), built once and solved many times.

    Parameters
    ----------
    arm : Arm
    criterion : "time" | "energy"
    settings : CollocationSettings

    Notes
    -----
    Holds CasADi ``nlpsol`` objects (SWIG): not picklable; build one per process (:func:`collocate`
    caches them).
    """

    def __init__(self, arm: Arm = Arm(), criterion: Criterion = "time", settings: CollocationSettings = CollocationSettings()) -> None:
        if criterion not in CRITERIA:
            raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
        if not isinstance(arm, Arm):
            raise ValueError(f"arm must be an r2opt.Arm, got {type(arm).__name__}")
        self.arm = arm
        self.criterion = criterion
        self.settings = settings
        self._solvers: dict[tuple, Any] = {}
        self._build()

    # ------------------------------------------------------------------ NLP
    def _build(self) -> None:
        import casadi as ca

        arm, s = self.arm, self.settings
        n = s.intervals
        energy = self.criterion == "energy"
        tau_max = np.array(arm.tau_max)

        T = ca.SX.sym("T")
        Q = ca.SX.sym("Q", 2, n + 1)
        V = ca.SX.sym("V", 2, n + 1)
        A = ca.SX.sym("A", 2, n + 1)
        p = ca.SX.sym("p", 4)  # q_start, q_goal
        h = T / n

        def torque(q, qd, qdd):
            return torque_from_trig(
                arm.l1, arm.l2, arm.m1, arm.m2, arm.g,
                ca.cos(q[0, :]), ca.cos(q[0, :] + q[1, :]), ca.sin(q[1, :]), ca.cos(q[1, :]),
                qd[0, :], qd[1, :], qdd[0, :], qdd[1, :],
            )  # fmt: skip

        left = (Q[:, :-1], V[:, :-1], A[:, :-1], A[:, 1:])
        dq, dv = tr.defects(Q[:, :-1], V[:, :-1], A[:, :-1], Q[:, 1:], V[:, 1:], A[:, 1:], h)
        g_defect = ca.vertcat(ca.vec(dq), ca.vec(dv))
        g_ends = ca.vertcat(Q[:, 0] - p[0:2], Q[:, n] - p[2:4])

        ratios = []
        for sigma in tr.check_fractions(s.torque_points):
            qs, qds, qdds = tr.interval_point(*left, h, float(sigma))
            t1, t2 = torque(qs, qds, qdds)
            ratios += [t1 / tau_max[0], t2 / tau_max[1]]
        t1, t2 = torque(Q[:, n], V[:, n], A[:, n])
        ratios += [t1 / tau_max[0], t2 / tau_max[1]]
        g_torque = ca.vertcat(*[ca.vec(r) for r in ratios])

        # power at the composite-Simpson points: the nodes and σ = j/(2P) inside every interval
        fractions, weights = tr.simpson_rule(s.energy_panels)
        tn1, tn2 = torque(Q, V, A)
        rows = [ca.vec(ca.vertcat(tn1 * V[0, :], tn2 * V[1, :]))]  # nodes, 2 × (n+1)
        w_nodes = np.full((n + 1, 2), 2.0 * weights[0])
        w_nodes[[0, n]] = weights[0]
        w_rows = [w_nodes.ravel()]
        for sigma, w in zip(fractions[1:-1], weights[1:-1]):
            qj, qdj, qddj = tr.interval_point(*left, h, float(sigma))
            tj1, tj2 = torque(qj, qdj, qddj)
            rows.append(ca.vec(ca.vertcat(tj1 * qdj[0, :], tj2 * qdj[1, :])))
            w_rows.append(np.full(2 * n, w))
        power = ca.vertcat(*rows)
        w_power = np.concatenate(w_rows)
        n_pow = power.shape[0]
        node_energy = h * ca.dot(ca.DM(w_power), ca.fabs(power))

        parts = [T, ca.vec(Q), ca.vec(V), ca.vec(A)]
        g_parts = [g_defect, g_ends, g_torque]
        if energy:
            Pp = ca.SX.sym("Pp", n_pow)
            Pm = ca.SX.sym("Pm", n_pow)
            parts += [Pp, Pm]
            g_parts.append(Pp - Pm - power)
            f = h * ca.dot(ca.DM(w_power), Pp + Pm)
        else:
            f = T
        x = ca.vertcat(*parts)
        g = ca.vertcat(*g_parts)

        self._nlp = {"x": x, "p": p, "f": f, "g": g}
        self._n_x = x.shape[0]
        # bounds
        lbx = np.full(self._n_x, -np.inf)
        ubx = np.full(self._n_x, np.inf)
        lbx[0], ubx[0] = s.T_min, s.T_max
        iq = slice(1, 1 + 2 * (n + 1))
        iv = slice(iq.stop, iq.stop + 2 * (n + 1))
        lbx[iq], ubx[iq] = -s.joint_limit, s.joint_limit
        v_idx = np.arange(iv.start, iv.stop)
        for k in (0, n):  # rest at both ends
            lbx[v_idx[2 * k: 2 * k + 2]] = 0.0
            ubx[v_idx[2 * k: 2 * k + 2]] = 0.0
        if energy:
            lbx[1 + 6 * (n + 1):] = 0.0
        self._lbx, self._ubx = lbx, ubx
        n_eq = g_defect.shape[0] + g_ends.shape[0]
        n_tq = g_torque.shape[0]
        self._lbg = np.concatenate([np.zeros(n_eq), -np.ones(n_tq), np.zeros(g.shape[0] - n_eq - n_tq)])
        self._ubg = np.concatenate([np.zeros(n_eq), np.ones(n_tq), np.zeros(g.shape[0] - n_eq - n_tq)])
        # numeric helpers, built once
        x_state = ca.vertcat(T, ca.vec(Q), ca.vec(V), ca.vec(A))
        self._figures_fn = ca.Function("nodes", [x_state], [power, node_energy, ca.mmax(ca.fabs(g_torque))])
        self._g_fn = ca.Function("g", [x, p], [g])
        self._solver("ipopt")

    def _solver_key(self, kind: str, warm: bool = False, duals: bool = False) -> tuple:
        # warm and cold share one solver if their options agree
        return (kind, sv.freeze(self.settings.solver_options(kind, warm, duals), "option", nested=True))

    def _solver(self, kind: str, warm: bool = False, duals: bool = False) -> Any:
        """The CasADi solver ``kind`` for these options, built on first use and kept."""
        key = self._solver_key(kind, warm, duals)
        if key not in self._solvers:
            name = f"colloc_{self.criterion}_{kind}_{len(self._solvers)}"
            self._solvers[key] = sv.build_solver(kind, name, self._nlp, sv.thaw(key[1]))
        return self._solvers[key]

    def _drop_solver(self, kind: str, warm: bool = False) -> None:
        """Forget a solver (rebuilt on next use). After a failed QP, qpOASES keeps the failed QP's
        working set in the solver's memory and hot-starts the next solve's first QP from it, which
        then fails too ("previous QP is not solved"): a failed SQP solve drops its solver."""
        self._solvers.pop(self._solver_key(kind, warm), None)

    def _violation(self, x: np.ndarray, p: np.ndarray) -> float:
        """max violation of the bounds and constraints at x (inf if x is not finite)."""
        if not np.isfinite(x).all():
            return math.inf
        g = np.asarray(self._g_fn(x, p)).ravel()
        v = np.concatenate([self._lbg - g, g - self._ubg, self._lbx - x, x - self._ubx, [0.0]])
        return float(np.max(v[np.isfinite(v)]))

    def _run(self, kind: str, warm: bool, x0: np.ndarray, p: np.ndarray, duals: tuple | None = None):
        """One solver run: (x, f, lam_x, lam_g, SolveStage). A CasADi error is a failed stage."""
        solver = self._solver(kind, warm, duals is not None)
        args = dict(x0=x0, p=p, lbx=self._lbx, ubx=self._ubx, lbg=self._lbg, ubg=self._ubg)
        if duals is not None:
            args.update(lam_x0=duals[0], lam_g0=duals[1])
        try:
            sol = solver(**args)
        except RuntimeError as exc:  # the QP solver raised despite error_on_fail=False
            msg = str(exc).strip().splitlines()[-1] if str(exc).strip() else "unknown"
            stage = SolveStage(kind, f"Solver_Error ({msg})", False, 0, float("nan"))
            return x0, float("nan"), None, None, stage
        st = sv.run_stats(solver)
        stage = SolveStage(kind, st["status"], st["success"], st["iterations"], st["solver_time"], st["qp_solves"])
        x = np.asarray(sol["x"]).ravel()
        return x, float(sol["f"]), np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel(), stage

    # ------------------------------------------------------------------ initial points
    def _initial_point(
        self, q_start: np.ndarray, q_goal: np.ndarray, warm_start: Trajectory | None, T_guess: float | None = None
    ) -> np.ndarray:
        s = self.settings
        n = s.intervals
        if warm_start is None:
            T = float(np.clip(s.T_guess if T_guess is None else T_guess, s.T_min, s.T_max))
            q, qd, qdd = cold_guess(q_start, q_goal, T, n)
        else:
            if not isinstance(warm_start, Trajectory):
                raise ValueError(f"warm_start must be an r2opt.Trajectory, got {type(warm_start).__name__}")
            T = float(np.clip(warm_start.duration, s.T_min, s.T_max))
            t = np.linspace(0.0, warm_start.duration, n + 1)
            scale = warm_start.duration / T  # a clipped duration is a time scaling of the same path
            q = warm_start.q(t)
            qd = warm_start.qd(t) * scale
            qdd = warm_start.qdd(t) * scale**2
            q = np.clip(q, -s.joint_limit, s.joint_limit)
        state = np.concatenate([[T], q.ravel(), qd.ravel(), qdd.ravel()])
        if self.criterion == "energy":
            power = np.asarray(self._figures_fn(state)[0]).ravel()
            state = np.concatenate([state, np.maximum(power, 0.0), np.maximum(-power, 0.0)])
        return state

    # ------------------------------------------------------------------ solve
    def solve(
        self,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        warm_start: Trajectory | None = None,
        T_guess: float | None = None,
        duals: "CollocationResult | tuple[np.ndarray, np.ndarray] | None" = None,
    ) -> CollocationResult:
        """Solve from ``q_start`` to ``q_goal`` (joint configurations), cold or from ``warm_start``.

        ``T_guess`` overrides the cold guess's duration (ignored with a warm start). With a warm
        start the solver is ``settings.warm_solver``; a failed SQP continues with IPOPT from its
        last iterate if ``settings.sqp_fallback`` (both stages in ``stages``). ``duals`` (a result
        of this NLP, e.g. a nearby query's, or ``(lam_x, lam_g)``) starts IPOPT from those
        multipliers with the ``dual_ipopt`` options; its primal start is ``warm_start``, or the
        result's own trajectory if none is given. A failed solve is reported in
        ``status``/``success`` (the last iterate is kept), never raised.
        """
        if T_guess is not None and not (isinstance(T_guess, (int, float)) and math.isfinite(T_guess) and T_guess > 0):
            raise ValueError(f"T_guess must be a positive finite number, got {T_guess!r}")
        lim = self.settings.joint_limit
        q_start = _check_configuration(q_start, "q_start", lim)
        q_goal = _check_configuration(q_goal, "q_goal", lim)
        lam = None
        if duals is not None:
            if isinstance(duals, CollocationResult):
                if warm_start is None:
                    warm_start = duals.trajectory
                duals = (duals.lam_x, duals.lam_g)
            lam = tuple(np.asarray(d, dtype=float).ravel() if d is not None else None for d in duals)
            if lam[0] is None or lam[1] is None or lam[0].shape != (self._n_x,) or lam[1].shape != self._lbg.shape:
                raise ValueError(
                    f"duals must hold lam_x of size {self._n_x} and lam_g of size {self._lbg.size} "
                    "(a result of this NLP)"
                )
            if warm_start is None:
                raise ValueError("duals need a primal start: give warm_start (or a result with a trajectory)")
        warm = warm_start is not None
        t0 = time.perf_counter()
        x0 = self._initial_point(q_start, q_goal, warm_start, T_guess)
        p = np.concatenate([q_start, q_goal])
        stages = []
        kind = self.settings.warm_solver
        if warm and lam is None and kind != "ipopt":
            if self.settings.sqp_fresh:
                self._drop_solver(kind, True)  # no qpOASES working set carried over from a previous solve
            x, objective, lam_x, lam_g, stage = self._run(kind, True, x0, p)
            stages.append(stage)
            if not stage.success:
                self._drop_solver(kind, True)
                logger.info("SQP warm solve (%s) %s -> %s: %s", self.criterion, q_start, q_goal, stage.status)
                if self.settings.sqp_fallback:
                    start = x if self._violation(x, p) <= self._violation(x0, p) else x0
                    x, objective, lam_x, lam_g, stage = self._run("ipopt", True, start, p)
                    stages.append(stage)
        else:
            x, objective, lam_x, lam_g, stage = self._run("ipopt", warm, x0, p, lam)
            stages.append(stage)
        n = self.settings.intervals
        T = float(x[0])
        nodes = x[1: 1 + 6 * (n + 1)]
        q, qd, qdd = (nodes[i * 2 * (n + 1): (i + 1) * 2 * (n + 1)].reshape(n + 1, 2) for i in range(3))
        _, e_nodes, peak = self._figures_fn(x[: 1 + 6 * (n + 1)])
        traj = None
        if np.isfinite(x).all() and T > 0:
            label = f"collocation-{self.criterion}"
            traj = Trajectory.from_ppoly(tr.to_ppoly(T, q, qd, qdd), label)
        solve_time = time.perf_counter() - t0
        last = stages[-1]
        if not last.success:
            logger.warning("collocation (%s) %s -> %s: %s", self.criterion, q_start, q_goal, last.status)
        figures = dense_figures(traj, self.arm) if traj is not None else None
        return CollocationResult(
            trajectory=traj,
            objective=objective,
            figures=figures,
            status=last.status,
            success=last.success,
            iterations=int(sum(max(s.iterations, 0) for s in stages)),
            solve_time=solve_time,
            solver_time=float(sum(s.solver_time for s in stages)),
            node_energy=float(e_nodes),
            node_peak_ratio=float(peak),
            criterion=self.criterion,
            warm=warm,
            q_start=q_start,
            q_goal=q_goal,
            total_solve_time=solve_time,
            solver="+".join(s.solver for s in stages),
            stages=tuple(stages),
            qp_solves=int(sum(s.qp_solves for s in stages)),
            lam_x=lam_x,
            lam_g=lam_g,
        )

    def solve_best(
        self,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        T_guesses: Sequence[float] = (1.0, 2.0, 4.0, 8.0),
        warm_starts: Sequence[Trajectory] = (),
    ) -> CollocationResult:
        """Multi-start: cold solves from each ``T_guesses`` duration and one solve per warm start;
        the successful result with the lowest objective (the lowest-objective failure if none
        succeeded). The NLPs are non-convex: on the paper query the minimum energy found from
        T_guess = 8 s is 4 % below the one from 2 s.

        The returned result is that solve's own; ``starts`` and ``total_solve_time`` count all of them.
        """
        runs = [self.solve(q_start, q_goal, T_guess=float(t)) for t in T_guesses]
        runs += [self.solve(q_start, q_goal, warm_start=w) for w in warm_starts]
        if not runs:
            raise ValueError("solve_best needs at least one T_guess or warm start")
        ok = [r for r in runs if r.success and np.isfinite(r.objective)]
        pool = ok or [r for r in runs if np.isfinite(r.objective)] or runs
        best = min(pool, key=lambda r: r.objective if np.isfinite(r.objective) else np.inf)
        return replace(best, starts=len(runs), total_solve_time=float(sum(r.solve_time for r in runs)))

    def potential_rise(self, q_start: np.ndarray, q_goal: np.ndarray) -> float:
        """V(q_goal) − V(q_start): a lower bound of the energy E_a of any motion between them."""
        return float(potential_energy(self.arm, np.asarray(q_goal, float)) - potential_energy(self.arm, np.asarray(q_start, float)))


_CACHE: dict[tuple[Arm, str, CollocationSettings], Collocation] = {}


def collocate(
    start: np.ndarray,
    goal: np.ndarray,
    criterion: Criterion = "time",
    arm: Arm = Arm(),
    settings: CollocationSettings = CollocationSettings(),
    warm_start: Trajectory | None = None,
    branch: int = 1,
    configurations: bool = False,
    multistart: Sequence[float] = (),
) -> CollocationResult:
    """Locally optimal continuous motion from ``start`` to ``goal`` by direct collocation.

    Parameters
    ----------
    start, goal : array (2,)
        Cartesian points (x, y) [m], turned into configurations by :func:`r2opt.inverse` with
        ``branch``; joint configurations instead if ``configurations=True``.
    criterion : "time" | "energy"
    arm, settings : the NLP is built once per (arm, criterion, settings) in the process and reused.
    warm_start : Trajectory, optional
        Initial point (any producer's trajectory); the cold guess otherwise.
    multistart : sequence of float
        If given, :meth:`Collocation.solve_best` over cold guesses of these durations (plus the
        warm start, if any): the best local optimum found.

    Raises
    ------
    ValueError
        Unreachable or non-finite points, bad configurations, unknown criterion.
    """
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")
    if configurations:
        q_start, q_goal = np.asarray(start, float), np.asarray(goal, float)
    else:
        check_point(arm, np.asarray(start, float), "start")
        check_point(arm, np.asarray(goal, float), "goal")
        q_start = inverse(arm, np.asarray(start, float), branch=branch)
        q_goal = inverse(arm, np.asarray(goal, float), branch=branch)
    key = (arm, criterion, settings)
    if key not in _CACHE:
        _CACHE[key] = Collocation(arm, criterion, settings)
    if len(multistart):
        warm = [warm_start] if warm_start is not None else []
        return _CACHE[key].solve_best(q_start, q_goal, T_guesses=tuple(multistart), warm_starts=warm)
    return _CACHE[key].solve(q_start, q_goal, warm_start)
