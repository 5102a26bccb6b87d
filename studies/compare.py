"""``r2opt study compare``: tree answers scored against locally optimal continuous solutions.

For each grid n_C and criterion, ``pairs`` seeded random start/goal points (uniform on the reachable
disc, in distinct cells; the same points for both criteria). Every method goes between the
representative configurations of the two cells (the problem the store solved for that pair), and
every answer is scored by the one scorer with the criterion's default spec (dense torque term):

===========================  ==============================================================
method                       what
===========================  ==============================================================
tree-paper/<preset>          the store's answer, the paper's reconstruction (held cells)
tree-smoothed/<preset>       the store's answer, smoothed (and time-scaled where stored)
ga/<preset>                  the GA on that cell pair, ``ga_seeds`` seeds (plain = no polish)
ga-nopolish/default          the default GA with its polish switched off
collocation-cold             CasADi/IPOPT direct collocation from its documented cold guess
collocation-warm             the same, warm-started from tree-smoothed/default
collocation-best             the best of cold starts over several durations and the warm start
retime-tree                  TOPP-RA along the path of tree-smoothed/default
retime-line                  TOPP-RA along the straight joint line
===========================  ==============================================================

Outputs: ``compare.csv`` (one row per pair, criterion, n_C, method and seed), ``compare_summary.csv``,
``summary.md``, ``manifest.json``.
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import r2opt
from store.cache import cached_store

from .manifest import write_manifest
from .paper import build_settings_for, ga_settings_for
from .scoring import trajectory_row
from .settings import CompareSettings, settings_dict

__all__ = ["run_compare", "random_pairs", "summarise"]

log = logging.getLogger(__name__)

LATENCY_REPEATS = 25
#: a collocation answer is a gap reference when IPOPT converged and its dense peak ratio is ≤ 1 + this
REFERENCE_PEAK_TOL = 0.01


def random_pairs(arm: r2opt.Arm, grid, n_cells: int, k: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``k`` start/goal points uniform on the reachable disc, in distinct reachable cells (seeded per grid)."""
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(n_cells,)))
    out: list[tuple[np.ndarray, np.ndarray]] = []
    while len(out) < k:
        r = arm.reach * np.sqrt(rng.uniform(0.0, 1.0, 2))
        th = rng.uniform(-np.pi, np.pi, 2)
        p = np.stack([r * np.cos(th), r * np.sin(th)], axis=-1) * (1 - 1e-9)
        if grid.cell_of(p[0]) != grid.cell_of(p[1]):
            out.append((p[0], p[1]))
    return out


