"""The methods of a comparative study: objects with a ``name`` and a ``solve(problem)``.

A study poses :class:`Problem` s and runs a list of methods on each; every answer is then scored
by the one scorer (:func:`studies.scoring.trajectory_row`), so adding a method to a study is one
entry in its list. A method is any object with

* ``name`` — the value of the ``method`` column of its rows,
* ``solve(problem) -> (trajectory, stats)`` — a :class:`r2opt.Trajectory` from ``problem.q_start``
  to ``problem.q_goal`` (``None`` when the method found none: its row keeps the status, without
  figures) and its :class:`Stats`,
* optionally ``seeded = True`` — the study runs it once per seed ``0 … n − 1`` (``problem.seed``),
* optionally ``per_grid = False`` — its answer needs neither the stores nor ``problem.warm_start``,
  so the compare study solves it once per pair and repeats its rows on every grid (read as
  ``True``, once per grid, when absent),

and the classes below are r2opt's own: the store's tree answers (:class:`TreeAnswer`), the GA
(:class:`GARun`), CasADi/IPOPT collocation (:class:`CollocationRun`), TOPP-RA
(:class:`RetimeRun`) and the reference optimum every gap is measured against (:class:`ReferenceRun`).
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Protocol, runtime_checkable

import numpy as np

import ga
from baselines import (
    Collocation,
    CollocationSettings,
    ReferenceSettings,
    RetimeSettings,
    reference,
    retime,
    straight_line,
)
from r2opt import Arm, Trajectory
from store import Planner

from .reference_cache import cached_solve, reference_key
from .settings import ga_settings_for

__all__ = [
    "Problem",
    "Stats",
    "Method",
    "TreeAnswer",
    "GARun",
    "CollocationRun",
    "CollocationSolvers",
    "RetimeRun",
    "ReferenceRun",
    "median_latency",
    "LATENCY_REPEATS",
]

#: queries timed per tree answer (the latency is their median)
LATENCY_REPEATS = 25


@dataclass(frozen=True, eq=False)
class Problem:
    """One problem of a comparison: a rest-to-rest motion from ``q_start`` to ``q_goal`` under ``criterion``.

    Attributes
    ----------
    criterion : "time" | "energy"
        The criterion every method optimises.
    q_start, q_goal : arrays (2,)
        The configurations [rad] every method goes between.
    arm : r2opt.Arm
        The arm of the study (its dynamics and torque limits).
    start, goal : arrays (2,) or None
        The requested points (x, y) [m] (in the compare study ``q_start``, ``q_goal`` are their
        configurations on the elbow branch q2 ≥ 0).
    warm_start : Trajectory or None
        A motion between ``q_start`` and ``q_goal`` a method may start from or retime (in the
        compare study: the adapted answer of the default preset).
    planners : mapping str → store.Planner
        The study's store planners for this problem's grid and criterion, by GA preset.
    duals : (lam_x, lam_g) or None
        Multipliers a collocation warm start may start from (those of a nearby problem's optimum).
    seed : int or None
        The seed of a seeded method's run; ``None`` for the others.
    references : Path or None
        The folder of cached reference optima (:mod:`studies.reference_cache`); ``None`` solves every
        reference afresh.
    """

    criterion: str
    q_start: np.ndarray
    q_goal: np.ndarray
    arm: Arm = Arm()
    start: np.ndarray | None = None
    goal: np.ndarray | None = None
    warm_start: Trajectory | None = None
    planners: Mapping[str, Planner] = field(default_factory=dict)
    duals: tuple[np.ndarray, np.ndarray] | None = None
    seed: int | None = None
    references: Path | None = None


@dataclass(frozen=True)
class Stats:
    """What a method reports beside its trajectory (the non-figure columns of its row).

    Attributes
    ----------
    time_s : float
        The method's time for this answer [s] (wall time of a solve, median latency of a query).
    status : str
        ``"ok"`` or the solver's own status (IPOPT's ``Solve_Succeeded``, TOPP-RA's ``Ok``, …).
    iterations : int or None
        Solver iterations, where the method has them.
    solver_time_s : float or None
        The solver's own time, where it reports one (e.g. IPOPT's ``t_wall_total``).
    extra : mapping
        Further columns of the row, by name.
    result : object or None
        The method's own result object (e.g. a :class:`baselines.CollocationResult`) for callers
        that need more than the row; not a column.
    """

    time_s: float
    status: str = "ok"
    iterations: int | None = None
    solver_time_s: float | None = None
    extra: Mapping[str, Any] = field(default_factory=dict)
    result: Any = None


@runtime_checkable
class Method(Protocol):
    """A method of a comparison (module docstring); ``seeded`` is optional and read as ``False`` when absent."""

    name: str

    def solve(self, problem: Problem) -> tuple[Trajectory | None, Stats]: ...


def median_latency(fn: Callable[[], Any], repeats: int = LATENCY_REPEATS) -> float:
    """The median wall time [s] of ``repeats`` calls of ``fn``."""
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


@dataclass(frozen=True)
class TreeAnswer:
    """The store's answer to the problem's points: ``problem.planners[preset].query(start, goal, method)``.

    ``method`` (:data:`store.METHODS`): "adapted", the answer between the points themselves;
    "smoothed", r2opt's smoothed tree reconstruction (time-scaled where the store says so); "paper",
    the paper's reconstruction (each visited cell's configuration held for its sample count); the
    last two run between the cells' representative points (status ``same-cell`` and no answer when
    both points lie in one cell). ``refine=True`` (adapted only) scores
    :meth:`store.Planner.refine` of the answer, ``time_s`` then its wall time; ``shooting=True`` with it, the
    refinement with its bang-bang candidate (minimum time only: :attr:`criteria`). ``time_s`` is
    otherwise the median latency of ``repeats`` queries; columns ``scale`` (the stored time scaling)
    and ``end_offset_m`` (the larger of the two distances between the requested points and the
    answer's ends).
    """

    preset: str
    method: str = "adapted"
    repeats: int = LATENCY_REPEATS
    refine: bool = False
    shooting: bool = False

    @property
    def name(self) -> str:
        if self.refine:
            return f"tree-refined{'-shooting' if self.shooting else ''}/{self.preset}"
        return f"tree-{self.method}/{self.preset}"

    @property
    def criteria(self) -> tuple[str, ...]:
        """The criteria this method answers (the bang-bang refinement: minimum time)."""
        return ("time",) if self.shooting else ("time", "energy")

    def solve(self, problem: Problem) -> tuple[Trajectory | None, Stats]:
        planner = problem.planners[self.preset]
        if self.method != "adapted":
            grid = planner.store.grid
            if grid.cell_of(np.asarray(problem.start, float)) == grid.cell_of(np.asarray(problem.goal, float)):
                # a tree reconstruction between one cell's representative point and itself is no motion
                return None, Stats(time_s=float("nan"), status="same-cell")
        ans = planner.query(problem.start, problem.goal, method=self.method)
        latency = median_latency(lambda: planner.query(problem.start, problem.goal, method=self.method), self.repeats)
        status = "ok"
        if self.refine:
            ans = planner.refine(ans, shooting=self.shooting)
            latency = ans.refinement.time
            status = ans.refinement.shooting if self.shooting else ans.refinement.status
        scale = ans.stored.get("scale") if isinstance(ans.stored, dict) else None
        extra = {"scale": scale, "end_offset_m": max(ans.offset)}
        return ans.trajectory, Stats(time_s=latency, status=status, extra=extra)


@dataclass(frozen=True)
class GARun:
    """The GA of a preset (:func:`studies.settings.ga_settings_for`) between the problem's configurations.

    ``polish=False`` switches the preset's polish off (``None`` keeps the preset's own). Seeded:
    one run per seed. ``status`` and ``iterations`` are the polish's (``"ok"`` without one).
    """

    name: str
    preset: str
    generations: int | None = None
    polish: bool | None = None
    seeded: ClassVar[bool] = True
    per_grid: ClassVar[bool] = False

    def settings(self) -> ga.GASettings:
        gs = ga_settings_for(self.preset, self.generations)
        return gs if self.polish is None else dataclasses.replace(gs, polish=self.polish)

    def solve(self, problem: Problem) -> tuple[Trajectory, Stats]:
        seed = 0 if problem.seed is None else problem.seed
        res = ga.solve(
            problem.q_start,
            problem.q_goal,
            problem.criterion,
            self.settings(),
            seed=seed,
            arm=problem.arm,
            configurations=True,
        )
        pol = getattr(res, "polish", None)
        return res.trajectory, Stats(
            time_s=res.wall_time,
            status=(pol.status if pol is not None else "ok"),
            iterations=(pol.iterations if pol is not None else None),
            result=res,
        )


class CollocationSolvers:
    """One :class:`baselines.Collocation` per (arm, criterion) under one ``settings``, built on first use.

    The collocation methods of a study share one of these, so each NLP is built once per study.
    """

    def __init__(self, settings: CollocationSettings | None = None) -> None:
        self.settings = CollocationSettings() if settings is None else settings
        self._built: dict[tuple[Arm, str], Collocation] = {}

    def get(self, arm: Arm, criterion: str) -> Collocation:
        key = (arm, criterion)
        if key not in self._built:
            self._built[key] = Collocation(arm, criterion, self.settings)
        return self._built[key]


@dataclass(frozen=True)
class CollocationRun:
    """CasADi/IPOPT direct collocation between the problem's configurations.

    ``start``: ``"cold"`` — from the documented cold guess (:meth:`baselines.Collocation.solve`);
    ``"warm"`` — warm-started from ``problem.warm_start`` (and ``problem.duals`` when given);
    ``"best"`` — the best of cold starts of durations ``T_guesses`` and the warm start, if any
    (:meth:`baselines.Collocation.solve_best`). ``time_s`` is the total solve time (all starts of
    ``"best"``), ``solver_time_s`` the solver's own; columns ``success`` and ``objective``; the
    :class:`baselines.CollocationResult` is ``stats.result``.
    """

    name: str
    start: str
    solvers: CollocationSolvers = field(default_factory=CollocationSolvers, compare=False)
    T_guesses: tuple[float, ...] = (1.0, 2.0, 4.0, 8.0)

    STARTS: ClassVar[tuple[str, ...]] = ("cold", "warm", "best")

    @property
    def per_grid(self) -> bool:
        """Only the cold solve needs neither the stores nor the warm start."""
        return self.start != "cold"

    def __post_init__(self) -> None:
        if self.start not in self.STARTS:
            raise ValueError(f"start must be one of {self.STARTS}, got {self.start!r}")

    def solve(self, problem: Problem) -> tuple[Trajectory | None, Stats]:
        colloc = self.solvers.get(problem.arm, problem.criterion)
        qs, qg = problem.q_start, problem.q_goal
        if self.start == "cold":
            r = colloc.solve(qs, qg)
        elif self.start == "warm":
            r = colloc.solve(qs, qg, warm_start=problem.warm_start, duals=problem.duals)
        else:
            warm = () if problem.warm_start is None else (problem.warm_start,)
            r = colloc.solve_best(qs, qg, T_guesses=self.T_guesses, warm_starts=warm)
        return r.trajectory, Stats(
            time_s=r.total_solve_time,
            status=r.status,
            iterations=r.iterations,
            solver_time_s=r.solver_time,
            extra={"success": r.success, "objective": r.objective},
            result=r,
        )


@dataclass(frozen=True)
class RetimeRun:
    """TOPP-RA: the time-optimal motion along a path under the problem arm's torque limits.

    ``path``: ``"warm-start"`` — the path of ``problem.warm_start``; ``"line"`` — the straight
    joint line between the problem's configurations. Column ``success``; the
    :class:`baselines.RetimeResult` is ``stats.result``.
    """

    name: str
    path: str
    settings: RetimeSettings = RetimeSettings()

    PATHS: ClassVar[tuple[str, ...]] = ("warm-start", "line")

    @property
    def per_grid(self) -> bool:
        """The straight joint line needs neither the stores nor the warm start."""
        return self.path != "line"

    def __post_init__(self) -> None:
        if self.path not in self.PATHS:
            raise ValueError(f"path must be one of {self.PATHS}, got {self.path!r}")

    def solve(self, problem: Problem) -> tuple[Trajectory | None, Stats]:
        if self.path == "warm-start":
            if problem.warm_start is None:
                raise ValueError(f"{self.name}: the problem has no warm start to retime")
            path = problem.warm_start
        else:
            path = straight_line(problem.q_start, problem.q_goal)
        r = retime(path, problem.arm, self.settings)
        return r.trajectory, Stats(
            time_s=r.solve_time, status=r.status, solver_time_s=r.solver_time, extra={"success": r.success}, result=r
        )


@dataclass(frozen=True)
class ReferenceRun:
    """The reference optimum between the problem's configurations (:func:`baselines.reference`).

    The verified multistart of :class:`baselines.ReferenceSettings` and, when ``ga_preset`` is
    given, the GA of that preset run on the problem (seed 0) as one more start: the best verified
    answer, polished on the fine transcription. ``status`` is the reference solve's; columns
    ``success`` (a verified reference was found: only then is it a gap reference), ``objective``,
    ``best_start``, ``refined`` and ``cached`` (read from ``problem.references``, see
    :mod:`studies.reference_cache`; ``time_s`` is then the wall time of the solve that made it). The
    :class:`baselines.ReferenceResult` is ``stats.result`` when the reference was solved, ``None``
    when it was read.
    """

    name: str = "reference"
    settings: ReferenceSettings = ReferenceSettings()
    ga_preset: str | None = "default"
    generations: int | None = None
    per_grid: ClassVar[bool] = False

    def ga_settings(self) -> ga.GASettings | None:
        """The GA settings of the extra start (``None`` without one)."""
        return None if self.ga_preset is None else ga_settings_for(self.ga_preset, self.generations)

    def _solve(self, problem: Problem) -> tuple[Trajectory | None, dict[str, Any], Any]:
        t0 = time.perf_counter()
        warm = []
        gs = self.ga_settings()
        if gs is not None:
            res = ga.solve(
                problem.q_start, problem.q_goal, problem.criterion, gs, seed=0, arm=problem.arm, configurations=True
            )
            warm.append(res.trajectory)
        ref = reference(
            problem.q_start,
            problem.q_goal,
            problem.criterion,
            problem.arm,
            self.settings,
            warm_starts=tuple(warm),
            configurations=True,
        )
        r = ref.result
        columns = {
            "time_s": time.perf_counter() - t0,
            "status": r.status,
            "iterations": None if r.iterations is None else int(r.iterations),
            "solver_time_s": None if r.solver_time is None else float(r.solver_time),
            "success": bool(ref.success),
            "objective": float(ref.objective),
            "best_start": ref.best_start,
            "refined": bool(ref.refined),
        }
        return r.trajectory, columns, ref

    def solve(self, problem: Problem) -> tuple[Trajectory | None, Stats]:
        result = None
        if problem.references is None:
            traj, columns, result = self._solve(problem)
            cached = False
        else:
            key = reference_key(
                problem.arm, problem.criterion, problem.q_start, problem.q_goal, self.settings, self.ga_settings()
            )

            def solve() -> tuple[Trajectory | None, dict[str, Any]]:
                traj, columns, _ = self._solve(problem)
                return traj, columns

            traj, columns, cached = cached_solve(Path(problem.references), key, problem.criterion, solve)
        return traj, Stats(
            time_s=columns["time_s"],
            status=columns["status"],
            iterations=columns["iterations"],
            solver_time_s=columns["solver_time_s"],
            extra={k: columns[k] for k in ("success", "objective", "best_start", "refined")} | {"cached": cached},
            result=result,
        )
