"""Benchmark of the baselines: collocation solve times, cold vs warm iterations, overhead, TOPP-RA.

Queries: the paper's continuous query A = (−1.00, −0.20) → B = (1.40, 1.40) and a seeded set of
``TREE_PAIRS`` pairs (8; 1 with ``quick``) of cell centres of the 16-cell grid (the centres inside the reachable disc;
a pair never repeats a cell). The tree-answer rows (the warm-start target) are measured on all of them; the other
rows on the paper query and the first ``DETAIL_PAIRS`` (4) pairs. For each criterion, one
:class:`baselines.Collocation` is built (its build time is a row of its own) and every query is solved

* cold: a first solve (not timed into the medians), then ``repeats`` (3; 2 with ``quick``) more; the rows give the median
  wall time of :meth:`Collocation.solve` (dense scoring excluded), the median of IPOPT's own
  ``t_wall_total`` and the median per-solve ratio of the two (the framework overhead);
* warm, from three trajectories built from the cold optimum: ``toppra-line`` — the TOPP-RA
  retiming of the straight joint line (a feasible, non-optimal motion of another method),
  ``ga-like`` — the clamped spline through the optimum's 9 string configurations run 10 % slower,
  ``perturbed`` — that string with a 0.1 rad bump on both joints; and ``nearby-duals`` /
  ``nearby-primal`` — the optimum of a nearby query (goal ``NEARBY_SHIFT`` rad away on both joints)
  with / without its multipliers (IPOPT ``warm_start_init_point``, ``dual_ipopt`` options);
  iterations against the cold solve's and the objective gap to the cold optimum (the NLP is
  already built, so a warm solve is a repeated solve; SQP rows are repeated once more in the full
  bench when the SQP alone succeeded, and the median is of that repeat);
* tree answers: the smoothed answer of a 16-cell store (:func:`tree_answers`: r2opt's default GA
  and build via :func:`store.cache.cached_store`, built on first use) for the query's cells; the
  problem is then between that answer's own end configurations (row ``<query>/cells``), solved cold
  and warm from ``tree-smoothed`` (the answer as it is) and, for minimum time, ``tree-retimed``
  (its path retimed by TOPP-RA first: the stored answers are slowed for feasibility);
* every warm start once with IPOPT and, for minimum time (``SQP_CRITERIA``), once with the SQP warm
  solver (``CollocationSettings(warm_solver="sqp")``; the quick bench only on the paper query's
  three built warm starts; from the tree answers only ``tree-retimed``: a failed SQP solve costs 5–25 s,
  :func:`warm_solver_study` has both tree starts);
  ``solver`` says who solved it (``sqp+ipopt`` = a failed SQP continued by IPOPT), ``stages`` every
  stage's status and iterations, ``qp_solves`` the SQP's QPs;

* start gap (full bench only, :func:`start_gap_study`, IPOPT and the SQP): for the tree answers of a 16-cell and a
  256-cell store and for the GA's own answers between the same ends, how far each start is from the
  cold optimum (duration ratio, and the same after TOPP-RA along its path) and what a warm start from it
  gives (rows ``start-gap``, ``warm_from`` ``<start>@<n>cells``; also ``baselines_start_gap.csv``);

* multistart: :meth:`Collocation.solve_best` over cold guesses of durations 1, 2, 4, 8 s; the gap of
  its objective to the single cold solve's shows how much the local optima differ (its time is the
  total of the four solves).

TOPP-RA rows: the time per retimed path (median of ``repeats``) of the straight line on several grid
sizes and of the minimum-time collocation's own path, with the grid size, duration and peak ratio.

Writes ``baselines.csv`` (all rows) and ``baselines_summary.csv`` (medians per group) to ``out_dir``.

:func:`warm_solver_study` (not part of :func:`run`: minutes) compares warm solvers and their options
(``WARM_VARIANTS``) from the tree answers of the same queries, without IPOPT continuation, and
writes ``baselines_warm_solvers.csv``.
"""

from __future__ import annotations

import pathlib
import time
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

import ga
from baselines import Collocation, CollocationSettings, RetimeSettings, retime, straight_line
from r2opt import Arm, Trajectory, evaluate_strings, forward, inverse, reachable
from store import Grid, cached_store

