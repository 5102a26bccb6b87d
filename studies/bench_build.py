"""Benchmark of the whole offline build: one full grid built for real, timed, not projected.

The build budgets are the full 256-cell build (every ordered pair of the 224 reachable cells,
49,952 pairs) in at most 2 minutes with the paper's plain GA and at most 4 minutes with the
defaults on a 2-core machine. This builds both, minimum time, on local processes (one per usable
core): the paper's GA (``GASettings.paper()``) with ``BuildSettings.plain()`` — what
``r2opt build --cells 256 --criterion time --plain`` builds — and ``GASettings.default()`` with
``BuildSettings()`` — what ``r2opt build --cells 256 --criterion time`` builds. It writes
``build_full.csv``: per build wall time, CPU time (this process and its workers), pairs per second,
peak resident memory of this process and of the largest worker, the store's node count and
feasibility rates (the stored answers dense-feasible as stored, after ``answer_scale``, and as the solver
answered them, ``answer_scale`` = 1), and the median stored T. A third build runs the defaults without the
GA's feasibility pass (``GASettings.default(tighten_rounds=0)``, :mod:`ga.polish.tighten`): what the pass costs
and gives. ``quick`` builds 16 cells with few generations instead (seconds).

What a default build costs per pair, and what fewer GA generations and each polisher give in
quality, is :func:`polish_cost` (``polish_cost.csv``): on seeded random pairs of the 256-cell
grid, the GA (dense term, no polish) at several generation counts, then the polish of its best
string by the barrier method and by IPOPT; per pair the CPU time of each and the polished f
relative to IPOPT's at the largest generation count.
"""

from __future__ import annotations

import dataclasses
import os
import resource
import time
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["run", "measure_build", "polish_cost"]


def _cpu_s() -> float:
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def measure_build(n_cells: int, criterion: str, ga_settings, build_settings, workers: int) -> dict:
    """Build one whole store and return its timings, memory and figures (one CSV row)."""
    from store import build_store

    cpu0, t0 = _cpu_s(), time.perf_counter()
    st = build_store(n_cells, criterion, ga_settings, seed=0, workers=workers, settings=build_settings)
    wall, cpu = time.perf_counter() - t0, _cpu_s() - cpu0
    moving = st.table["start"] != st.table["goal"]
    pairs = int(moving.sum())
    return {
        "n_cells": n_cells,
        "criterion": criterion,
        "pairs": pairs,
        "workers": workers,
        "wall_s": wall,
        "cpu_s": cpu,
        "pairs_per_s": pairs / wall,
        "peak_rss_mb_main": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0,
        "peak_rss_mb_worker": resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0,
        "nodes": int(st.tries.stats["nodes"]),
        "unpruned_nodes": int(st.tries.stats["unpruned_nodes"]),
        "ga_feasible_rate": float(st.table["feasible"][moving].mean()),
        "smooth_feasible_rate": float(st.table["smooth_feasible"][moving].mean()),
        "unscaled_feasible_rate": float((st.table["feasible"] & (st.table["answer_scale"] == 1.0))[moving].mean()),
        "median_T": float(np.median(st.table["T"][moving])),
        "ga_settings": repr(dataclasses.asdict(ga_settings)),
        "build_settings": repr(build_settings.to_dict()),
    }


def polish_cost(
    n_pairs: int = 48,
    generations: tuple[int, ...] = (100, 300),
    n_cells: int = 256,
    seed: int = 7,
    iteration_caps: tuple[int, ...] = (10,),
) -> pd.DataFrame:
    """Per-pair cost of the default build's two stages and the polished f per generation count and polisher.

    Each GA output is polished by both solvers in the same run: the compiled barrier method (the
    default, ``polisher = "barrier"``) and IPOPT (``"ipopt"``). ``iteration_caps``: IPOPT also run
    with its ``max_iter`` at these values after the smallest generation count (what an IPOPT
    polish held to a time budget costs in f). Every f is relative to the uncapped IPOPT polish
    after the largest generation count.
    """
    import numpy as np

    from ga import GASettings, solve_many
    from ga.barrier import BarrierSettings
    from ga.polish import PolishSettings, get_polisher
    from store import Grid

    g = Grid(n_cells)
    rng = np.random.default_rng(seed)
    pairs = [tuple(int(c) for c in rng.choice(g.cells, 2, replace=False)) for _ in range(n_pairs)]
    qs = np.array([g.configs[a, 0] for a, _ in pairs])
    qg = np.array([g.configs[b, 0] for _, b in pairs])
    rows = []
    for criterion in ("time", "energy"):
        for G in generations:
            gs = GASettings.default(polish=False, generations=G)
            seeds = [np.random.SeedSequence(0, spawn_key=p) for p in pairs]
            solve_many(qs[:1], qg[:1], criterion, gs, seeds[:1])  # compiled before the clock starts
            t0 = time.process_time()
            batch = solve_many(qs, qg, criterion, gs, seeds)
            ga_s = (time.process_time() - t0) / n_pairs
            X = np.asarray(batch.x)
            variants = [("barrier", BarrierSettings()), ("ipopt", PolishSettings())]
            if G == min(generations):
                variants += [("ipopt", PolishSettings(max_iter=cap)) for cap in iteration_caps]
            for name, settings in variants:
                pol = get_polisher(spec=gs.spec(criterion), dt_bounds=gs.dt_bounds, settings=settings)
                pol.polish(X[0], qs[0], qg[0])
                for i, (a, b) in enumerate(pairs):
                    t0 = time.process_time()
                    r = pol.polish(X[i], qs[i], qg[i])
                    rows.append({"criterion": criterion, "generations": G, "polisher": name,
                                 "max_iter": settings.max_iter, "start": a, "goal": b, "ga_cpu_ms": 1e3 * ga_s,
                                 "polish_cpu_ms": 1e3 * (time.process_time() - t0),
                                 "polish_iterations": r.iterations, "polish_status": r.status,
                                 "f_ga": r.f_before, "f_polished": r.f_after})  # fmt: skip
    df = pd.DataFrame(rows)
    top = (df.generations == max(generations)) & (df.polisher == "ipopt") & (df.max_iter == PolishSettings().max_iter)
    ref = df[top].set_index(["criterion", "start", "goal"]).f_polished
    ref_f = ref.loc[list(zip(df.criterion, df.start, df.goal))].to_numpy()
    df["f_polished_rel"] = df.f_polished / ref_f
    df["f_ga_rel"] = df.f_ga / ref_f
    return df


