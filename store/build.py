r"""The offline build: every ordered pair of reachable cells solved by a batch solver (the GA by default).

Work is cut into batches (one start cell, up to ``batch_size`` goal cells) and handed to any
:class:`concurrent.futures.Executor`: a local :class:`~concurrent.futures.ProcessPoolExecutor` by
default, a Dask cluster when a scheduler address is given (``Client(scheduler).get_executor()``),
or the caller's own. In each batch the worker

1. runs the batch solver (:class:`store.solver.BatchSolver`; :class:`store.solver.GASolver`, i.e.
   :func:`ga.solve_many`, for a :class:`ga.GASettings`) with one random stream per pair,
   ``numpy.random.SeedSequence(seed, spawn_key=(start, goal))``;
2. checks the GA's answer densely (:func:`r2opt.dense_fast.dense_figures_fast`, the compiled
   :func:`r2opt.dense_figures`, of its trajectory, the clamped
   spline through the string) and, with ``BuildSettings.scale_answers``, records the smallest
   uniform slow-down that makes an answer which breaks a limit pass, with the figures of the
   slowed answer;
3. discretises that trajectory at the store's sample period and loop-erases its cell path
   (:mod:`store.paths`);
4. checks the pair's smoothed reconstruction densely and finds its time-scaling factors: the
   uniform one (:func:`store.reconstruct.feasibility_scale`) and, with
   ``BuildSettings.retime_iterations`` > 0, one per knot interval (:func:`store.reconstruct.retime_knots`).

The pair's result is one record of :mod:`store.records` (the schema of the journal, the table and
the file). Every pair's result depends on the pair alone, so the store is the same bit for bit
whatever the executor, the worker count, the batch size or the order in which batches finish.
Finished batches go into the SQLite journal (one transaction each, :mod:`store.journal`); a build
started again with the same arguments and journal skips them. The pair of a cell with itself is the trivial
motion (zero duration, the cell's one sample) and needs no GA.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import time
from collections.abc import Callable, Iterable
from concurrent.futures import Executor, ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from ga import GASettings
from r2opt import FEASIBILITY_TOL, Arm, evaluate_strings, gravity, string_trajectory
from r2opt.dense_fast import dense_figures_fast

from .grid import Grid
from .journal import Journal
from .paths import CellPath, cell_path
from .reconstruct import SCALE_MARGIN, retime_knots, scale_to_feasible
from .records import empty_records, record_dtype, record_layout, table_from_records
from .solver import BatchSolver, batch_solver
from .store import FORMAT_VERSION, Store
from .trie import Reductions

__all__ = [
    "BuildSettings",
    "build_store",
    "pair_batches",
    "solve_batch",
    "BatchTask",
    "BUILD_VERSION",
    "build_identity",
]

#: the version of the build algorithm: part of a build's identity (the journal's and the cache key), so that
#: a journal or a cached store made by another version of the build is refused or rebuilt, never reused.
#: Raise it with every change of the build that changes a record of the same settings and seed (the GA's and the
#: polish's constants included, such as those of the feasibility pass, ga.polish.tighten). 2: the feasibility pass.
BUILD_VERSION = 2

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class BuildSettings:
    """Settings of the build that are not the GA's.

    Parameters
    ----------
    sample_period : float
        δ [s], the store-wide period at which GA trajectories are discretised; a leaf's count
        times δ is the time spent in its cell.
    dense_dt : float
        Step [s] of the dense checks (r2opt's 1 ms default).
    batch_size : int
        Goal cells per batch (one start cell per batch); one journal transaction per batch.
    reductions : Reductions
        Key order and lossless reductions of the tries (:mod:`store.trie`).
    knots : int
        K, the equally spaced knots of the smoothed reconstruction (:mod:`store.reconstruct`).
    scale_answers : bool
        Where the GA's answer breaks a torque limit on the dense check, the stored answer is that
        string run k times slower (Δt·k, the smallest k that passes:
        :func:`store.reconstruct.scale_to_feasible`): the pair keeps the GA's own string ``x`` and
        cell path (so the tree answers keep the GA's timing) and stores ``answer_scale`` = k with
        the scaled answer's f, T, E_a, peak ratios and feasibility. On by default; off for the
        paper's plain method (``r2opt build --plain``, the studies' plain stores). Δt·k may exceed
        the GA's upper bound.
    retime_iterations : int
        Iterations of the per-interval time scaling of the smoothed reconstruction
        (:mod:`store._retime`): each knot interval gets its own slow-down, so a motion is slowed
        where its limits bind rather than all along; 0 keeps the one uniform factor
        (:func:`store.reconstruct.scale_to_feasible`). Minimum-time stores only: it shortens the
        motion, which under the energy criterion costs energy (``r2opt study compare``: the tree
        answers' energy gap +65 % with it, +33 % without), so energy stores keep the uniform factor. The uniform factor is stored either way (``scale``).
    branch : int or (int, int)
        The elbow branch of the cells' representative configurations that the pairs' motions join: +1
        (q2 ≥ 0, elbow up: the paper's store), −1 (q2 ≤ 0, an elbow-down store, which answers queries
        between elbow-down configurations without flipping the elbow: :class:`store.Planner`'s
        ``elbow_down``) or (1, −1) (a mixed store: from the start cell's elbow-up configuration to the goal
        cell's elbow-down one, the pair of a cell with itself included; the planner's ``mixed``, which also
        answers (−1, 1) queries by time reversal). It enters the store's identity only when it is not +1, so
        elbow-up stores keep theirs.
    """

    sample_period: float = 0.02
    dense_dt: float = 1e-3
    batch_size: int = 256
    reductions: Reductions = field(default_factory=Reductions)
    knots: int = 9
    scale_answers: bool = True
    retime_iterations: int = 12
    branch: int | tuple[int, int] = 1

    def __post_init__(self) -> None:
        b = self.branch
        if isinstance(b, np.integer) and not isinstance(b, np.bool_):  # numpy's integers as Python's
            b = int(b)
            object.__setattr__(self, "branch", b)
        if isinstance(b, (tuple, list)):
            b = [int(v) if isinstance(v, np.integer) and not isinstance(v, np.bool_) else v for v in b]
            if not (len(b) == 2 and all(type(v) is int for v in b)):
                raise ValueError(f"BuildSettings.branch must be 1, -1 or (1, -1), got {self.branch!r}")
            b = tuple(b)
            if b == (-1, 1):
                raise ValueError(
                    "BuildSettings.branch (-1, 1) is not built: build (1, -1), whose motions reversed in time answer "
                    "(-1, 1) queries (the planner's mixed store)"
                )
            b = b[0] if b[0] == b[1] else b
            object.__setattr__(self, "branch", b)
        if not ((type(b) is int and b in (1, -1)) or (isinstance(b, tuple) and b == (1, -1))):
            raise ValueError(f"BuildSettings.branch must be 1, -1 or (1, -1), got {self.branch!r}")
        if isinstance(self.retime_iterations, bool) or not (
            isinstance(self.retime_iterations, int) and self.retime_iterations >= 0
        ):
            raise ValueError(f"BuildSettings.retime_iterations must be an integer >= 0, got {self.retime_iterations!r}")
        if not isinstance(self.scale_answers, bool):
            raise ValueError(f"BuildSettings.scale_answers must be a bool, got {self.scale_answers!r}")
        for name in ("sample_period", "dense_dt"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ValueError(f"BuildSettings.{name} must be a positive number, got {v!r}")
        if not (isinstance(self.batch_size, int) and self.batch_size >= 1):
            raise ValueError(f"BuildSettings.batch_size must be an integer >= 1, got {self.batch_size!r}")
        if not (isinstance(self.knots, int) and 2 <= self.knots <= 10_000):
            raise ValueError(f"BuildSettings.knots must be an integer >= 2, got {self.knots!r}")
        if not isinstance(self.reductions, Reductions):
            raise ValueError("BuildSettings.reductions must be a store.trie.Reductions")

    @classmethod
    def plain(cls, **kw) -> BuildSettings:
        """The paper's method made feasible by one uniform factor: answers with the GA's own timing
        (``scale_answers=False``) and one uniform time-scaling factor per smoothed answer
        (``retime_iterations=0``); ``r2opt build --plain`` and the studies' plain stores."""
        kw.setdefault("scale_answers", False)
        kw.setdefault("retime_iterations", 0)
        return cls(**kw)

    @property
    def branches(self) -> tuple[int, int]:
        """The branches (start, goal) of the pairs' ends: ``branch`` as a pair."""
        return self.branch if isinstance(self.branch, tuple) else (self.branch, self.branch)

    def to_dict(self) -> dict:
        """What the store file records (batch size is left out: it does not change the store)."""
        return {
            "sample_period": float(self.sample_period),
            "dense_dt": float(self.dense_dt),
            "reductions": dataclasses.asdict(self.reductions),
            "knots": int(self.knots),
            "scale_answers": bool(self.scale_answers),
            "retime_iterations": int(self.retime_iterations),
            # left out for elbow-up stores: their identity does not depend on it
            **({} if self.branch == 1 else {"branch": self.branch if self.branch == -1 else list(self.branch)}),
        }


@dataclass(frozen=True)
class BatchTask:
    """One batch of pairs with everything a worker needs (picklable)."""

    n_cells: int
    arm: Arm
    criterion: str
    solver: BatchSolver
    seed: int
    start: int
    goals: tuple[int, ...]
    sample_period: float
    dense_dt: float
    knots: int = 9
    scale_answers: bool = False
    retime_iterations: int = 0
    branches: tuple[int, int] = (1, 1)


def build_identity(
    n_cells: int, criterion: str, solver: BatchSolver, seed: int, arm: Arm, settings: BuildSettings
) -> dict:
    """Everything that decides a pair's record: the journal's identity (and, with the goals, the cache key)."""
    return {
        "arm": arm.to_dict(),
        "n_cells": int(n_cells),
        "criterion": criterion,
        "ga_settings": solver.identity,
        "seed": int(seed),
        "build": settings.to_dict(),
        "build_version": BUILD_VERSION,
        # a journal of another record layout is refused
        "record": {"format_version": FORMAT_VERSION, "columns": record_layout()},
    }


@lru_cache(maxsize=8)
def _grid(n_cells: int, arm: Arm) -> Grid:
    return Grid(n_cells, arm)


def solve_batch(task: BatchTask) -> list[tuple[int, int, np.void, np.ndarray]]:
    """Solve one batch (module docstring, steps 1–4): rows (start, goal, record, path (4, L))."""
    grid = _grid(task.n_cells, task.arm)
    arm = task.arm
    spec = task.solver.spec(task.criterion)
    s = int(task.start)
    goals = np.asarray(task.goals, dtype=np.int64)
    P = len(goals)
    qs = np.repeat(grid.configs_on(task.branches[0])[s][None, :], P, axis=0)
    qg = grid.configs_on(task.branches[1])[goals].copy()
    seeds = [np.random.SeedSequence(task.seed, spawn_key=(s, int(g))) for g in goals]
    X, f = task.solver(qs, qg, task.criterion, seeds, arm)
    X = np.asarray(X, dtype=float)
    f = np.asarray(f, dtype=float)
    recs = empty_records(P, spec.string_length, task.knots)
    rows = []
    scaled = []  # (row, string) of the answers run answer_scale times slower
    for i, g in enumerate(goals.tolist()):
        traj = string_trajectory(X[i], qs[i], qg[i])
        figs = dense_figures_fast(traj, arm, task.dense_dt)
        k_ans, f_ans = 1.0, f[i]
        if task.scale_answers and figs.peak_ratio > 1.0 + FEASIBILITY_TOL:
            k, ok = scale_to_feasible(traj, arm, task.dense_dt, torque_only=True)
            if ok and k > 1.0:  # the stored answer: the same string with Δt·k (the spline run k times slower)
                xk = X[i].copy()
                xk[0] *= k
                figs = dense_figures_fast(string_trajectory(xk, qs[i], qg[i]), arm, task.dense_dt)
                k_ans = k
                scaled.append((i, xk))  # its f: one vectorised evaluate_strings call below
        path = cell_path(traj, grid, task.sample_period)
        if path.cells[0] != s or path.cells[-1] != g:
            raise RuntimeError(f"pair ({s}, {g}): the solver's trajectory runs {path.cells[0]} -> {path.cells[-1]}")
        # per-interval timing shortens the motion: for minimum-time stores only (a faster motion costs energy)
        iterations = task.retime_iterations if task.criterion == "time" else 0
        factors, k, ok = retime_knots(path, grid.configs, task.sample_period, arm, task.dense_dt, knots=task.knots,
                                      iterations=iterations)  # fmt: skip
        r = recs[i]
        r["x"], r["f"], r["T"], r["E_a"] = X[i], f_ans, figs.T, figs.E_a
        r["peak_ratio_1"], r["peak_ratio_2"], r["feasible"] = figs.peak_ratio1, figs.peak_ratio2, figs.feasible
        r["scale"], r["smooth_feasible"], r["answer_scale"], r["knot_scale"] = k, ok, k_ans, factors
        rows.append((s, g, r, np.stack([path.cells, path.counts, path.branches, path.turns])))
    if scaled:
        idx = [i for i, _ in scaled]
        xs = np.stack([xk for _, xk in scaled])
        f_scaled = evaluate_strings(xs, qs[idx], qg[idx], arm, spec).f
        for i, fk in zip(idx, np.atleast_1d(f_scaled)):
            recs[i]["f"] = float(fk)
    return rows


def _check_gravity(grid: Grid, branches: tuple[int, int] = (1, 1)) -> None:
    """Refuse an arm that cannot hold itself at rest at some cells' representative configurations: every motion of
    those cells starts or ends at rest there, |τ| = |G(q̄)| beyond τ_max (1 − SCALE_MARGIN), and no time scaling
    helps (``ValueError`` naming the cells, before any pair is solved)."""
    lim = np.array(grid.arm.tau_max) * (1.0 - SCALE_MARGIN)
    ratio = np.stack([np.abs(gravity(grid.arm, grid.configs_on(b)[grid.cells])) / lim for b in sorted(set(branches))])
    bad = np.flatnonzero((ratio.max(axis=2) > 1.0).any(axis=0))  # cells whose configuration on a used branch fails
    if len(bad):
        worst = ratio.max(axis=(0, 1)) * (1.0 - SCALE_MARGIN)
        raise ValueError(
            f"the arm cannot hold itself at rest at the representative configurations of {len(bad)} of the "
            f"{len(grid.cells)} reachable cells (e.g. {grid.cells[bad[:5]].tolist()}): gravity alone reaches "
            f"{worst[0]:.3g} x tau1_max and {worst[1]:.3g} x tau2_max there ({grid.arm!r}); raise the torque limits "
            "or lighten the arm"
        )


def _trivial_row(grid: Grid, c: int, string_length: int, knots: int, branch: int = 1) -> tuple[np.void, np.ndarray]:
    """The pair of a cell with itself: held at the cell's configuration (on elbow branch ``branch``) for zero time."""
    q = grid.configs_on(branch)[c]
    m = (string_length - 1) // 2
    ratio = np.abs(gravity(grid.arm, q)) / np.array(grid.arm.tau_max)
    r = empty_records(1, string_length, knots)[0]
    r["x"] = np.concatenate([[0.0], np.tile(q, m)])
    r["f"], r["T"], r["E_a"] = 0.0, 0.0, 0.0
    r["peak_ratio_1"], r["peak_ratio_2"], r["feasible"] = ratio[0], ratio[1], np.all(ratio <= 1.0)
    r["scale"], r["smooth_feasible"], r["answer_scale"], r["knot_scale"] = 1.0, True, 1.0, np.ones(knots - 1)
    return r, np.array([[c], [1], [branch], [0]], dtype=np.int64)


def pair_batches(
    grid: Grid,
    goals: Iterable[int] | None,
    batch_size: int,
    done: set[tuple[int, int]] = frozenset(),
    with_self: bool = False,
) -> list[tuple[int, tuple[int, ...]]]:
    """The batches (start, goals) still to solve, in a fixed order (``with_self``: a cell's pair with itself too)."""
    goal_cells = grid.cells.tolist() if goals is None else sorted(goals)
    out = []
    for s in grid.cells.tolist():
        todo = [g for g in goal_cells if (g != s or with_self) and (s, g) not in done]
        for i in range(0, len(todo), batch_size):
            out.append((s, tuple(todo[i : i + batch_size])))
    return out


def build_store(
    n_cells: int,
    criterion: str,
    solver: BatchSolver | GASettings,
    seed: int = 0,
    arm: Arm = Arm(),
    *,
    goals: Iterable[int] | None = None,
    workers: int | None = None,
    executor: Executor | None = None,
    scheduler: str | None = None,
    journal=None,
    progress: Callable[[int, int], None] | None = None,
    settings: BuildSettings = BuildSettings(),
) -> Store:
    """Build the store of a grid and a criterion (module docstring).

    Parameters
    ----------
    n_cells : int
        Grid size, a power of 4.
    criterion : "time" | "energy"
    solver : ga.GASettings or store.BatchSolver
        What answers the pairs: the GA with these settings (``GASettings.default()``: dense torque
        term and polish; ``GASettings.paper()``: the paper's plain GA), i.e.
        :class:`store.solver.GASolver`, or any :class:`store.solver.BatchSolver`. The store records
        its identity.
    seed : int
        Root of the per-pair seeds ``SeedSequence(seed, spawn_key=(start, goal))``.
    arm : Arm
    goals : iterable of int or None
        Build only the pairs (s, g) with g in ``goals`` (every reachable s); a tree query to another
        goal is then an error, and an adapted answer equals the full store's for the goals of
        :func:`store.substore_goals`. None: every goal.
    workers : int or None
        Processes of the default local executor (None: the CPU count; 0: run in this process).
    executor : concurrent.futures.Executor or None
        Use this executor instead (it is not shut down).
    scheduler : str or None
        Address of a Dask scheduler: run on ``dask.distributed.Client(scheduler).get_executor()``.
    journal : path or None
        SQLite file of finished pairs; a build with the same arguments resumes from it.
    progress : callable(done, total) or None
        Called with the number of pairs finished (including those found in the journal).
    settings : BuildSettings

    Returns
    -------
    Store
    """
    if criterion not in ("time", "energy"):
        raise ValueError(f"criterion must be 'time' or 'energy', got {criterion!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    if not isinstance(settings, BuildSettings):
        raise ValueError("settings must be a store.BuildSettings")
    if sum(v is not None for v in (executor, scheduler)) > 1:
        raise ValueError("give at most one of executor and scheduler")
    if workers is not None and (not isinstance(workers, int) or workers < 0):
        raise ValueError(f"workers must be a non-negative integer, got {workers!r}")
    seed = int(seed)
    grid = Grid(n_cells, arm)
    goal_list = None
    if goals is not None:
        goal_list = sorted({int(g) for g in goals})
        bad = [g for g in goal_list if not (0 <= g < grid.n_cells and grid.is_reachable(g))]
        if bad or not goal_list:
            raise ValueError(f"goals must be reachable cells of the {grid.n_cells}-cell grid, got {bad or 'none'}")
    _check_gravity(grid, settings.branches)
    solver = batch_solver(solver)
    string_length = solver.spec(criterion).string_length
    identity = build_identity(grid.n_cells, criterion, solver, seed, arm, settings)
    goal_set = set(grid.cells.tolist()) if goal_list is None else set(goal_list)
    mixed = settings.branches[0] != settings.branches[1]  # a cell's pair with itself is a motion: the solver's
    wanted = {(s, g) for s in grid.cells.tolist() for g in goal_set if s != g or mixed}
    results: dict[tuple[int, int], tuple[np.void, np.ndarray]] = {}
    jr = Journal(journal, identity, record_dtype(string_length, settings.knots)) if journal is not None else None
    try:
        done = jr.done() & wanted if jr is not None else set()
        total = len(wanted)
        n_done = len(done)
        if progress is not None:
            progress(n_done, total)
        batches = pair_batches(grid, goal_list, settings.batch_size, done, with_self=mixed)
        log.info(
            "build %d cells, %s: %d pairs, %d done, %d batches", grid.n_cells, criterion, total, n_done, len(batches)
        )
        tasks = [
            BatchTask(grid.n_cells, arm, criterion, solver, seed, s, gs, settings.sample_period,
                      settings.dense_dt, settings.knots, settings.scale_answers, settings.retime_iterations,
                      settings.branches)
            for s, gs in batches
        ]  # fmt: skip
        t0 = time.perf_counter()
        if tasks:
            own = None
            ex = executor
            client = None
            if ex is None and scheduler is not None:
                from dask.distributed import Client

                client = Client(scheduler)
                ex = client.get_executor()
            nw = (os.cpu_count() or 1) if workers is None else workers
            if ex is None and nw > 0:
                ex = own = ProcessPoolExecutor(max_workers=nw)
            try:
                if ex is None:  # workers=0: one batch after the other in this process
                    finished = (solve_batch(t) for t in tasks)
                else:
                    finished = (f.result() for f in as_completed([ex.submit(solve_batch, t) for t in tasks]))
                for rows in finished:
                    if jr is not None:
                        jr.add_batch(rows)
                    for s, g, rec, path in rows:
                        results[(s, g)] = (rec, path)
                    n_done += len(rows)
                    if progress is not None:
                        progress(n_done, total)
            finally:
                if own is not None:
                    own.shutdown(wait=True, cancel_futures=True)
                if client is not None:
                    client.close()
        log.info("build solved %d pairs in %.1f s", sum(len(t.goals) for t in tasks), time.perf_counter() - t0)
        if jr is not None:
            results.update(jr.read(done))
    finally:
        if jr is not None:
            jr.close()
    for c in grid.cells.tolist():
        if not mixed and (goal_list is None or c in goal_set):
            results[(c, c)] = _trivial_row(grid, c, string_length, settings.knots, settings.branch)
    return assemble_store(grid, results, criterion, solver, seed, settings, goal_list)


def assemble_store(
    grid: Grid,
    results: dict[tuple[int, int], tuple[np.void, np.ndarray]],
    criterion: str,
    solver: BatchSolver,
    seed: int,
    settings: BuildSettings,
    goals: list[int] | None,
) -> Store:
    """The canonical store of per-pair (record, path) results (sorted by pair; no timings)."""
    keys = sorted(results)
    recs = empty_records(len(keys), solver.spec(criterion).string_length, settings.knots)
    for i, k in enumerate(keys):
        recs[i] = results[k][0]
    table = table_from_records(np.array([k[0] for k in keys]), np.array([k[1] for k in keys]), recs)
    paths = []
    for k in keys:
        p = np.asarray(results[k][1], dtype=np.int64)
        paths.append(CellPath(p[0].copy(), p[1].copy(), p[2].copy(), p[3].copy()))
    meta = {
        "criterion": criterion,
        "ga_settings": solver.identity,
        "seed": seed,
        "build": settings.to_dict(),
        "goals": goals,
    }
    return Store.from_paths(grid, meta, table, paths, settings.reductions)