from .methods import CollocationRun, CollocationSolvers, Method, Problem, RetimeRun
from .settings import build_settings_for, ga_settings_for

__all__ = [
    "run",
    "cell_pairs",
    "warm_starts",
    "tree_answers",
    "ga_answer",
    "nearby_goal",
    "warm_solver_study",
    "start_gap_study",
    "cold_row",
    "warm_row",
    "warm_solvers",
    "WarmSolver",
    "WARM_VARIANTS",
    "PAPER_QUERY",
]

PAPER_QUERY = (np.array([-1.00, -0.20]), np.array([1.40, 1.40]))
#: cold-guess durations of the multi-start rows [s]
MULTISTART = (1.0, 2.0, 4.0, 8.0)
#: the store behind the tree answers: GA preset ("default": r2opt's GA and build) and seed
TREE_GA = "default"
TREE_SEED = 0
#: criteria with SQP warm rows (on the energy NLP the SQP's QPs fail: docs/baselines.md)
SQP_CRITERIA = ("time",)
#: joint offset [rad] of the nearby query whose multipliers start the "nearby-duals" rows
NEARBY_SHIFT = 0.05
#: seeded cell pairs of the full bench (tree-answer rows on all of them) and how many carry the other rows
TREE_PAIRS = 8
DETAIL_PAIRS = 4
#: grids of the tree answers in :func:`start_gap_study`: the bench's 16 cells and the paper's 256
GAP_CELLS = (16, 256)
#: time scalings of the cold optimum's 9-configuration string whose GA fitness :func:`start_gap_study` reports
STRING_SCALES = (1.0, 1.1, 1.2, 1.3, 1.5, 2.0)
#: warm solvers of :func:`warm_solver_study`: name → (``warm_solver``, its options on top of the defaults)
WARM_VARIANTS: dict[str, tuple[str, dict]] = {
    "sqp": ("sqp", {}),
    "sqp max_iter_ls=6": ("sqp", {"max_iter_ls": 6}),
    "sqp max_iter_ls=20 beta=0.5": ("sqp", {"max_iter_ls": 20, "beta": 0.5}),
    "sqp regularize": ("sqp", {"convexify_strategy": "regularize"}),
    "sqp eigen-clip": ("sqp", {"convexify_strategy": "eigen-clip"}),
    "blocksqp": ("blocksqp", {}),
}


