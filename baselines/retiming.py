r"""Time-optimal retiming of a joint path under the torque limits with TOPP-RA.

For a path q(s) the torques along any time law are (TOPP-RA's second-order form)::

    τ(s) = a(s) s̈ + b(s) ṡ² + c(s),   a = M(q) q',   b = M(q) q'' + C(q, q') q',   c = G(q)

with a, b, c read off r2opt's inverse dynamics (:class:`r2opt.InverseDynamics` as ``inv_dyn``).
TOPP-RA maximises ṡ on a grid s_0 … s_N under |τ_i| ≤ τ_i,max (``JointTorqueConstraint`` with
zero dry friction and the ``Interpolation`` discretisation, rest at both ends: ṡ = 0 where the path
has a tangent, the largest feasible ṡ where q' = 0 already, :func:`_end_velocities`) and
``ParametrizeConstAccel`` turns the grid velocities into piecewise-constant s̈. The retimed motion
q(s(t)) is composed exactly (:func:`baselines.paths.compose_time_law`) and scored densely: the
limits hold at the grid by construction, and the dense check reports what happens in between.
``torque_margin`` (default 0) shrinks the limits given to TOPP-RA if a caller wants slack; it is
never applied silently.

The path should have a continuous q'' (a C² path: a collocation answer, a clamped spline through
samples, a straight line). TOPP-RA evaluates the path at each grid point once, so where q'' jumps at
a breakpoint (a C¹ path, such as a previous TOPP-RA output) the torque is checked on one side only;
:func:`retime` logs a warning, and the dense figures show the consequence (1.3 % over the limit when
the retimed straight line is retimed again on the paper query).

toppra (which loads matplotlib) is imported inside :func:`retime` only.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import numpy as np

from r2opt import Arm, InverseDynamics, Trajectory, dense_figures

from .paths import TrajectoryPath, compose_time_law, path_grid
from .result import SolveResult

__all__ = ["RetimeSettings", "RetimeResult", "retime"]

#: a path tangent below this fraction of the path's largest tangent counts as zero (the arm rests)
_REST_TANGENT = 1e-9
#: how far inside TOPP-RA's controllable/reachable bounds an end velocity is taken
_INSIDE = 1.0 - 1e-6

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class RetimeSettings:
    """Settings of a TOPP-RA retiming.

    Parameters
    ----------
    grid_intervals : int
        Uniform grid intervals on the path (the path's own breakpoints are added).
    solver_wrapper : str
        TOPP-RA's LP solver ("seidel": its own 2-variable LP, the fastest).
    torque_margin : float
        Relative margin: TOPP-RA sees limits (1 − margin) τ_max. 0 by default.
    """

    grid_intervals: int = 200
    solver_wrapper: str = "seidel"
    torque_margin: float = 0.0

    def __post_init__(self) -> None:
        if not (isinstance(self.grid_intervals, int) and self.grid_intervals >= 2):
            raise ValueError(f"grid_intervals must be an integer >= 2, got {self.grid_intervals!r}")
        if not (isinstance(self.torque_margin, (int, float)) and 0.0 <= self.torque_margin < 1.0):
            raise ValueError(f"torque_margin must lie in [0, 1), got {self.torque_margin!r}")
        if self.solver_wrapper not in ("seidel", "hotqpoases", "qpoases", "cvxpy", "ecos"):
            raise ValueError(f"unknown TOPP-RA solver wrapper {self.solver_wrapper!r}")


@dataclass(frozen=True)
class RetimeResult(SolveResult):
    """What one retiming gives (the fields of :class:`baselines.SolveResult`, read as follows).

    Attributes
    ----------
    trajectory : Trajectory or None
        q(s(t)), exactly (None when TOPP-RA fails).
    objective : float
        The retimed duration T [s] (NaN on failure).
    status : str
        TOPP-RA's ``ParameterizationReturnCode`` name ("Ok", "FailUncontrollable", …).
    iterations : int
        Grid stages N processed (TOPP-RA makes one backward and one forward pass over them).
    solve_time : float
        Wall time of :func:`retime` without the dense scoring [s].
    solver_time : float
        Wall time of TOPP-RA's own work: its constraint set-up, controllable and reachable sets,
        forward pass and parametrizer (no import, no composition, no scoring) [s].
    grid_points : int
        Points of the grid used (N + 1).
    """

    grid_points: int = 0


def _end_velocities(algo, geo: TrajectoryPath, grid: np.ndarray) -> tuple[float, float]:
    """Path velocities ṡ(0), ṡ(S) for a rest-to-rest motion.

    The joint velocity is q̇ = q'(s) ṡ. Where the path's tangent q' is non-zero (a straight line),
    rest needs ṡ = 0. Where q' = 0 already (a rest-to-rest trajectory used as its own path, such
    as a collocation answer or a spline through a GA string), the arm is at rest for any ṡ, and
    pinning ṡ = 0 there would only add a needless O(grid step) delay: the start then takes the
    largest controllable ṡ, the end the largest ṡ reachable from that start.
    """
    tangent = np.linalg.norm(geo(grid, 1), axis=-1)
    scale = max(float(tangent.max()), 1.0)
    free_start = tangent[0] <= _REST_TANGENT * scale
    free_end = tangent[-1] <= _REST_TANGENT * scale
    sd_start = sd_end = 0.0
    if free_start:
        K = algo.compute_controllable_sets(0.0, 0.0)
        if np.isfinite(K[0, 1]):
            sd_start = float(np.sqrt(max(K[0, 1], 0.0)) * _INSIDE)
    if free_end:
        L = algo.compute_reachable_sets(sd_start, sd_start)
        if np.isfinite(L[-1, 1]):
            sd_end = float(np.sqrt(max(L[-1, 1], 0.0)) * _INSIDE)
            K = algo.compute_controllable_sets(sd_end, sd_end)
            if np.isfinite(K[0, 1]):
                sd_start = min(sd_start, float(np.sqrt(max(K[0, 1], 0.0)) * _INSIDE))
            else:
                sd_end = 0.0
    return sd_start, sd_end


def _curvature_jump(path: Trajectory) -> float:
    """Largest jump of q''(s) across the path's interior breakpoints, relative to max |q''|."""
    knots = path.knots[1:-1]
    if len(knots) == 0 or path.poly.c.shape[0] < 3:
        return 0.0
    d2 = path.poly.derivative(2)
    eps = 1e-9 * path.duration
    left, right = d2(knots - eps), d2(knots + eps)
    scale = max(float(np.abs(d2(path.knots)).max()), 1e-12)
    return float(np.abs(right - left).max() / scale)


