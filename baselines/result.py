"""What a baseline solve returns: one base for collocation and retiming results.

Every result carries the producer's own interpolant as an :class:`r2opt.Trajectory`, its dense
figures from :func:`r2opt.dense_figures` (1 ms resampling), the solver's return status and success
flag (a failure is reported, never raised), and its cost.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r2opt import DenseFigures, Trajectory

__all__ = ["SolveResult", "SolveStage", "DenseCheck", "CollocationResult"]


@dataclass(frozen=True)
class SolveResult:
    """Fields every baseline result has.

    Attributes
    ----------
    trajectory : Trajectory or None
        The producer's own interpolant (None when the solver gave nothing usable).
    objective : float
        The solver's objective (T [s], or an energy [J]).
    figures : DenseFigures or None
        :func:`r2opt.dense_figures` of the trajectory.
    status : str
        The solver's return status.
    success : bool
        The solver's own success flag (for a verified collocation solve: converged *and* verified).
    iterations : int
    solve_time : float
        Wall time of the call without the final dense scoring [s].
    solver_time : float
        The solver's own time [s].
    """

    trajectory: Trajectory | None
    objective: float
    figures: DenseFigures | None
    status: str
    success: bool
    iterations: int
    solve_time: float
    solver_time: float

    @property
    def dense_feasible(self) -> bool:
        """The trajectory meets the torque limits (1 + 10⁻³) and the joint range on the dense check."""
        return self.figures is not None and bool(self.figures.feasible)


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


@dataclass(frozen=True)
class DenseCheck:
    """One dense check of a verified collocation solve (:mod:`baselines.verify`).

    Attributes
    ----------
    peak_ratio : float
        max_t |τ_i(t)|/τ_i,max of the answer checked, on the 1 ms grid.
    joint_range_ok : bool
    quadrature_gap : float
        |E_dense − E_nodes| / E_dense of the answer checked (energy criterion; NaN for time).
    passed : bool
        The answer met the dense check (and, for energy, the quadrature agreement).
    tightened : int
        Constraint bounds tightened after this check (0 when it passed).
    iterations : int
        Solver iterations of the re-solve that followed (0 when it passed).
    time : float
        Wall time of the check and the re-solve [s].
    """

    peak_ratio: float
    joint_range_ok: bool
    quadrature_gap: float
    passed: bool
    tightened: int
    iterations: int
    time: float


@dataclass(frozen=True)
class CollocationResult(SolveResult):
    """What one collocation solve gives (the fields of :class:`SolveResult`, and these).

    Attributes
    ----------
    node_energy : float
        Composite-Simpson energy of |τ_i q̇_i| at the quadrature points (both criteria).
    node_peak_ratio : float
        max |τ_i|/τ_i,max over the torque check points, against the untightened limits.
    criterion, warm : str, bool
    q_start, q_goal : arrays (2,)
    starts : int
        Solves behind this result (1, or the number of starts of a multistart).
    total_solve_time : float
        Wall time of all of them [s] (the ``solve_time`` for a single solve).
    solver : str
        Who solved it: ``"ipopt"``, ``"sqp"``, ``"blocksqp"``, or ``"sqp+ipopt"`` /
        ``"blocksqp+ipopt"`` (a failed SQP continued by IPOPT), with ``"+verify"`` re-solves.
    stages : tuple of SolveStage
        Every solver run of this solve, in order; ``iterations`` and ``solver_time`` are their sums.
    qp_solves : int
        QPs solved by the SQP stages.
    lam_x, lam_g : arrays or None
        The multipliers of the bounds and constraints at the result (to start a nearby solve).
    verified : bool or None
        None: the solve was not verified; True: the answer passed the dense check; False: it did
        not within the re-solve limit (``status`` then says ``Verify_Resolve_Limit``) or the solver failed.
    checks : tuple of DenseCheck
        The dense checks of a verified solve, in order (the last one passed when ``verified``).
    verify_time : float
        Wall time spent on the checks and re-solves [s] (part of ``solve_time``).
    converged_status : str
        The solver's own status of the last solve (``status`` unless the re-solve limit was hit).
    """

    node_energy: float = float("nan")
    node_peak_ratio: float = float("nan")
    criterion: str = "time"
    warm: bool = False
    q_start: np.ndarray | None = None
    q_goal: np.ndarray | None = None
    starts: int = 1
    total_solve_time: float = float("nan")
    solver: str = "ipopt"
    stages: tuple = ()
    qp_solves: int = 0
    lam_x: np.ndarray | None = None
    lam_g: np.ndarray | None = None
    verified: bool | None = None
    checks: tuple = ()
    verify_time: float = 0.0
    converged_status: str = ""