def run(out_dir: Path, quick: bool = False, progress=None) -> pd.DataFrame:
    """Build the full plain and default stores (module docstring); ``quick``: 16 cells, few generations."""
    from ga import GASettings
    from store import BuildSettings

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n_cells = 16 if quick else 256
    workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    builds = [  # (variant, GA settings, build settings): the plain GA, then the defaults
        ("plain GA (paper), full grid", GASettings.paper(generations=20) if quick else GASettings.paper(),
         BuildSettings.plain()),
        ("defaults (dense term, barrier polish), full grid",
         GASettings.default(generations=10) if quick else GASettings.default(), BuildSettings()),
        ("defaults without the feasibility pass (tighten_rounds=0), full grid",
         GASettings.default(generations=10, tighten_rounds=0) if quick else GASettings.default(tighten_rounds=0),
         BuildSettings()),
    ]  # fmt: skip
    rows, out = [], []
    metrics = ("pairs", "wall_s", "cpu_s", "pairs_per_s", "peak_rss_mb_main", "peak_rss_mb_worker",
               "ga_feasible_rate", "smooth_feasible_rate", "unscaled_feasible_rate", "median_T")  # fmt: skip
    for k, (variant, ga, bs) in enumerate(builds):
        row = {"variant": variant, **measure_build(n_cells, "time", ga, bs, workers)}
        rows.append(row)
        out += [{"table": "full build", "n_cells": n_cells, "variant": variant, "metric": m, "value": float(row[m])}
                for m in metrics]  # fmt: skip
        if progress is not None:
            progress(k + 1, len(builds) + 1)
    pd.DataFrame(rows).to_csv(out_dir / "build_full.csv", index=False)
    cost = polish_cost(n_pairs=4, generations=(5, 10), n_cells=16, iteration_caps=(5,)) if quick else polish_cost()
    cost.to_csv(out_dir / "polish_cost.csv", index=False)
    if progress is not None:
        progress(len(builds) + 1, len(builds) + 1)
    summary = (
        cost.groupby(["criterion", "generations", "polisher", "max_iter"])
        .agg(
            ga_cpu_ms=("ga_cpu_ms", "median"),
            polish_cpu_ms=("polish_cpu_ms", "median"),
            polish_cpu_ms_mean=("polish_cpu_ms", "mean"),
            f_ga_rel=("f_ga_rel", "median"),
            polish_iterations=("polish_iterations", "median"),
            f_polished_rel=("f_polished_rel", "median"),
            f_polished_rel_p90=("f_polished_rel", lambda v: float(v.quantile(0.9))),
            worse_than_ref=("f_polished_rel", lambda v: float((v > 1 + 1e-6).mean())),
        )
        .reset_index()
    )
    summary.to_csv(out_dir / "polish_cost_summary.csv", index=False)
    for _, r in summary.iterrows():
        for m in (
            "ga_cpu_ms",
            "polish_cpu_ms",
            "polish_cpu_ms_mean",
            "polish_iterations",
            "f_polished_rel",
            "worse_than_ref",
        ):
            out.append({"table": "default build cost per pair", "n_cells": 16 if quick else 256,
                        "variant": f"{r['criterion']}, {int(r['generations'])} generations, {r['polisher']} polish, "
                                   f"max_iter {int(r['max_iter'])}",
                        "metric": m,
                        "value": float(r[m])})  # fmt: skip
    return pd.DataFrame(out)
