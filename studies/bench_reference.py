"""Benchmark of the reference optimum: verification cost, and how good the default multistart is.

On random point pairs (uniform on the reachable annulus, seeded) and for each criterion, every pair
gets, all on the same machine in the same run:

* ``single`` — one cold collocation solve (40 intervals, the joint line over 2 s) without
  verification: its dense feasibility and wall time, the figures of an unverified solve;
* ``verified`` — the same solve verified (:mod:`baselines.verify`): checks and wall time;
* ``wide`` — the wide multistart (:meth:`baselines.ReferenceSettings.wide`, 25 starts) on the
  coarse NLP: its best verified objective, and which starts come within 0.1 % of it;
* ``default`` — the default start set's best, read from the same solves (a start's solve is the
  same deterministic solve in both sets), and :func:`baselines.reference` as a user calls it (those
  starts, then the fine polish): its objective, dense feasibility, quadrature gap (energy) and
  wall time.

It writes ``reference_pairs.csv`` (a row per pair and criterion), ``reference_starts.csv`` (a row per
start) and ``reference_summary.csv``; :func:`summarise` states the targets' figures: the share of
pairs where the default set's coarse best is within 0.5 % of the wide best, the share of verified
references, and the median wall times.
"""

from __future__ import annotations

import logging
import math
import pathlib
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from baselines import CollocationSettings, ReferenceSettings, reference, shared_collocation
from r2opt import Arm, inverse

from .parallel import map_jobs
from .points import random_points

__all__ = ["random_points", "run", "summarise", "pair_rows", "DEFAULT_PAIRS"]

log = logging.getLogger(__name__)

#: pairs per criterion at the default setting, and in the quick one
DEFAULT_PAIRS = {"time": 100, "energy": 100}
QUICK_PAIRS = {"time": 3, "energy": 0}
#: the default start set's miss threshold, and the "finds the best" threshold of a start
MISS_TOL = 5e-3
FINDS_TOL = 1e-3


def pair_rows(arm: Arm, criterion: str, a: np.ndarray, b: np.ndarray, pair: int) -> tuple[dict, list[dict]]:
    """The pair row and start rows of one pair (module docstring)."""
    qa, qb = inverse(arm, a), inverse(arm, b)
    colloc = shared_collocation(arm, criterion, CollocationSettings())
    single = colloc.solve(qa, qb, verify=False)
    verified = colloc.solve(qa, qb)
    wide = reference(qa, qb, criterion, arm, ReferenceSettings.wide(fine=None), configurations=True)
    default = ReferenceSettings()
    names = set().union(*default.start_names())
    ok = {s.name: s.objective for s in wide.starts if s.success}
    wide_best = min(ok.values()) if ok else math.nan
    sub = {n: v for n, v in ok.items() if n in names}
    sub_best = min(sub.values()) if sub else math.nan
    best_name = min(sub, key=sub.get) if sub else ""
    # the default reference as a user calls it (its starts repeat solves of the wide set, bit for bit)
    t0 = time.perf_counter()
    ref = reference(qa, qb, criterion, arm, default, configurations=True)
    ref_time = time.perf_counter() - t0
    rf = ref.result.figures if ref is not None and ref.result.figures is not None else None
    row = {
        "criterion": criterion,
        "pair": pair,
        "ax": a[0],
        "ay": a[1],
        "bx": b[0],
        "by": b[1],
        "single_objective": single.objective,
        "single_status": single.status,
        "single_dense_feasible": single.dense_feasible,
        "single_peak_ratio": single.figures.peak_ratio if single.figures else math.nan,
        "single_time": single.solve_time,
        "verified_objective": verified.objective,
        "verified_status": verified.status,
        "verified_ok": bool(verified.verified),
        "verified_checks": len(verified.checks),
        "verified_time": verified.solve_time,
        "wide_best": wide_best,
        "wide_verified_starts": len(ok),
        "wide_time": sum(s.solve_time for s in wide.starts),
        "default_coarse_best": sub_best,
        "default_best_start": best_name,
        "default_miss": (sub_best / wide_best - 1.0) if ok and sub else math.nan,
        "reference_objective": ref.objective if ref is not None else math.nan,
        "reference_ok": bool(ref is not None and ref.success),
        "reference_refined": bool(ref is not None and ref.refined),
        "reference_dense_feasible": bool(rf is not None and rf.feasible),
        "reference_peak_ratio": rf.peak_ratio if rf is not None else math.nan,
        "reference_quadrature_gap": (
            abs(rf.E_a - ref.result.node_energy) / rf.E_a if rf is not None and criterion == "energy" else math.nan
        ),
        "reference_time": ref_time,
    }
    starts = [
        {
            "criterion": criterion,
            "pair": pair,
            **vars(s),
            "in_default": s.name in names,
            "finds_best": bool(s.success and s.objective <= wide_best * (1 + FINDS_TOL)),
        }
        for s in wide.starts
    ]
    return row, starts


