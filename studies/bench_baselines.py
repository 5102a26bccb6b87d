"""Benchmark of the baselines: collocation solve times, cold vs warm iterations, overhead, TOPP-RA.

Queries: the paper's continuous query A = (−1.00, −0.20) → B = (1.40, 1.40) and a seeded set of
pairs (4; 1 with ``quick``) of cell centres of the 16-cell grid (the centres inside the reachable disc; a pair never
repeats a cell). For each criterion, one :class:`baselines.Collocation` is built (its build time is
a row of its own) and every query is solved

* cold: a first solve (not timed into the medians), then ``repeats`` (3; 2 with ``quick``) more; the rows give the median
  wall time of :meth:`Collocation.solve` (dense scoring excluded), the median of IPOPT's own
  ``t_wall_total`` and the median per-solve ratio of the two (the framework overhead);
* warm, from three trajectories the store is not needed for (it is not available here):
  ``toppra-line`` — the TOPP-RA retiming of the straight joint line (a feasible, non-optimal motion
  of another method, the nearest stand-in for a tree answer), ``ga-like`` — the clamped spline
  through the optimum's 9 string configurations run 10 % slower (what a GA answer to the same query
  looks like), ``perturbed`` — that string with a 0.1 rad bump on both joints;
  iterations against the cold solve's and the objective gap to the cold optimum (one warm solve
  each: the NLP is already built, so it is a repeated solve; its time is the row's median).

* multistart: :meth:`Collocation.solve_best` over cold guesses of durations 1, 2, 4, 8 s; the gap of
  its objective to the single cold solve's shows how much the local optima differ (its time is the
  total of the four solves).

TOPP-RA rows: the time per retimed path (median of ``repeats``) of the straight line on several grid
sizes and of the minimum-time collocation's own path, with the grid size, duration and peak ratio.

Writes ``baselines.csv`` (all rows) and ``baselines_summary.csv`` (medians per group) to ``out_dir``.
"""

from __future__ import annotations

import pathlib
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from baselines import Collocation, CollocationSettings, RetimeSettings, retime, straight_line
from r2opt import Arm, Trajectory, inverse, reachable

__all__ = ["run", "cell_pairs", "warm_starts", "PAPER_QUERY"]

PAPER_QUERY = (np.array([-1.00, -0.20]), np.array([1.40, 1.40]))
#: cold-guess durations of the multi-start rows [s]
MULTISTART = (1.0, 2.0, 4.0, 8.0)


def cell_pairs(arm: Arm, n_pairs: int, seed: int = 2026, k: int = 2) -> list[tuple[np.ndarray, np.ndarray]]:
    """``n_pairs`` distinct ordered pairs of reachable cell centres of the 4^k grid (seeded)."""
    side = 2**k
    w = 2.0 * arm.reach / side
    centres = np.array([(-arm.reach + w * (i + 0.5), -arm.reach + w * (j + 0.5)) for i in range(side) for j in range(side)])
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