def cell_pairs(arm: Arm, n_pairs: int, seed: int = 2026, k: int = 2) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n_pairs`` distinct ordered pairs of reachable cell centres of the 4^k grid (seeded)."""
    side = 2**k
    w = 2.0 * arm.reach / side
    centres = np.array(
        [(-arm.reach + w * (i + 0.5), -arm.reach + w * (j + 0.5)) for i in range(side) for j in range(side)]
    )
    centres = centres[reachable(arm, centres)]
    rng = np.random.default_rng(seed)
    all_pairs = [(i, j) for i in range(len(centres)) for j in range(len(centres)) if i != j]
    pick = rng.choice(len(all_pairs), size=min(n_pairs, len(all_pairs)), replace=False)
    return [(centres[all_pairs[p][0]], centres[all_pairs[p][1]]) for p in pick]


def warm_starts(optimum: Trajectory, q_start: np.ndarray, q_goal: np.ndarray, arm: Arm) -> dict[str, Trajectory]:
    """The three warm starts of the module docstring."""
    x, qs, qg = optimum.string(7)
    configs = np.vstack([qs, x[1:].reshape(7, 2), qg])
    t = np.arange(9) * x[0] * 1.1
    bump = 0.1 * np.sin(np.pi * np.arange(9) / 8)[:, None] * np.array([1.0, -1.0])
    out = {
        "ga-like": Trajectory.from_samples(t, configs, "ga-like"),
        "perturbed": Trajectory.from_samples(t, configs + bump, "perturbed"),
    }
    line = retime(straight_line(q_start, q_goal), arm)
    if line.trajectory is not None:
        out = {"toppra-line": line.trajectory} | out
    return out


def _fmt(p: np.ndarray) -> str:
    return f"({p[0]:+.2f},{p[1]:+.2f})"


def tree_answers(
    arm: Arm, criterion: str, queries: list[tuple[str, np.ndarray, np.ndarray]], n_cells: int = 16
) -> dict[str, Trajectory]:
    """The smoothed tree answers of an ``n_cells`` store (16 by default) of ``criterion`` for the queries (by name).

    The store is :func:`store.cache.cached_store` of ``TREE_GA`` (r2opt's default GA), seed
    ``TREE_SEED``, r2opt's default build (answers slowed to meet the limits where the GA's break
    them), restricted to the goal cells of the queries: built on first use (seconds), loaded after.
    A tree answer goes between the representative points of the query's cells, not the query's
    own points.
    """
    grid = Grid(n_cells, arm)
    goals = sorted({grid.cell_of(b) for _, _, b in queries})
    st = cached_store(
        n_cells,
        criterion,
        ga_settings_for(TREE_GA),
        TREE_SEED,
        arm,
        goals=goals,
        workers=0,
        settings=build_settings_for(TREE_GA),
    )
    planner = st.planner()
    return {name: planner.query(a, b, "smoothed").trajectory for name, a, b in queries}


def ga_answer(q_start: np.ndarray, q_goal: np.ndarray, criterion: str, arm: Arm):
    """The GA's own answer (``TREE_GA`` settings, seed ``TREE_SEED``) between two configurations: a fresh
    run of the GA a store of those settings runs on every pair (the store draws its own per-pair seeds), before
    any reconstruction."""
    return ga.solve(q_start, q_goal, criterion, ga_settings_for(TREE_GA), seed=TREE_SEED, arm=arm, configurations=True)


def nearby_goal(arm: Arm, q_goal: np.ndarray, shift: float = NEARBY_SHIFT) -> np.ndarray:
    """A goal configuration ``shift`` rad away on both joints (towards the middle of the range)."""
    return np.asarray(q_goal, float) - shift * np.sign(q_goal)


def _stages(r) -> str:
    return ";".join(f"{s.solver}:{s.status}:{s.iterations}" for s in r.stages)


def _figure_cols(r) -> dict:
    f = r.figures
    return {
        "T": f.T if f else np.nan,
        "E_a": f.E_a if f else np.nan,
        "node_energy": r.node_energy,
        "peak_ratio": f.peak_ratio if f else np.nan,
        "dense_feasible": bool(f is not None and f.feasible),
        "verified": getattr(r, "verified", None),
    }


def _warm_cols(w, cold) -> dict:
    """The columns of a warm solve ``w`` against the cold solve ``cold`` of the same problem."""
    ratio = cold.iterations / max(w.iterations, 1)
    return {
        "solver": w.solver,
        "status": w.status,
        "success": w.success,
        "iterations": w.iterations,
        "iteration_ratio": ratio,
        "iteration_ratio_fail0": ratio if w.success else 0.0,
        "objective": w.objective,
        "objective_gap": w.objective / cold.objective - 1.0,
        "solve_time": w.solve_time,
    }


def tree_sources(tree, criterion: str, arm) -> dict:
    """The warm starts a tree answer gives: itself ("tree-smoothed") and, under minimum time, its
    TOPP-RA retiming ("tree-retimed") when TOPP-RA succeeds."""
    sources = {"tree-smoothed": tree}
    if criterion == "time":
        rt = retime(tree, arm)
        if rt.trajectory is not None:
            sources["tree-retimed"] = rt.trajectory
    return sources


@dataclass(frozen=True)
class WarmSolver:
    """A warm solver of :func:`run` and the warm starts it is run from.

    Attributes
    ----------
    method : CollocationRun
        The solver (``start="warm"``); its name is the one of the ``solver`` column's first stage.
    built_repeats : int or None
        Timed repeats of its rows from the starts built from the cold optimum (``None``: not run from them).
    built_queries : tuple of str or None
        The queries it runs those on (``None``: every detail query).
    tree_sources : tuple of str or None
        The tree starts it runs from (``None``: all of them).
    nearby : bool
        Whether it runs the ``nearby-duals`` / ``nearby-primal`` rows.
    """

    method: CollocationRun
    built_repeats: int | None = 0
    built_queries: tuple[str, ...] | None = None
    tree_sources: tuple[str, ...] | None = None
    nearby: bool = False

    def runs_built(self, query: str) -> bool:
        return self.built_repeats is not None and (self.built_queries is None or query in self.built_queries)

    def runs_tree(self, source: str) -> bool:
        return self.tree_sources is None or source in self.tree_sources


def warm_solvers(criterion: str, ipopt: CollocationSolvers, sqp: CollocationSolvers, quick: bool) -> list[WarmSolver]:
    """The warm solvers of :func:`run` for a criterion, in the order of their rows (module docstring).

    IPOPT from every start; for ``SQP_CRITERIA`` the SQP too, with IPOPT continuation: in the quick
    bench only from the paper query's built starts, in the full bench from every built start
    (repeated once) and from ``tree-retimed``.
    """
    out = [WarmSolver(CollocationRun("ipopt", "warm", ipopt), nearby=True)]
    if criterion in SQP_CRITERIA:
        out.append(
            WarmSolver(
                CollocationRun("sqp", "warm", sqp),
                built_repeats=0 if quick else 1,
                built_queries=("paper",) if quick else None,
                tree_sources=() if quick else ("tree-retimed",),
            )
        )
    return out


def _query_cols(name: str, problem: Problem) -> dict:
    return {"query": name, "start": _fmt(problem.start), "goal": _fmt(problem.goal)}


def _result(method: Method, problem: Problem):
    """The solver's own result of one ``method.solve`` (``stats.result``)."""
    return method.solve(problem)[1].result