def _job(args) -> tuple[dict, list[dict]]:
    arm, criterion, a, b, pair = args
    return pair_rows(arm, criterion, a, b, pair)


def run(
    out_dir: pathlib.Path,
    quick: bool = False,
    progress: Callable[[int, int], None] | None = None,
    pairs: dict[str, int] | None = None,
    seed: int = 2026,
    workers: int | None = None,
    arm: Arm = Arm(),
) -> pd.DataFrame:
    """Run the benchmark (module docstring) and write its CSVs into ``out_dir``; the summary rows."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    counts = pairs or (QUICK_PAIRS if quick else DEFAULT_PAIRS)
    jobs = []
    for c_idx, (criterion, n) in enumerate(counts.items()):
        if n <= 0:
            continue
        pts = random_points(arm, 2 * n, seed + c_idx)
        jobs += [(arm, criterion, pts[2 * j], pts[2 * j + 1], j) for j in range(n)]
    results = map_jobs(_job, jobs, workers, progress)
    rows = pd.DataFrame([r[0] for r in results])
    starts = pd.DataFrame([s for r in results for s in r[1]])
    rows.to_csv(out_dir / "reference_pairs.csv", index=False)
    starts.to_csv(out_dir / "reference_starts.csv", index=False)
    summary = summarise(rows, starts)
    summary.to_csv(out_dir / "reference_summary.csv", index=False)
    return summary


def summarise(rows: pd.DataFrame, starts: pd.DataFrame) -> pd.DataFrame:
    """A row per criterion: the targets' figures (module docstring)."""
    out = []
    for criterion, g in rows.groupby("criterion", sort=False):
        st = starts[starts["criterion"] == criterion]
        finds = st.groupby("name", sort=False)["finds_best"].mean()
        out.append(
            {
                "method": "reference",
                "row": "summary",
                "criterion": criterion,
                "pairs": len(g),
                "single_dense_feasible_rate": float(g["single_dense_feasible"].mean()),
                "verified_rate": float(g["verified_ok"].mean()),
                "verified_checks_median": float(g["verified_checks"].median()),
                "reference_ok_rate": float(g["reference_ok"].mean()),
                "reference_dense_feasible_rate": float(g["reference_dense_feasible"].mean()),
                "default_within_0p5pct_rate": float((g["default_miss"] <= MISS_TOL).mean()),
                "default_miss_max": float(g["default_miss"].max()),
                "reference_vs_wide_coarse_median": float((g["reference_objective"] / g["wide_best"]).median()),
                "single_time_median": float(g["single_time"].median()),
                "verified_time_median": float(g["verified_time"].median()),
                "verified_over_single_time": float((g["verified_time"] / g["single_time"]).median()),
                "reference_time_median": float(g["reference_time"].median()),
                "wide_time_median": float(g["wide_time"].median()),
                "reference_quadrature_gap_max": float(g["reference_quadrature_gap"].max()),
                "best_start_rates": "; ".join(f"{k} {v:.2f}" for k, v in finds.sort_values(ascending=False).items()),
            }
        )
    return pd.DataFrame(out)
