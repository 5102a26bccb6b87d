"""Benchmark of warm starts as a user feels them: collocation from the planner's answers against a cold solve.

For each criterion, with the full store of the default preset at ``cells`` (the answers
benchmark's store, from the store cache) and on the answers benchmark's first random query points
(uniform on the reachable annulus, seeded; the same points as its reference pairs): the planner's
adapted answer (:meth:`store.Planner.query`) and its refinement (:meth:`store.Planner.refine`),
then the verified collocation (:class:`baselines.Collocation`, default settings) between the same
points, solved

* cold: IPOPT from the documented cold guess;
* warm by IPOPT from the adapted answer and from the refined one;
* (minimum time) warm by the SQP warm solver (``warm_solver="sqp"``, IPOPT continuing a failed
  SQP, the default) from each of the two.

Each solve is timed as a user calls it: the wall time of ``Collocation.solve`` on solvers built
beforehand (a first solve of each kind warms them up, untimed), the dense verification included;
``total_s`` adds the start's own time (the query's latency, or query and refinement). Columns per
solve: criterion, pair, start, solver, status, success (verified), iterations, ``wall_s``,
``total_s``, objective, the start's objective (``start_objective``: T or dense E_a), and
``objective_ratio`` to the cold solve's objective of the same pair.

The summary has per criterion, start and solver: the share of verified answers, median iterations,
median wall and total time, the median per-pair ratio of cold wall time over this wall time
(``speedup_median``: above 1 is faster than cold), the median objective ratio to cold, and the
shares of pairs where this solve is within 0.1 % of the cold objective, below it by more (a better
optimum) and above it by more.

Writes ``warm_solves.csv`` and ``warm_summary.csv``; :func:`run` returns the summary.
"""

from __future__ import annotations

import logging
import pathlib
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from baselines import Collocation, CollocationSettings
from r2opt import Arm, dense_figures_fast, inverse
from store import cached_store

from .bench_answers import DEFAULT as ANSWERS_DEFAULT
from .bench_answers import STORE_SEED
from .points import random_points
from .settings import build_settings_for, ga_settings_for

__all__ = ["run", "summarise", "DEFAULT", "QUICK", "SAME_TOL"]

log = logging.getLogger(__name__)

#: the grid, criteria and pairs per criterion at the default setting and the quick one
DEFAULT = {"cells": 256, "criteria": ("time", "energy"), "pairs": {"time": 30, "energy": 15}}
QUICK = {"cells": 16, "criteria": ("time",), "pairs": {"time": 2}, "generations": 20}
#: relative objective difference under which two solves reach "the same optimum"
SAME_TOL = 1e-3


