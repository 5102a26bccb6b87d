"""``r2opt study compare``: tree answers scored against locally optimal continuous solutions.

The same ``pairs`` seeded random start/goal points (uniform on the reachable annulus) serve every
grid n_C; minimum energy runs on the first ``energy_pairs`` of them. The problem is the one a user
asks: a rest-to-rest motion between the requested points themselves (their configurations on the
elbow branch q2 ≥ 0). Every answer is scored by the one scorer with the criterion's default spec
(dense torque term); the tree reconstructions run between the cells' representative points instead,
and their rows say how far off they end (``offset_start``, ``offset_goal`` [m]; no answer, status
``same-cell``, when both points lie in one cell):

===========================  ==============================================================
method                       what
===========================  ==============================================================
tree-adapted/<preset>        the planner's answer between the points (:mod:`store.adapt`)
tree-refined/default         that answer refined (:meth:`store.Planner.refine`); ``time_s`` its wall time
tree-refined-shooting/       that answer refined with the bang-bang candidate (``refine(..., shooting=True)``,
default                      minimum time only); ``status`` the shooting's
tree-paper/<preset>          the paper's reconstruction (held cells), between representative points
tree-smoothed/<preset>       the smoothed reconstruction (time-scaled where stored), likewise
ga/<preset>                  the GA between the points, ``ga_seeds`` seeds (plain = no polish)
ga-nopolish/default          the default GA with its polish switched off
reference                    the reference optimum (:func:`baselines.reference`, the GA's answer as one
                             more start): the verified multistart, polished; every gap's reference
collocation-cold             CasADi/IPOPT direct collocation from its documented cold guess (verified)
collocation-warm             the same, warm-started from tree-adapted/default
retime-tree                  TOPP-RA along the path of tree-adapted/default
retime-line                  TOPP-RA along the straight joint line
===========================  ==============================================================

The gap of an answer is its T (minimum time) or dense E_a (minimum energy) over the reference's, on
the same pair: only a verified reference counts (dense-feasible by construction, see
:mod:`baselines.verify`); a pair whose reference could not be verified has no gap, and the summary
counts such pairs (``reference_failures``).

Each row of the table is a method of :mod:`studies.methods` in the list :func:`compare_methods`
makes from the settings; ``run_compare(..., methods=[*compare_methods(s), my_method])`` adds one.
The methods that need no store (the GA, the reference, the cold collocation, TOPP-RA along the line)
are solved once per pair, and their rows repeat on every grid; each reference is cached
(:mod:`studies.reference_cache`), so a second run of the study, or another study on the same
points, reads it instead of solving it again. The pairs run on ``workers`` processes.

Outputs: ``compare.csv`` (one row per pair, criterion, n_C, method and seed), ``compare_summary.csv``,
``summary.md``, ``manifest.json``, and (``figures``) ``compare_gap.png`` (each method's median gap against n_C)
and ``compare_query_<kind>.png`` (the answers of the first pair of the largest grid, first criterion, drawn
over each other: path, q, q̇, τ, E_a).
"""

from __future__ import annotations

import dataclasses
import logging
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import r2opt
from baselines import CollocationSettings
from store import Grid, cache_dir, cached_store, substore_goals

from .figures import gap_figure, paper_figures
from .manifest import write_manifest
from .methods import CollocationRun, CollocationSolvers, GARun, Method, Problem, ReferenceRun, RetimeRun, TreeAnswer
from .parallel import default_workers, map_jobs
from .points import random_points
from .scoring import trajectory_row
from .settings import CompareSettings, build_settings_for, ga_settings_for, settings_dict
from .stats import bootstrap_median
from .summary import compare_summary_md

__all__ = ["run_compare", "compare_methods", "method_rows", "random_pairs", "summarise"]

log = logging.getLogger(__name__)

#: the methods (name up to "/") whose answers to one query the study draws over each other
_DRAWN = ("tree-adapted", "tree-refined", "tree-smoothed", "ga", "reference", "retime-line")


