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

from r2opt import Arm, Trajectory, dense_figures, inverse, potential_energy, torque_from_trig
from r2opt.dense import RANGE_SLACK
from r2opt.kinematics import check_point

from . import solvers as sv
from . import transcription as tr
from .layout import NLPLayout
from .result import CollocationResult, DenseCheck, SolveStage
from .verify import QUADRATURE_STATUS, RESOLVE_LIMIT_STATUS, VerifySettings, interval_peaks
from .warm import Bounds, RunOutput, run_chain

__all__ = ["CollocationSettings", "Collocation", "collocate", "cold_guess", "shared_collocation"]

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
#: the least a node of an interval leaving the joint range moves inward [rad]: above IPOPT's
#: bound relaxation (bound_relax_factor 1e-8 × |π|), which alone can put a node 3e-8 past π
_MIN_RANGE_STEP = 1e-6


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
        Bounds of the free final time [s]; T_max = 8 × 1.6 = 12.8 s like the GA's strings; T_min far below the GA's
        8 × 0.05 = 0.4 s, which would bind the minimum time of short moves.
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
    verify : bool
        Check every converged answer on the 1 ms dense grid and refine the transcription until it
        passes (:mod:`baselines.verify`); on by default. ``False`` returns IPOPT's answer as it is.
    verify_settings : VerifySettings
        Round limit, tolerance and margin of the verification.
    """

    intervals: int = 40
    scheme: str = "linear-acceleration"
    torque_points: int = 6
    energy_panels: int = 2
    T_min: float = 0.02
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
    verify: bool = True
    verify_settings: VerifySettings = VerifySettings()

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
        if not isinstance(self.verify, bool):
            raise ValueError(f"verify must be True or False, got {self.verify!r}")
        if not isinstance(self.verify_settings, VerifySettings):
            raise ValueError(f"verify_settings must be a VerifySettings, got {type(self.verify_settings).__name__}")
        sqp = sv.freeze(sv.DEFAULT_SQP, "SQP option", nested=True)
        object.__setattr__(
            self,
            "sqp",
            sv.freeze(dict(sqp) | dict(sv.freeze(self.sqp, "SQP option", nested=True)), "SQP option", nested=True),
        )
        blk = sv.freeze(sv.DEFAULT_BLOCKSQP, "blocksqp option", nested=True)
        object.__setattr__(
            self,
            "blocksqp",
            sv.freeze(
                dict(blk) | dict(sv.freeze(self.blocksqp, "blocksqp option", nested=True)),
                "blocksqp option",
                nested=True,
            ),
        )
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


def _check_configuration(q: Any, what: str, limit: float) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.shape != (2,):
        raise ValueError(f"{what} must be a joint configuration of shape (2,), got shape {q.shape}")
    if not np.isfinite(q).all():
        raise ValueError(f"{what} {tuple(q)} is not finite (NaN or inf)")
    if np.any(np.abs(q) > limit + 1e-12):
        raise ValueError(f"{what} {tuple(q)} lies outside the joint range [-{limit:.6g}, {limit:.6g}]")
    return q


def end_configurations(
    arm: Arm, start: Any, goal: Any, configurations: bool, branch: int, joint_limit: float = math.pi
) -> tuple[np.ndarray, np.ndarray]:
    """The (q_start, q_goal) of a request: checked configurations, or the IK of reachable points on ``branch``."""
    if configurations:
        return (_check_configuration(start, "q_start", joint_limit), _check_configuration(goal, "q_goal", joint_limit))
    q_start = inverse(arm, check_point(arm, np.asarray(start, float), "start"), branch=branch)
    q_goal = inverse(arm, check_point(arm, np.asarray(goal, float), "goal"), branch=branch)
    return q_start, q_goal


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

    def __init__(
        self, arm: Arm = Arm(), criterion: Criterion = "time", settings: CollocationSettings = CollocationSettings()
    ) -> None:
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
        self.layout = NLPLayout(n, s.torque_points, n_pow if energy else 0)
        lay = self.layout
        assert lay.size == x.shape[0] and lay.constraints == g.shape[0]
        self._n_x = lay.size
        # bounds
        lbx = np.full(lay.size, -np.inf)
        ubx = np.full(lay.size, np.inf)
        lbx[0], ubx[0] = s.T_min, s.T_max
        lbx[lay.q], ubx[lay.q] = -s.joint_limit, s.joint_limit
        rest = lay.qd_index(np.array([0, 0, n, n]), np.array([0, 1, 0, 1]))  # rest at both ends
        lbx[rest] = ubx[rest] = 0.0
        lbx[lay.slacks] = 0.0
        lbg = np.zeros(lay.constraints)
        ubg = np.zeros(lay.constraints)
        lbg[lay.torque], ubg[lay.torque] = -1.0, 1.0
        self._bounds = Bounds(lbx, ubx, lbg, ubg)
        # numeric helpers, built once
        x_state = ca.vertcat(T, ca.vec(Q), ca.vec(V), ca.vec(A))
        self._figures_fn = ca.Function("nodes", [x_state], [power, node_energy, ca.mmax(ca.fabs(g_torque))])
        self._g_fn = ca.Function("g", [x, p], [g])
        self.prepare_solver("ipopt")

    @property
    def bounds(self) -> Bounds:
        """A copy of the NLP's bounds (x and g) as built."""
        return self._bounds.copy()

    # ------------------------------------------------------------------ solvers
    def _solver_key(self, kind: str, warm: bool = False, duals: bool = False) -> tuple:
        # warm and cold share one solver if their options agree
        return (kind, sv.freeze(self.settings.solver_options(kind, warm, duals), "option", nested=True))

    def prepare_solver(self, kind: str = "ipopt", warm: bool = False, duals: bool = False) -> Any:
        """The CasADi solver ``kind`` of a cold (``warm``, multiplier-started ``duals``) solve.

        Built on first use and kept, so a caller that times solves can build it beforehand.
        """
        key = self._solver_key(kind, warm, duals)
        if key not in self._solvers:
            name = f"colloc_{self.criterion}_{kind}_{len(self._solvers)}"
            self._solvers[key] = sv.build_solver(kind, name, self._nlp, sv.thaw(key[1]))
        return self._solvers[key]

    def drop_solver(self, kind: str, warm: bool = False) -> None:
        """Forget a solver (rebuilt on next use). After a failed QP, qpOASES keeps the failed QP's
        working set in the solver's memory and hot-starts the next solve's first QP from it, which
        then fails too ("previous QP is not solved"): a failed SQP solve drops its solver."""
        self._solvers.pop(self._solver_key(kind, warm), None)

    def constraint_values(self, x: np.ndarray, p: np.ndarray) -> np.ndarray:
        """g(x, p), the NLP's constraint rows in :class:`NLPLayout` order."""
        return np.asarray(self._g_fn(np.asarray(x, float), np.asarray(p, float))).ravel()

    def violation(self, x: np.ndarray, p: np.ndarray, bounds: Bounds | None = None) -> float:
        """max violation of the bounds and constraints at x (inf if x is not finite)."""
        if not np.isfinite(x).all():
            return math.inf
        b = self._bounds if bounds is None else bounds
        g = np.asarray(self._g_fn(x, p)).ravel()
        v = np.concatenate([b.lbg - g, g - b.ubg, b.lbx - x, x - b.ubx, [0.0]])
        return float(np.max(v[np.isfinite(v)]))

    def run(
        self, kind: str, warm: bool, x0: np.ndarray, p: np.ndarray, bounds: Bounds, duals: tuple | None = None
    ) -> RunOutput:
        """One solver run from x0 within ``bounds``. A CasADi error is a failed stage, never raised."""
        solver = self.prepare_solver(kind, warm, duals is not None)
        args = dict(x0=x0, p=p, lbx=bounds.lbx, ubx=bounds.ubx, lbg=bounds.lbg, ubg=bounds.ubg)
        if duals is not None:
            args.update(lam_x0=duals[0], lam_g0=duals[1])
        try:
            sol = solver(**args)
        except RuntimeError as exc:  # the QP solver raised despite error_on_fail=False
            msg = str(exc).strip().splitlines()[-1] if str(exc).strip() else "unknown"
            stage = SolveStage(kind, f"Solver_Error ({msg})", False, 0, float("nan"))
            return RunOutput(x0, float("nan"), None, None, stage)
        st = sv.run_stats(solver)
        stage = SolveStage(kind, st["status"], st["success"], st["iterations"], st["solver_time"], st["qp_solves"])
        x = np.asarray(sol["x"]).ravel()
        return RunOutput(x, float(sol["f"]), np.asarray(sol["lam_x"]).ravel(), np.asarray(sol["lam_g"]).ravel(), stage)

    # ------------------------------------------------------------------ initial points
    def initial_point(
        self,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        warm_start: Trajectory | None = None,
        T_guess: float | None = None,
    ) -> np.ndarray:
        """The NLP's x for the cold guess (of duration ``T_guess``) or sampled from ``warm_start``."""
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
        state = self.layout.pack_state(T, q, qd, qdd)
        if self.criterion == "energy":
            power = np.asarray(self._figures_fn(state)[0]).ravel()
            state = np.concatenate([state, np.maximum(power, 0.0), np.maximum(-power, 0.0)])
        return state

    def trajectory(self, x: np.ndarray) -> Trajectory | None:
        """The transcription's cubic of x (None if x is not finite or T ≤ 0)."""
        T, q, qd, qdd = self.layout.unpack(x)
        if not (np.isfinite(x).all() and T > 0):
            return None
        return Trajectory.from_ppoly(tr.to_ppoly(T, q, qd, qdd), f"collocation-{self.criterion}")

    # ------------------------------------------------------------------ verification
    def _verify(self, out: RunOutput, stages: list, p: np.ndarray, bounds: Bounds, verify: VerifySettings):
        """Check ``out`` densely and refine until it passes (:mod:`baselines.verify`).

        Returns (output, verified, checks, status): the last run's output, whether its answer
        passed, every check, and the status to report.
        """
        lay, arm = self.layout, self.arm
        checks: list[DenseCheck] = []
        energy = self.criterion == "energy"
        for r in range(verify.resolves + 1):
            t0 = time.perf_counter()
            if not out.stage.success:
                return out, False, checks, out.stage.status
            traj = self.trajectory(out.x)
            if traj is None:
                return out, False, checks, out.stage.status
            pk = interval_peaks(traj, arm, verify.dt)
            gap = math.nan
            if energy:
                e_nodes = float(self._figures_fn(out.x[: lay.state_size])[1])
                gap = abs(pk.energy - e_nodes) / max(pk.energy, 1e-12)
            torque_ok = pk.peak_ratio <= 1.0 + verify.tol
            range_ok = pk.range_ok()
            quad_ok = not energy or gap <= verify.quadrature_tol
            if torque_ok and range_ok:
                checks.append(DenseCheck(pk.peak_ratio, range_ok, gap, quad_ok, 0, 0, time.perf_counter() - t0))
                return out, quad_ok, checks, (out.stage.status if quad_ok else QUADRATURE_STATUS)
            if r == verify.resolves:
                checks.append(DenseCheck(pk.peak_ratio, range_ok, gap, False, 0, 0, time.perf_counter() - t0))
                return out, False, checks, RESOLVE_LIMIT_STATUS
            tightened = self._tighten(bounds, pk, out.x, verify)
            duals = (out.lam_x, out.lam_g) if out.lam_x is not None else None
            nxt = self.run("ipopt", True, out.x, p, bounds, duals)
            stages.append(nxt.stage)
            if not nxt.stage.success and duals is not None:  # a multiplier start can stall: try primal only
                nxt = self.run("ipopt", True, out.x, p, bounds)
                stages.append(nxt.stage)
            checks.append(
                DenseCheck(
                    pk.peak_ratio, range_ok, gap, False, tightened, nxt.stage.iterations, time.perf_counter() - t0
                )
            )
            out = nxt
        raise AssertionError("unreachable")  # pragma: no cover

    def _tighten(self, bounds: Bounds, pk, x: np.ndarray, verify: VerifySettings) -> int:
        """Tighten the bounds of the failing intervals in place (module :mod:`baselines.verify`)."""
        lay = self.layout
        n = lay.intervals
        count = 0
        for k, i in zip(*np.nonzero(pk.ratio > 1.0 + 0.5 * verify.tol)):
            rows = lay.torque_rows(int(k), int(i))
            factor = 1.0 / (pk.ratio[k, i] * (1.0 + verify.margin))
            bounds.lbg[rows] *= factor
            bounds.ubg[rows] *= factor
            count += len(rows)
        _, q, _, _ = lay.unpack(x)
        for k, i in zip(*np.nonzero(pk.angle > np.pi + RANGE_SLACK)):
            step = max((pk.angle[k, i] - np.pi) * (1.0 + verify.margin), _MIN_RANGE_STEP)
            for node in (int(k), int(k) + 1):
                if 0 < node < n:  # the end nodes are the requested configurations
                    j = lay.q_index(node, int(i))
                    v = q[node, int(i)]  # move the node inward from where it is by the excess
                    if v >= 0.0:
                        bounds.ubx[j] = min(bounds.ubx[j], v - step)
                    else:
                        bounds.lbx[j] = max(bounds.lbx[j], v + step)
                    count += 1
        return count

    # ------------------------------------------------------------------ solve
    def solve(
        self,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        warm_start: Trajectory | None = None,
        T_guess: float | None = None,
        duals: CollocationResult | tuple[np.ndarray, np.ndarray] | None = None,
        verify: bool | None = None,
    ) -> CollocationResult:
        """Solve from ``q_start`` to ``q_goal`` (joint configurations), cold or from ``warm_start``.

        ``T_guess`` overrides the cold guess's duration (ignored with a warm start). With a warm
        start the solver is ``settings.warm_solver``; a failed SQP continues with IPOPT from its
        last iterate if ``settings.sqp_fallback`` (both stages in ``stages``). ``duals`` (a result
        of this NLP, e.g. a nearby query's, or ``(lam_x, lam_g)``) starts IPOPT from those
        multipliers with the ``dual_ipopt`` options; its primal start is ``warm_start``, or the
        result's own trajectory if none is given.

        ``verify`` (default ``settings.verify``) checks the converged answer on the dense grid and
        refines the transcription until it passes (:mod:`baselines.verify`): ``success`` is then
        "converged and verified", ``verified`` and ``checks`` say how, and a solve that still fails
        after ``settings.verify_settings.resolves`` re-solves has status ``Verify_Resolve_Limit``.
        A failed solve is reported in ``status``/``success`` (the last iterate is kept), never raised.
        """
        if T_guess is not None and not (isinstance(T_guess, (int, float)) and math.isfinite(T_guess) and T_guess > 0):
            raise ValueError(f"T_guess must be a positive finite number, got {T_guess!r}")
        lim = self.settings.joint_limit
        q_start = _check_configuration(q_start, "q_start", lim)
        q_goal = _check_configuration(q_goal, "q_goal", lim)
        verify = self.settings.verify if verify is None else bool(verify)
        lam = None
        if duals is not None:
            if isinstance(duals, CollocationResult):
                if warm_start is None:
                    warm_start = duals.trajectory
                duals = (duals.lam_x, duals.lam_g)
            lam = tuple(np.asarray(d, dtype=float).ravel() if d is not None else None for d in duals)
            if (
                lam[0] is None
                or lam[1] is None
                or lam[0].shape != (self._n_x,)
                or lam[1].shape != self._bounds.lbg.shape
            ):
                raise ValueError(
                    f"duals must hold lam_x of size {self._n_x} and lam_g of size {self._bounds.lbg.size} "
                    "(a result of this NLP)"
                )
            if warm_start is None:
                raise ValueError("duals need a primal start: give warm_start (or a result with a trajectory)")
        warm = warm_start is not None
        t0 = time.perf_counter()
        x0 = self.initial_point(q_start, q_goal, warm_start, T_guess)
        p = np.concatenate([q_start, q_goal])
        bounds = self.bounds
        s = self.settings
        out, stages = run_chain(self, x0, p, bounds, warm, s.warm_solver, lam, s.sqp_fresh, s.sqp_fallback)
        chain = "+".join(st.solver for st in stages)
        verified, checks, status, verify_time = None, (), out.stage.status, 0.0
        if verify:
            tv = time.perf_counter()
            out, verified, checks, status = self._verify(out, stages, p, bounds, s.verify_settings)
            verify_time = time.perf_counter() - tv
            if len(checks) > 1:
                chain += "+verify"
        x = out.x
        _, e_nodes, peak = self._figures_fn(x[: self.layout.state_size])
        traj = self.trajectory(x)
        solve_time = time.perf_counter() - t0
        success = out.stage.success if verified is None else bool(verified)
        if not success:
            logger.warning("collocation (%s) %s -> %s: %s", self.criterion, q_start, q_goal, status)
        figures = dense_figures(traj, self.arm) if traj is not None else None
        return CollocationResult(
            trajectory=traj,
            objective=out.f,
            figures=figures,
            status=status,
            success=success,
            iterations=int(sum(max(st.iterations, 0) for st in stages)),
            solve_time=solve_time,
            solver_time=float(sum(st.solver_time for st in stages)),
            node_energy=float(e_nodes),
            node_peak_ratio=float(peak),
            criterion=self.criterion,
            warm=warm,
            q_start=q_start,
            q_goal=q_goal,
            total_solve_time=solve_time,
            solver=chain,
            stages=tuple(stages),
            qp_solves=int(sum(st.qp_solves for st in stages)),
            lam_x=out.lam_x,
            lam_g=out.lam_g,
            verified=verified,
            checks=tuple(checks),
            verify_time=verify_time,
            converged_status=out.stage.status,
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
        return float(
            potential_energy(self.arm, np.asarray(q_goal, float))
            - potential_energy(self.arm, np.asarray(q_start, float))
        )


_CACHE: dict[tuple[Arm, str, CollocationSettings], Collocation] = {}


def shared_collocation(arm: Arm, criterion: str, settings: CollocationSettings) -> Collocation:
    """The process's one :class:`Collocation` for (arm, criterion, settings), built on first use.

    :func:`collocate` and :func:`baselines.reference` solve on these, so each NLP is built once per process
    (CasADi solvers do not pickle: every worker process builds its own).
    """
    key = (arm, criterion, settings)
    if key not in _CACHE:
        _CACHE[key] = Collocation(arm, criterion, settings)
    return _CACHE[key]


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
    q_start, q_goal = end_configurations(arm, start, goal, configurations, branch, settings.joint_limit)
    colloc = shared_collocation(arm, criterion, settings)
    if len(multistart):
        warm = [warm_start] if warm_start is not None else []
        return colloc.solve_best(q_start, q_goal, T_guesses=tuple(multistart), warm_starts=warm)
    return colloc.solve(q_start, q_goal, warm_start)
