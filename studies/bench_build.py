"""Benchmark of the whole offline build: one full grid built for real, timed, not projected.

The issue's target is the full 256-cell build (every ordered pair of the 224 reachable cells,
49,952 pairs) in at most 2 minutes with the paper's plain GA on this 2-core machine. This builds
it with the paper's GA (``GASettings.paper()``, the default 300 generations) and
``BuildSettings(scale_answers=False)`` — what ``r2opt build --cells 256 --criterion time --plain``
builds — on local processes (one per usable core), and writes ``build_full.csv``: wall time, CPU
time (this process and its workers), pairs per second, peak resident memory of this process and of
the largest worker, the store's node count and feasibility rates. ``quick`` builds 16 cells at 20
generations instead (seconds).

The defaults (dense term + polish) are measured on a slice and projected by
:mod:`studies.bench_store`: a full default build takes half an hour (the polish).
"""

from __future__ import annotations

import dataclasses
import os
import resource
import time
from pathlib import Path

import pandas as pd

__all__ = ["run", "measure_build"]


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
        "ga_settings": repr(dataclasses.asdict(ga_settings)),
        "build_settings": repr(build_settings.to_dict()),
    }


def run(out_dir: Path, quick: bool = False, progress=None) -> pd.DataFrame:
    """Build the full plain store (module docstring); ``quick``: 16 cells, 20 generations."""
    from ga import GASettings

    from store import BuildSettings

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    n_cells = 16 if quick else 256
    ga = GASettings.paper(generations=20) if quick else GASettings.paper()
    workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    row = measure_build(n_cells, "time", ga, BuildSettings(scale_answers=False), workers)
    if progress is not None:
        progress(1, 1)
    pd.DataFrame([row]).to_csv(out_dir / "build_full.csv", index=False)
    metrics = ("pairs", "wall_s", "cpu_s", "pairs_per_s", "peak_rss_mb_main", "peak_rss_mb_worker",
               "smooth_feasible_rate")  # fmt: skip
    return pd.DataFrame([{"table": "full build", "n_cells": n_cells, "variant": "plain GA (paper), full grid",
                          "metric": m, "value": float(row[m])} for m in metrics])  # fmt: skip