def run(out_dir: pathlib.Path, quick: bool = False, progress: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """Run the benchmark (module docstring), write its CSVs into ``out_dir`` and return all rows."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = Arm()
    settings = CollocationSettings()
    repeats = 2 if quick else 3
    queries = [("paper", *PAPER_QUERY)] + [
        (f"cells-{i}", a, b) for i, (a, b) in enumerate(cell_pairs(arm, 1 if quick else 4))
    ]
    grids = (100, 200) if quick else (100, 200, 400)
    total = 2 * len(queries) + len(queries)
    done = 0
    rows: list[dict] = []

    def base(name: str, a: np.ndarray, b: np.ndarray) -> dict:
        return {"query": name, "start": _fmt(a), "goal": _fmt(b)}

    min_time_paths: dict[str, Trajectory] = {}
    for criterion in ("time", "energy"):
        t0 = time.perf_counter()
        colloc = Collocation(arm, criterion, settings)
        rows.append({"method": "collocation", "criterion": criterion, "row": "build", "build_time": time.perf_counter() - t0,
                     "intervals": settings.intervals, "torque_points": settings.torque_points})
        for name, a, b in queries:
            qa, qb = inverse(arm, a), inverse(arm, b)
            first = colloc.solve(qa, qb)
            again = [colloc.solve(qa, qb) for _ in range(repeats)]
            f = first.figures
            cold = {
                "method": "collocation", "criterion": criterion, "row": "cold", **base(name, a, b),
                "warm_from": "", "status": first.status, "success": first.success,
                "iterations": first.iterations, "iterations_cold": first.iterations, "iteration_ratio": 1.0,
                "objective": first.objective, "objective_gap": 0.0,
                "T": f.T if f else np.nan, "E_a": f.E_a if f else np.nan, "node_energy": first.node_energy,
                "peak_ratio": f.peak_ratio if f else np.nan,
                "first_solve_time": first.solve_time,
                "solve_time_median": float(np.median([r.solve_time for r in again])),
                "solver_time_median": float(np.median([r.solver_time for r in again])),
                "overhead_ratio": float(np.median([r.solve_time / r.solver_time for r in again])),
                "repeats": repeats,
            }  # fmt: skip
            rows.append(cold)
            if criterion == "time" and first.trajectory is not None:
                min_time_paths[name] = first.trajectory
            if first.trajectory is not None:
                for source, traj in warm_starts(first.trajectory, qa, qb, arm).items():
                    w = colloc.solve(qa, qb, warm_start=traj)  # the NLP is built: this is a repeated solve
                    timed = [w]
                    rows.append({
                        "method": "collocation", "criterion": criterion, "row": "warm", **base(name, a, b),
                        "warm_from": source, "status": w.status, "success": w.success,
                        "iterations": w.iterations, "iterations_cold": first.iterations,
                        "iteration_ratio": first.iterations / max(w.iterations, 1),
                        "objective": w.objective, "objective_gap": w.objective / first.objective - 1.0,
                        "T": w.figures.T if w.figures else np.nan, "E_a": w.figures.E_a if w.figures else np.nan,
                        "node_energy": w.node_energy, "peak_ratio": w.figures.peak_ratio if w.figures else np.nan,
                        "solve_time_median": float(np.median([r.solve_time for r in timed])),
                        "solver_time_median": float(np.median([r.solver_time for r in timed])),
                        "overhead_ratio": float(np.median([r.solve_time / r.solver_time for r in timed])),
                        "repeats": len(timed),
                    })  # fmt: skip
            best = colloc.solve_best(qa, qb, T_guesses=MULTISTART)
            rows.append({
                "method": "collocation", "criterion": criterion, "row": "multistart", **base(name, a, b),
                "warm_from": "T_guess " + "/".join(f"{t:g}" for t in MULTISTART), "status": best.status,
                "success": best.success, "iterations": best.iterations, "iterations_cold": first.iterations,
                "objective": best.objective, "objective_gap": best.objective / first.objective - 1.0,
                "T": best.figures.T if best.figures else np.nan, "E_a": best.figures.E_a if best.figures else np.nan,
                "node_energy": best.node_energy, "peak_ratio": best.figures.peak_ratio if best.figures else np.nan,
                "solve_time_median": best.total_solve_time, "repeats": 1,
            })  # fmt: skip
            done += 1
            if progress:
                progress(done, total)

    for name, a, b in queries:
        qa, qb = inverse(arm, a), inverse(arm, b)
        paths = [("straight-line", straight_line(qa, qb), g) for g in grids]
        if name in min_time_paths:
            paths.append(("collocation-time", min_time_paths[name], 200))
        for kind, path, grid in paths:
            runs = [retime(path, arm, RetimeSettings(grid_intervals=grid)) for _ in range(1 + repeats)]
            r = runs[0]
            rows.append({
                "method": "toppra", "criterion": "time", "row": "retime", **base(name, a, b), "warm_from": kind,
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

    df = pd.DataFrame(rows)
    df.to_csv(out_dir / "baselines.csv", index=False)
    summary = summarise(df)
    summary.to_csv(out_dir / "baselines_summary.csv", index=False)
    return df


def summarise(df: pd.DataFrame) -> pd.DataFrame:
    """Medians per (method, criterion, row, warm source / path kind, grid)."""
    solved = df[df["row"] != "build"].copy()
    solved["grid_points"] = solved.get("grid_points", pd.Series(np.nan, index=solved.index)).fillna(0).astype(int)
    groups = solved.groupby(["method", "criterion", "row", "warm_from", "grid_points"], dropna=False)
    out = groups.agg(
        queries=("query", "count"),
        success=("success", "mean"),
        iterations_median=("iterations", "median"),
        iteration_ratio_median=("iteration_ratio", "median"),
        objective_gap_median=("objective_gap", "median"),
        peak_ratio_max=("peak_ratio", "max"),
        solve_time_median=("solve_time_median", "median"),
        solver_time_median=("solver_time_median", "median"),
        overhead_ratio_median=("overhead_ratio", "median"),
    ).reset_index()
    return out