def _points(arm: Arm, n: int, criterion: str, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The answers benchmark's query points for grid ``n`` and ``criterion`` (starts, goals)."""
    pts = random_points(arm, 2 * ANSWERS_DEFAULT["queries"], seed + n + (0 if criterion == "time" else 1))
    return pts[0::2], pts[1::2]


def _solve_row(colloc: Collocation, qa, qb, warm) -> dict:
    t0 = time.perf_counter()
    r = colloc.solve(qa, qb, warm_start=warm)
    wall = time.perf_counter() - t0
    return {
        "status": r.status,
        "success": bool(r.success and r.verified),
        "iterations": r.iterations,
        "wall_s": wall,
        "solver_time_s": r.solver_time,
        "objective": r.objective if r.success else float("nan"),
        "used": r.solver,
    }


def _criterion_rows(criterion: str, cfg: dict, seed: int, arm: Arm, cache) -> list[dict]:
    n = cfg["cells"]
    gs = ga_settings_for("default", cfg.get("generations"))
    st = cached_store(n, criterion, gs, STORE_SEED, arm=arm, settings=build_settings_for("default"), directory=cache)
    planner = st.planner()
    starts, goals = _points(arm, n, criterion, seed)
    k = cfg["pairs"].get(criterion, 0)
    solvers = {"ipopt": Collocation(arm, criterion, CollocationSettings())}
    if criterion == "time":
        solvers["sqp"] = Collocation(arm, criterion, CollocationSettings(warm_solver="sqp"))
    # build every solver and run one untimed solve of each kind (the first call pays for its set-up)
    a0, b0 = inverse(arm, starts[-1]), inverse(arm, goals[-1])
    warm0 = planner.query(tuple(starts[-1]), tuple(goals[-1])).trajectory
    solvers["ipopt"].solve(a0, b0)
    for c in solvers.values():
        c.solve(a0, b0, warm_start=warm0)
    rows = []
    cold_of: dict[int, dict] = {}
    for i in range(min(k, len(starts))):
        a, b = tuple(starts[i]), tuple(goals[i])
        qa, qb = inverse(arm, starts[i]), inverse(arm, goals[i])
        t0 = time.perf_counter()
        adapted = planner.query(a, b)
        t_query = time.perf_counter() - t0
        refined = planner.refine(adapted)
        t_refine = t_query + refined.refinement.time
        base = {"criterion": criterion, "n_cells": n, "pair": i}
        cold = {**base, "start": "cold", "solver": "ipopt", "start_objective": float("nan"), "start_time_s": 0.0,
                **_solve_row(solvers["ipopt"], qa, qb, None)}  # fmt: skip
        rows.append(cold)
        cold_of[i] = cold
        for name, ans, t_start in (("adapted", adapted, t_query), ("refined", refined, t_refine)):
            f = dense_figures_fast(ans.trajectory, arm)
            value = f.T if criterion == "time" else f.E_a
            for solver, colloc in solvers.items():
                rows.append({**base, "start": name, "solver": solver, "start_objective": value,
                             "start_time_s": t_start, **_solve_row(colloc, qa, qb, ans.trajectory)})  # fmt: skip
    for r in rows:
        cold = cold_of[r["pair"]]
        r["total_s"] = r["wall_s"] + r["start_time_s"]
        r["objective_ratio"] = r["objective"] / cold["objective"]
        r["speedup"] = cold["wall_s"] / r["wall_s"]
    return rows


def summarise(solves: pd.DataFrame) -> pd.DataFrame:
    """One row per criterion, start and solver (module docstring)."""
    out = []
    for (crit, start, solver), g in solves.groupby(["criterion", "start", "solver"], sort=False):
        ratio = g["objective_ratio"].to_numpy()
        out.append(
            {
                "criterion": crit,
                "start": start,
                "solver": solver,
                "pairs": len(g),
                "verified_rate": float(g["success"].mean()),
                "iterations_median": float(g["iterations"].median()),
                "wall_median_s": float(g["wall_s"].median()),
                "total_median_s": float(g["total_s"].median()),
                "speedup_median": float(g["speedup"].median()),
                "objective_ratio_median": float(np.nanmedian(ratio)),
                "same_rate": float(np.mean(np.abs(ratio - 1.0) <= SAME_TOL)),
                "better_rate": float(np.mean(ratio < 1.0 - SAME_TOL)),
                "worse_rate": float(np.mean(ratio > 1.0 + SAME_TOL)),
            }
        )
    return pd.DataFrame(out)


def run(
    out_dir: pathlib.Path,
    quick: bool = False,
    progress: Callable[[int, int], None] | None = None,
    seed: int = 2026,
    arm: Arm = Arm(),
    cache=None,
    config: dict | None = None,
) -> pd.DataFrame:
    """Run the benchmark (module docstring) into ``out_dir``, one process; returns the summary rows."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cfg = config or (QUICK if quick else DEFAULT)
    rows: list[dict] = []
    for i, crit in enumerate(cfg["criteria"]):
        rows += _criterion_rows(crit, cfg, seed, arm, cache)
        if progress:
            progress(i + 1, len(cfg["criteria"]))
    solves = pd.DataFrame(rows)
    solves.to_csv(out_dir / "warm_solves.csv", index=False)
    summary = summarise(solves)
    summary.to_csv(out_dir / "warm_summary.csv", index=False)
    return summary