def cold_row(method: Method, problem: Problem, name: str, n_again: int) -> tuple[dict, object]:
    """The ``cold`` row of ``problem`` (named ``name``): a first solve, then ``n_again`` timed repeats.

    Returns the row and the first solve's result (the reference of the warm rows).
    """
    first = _result(method, problem)
    again = [_result(method, problem) for _ in range(n_again)]
    row = {
        "method": "collocation", "criterion": problem.criterion, "row": "cold", **_query_cols(name, problem),
        "warm_from": "", "solver": first.solver, "status": first.status, "success": first.success,
        "iterations": first.iterations, "iterations_cold": first.iterations, "iteration_ratio": 1.0,
        "objective": first.objective, "objective_gap": 0.0, **_figure_cols(first),
        "first_solve_time": first.solve_time,
        "solve_time_median": float(np.median([r.solve_time for r in again])),
        "solver_time_median": float(np.median([r.solver_time for r in again])),
        "overhead_ratio": float(np.median([r.solve_time / r.solver_time for r in again])),
        "repeats": n_again, "stages": _stages(first),
    }  # fmt: skip
    return row, first


def warm_row(method: Method, problem: Problem, name: str, source: str, cold, n_again: int = 0) -> dict:
    """The ``warm`` row of ``problem`` (named ``name``) from ``problem.warm_start`` (named ``source``).

    Against the cold solve ``cold`` of the same problem; repeated ``n_again`` times (timed) only if
    the first solver alone succeeded (a fallback's time is the first solve's).
    """
    w = _result(method, problem)  # the NLP is built: this is a repeated solve
    alone = w.success and "+" not in w.solver
    again = [_result(method, problem) for _ in range(n_again)] if alone else []
    timed = again or [w]
    traj = problem.warm_start
    return {
        "method": "collocation", "criterion": problem.criterion, "row": "warm", **_query_cols(name, problem),
        "warm_from": source, "solver": w.solver, "status": w.status, "success": w.success,
        "iterations": w.iterations, "iterations_cold": cold.iterations,
        "iteration_ratio": cold.iterations / max(w.iterations, 1),
        "objective": w.objective, "objective_gap": w.objective / cold.objective - 1.0, **_figure_cols(w),
        "first_solve_time": w.solve_time,
        "solve_time_median": float(np.median([r.solve_time for r in timed])),
        "solver_time_median": float(np.median([r.solver_time for r in timed])),
        "overhead_ratio": float(np.median([r.solve_time / r.solver_time for r in timed])),
        "repeats": len(again), "stages": _stages(w), "qp_solves": w.qp_solves,
        "warm_duration": traj.duration if traj is not None else np.nan,
    }  # fmt: skip