def random_pairs(arm: r2opt.Arm, k: int, seed: int) -> list[tuple[np.ndarray, np.ndarray]]:
    """``k`` start/goal point pairs uniform (by area) on the reachable annulus, seeded; the same for every grid.

    Pairs whose points lie within 1 mm of each other are drawn again (no motion to speak of); two
    points may share a cell of a coarse grid.
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(0xC0,)))
    out: list[tuple[np.ndarray, np.ndarray]] = []
    while len(out) < k:
        p = random_points(arm, 2, rng)
        if np.linalg.norm(p[0] - p[1]) > 1e-3:
            out.append((p[0], p[1]))
    return out


def compare_methods(settings: CompareSettings) -> list[Method]:
    """The methods of the module docstring's table, in the order of their rows.

    The collocation methods share one :class:`studies.methods.CollocationSolvers` (one NLP per
    criterion), with ``settings.collocation_intervals`` when it is given.
    """
    presets = list(dict.fromkeys(settings.presets))
    methods: list[Method] = []
    for p in presets:
        methods.append(TreeAnswer(p, "adapted"))
        if p == "default":
            methods.append(TreeAnswer(p, "adapted", refine=True))
            methods.append(TreeAnswer(p, "adapted", refine=True, shooting=True))
        methods += [TreeAnswer(p, "paper"), TreeAnswer(p, "smoothed")]
    for preset in settings.presets:
        methods.append(GARun(f"ga/{preset}", preset, settings.generations))
        if preset == "default":
            methods.append(GARun("ga-nopolish/default", preset, settings.generations, polish=False))
    csettings = (
        CollocationSettings()
        if settings.collocation_intervals is None
        else dataclasses.replace(CollocationSettings(), intervals=settings.collocation_intervals)
    )
    solvers = CollocationSolvers(csettings)
    ga_preset = "default" if "default" in settings.presets else None
    methods += [
        ReferenceRun("reference", settings.reference_settings(), ga_preset, settings.generations),
        CollocationRun("collocation-cold", "cold", solvers),
        CollocationRun("collocation-warm", "warm", solvers),
        RetimeRun("retime-tree", "warm-start"),
        RetimeRun("retime-line", "line"),
    ]
    return methods


def _end_offsets(arm: r2opt.Arm, traj: r2opt.Trajectory, a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    pa = r2opt.forward(arm, traj.start)
    pb = r2opt.forward(arm, traj.end)
    return {"offset_start": float(np.linalg.norm(pa - a)), "offset_goal": float(np.linalg.norm(pb - b))}


def method_rows(
    method: Method,
    problem: Problem,
    seeds: int = 1,
    base: dict[str, Any] | None = None,
    keep: dict[str, r2opt.Trajectory] | None = None,
) -> list[dict[str, Any]]:
    """The rows of one method on one problem: one, or one per seed ``0 … seeds − 1`` for a seeded method.

    A row is ``base``, the method's name, seed and :class:`studies.methods.Stats`, the figure
    columns of its trajectory (scored under ``problem.arm`` with the criterion's default spec) and
    its end offsets to ``problem.start``, ``problem.goal`` (when the problem has points), then the
    stats' extra columns. A method that returns no trajectory keeps its row without figures. ``keep``,
    when given, receives the trajectory of the method's first seed under its name.
    """
    spec = r2opt.FitnessSpec(criterion=problem.criterion)
    rows = []
    for seed in range(seeds) if getattr(method, "seeded", False) else (None,):
        traj, stats = method.solve(problem if seed is None else dataclasses.replace(problem, seed=seed))
        row = {
            **(base or {}),
            "method": method.name,
            "seed": seed,
            "status": stats.status,
            "iterations": stats.iterations,
            "time_s": stats.time_s,
            "solver_time_s": stats.solver_time_s,
        }
        if traj is not None:
            if keep is not None and method.name not in keep:
                keep[method.name] = traj
            row.update(trajectory_row(traj, problem.arm, spec))
            if problem.start is not None and problem.goal is not None:
                row.update(_end_offsets(problem.arm, traj, problem.start, problem.goal))
        row.update(stats.extra)
        rows.append(row)
    return rows


def _store_goals(grid: Grid, pairs: Sequence[tuple[np.ndarray, np.ndarray]]) -> list[int] | None:
    """The goal cells a study's stores hold: the sub-store of the pairs' goals, or every cell (``None``)
    when the sub-store would hold more than half of them (the full store then costs little more and is
    shared with every other study)."""
    goals = substore_goals(grid, [b for _, b in pairs])
    return None if len(goals) > grid.n_cells // 2 else goals


#: the planners a worker process has opened, by (n_C, criterion, preset, store key inputs)
_OPEN: dict[tuple, Any] = {}


def _planners(settings: CompareSettings, n: int, crit: str, goals, cache, prog=None) -> dict[str, Any]:
    """The planners of the study's presets for one grid and criterion (stores built or read from the cache)."""
    out = {}
    for preset in settings.presets:
        key = (n, crit, preset, settings.seed, settings.generations, settings.arm, None if goals is None else tuple(goals),
               None if cache is None else str(cache))  # fmt: skip
        if key not in _OPEN:
            st = cached_store(
                n,
                crit,
                ga_settings_for(preset, settings.generations),
                settings.seed,
                goals=goals,
                arm=settings.arm,
                workers=settings.workers,
                settings=build_settings_for(preset),
                directory=cache,
                progress=None if prog is None else prog(f"build n_C={n} {crit} {preset}"),
            )
            _OPEN[key] = st.planner()
        out[preset] = _OPEN[key]
    return out


def _pair_rows(job: tuple) -> tuple[dict[int, list[dict[str, Any]]], dict[str, r2opt.Trajectory]]:
    """Every method's rows on one pair and criterion, per grid; the grid-independent methods solved once.

    Returns the rows by n_C and, for the drawn pair (``keep``), the first answer of each method on
    the largest grid.
    """
    settings, methods, crit, i, a, b, goals, cache, references, keep_drawn = job
    arm = settings.arm
    qa, qb = r2opt.inverse(arm, a), r2opt.inverse(arm, b)
    pair = Problem(crit, qa, qb, arm, start=a, goal=b, references=references)
    head = dict(pair=i, criterion=crit)
    shared: dict[str, list[dict[str, Any]]] = {}
    keep: dict[str, r2opt.Trajectory] = {}
    methods = [m for m in methods if crit in getattr(m, "criteria", (crit,))]
    for method in methods:
        if not getattr(method, "per_grid", True):
            shared[method.name] = method_rows(method, pair, settings.ga_seeds, None, keep if keep_drawn else None)
    out: dict[int, list[dict[str, Any]]] = {}
    for n in settings.cells:
        grid = Grid(n, arm)
        planners = _planners(settings, n, crit, goals[n], cache)
        first = "default" if "default" in planners else next(iter(planners))
        warm = planners[first].query(a, b).trajectory
        problem = dataclasses.replace(pair, warm_start=warm, planners=planners)
        base = dict(
            **head,
            n_cells=n,
            start_x=a[0],
            start_y=a[1],
            goal_x=b[0],
            goal_y=b[1],
            start_cell=grid.code(grid.cell_of(a)),
            goal_cell=grid.code(grid.cell_of(b)),
        )
        drawn = keep if keep_drawn and n == max(settings.cells) else None
        rows: list[dict[str, Any]] = []
        for method in methods:
            if method.name in shared:
                rows += [{**base, **r} for r in shared[method.name]]
            else:
                rows += method_rows(method, problem, settings.ga_seeds, base, drawn)
        out[n] = rows
    return out, keep


def run_compare(
    settings: CompareSettings,
    out_dir: Path,
    *,
    cache: str | Path | None = None,
    progress: Callable[[str], Callable[[int, int], None] | None] | None = None,
    methods: Sequence[Method] | None = None,
) -> dict[str, pd.DataFrame]:
    """Run the compare study into ``out_dir``; returns ``compare`` and ``compare_summary`` (also written as CSV).

    ``methods`` defaults to :func:`compare_methods` of ``settings``. The same ``settings.pairs``
    random point pairs (:func:`random_pairs`) serve every grid, the first ``settings.energy_pairs``
    of them under minimum energy. Per grid and criterion, the stores of ``settings.presets`` are
    built or read from the store cache ``cache`` (:func:`store.cached_store`: the pairs' goal cells,
    or the full store when they are more than half of the grid). Per pair, the problem goes between
    the requested points' configurations (elbow branch q2 ≥ 0), with the adapted answer of the
    default preset (the first preset's without it) as its warm start. A method that needs neither
    (``per_grid = False``: the GA, the reference, the cold collocation, TOPP-RA along the line) is
    solved once per pair and its rows repeat on every grid; references are read from and written to
    the ``references/`` folder of the store cache (:mod:`studies.reference_cache`). The pairs run on
    ``settings.workers`` processes (the methods must then pickle); the rows are the same, bit for
    bit but for the wall-time columns, whatever the worker count. Every method, store and score
    uses ``settings.arm``.
    """
    started = time.time()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = settings.arm
    methods = compare_methods(settings) if methods is None else list(methods)
    prog = progress or (lambda label: None)
    pairs = random_pairs(arm, settings.pairs, settings.seed)
    goals = {n: _store_goals(Grid(n, arm), pairs) for n in settings.cells}
    for n in settings.cells:  # build (or check) every store before the pairs run
        for crit in settings.criteria:
            _planners(settings, n, crit, goals[n], cache, prog)
    references = (Path(cache) if cache is not None else cache_dir()) / "references"
    drawn = (settings.criteria[0], 0)  # the query whose answers are drawn (on the largest grid)
    jobs = [
        (settings, methods, crit, i, a, b, goals, cache, references, (crit, i) == drawn)
        for crit in settings.criteria
        for i, (a, b) in enumerate(pairs[: settings.pairs_for(crit)])
    ]
    workers = default_workers(settings.workers)
    results = map_jobs(_pair_rows, jobs, workers, prog("compare pairs"))
    rows: list[dict[str, Any]] = []
    curves: dict[str, r2opt.Trajectory] = {}
    for n in settings.cells:
        for by_grid, _ in results:
            rows += by_grid[n]
    for job, (_, keep) in zip(jobs, results, strict=True):
        if job[-1]:
            curves = keep
    table = pd.DataFrame(rows)
    summary = summarise(table)
    table.to_csv(out_dir / "compare.csv", index=False)
    summary.to_csv(out_dir / "compare_summary.csv", index=False)
    figures = []
    if settings.figures:
        figures.append(gap_figure(summary, out_dir).name)
        shown = {k: v for k, v in curves.items() if k.split("/")[0] in _DRAWN}
        title = f"compare, pair 0 of n_C={max(settings.cells)}, minimum {drawn[0]}"
        figures += [p.name for p in paper_figures(shown, arm, out_dir, "compare_query", title)]
    (out_dir / "summary.md").write_text(compare_summary_md(summary, settings))
    write_manifest(
        out_dir,
        "compare",
        settings_dict(settings),
        started,
        {"methods": [m.name for m in methods], "workers": workers},
    )
    return {"compare": table, "compare_summary": summary}


def summarise(table: pd.DataFrame) -> pd.DataFrame:
    """Medians, spreads, gaps to the reference optimum, feasibility rates and speed ratios per method.

    The gap per method, criterion and grid: its median, quartiles, 90th percentile and maximum, and the
    bootstrap 95 % interval of the median (:func:`studies.stats.bootstrap_median`, seeded);
    ``offset_goal_median`` is the median distance [m] between the requested goal and where the answers end.

    The reference of a pair is its ``reference`` row when that reference was verified (column
    ``success``); ``reference_failures`` counts, per criterion and grid, the pairs without one.
    """
    t = table.copy()
    t["value"] = np.where(t["criterion"] == "time", t["T"], t["E_a_dense"])
    keys = ["criterion", "n_cells", "pair"]
    refs = t[t["method"] == "reference"]
    ok = refs["success"].fillna(False).astype(bool) & refs["feasible"].fillna(False).astype(bool)
    best = refs[ok].groupby(keys)["value"].min().rename("best")
    t = t.join(best, on=keys)
    t["gap"] = t["value"] / t["best"] - 1.0
    failures = refs.assign(bad=~ok).groupby(["criterion", "n_cells"])["bad"].sum().rename("reference_failures")
    ref = (
        t[t["method"] == "tree-smoothed/default"]
        .groupby(["criterion", "n_cells"])["time_s"]
        .median()
        .rename("tree_time")
    )
    g = t.groupby(["criterion", "n_cells", "method"], sort=False)
    out = g.agg(
        rows=("f", "size"),
        f_median=("f", "median"),
        f_q25=("f", lambda s: s.quantile(0.25)),
        f_q75=("f", lambda s: s.quantile(0.75)),
        T_median=("T", "median"),
        E_a_median=("E_a_dense", "median"),
        gap_median=("gap", "median"),
        gap_q25=("gap", lambda s: s.quantile(0.25)),
        gap_q75=("gap", lambda s: s.quantile(0.75)),
        gap_p90=("gap", lambda s: s.quantile(0.90)),
        gap_median_ci=("gap", lambda s: bootstrap_median(s.to_numpy())),
        gap_max=("gap", "max"),
        offset_goal_median=("offset_goal", "median"),
        feasible_rate=("feasible", lambda s: float(s.fillna(False).astype(bool).mean())),
        time_median_s=("time_s", "median"),
    ).reset_index()
    out["gap_median_ci_low"] = [ci[0] for ci in out["gap_median_ci"]]
    out["gap_median_ci_high"] = [ci[1] for ci in out["gap_median_ci"]]
    out = out.drop(columns=["gap_median_ci"])
    out = out.join(ref, on=["criterion", "n_cells"]).join(failures, on=["criterion", "n_cells"])
    out["reference_failures"] = out["reference_failures"].fillna(0).astype(int)
    out["time_ratio_to_tree"] = out["time_median_s"] / out["tree_time"]
    return out.drop(columns=["tree_time"])