def retime(path: Trajectory, arm: Arm = Arm(), settings: RetimeSettings = RetimeSettings()) -> RetimeResult:
    """Time-optimal, rest-to-rest retiming of ``path`` under ``arm``'s torque limits (TOPP-RA).

    Parameters
    ----------
    path : Trajectory
        Any motion; only its geometric path q(s) is used (its own timing is discarded).
    arm : Arm
    settings : RetimeSettings

    Raises
    ------
    ValueError
        ``path`` is not a Trajectory or has zero length. TOPP-RA failures are a status.
    """
    if not isinstance(path, Trajectory):
        raise ValueError(f"path must be an r2opt.Trajectory, got {type(path).__name__}")
    t0 = time.perf_counter()
    import toppra
    import toppra.algorithm
    import toppra.constraint

    t1 = time.perf_counter()
    geo = TrajectoryPath(path)
    grid = path_grid(path, settings.grid_intervals)
    if not np.any(np.linalg.norm(geo(grid, 1), axis=-1) > 0.0):
        raise ValueError(f"path {path.label!r} does not move (zero tangent everywhere): nothing to retime")
    jump = _curvature_jump(path)
    if jump > 1e-6:
        logger.warning(
            "path %r has q'' jumping by %.3g (relative) at its breakpoints: TOPP-RA checks the torque "
            "on one side of each breakpoint only; read the dense figures", path.label, jump,
        )  # fmt: skip
    lim = (1.0 - settings.torque_margin) * np.array(arm.tau_max)
    constraint = toppra.constraint.JointTorqueConstraint(
        InverseDynamics(arm),
        np.stack([-lim, lim], axis=1),
        np.zeros(2),
        discretization_scheme=toppra.constraint.DiscretizationType.Interpolation,
    )
    algo = toppra.algorithm.TOPPRA(
        [constraint], geo, gridpoints=grid, solver_wrapper=settings.solver_wrapper,
        parametrizer="ParametrizeConstAccel",
    )  # fmt: skip
    sd_start, sd_end = _end_velocities(algo, geo, grid)
    out = algo.compute_trajectory(sd_start, sd_end)
    solver_time = time.perf_counter() - t1
    data = algo.problem_data
    status = getattr(data.return_code, "name", str(data.return_code))
    traj = None
    if out is not None:
        # the grid velocities the parametrizer was built from: the time law is rebuilt from them exactly
        traj = compose_time_law(
            path, data.gridpoints, data.sd_vec, label=f"toppra({path.label})" if path.label else "toppra"
        )
        if not math.isclose(traj.duration, out.duration, rel_tol=1e-9):
            logger.error("composed duration %.12g differs from toppra's %.12g", traj.duration, out.duration)
    solve_time = time.perf_counter() - t0
    if traj is None:
        logger.warning("TOPP-RA failed on path %r: %s", path.label, status)
    return RetimeResult(
        trajectory=traj,
        objective=traj.duration if traj is not None else float("nan"),
        figures=dense_figures(traj, arm) if traj is not None else None,
        status=status,
        success=traj is not None,
        iterations=len(grid) - 1,
        solve_time=solve_time,
        solver_time=solver_time,
        grid_points=len(grid),
    )