def run(out_dir: pathlib.Path, quick: bool = False, progress: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """Run the benchmark (module docstring), write its CSVs into ``out_dir`` and return all rows."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = Arm()
    settings = CollocationSettings()
    sqp_settings = replace(settings, warm_solver="sqp")
    ipopt_pool, sqp_pool = CollocationSolvers(settings), CollocationSolvers(sqp_settings)
    repeats = 2 if quick else 3
    queries = _queries(arm, 1 if quick else TREE_PAIRS)
    detail = {name for name, _, _ in queries[: 1 + DETAIL_PAIRS]}
    grids = (100, 200) if quick else (100, 200, 400)
    total = 2 * len(queries) + len(detail) + (0 if quick else len(GAP_CELLS) * len(queries))
    done = 0
    rows: list[dict] = []

    min_time_paths: dict[str, Trajectory] = {}
    for criterion in ("time", "energy"):
        t0 = time.perf_counter()
        colloc = ipopt_pool.get(arm, criterion)
        rows.append(
            {
                "method": "collocation",
                "criterion": criterion,
                "row": "build",
                "build_time": time.perf_counter() - t0,
                "intervals": settings.intervals,
                "torque_points": settings.torque_points,
                "solver": "ipopt",
            }
        )
        t0 = time.perf_counter()
        colloc.prepare_solver("ipopt", warm=True, duals=True)  # the IPOPT of multiplier starts (other options)
        rows.append(
            {
                "method": "collocation",
                "criterion": criterion,
                "row": "build",
                "build_time": time.perf_counter() - t0,
                "intervals": settings.intervals,
                "torque_points": settings.torque_points,
                "solver": "ipopt-duals",
            }
        )
        if criterion in SQP_CRITERIA:
            t0 = time.perf_counter()
            sqp = sqp_pool.get(arm, criterion)
            sqp.prepare_solver("sqp", True)
            rows.append(
                {
                    "method": "collocation",
                    "criterion": criterion,
                    "row": "build",
                    "solver": "sqp",
                    "build_time": time.perf_counter() - t0,
                    "intervals": settings.intervals,
                    "torque_points": settings.torque_points,
                }
            )
        cold = CollocationRun("ipopt", "cold", ipopt_pool)
        warm = warm_solvers(criterion, ipopt_pool, sqp_pool, quick)
        multistart = CollocationRun("multistart", "best", ipopt_pool, T_guesses=MULTISTART)
        t0 = time.perf_counter()
        trees = tree_answers(arm, criterion, queries)
        rows.append(
            {
                "method": "store",
                "criterion": criterion,
                "row": "build",
                "solver": f"cached_store {TREE_GA}",
                "build_time": time.perf_counter() - t0,
            }
        )
        for name, a, b in queries:
            problem = Problem(criterion, inverse(arm, a), inverse(arm, b), arm, start=a, goal=b)
            if name in detail:
                cold_r, first = cold_row(cold, problem, name, repeats)
                rows.append(cold_r)
                if criterion == "time" and first.trajectory is not None:
                    min_time_paths[name] = first.trajectory
            if name in detail and first.trajectory is not None:
                for source, traj in warm_starts(first.trajectory, problem.q_start, problem.q_goal, arm).items():
                    for ws in warm:
                        if ws.runs_built(name):
                            rows.append(
                                warm_row(
                                    ws.method,
                                    replace(problem, warm_start=traj),
                                    name,
                                    source,
                                    first,
                                    n_again=ws.built_repeats,
                                )
                            )
                # multipliers of a nearby query's optimum (goal NEARBY_SHIFT rad away), primal start its trajectory
                near = colloc.solve(problem.q_start, nearby_goal(arm, problem.q_goal))
                if near.success and near.trajectory is not None:
                    for ws in warm:
                        if ws.nearby:
                            p = replace(problem, warm_start=near.trajectory)
                            rows.append(
                                warm_row(
                                    ws.method, replace(p, duals=(near.lam_x, near.lam_g)), name, "nearby-duals", first
                                )
                            )
                            rows.append(warm_row(ws.method, p, name, "nearby-primal", first))
            # the store's answer: the problem between its own end configurations (the cells' representatives)
            tree = trees[name]
            tproblem = Problem(
                criterion, tree.start, tree.end, arm, start=forward(arm, tree.start), goal=forward(arm, tree.end)
            )
            tname = f"{name}/cells"
            tcold_row, tcold = cold_row(cold, tproblem, tname, n_again=1)
            tcold_row["tree_T"] = tree.duration
            rows.append(tcold_row)
            for source, traj in tree_sources(tree, criterion, arm).items():
                for ws in warm:
                    if ws.runs_tree(source):
                        rows.append(warm_row(ws.method, replace(tproblem, warm_start=traj), tname, source, tcold))
            done += 1
            if progress:
                progress(done, total)
            if name not in detail:
                continue
            _, stats = multistart.solve(problem)
            best = stats.result
            rows.append({
                "method": "collocation", "criterion": criterion, "row": "multistart", **_query_cols(name, problem),
                "warm_from": "T_guess " + "/".join(f"{t:g}" for t in MULTISTART), "solver": best.solver,
                "status": best.status, "success": best.success, "iterations": best.iterations,
                "iterations_cold": first.iterations,
                "objective": best.objective, "objective_gap": best.objective / first.objective - 1.0,
                **_figure_cols(best), "solve_time_median": best.total_solve_time, "repeats": 1,
            })  # fmt: skip

    for name, a, b in queries:
        if name not in detail:
            continue
        qa, qb = inverse(arm, a), inverse(arm, b)
        problem = Problem("time", qa, qb, arm, start=a, goal=b)
        paths = [("straight-line", straight_line(qa, qb), g) for g in grids]
        if name in min_time_paths:
            paths.append(("collocation-time", min_time_paths[name], 200))
        for kind, path, grid in paths:
            method = RetimeRun(kind, "warm-start", RetimeSettings(grid_intervals=grid))
            runs = [_result(method, replace(problem, warm_start=path)) for _ in range(1 + repeats)]
            r = runs[0]
            rows.append({
                "method": "toppra", "criterion": "time", "row": "retime", **_query_cols(name, problem), "warm_from": kind,
                "status": r.status, "success": r.success, "iterations": r.iterations, "grid_points": r.grid_points,
                "objective": r.objective, "T": r.figures.T if r.figures else np.nan,
                "E_a": r.figures.E_a if r.figures else np.nan,
                "peak_ratio": r.figures.peak_ratio if r.figures else np.nan,
                "feasible": r.figures.feasible if r.figures else False,
                "objective_gap": (r.objective / min_time_paths[name].duration - 1.0) if name in min_time_paths else np.nan,
                "first_solve_time": r.solve_time,
                "solve_time_median": float(np.median([x.solve_time for x in runs[1:]])),
                "solver_time_median": float(np.median([x.solver_time for x in runs[1:]])),
                "repeats": repeats,
            })  # fmt: skip
        done += 1
        if progress:
            progress(done, total)

    if not quick:  # how far the planner's warm starts are from the optimum, and what IPOPT and the SQP make of them
        base_done = done
        gap = start_gap_study(
            out_dir,
            TREE_PAIRS,
            GAP_CELLS,
            sqp=True,
            progress=(lambda d, t: progress(base_done + d, total)) if progress else None,
        )
        rows += gap_rows(gap)
    df = pd.DataFrame(rows)
    df.to_csv(out_dir / "baselines.csv", index=False)
    summary = summarise(df)
    summary.to_csv(out_dir / "baselines_summary.csv", index=False)
    return df


def _queries(arm: Arm, n_pairs: int) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The paper query and ``n_pairs`` seeded cell pairs, named "paper", "cells-0", …"""
    return [("paper", *PAPER_QUERY)] + [(f"cells-{i}", a, b) for i, (a, b) in enumerate(cell_pairs(arm, n_pairs))]


def warm_solver_study(
    out_dir: pathlib.Path,
    n_pairs: int = TREE_PAIRS,
    variants: dict[str, tuple[str, dict]] | None = None,
    criteria: tuple[str, ...] = ("time",),
    progress: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """Warm solvers from the tree answers: every variant once per query and start, no IPOPT continuation.

    Queries as in :func:`run` (the paper query and ``n_pairs`` seeded cell pairs), problems between the
    tree answers' own ends; starts ``tree-smoothed`` and, for minimum time, ``tree-retimed``. Per query,
    one cold IPOPT solve gives ``iterations_cold``; each variant (``WARM_VARIANTS`` by default: name →
    (``warm_solver``, options)) has one :class:`baselines.Collocation`, used for all queries in order
    (qpOASES hot-starts a solve from the previous one; a failed solve drops the solver). A failed warm
    solve is a row with its status (``iteration_ratio`` counts its iterations all the same). Writes
    ``baselines_warm_solvers.csv`` into ``out_dir`` and returns the rows.
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    variants = WARM_VARIANTS if variants is None else variants
    arm = Arm()
    queries = _queries(arm, n_pairs)
    rows: list[dict] = []
    total, done = len(criteria) * len(queries), 0
    for criterion in criteria:
        trees = tree_answers(arm, criterion, queries)
        cold_c = Collocation(arm, criterion, CollocationSettings())
        warm_c = {}
        for v, (kind, opts) in variants.items():
            key = "blocksqp" if kind == "blocksqp" else "sqp"
            warm_c[v] = Collocation(
                arm, criterion, CollocationSettings(warm_solver=kind, sqp_fallback=False, **{key: opts})
            )
        for name, _, _ in queries:
            tree = trees[name]
            cold = cold_c.solve(tree.start, tree.end)
            sources = tree_sources(tree, criterion, arm)
            for source, traj in sources.items():
                for v, colloc in warm_c.items():
                    w = colloc.solve(tree.start, tree.end, warm_start=traj)
                    rows.append({
                        "criterion": criterion, "query": f"{name}/cells", "warm_from": source, "variant": v,
                        **_warm_cols(w, cold), "qp_solves": w.qp_solves, "iterations_cold": cold.iterations,
                        "objective_cold": cold.objective,
                        "peak_ratio": w.figures.peak_ratio if w.figures else np.nan,
                        "solve_time_cold": cold.solve_time, "warm_duration": traj.duration,
                    })  # fmt: skip
            done += 1
            if progress:
                progress(done, total)
    df = pd.DataFrame(rows)
    df.to_csv(out_dir / "baselines_warm_solvers.csv", index=False)
    return df


def gap_rows(gap: pd.DataFrame) -> list[dict]:
    """:func:`start_gap_study`'s rows as rows of :func:`run`: row ``start-gap``, ``warm_from`` ``<start>@<n>cells``,
    the one solve's time as ``solve_time_median``."""
    if gap.empty:
        return []
    gap = gap.assign(
        method="collocation",
        criterion="time",
        row="start-gap",
        warm_from=gap["warm_from"] + "@" + gap["n_cells"].astype(str) + "cells",
        solve_time_median=gap["solve_time"],
    )
    return gap.drop(columns=["solve_time"]).to_dict("records")


def start_gap_study(
    out_dir: pathlib.Path,
    n_pairs: int = TREE_PAIRS,
    cells: tuple[int, ...] = GAP_CELLS,
    sqp: bool = False,
    progress: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """How far the warm starts a planner gives are from the optimum they are meant to start (minimum time).

    For each tree grid in ``cells`` and each query of :func:`run` (the paper query and ``n_pairs`` seeded cell
    pairs), the problem between the tree answer's own ends is solved cold by IPOPT and warm from four starts:
    ``tree-smoothed`` (the store's answer), ``tree-retimed`` (its path retimed by TOPP-RA: the fastest motion
    along the tree's path), ``ga-answer`` (:func:`ga_answer`: the GA's own answer for the same ends, before the
    store's reconstruction) and ``ga-retimed`` (its path retimed). With ``sqp`` every start is also solved by the
    SQP warm solver (no IPOPT continuation). Per row: the start's duration ``start_T`` and its ratio to the cold
    optimum ``start_T_ratio``; the iterations and ``iteration_ratio`` (cold/warm; ``iteration_ratio_fail0`` is 0 for a
    solve that failed: the warm-start target's median is of that column); the objective reached and its
    ``objective_gap`` to the cold one (another local optimum when it is not ~0). Per query (repeated on its rows):
    the GA answer's fitness ``ga_f`` and ``optimum_string_f``, the GA fitness of the cold optimum's own
    9-configuration string at the best of the time scalings ``STRING_SCALES`` (``optimum_string_scale``): the
    GA's objective at a point of its own search space near the continuous optimum. Writes
    ``baselines_start_gap.csv`` into ``out_dir`` and returns the rows.
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = Arm()
    spec = ga_settings_for(TREE_GA).spec("time")
    queries = _queries(arm, n_pairs)
    cold_c = Collocation(arm, "time", CollocationSettings())
    solvers = {"ipopt": cold_c}
    if sqp:
        solvers["sqp"] = Collocation(arm, "time", CollocationSettings(warm_solver="sqp", sqp_fallback=False))
    rows: list[dict] = []
    total, done = len(cells) * len(queries), 0
    for n_cells in cells:
        trees = tree_answers(arm, "time", queries, n_cells=n_cells)
        for name, _, _ in queries:
            tree = trees[name]
            cold = cold_c.solve(tree.start, tree.end)
            g = ga_answer(tree.start, tree.end, "time", arm)
            sources = tree_sources(tree, "time", arm)
            sources["ga-answer"] = g.trajectory
            ga_rt = retime(g.trajectory, arm)
            if ga_rt.trajectory is not None:
                sources["ga-retimed"] = ga_rt.trajectory
            f_best, scale_best = np.nan, np.nan
            if cold.trajectory is not None:  # a failed cold solve keeps its row, with its status in the cold columns
                x, qs, qg = cold.trajectory.string(spec.m)
                scaled = np.repeat(x[None, :], len(STRING_SCALES), axis=0)
                scaled[:, 0] *= np.asarray(STRING_SCALES)
                f_opt = np.ravel(evaluate_strings(scaled, qs, qg, arm, spec).f)
                f_best, scale_best = float(f_opt.min()), STRING_SCALES[int(np.argmin(f_opt))]
            per_query = {
                "n_cells": n_cells,
                "query": f"{name}/cells",
                "status_cold": cold.status,
                "iterations_cold": cold.iterations,
                "objective_cold": cold.objective,
                "ga_f": g.f,
                "optimum_string_f": f_best,
                "optimum_string_scale": scale_best,
            }
            for source, traj in sources.items():
                for colloc in solvers.values():
                    w = colloc.solve(tree.start, tree.end, warm_start=traj)
                    rows.append({
                        **per_query, "warm_from": source, **_warm_cols(w, cold),
                        "start_T": traj.duration, "start_T_ratio": traj.duration / cold.objective,
                    })  # fmt: skip
            done += 1
            if progress:
                progress(done, total)
    df = pd.DataFrame(rows)
    df.to_csv(out_dir / "baselines_start_gap.csv", index=False)
    return df


def summarise(df: pd.DataFrame) -> pd.DataFrame:
    """Medians per (method, criterion, row, warm source / path kind, grid)."""
    solved = df[df["row"] != "build"].copy()
    solved["grid_points"] = solved.get("grid_points", pd.Series(np.nan, index=solved.index)).fillna(0).astype(int)
    if "solver" not in solved:
        solved["solver"] = ""
    solved["solver"] = solved["solver"].fillna("")
    for col in (
        "start_T_ratio",
        "objective_gap",
        "peak_ratio",
        "solve_time_median",
        "solver_time_median",
        "overhead_ratio",
        "dense_feasible",
    ):  # columns some row kinds lack (start_T_ratio: the full bench's start-gap rows)
        if col not in solved:
            solved[col] = np.nan
    # a solve that did not succeed counts as no speed-up (the warm-start target's median)
    solved["iteration_ratio_fail0"] = solved["iteration_ratio"].where(solved["success"].eq(True), 0.0)
    # the dense verification's re-solves ("+verify") belong to the solve they verify
    solver = solved["solver"].str.replace("+verify", "", regex=False)
    solved["solver_used"] = solver.where(solved["row"] != "warm", solver.str.split("+").str[0])
    groups = solved.groupby(["method", "criterion", "row", "warm_from", "solver_used", "grid_points"], dropna=False)
    out = groups.agg(
        queries=("query", "count"),
        success=("success", "mean"),
        iterations_median=("iterations", "median"),
        iteration_ratio_median=("iteration_ratio", "median"),
        iteration_ratio_fail0_median=("iteration_ratio_fail0", "median"),
        iteration_ratio_min=("iteration_ratio", "min"),
        objective_gap_median=("objective_gap", "median"),
        start_T_ratio_median=("start_T_ratio", "median"),
        peak_ratio_max=("peak_ratio", "max"),
        dense_feasible_rate=("dense_feasible", "mean"),
        solve_time_median=("solve_time_median", "median"),
        solver_time_median=("solver_time_median", "median"),
        overhead_ratio_median=("overhead_ratio", "median"),
    ).reset_index()
    return out