def _median_latency(fn: Callable[[], Any], repeats: int = LATENCY_REPEATS) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _end_offsets(arm: r2opt.Arm, traj: r2opt.Trajectory, a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    pa = r2opt.forward(arm, traj.start)
    pb = r2opt.forward(arm, traj.end)
    return {"offset_start": float(np.linalg.norm(pa - a)), "offset_goal": float(np.linalg.norm(pb - b))}


def run_compare(settings: CompareSettings, out_dir: Path, *, cache: str | Path | None = None,
                progress: Callable[[str], Callable[[int, int], None] | None] | None = None) -> dict[str, pd.DataFrame]:
    import ga
    from baselines import Collocation, CollocationSettings, retime, straight_line
    from store import Grid

    started = time.time()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = r2opt.Arm()
    prog = progress or (lambda label: None)
    csettings = CollocationSettings() if settings.collocation_intervals is None else \
        dataclasses.replace(CollocationSettings(), intervals=settings.collocation_intervals)
    colloc = {c: Collocation(arm, c, csettings) for c in settings.criteria}
    rows: list[dict[str, Any]] = []
    n_tasks = len(settings.cells) * len(settings.criteria) * settings.pairs
    done = 0
    bar = prog("compare pairs")
    for n in settings.cells:
        grid = Grid(n, arm)
        pairs = random_pairs(arm, grid, n, settings.pairs, settings.seed)
        goals = sorted({grid.cell_of(b) for _, b in pairs})
        for crit in settings.criteria:
            spec = r2opt.FitnessSpec(criterion=crit)
            planners = {}
            for preset in settings.presets:
                gs = ga_settings_for(preset, settings.generations)
                st = cached_store(n, crit, gs, settings.seed, goals=goals, arm=arm, workers=settings.workers,
                                  settings=build_settings_for(preset),
                                  directory=cache, progress=prog(f"build n_C={n} {crit} {preset}"))
                planners[preset] = st.planner()
            for i, (a, b) in enumerate(pairs):
                ca, cb = grid.cell_of(a), grid.cell_of(b)
                base = dict(pair=i, criterion=crit, n_cells=n, start_x=a[0], start_y=a[1], goal_x=b[0], goal_y=b[1],
                            start_cell=grid.code(ca), goal_cell=grid.code(cb))

                def add(method: str, traj, time_s: float, status: str = "ok", iterations=None, seed=None,
                        solver_time_s=None, extra: dict | None = None) -> None:
                    row = {**base, "method": method, "seed": seed, "status": status, "iterations": iterations,
                           "time_s": time_s, "solver_time_s": solver_time_s}
                    if traj is not None:
                        row.update(trajectory_row(traj, arm, spec))
                        row.update(_end_offsets(arm, traj, a, b))
                    row.update(extra or {})
                    rows.append(row)

                warm_traj = None
                for preset, planner in planners.items():
                    for recon, smooth in (("paper", False), ("smoothed", True)):
                        ans = planner.query(a, b, smooth=smooth)
                        lat = _median_latency(lambda: planner.query(a, b, smooth=smooth))
                        add(f"tree-{recon}/{preset}", ans.trajectory, lat,
                            extra={"scale": ans.stored.get("scale") if isinstance(ans.stored, dict) else None})
                        if smooth and (preset == "default" or warm_traj is None):
                            warm_traj = ans.trajectory
                qs, qg = warm_traj.start, warm_traj.end
                for preset in settings.presets:
                    variants = [(f"ga/{preset}", ga_settings_for(preset, settings.generations))]
                    if preset == "default":
                        variants.append(("ga-nopolish/default",
                                         dataclasses.replace(ga_settings_for(preset, settings.generations), polish=False)))
                    for method, gs in variants:
                        for s in range(settings.ga_seeds):
                            res = ga.solve(qs, qg, crit, gs, seed=s, arm=arm, configurations=True)
                            pol = getattr(res, "polish", None)
                            add(method, res.trajectory, res.wall_time, seed=s,
                                status=(pol.status if pol is not None else "ok"),
                                iterations=(pol.iterations if pol is not None else None))
                for method, solve in (
                    ("collocation-cold", lambda: colloc[crit].solve(qs, qg)),
                    ("collocation-warm", lambda: colloc[crit].solve(qs, qg, warm_start=warm_traj)),
                    ("collocation-best", lambda: colloc[crit].solve_best(qs, qg, warm_starts=(warm_traj,))),
                ):
                    r = solve()
                    add(method, r.trajectory if r.trajectory is not None else None, r.total_solve_time,
                        status=r.status, iterations=r.iterations, solver_time_s=r.solver_time,
                        extra={"success": r.success, "objective": r.objective})
                for method, path in (("retime-tree", warm_traj), ("retime-line", straight_line(qs, qg))):
                    r = retime(path, arm)
                    add(method, r.trajectory if r.trajectory is not None else None, r.solve_time, status=r.status,
                        solver_time_s=r.solver_time, extra={"success": r.success})
                done += 1
                if bar:
                    bar(done, n_tasks)
    table = pd.DataFrame(rows)
    summary = summarise(table)
    table.to_csv(out_dir / "compare.csv", index=False)
    summary.to_csv(out_dir / "compare_summary.csv", index=False)
    from .summary import compare_summary_md

    (out_dir / "summary.md").write_text(compare_summary_md(summary, settings))
    write_manifest(out_dir, "compare", settings_dict(settings), started)
    return {"compare": table, "compare_summary": summary}


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    """Medians, spreads, gaps to the collocation optimum, feasibility rates and speed ratios per method."""
    t = table.copy()
    t["value"] = np.where(t["criterion"] == "time", t["T"], t["E_a_dense"])
    # the reference: converged collocation answers within 1 % of the limits on the dense check (the
    # transcription checks torques at 6 points per interval and can exceed by up to ~0.8 % between them)
    peak = t[["peak_ratio1", "peak_ratio2"]].max(axis=1)
    coll = t[t["method"].str.startswith("collocation") & (t["status"] == "Solve_Succeeded")
             & (peak <= 1.0 + REFERENCE_PEAK_TOL)]
    best = coll.groupby(["criterion", "n_cells", "pair"])["value"].min().rename("best")
    t = t.join(best, on=["criterion", "n_cells", "pair"])
    t["gap"] = t["value"] / t["best"] - 1.0
    ref = t[t["method"] == "tree-smoothed/default"].groupby(["criterion", "n_cells"])["time_s"].median().rename("tree_time")
    g = t.groupby(["criterion", "n_cells", "method"], sort=False)
    out = g.agg(rows=("f", "size"), f_median=("f", "median"),
                f_q25=("f", lambda s: s.quantile(0.25)), f_q75=("f", lambda s: s.quantile(0.75)),
                T_median=("T", "median"), E_a_median=("E_a_dense", "median"),
                gap_median=("gap", "median"), gap_max=("gap", "max"),
                feasible_rate=("feasible", lambda s: float(s.fillna(False).astype(bool).mean())),
                time_median_s=("time_s", "median")).reset_index()
    out = out.join(ref, on=["criterion", "n_cells"])
    out["time_ratio_to_tree"] = out["time_median_s"] / out["tree_time"]
    return out.drop(columns=["tree_time"])
