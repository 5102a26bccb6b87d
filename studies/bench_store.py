"""Benchmark of the tree store: query latency per n_C, build throughput, sizes and pruning.

``run(out_dir, quick)`` writes

* ``store_latency.csv`` — one query through the Python API (``Planner.query`` by points, random
  reachable points, timed one by one with ``perf_counter_ns``): median and p99 [µs] per n_C, for
  the flat layout (per-pair answers derived from the tries) and the trie walk, smoothed and hold;
* ``store_sizes.csv``   — nodes, leaves, bytes in memory and on disk for the largest grid, for the
  unpruned tries, the paper's rule alone and each reduction added (module :mod:`store.trie`);
* ``store_build.csv``   — build wall time, pairs per second and peak memory of every build the
  benchmark made, with the GA settings used, and the projected time of the whole grid;

with ``R2OPT_BENCH_DASK=1``, ``store_dask.csv`` (:func:`dask_scaling`: a 1024-cell slice on a
local Dask cluster of 1 and 2 workers, and the projected full build on N workers);

and returns all rows as one long DataFrame (``table``, ``n_cells``, ``variant``, ``metric``,
``value``). The stores for the latency rows are built with reduced GA settings (few generations,
no polish) and a 5 ms dense-check step: the tree shapes, not the answers' quality, decide latency
and size. The build
throughput at the project's default settings is measured on a slice (every start cell, a few goal
cells) and projected to the whole grid.
"""

from __future__ import annotations

import dataclasses
import os
import resource
import time
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["run"]


def _peak_rss_mb() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    kids = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return max(own, kids) / 1024.0


def _random_points(rng: np.random.Generator, k: int, reach: float) -> np.ndarray:
    r = reach * 0.999 * np.sqrt(rng.random(k))
    a = rng.uniform(-np.pi, np.pi, k)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def _latency(planner, starts: np.ndarray, goals: np.ndarray, method: str) -> np.ndarray:
    q = planner.query
    pts = list(zip(map(tuple, starts.tolist()), map(tuple, goals.tolist())))
    for a, b in pts[:50]:  # warm up (compilation, caches)
        q(a, b, method)
    out = np.empty(len(pts))
    clock = time.perf_counter_ns
    for i, (a, b) in enumerate(pts):
        t0 = clock()
        q(a, b, method)
        out[i] = clock() - t0
    return out / 1e3


def _build(n_cells, criterion, settings, goals=None, workers=None, build=None):
    from store import BuildSettings, build_store

    t0 = time.perf_counter()
    st = build_store(n_cells, criterion, settings, seed=0, goals=goals, workers=workers,
                     settings=build or BuildSettings())  # fmt: skip
    return st, time.perf_counter() - t0


def run(out_dir: Path, quick: bool = False, progress=None) -> pd.DataFrame:
    """Run the benchmark (module docstring); ``quick`` keeps it under ~30 s."""
    from ga import GASettings
    from store import BuildSettings, Reductions, Store

    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    grids = (4, 16, 64) if quick else (4, 16, 64, 256)
    fast = GASettings.default(generations=5 if quick else 20, population=20 if quick else 50, polish=False)
    n_queries = 2000 if quick else 20000
    workers = os.cpu_count() or 1
    rows: list[dict] = []
    build_rows: list[dict] = []
    steps = len(grids) + 2
    done = 0

    def tick():
        nonlocal done
        done += 1
        if progress is not None:
            progress(done, steps)

    stores = {}
    for n in grids:
        st, wall = _build(n, "time", fast, workers=workers, build=BuildSettings(dense_dt=5e-3))
        stores[n] = st
        moving = int((st.table["start"] != st.table["goal"]).sum())
        build_rows.append({
            "n_cells": n, "variant": "reduced GA (latency stores)", "pairs": moving, "wall_s": wall,
            "pairs_per_s": moving / wall, "peak_rss_mb": _peak_rss_mb(), "workers": workers,
            "ga_settings": repr(dataclasses.asdict(fast)) + " dense_dt=5ms", "projected_full_s": wall,
        })  # fmt: skip
        rng = np.random.default_rng(n)
        starts = _random_points(rng, n_queries, st.grid.arm.reach)
        goals = _random_points(rng, n_queries, st.grid.arm.reach)
        for layout in ("flat", "trie"):
            pl = st.planner(layout)
            for method in ("smoothed", "paper"):
                lat = _latency(pl, starts, goals, method)
                variant = f"{layout} {method}"
                for metric, value in (
                    ("median_us", np.median(lat)),
                    ("p99_us", np.percentile(lat, 99)),
                    ("mean_us", lat.mean()),
                ):
                    rows.append({"table": "latency", "n_cells": n, "variant": variant, "metric": metric,
                                 "value": float(value)})  # fmt: skip
        tick()

    # sizes and reductions of the largest grid
    big = grids[-1]
    st = stores[big]
    file_bytes = len(st.to_bytes())
    size_rows = []
    variants = [
        ("unpruned, paper key order", Reductions.none("concat")),
        ("paper rule (merge), paper order", Reductions.paper("concat")),
        ("merge, morton4 order", Reductions.paper("morton4")),
        ("merge + absorb, morton4", Reductions("morton4", True, True, False)),
        ("merge + absorb + share, paper order", Reductions("concat", True, True, True)),
        ("merge + absorb + share, morton4 (default)", Reductions()),
    ]
    base_nodes = None
    for name, red in variants:
        other = st if red == st.tries.reductions else st.with_reductions(red)
        s = other.tries.stats
        base_nodes = base_nodes or s["nodes"]
        tmp = Store(other.grid, other.meta, other.table, other.tries)
        size_rows.append({
            "n_cells": big, "variant": name, "nodes": s["nodes"], "leaves": s["leaves"],
            "internal": s["internal"], "trie_bytes": other.tries.nbytes, "file_bytes": len(tmp.to_bytes()),
            "reduction_vs_unpruned": base_nodes / s["nodes"],
        })  # fmt: skip
    tick()
    for r in size_rows:
        for metric in ("nodes", "leaves", "trie_bytes", "file_bytes", "reduction_vs_unpruned"):
            rows.append({"table": "sizes", "n_cells": big, "variant": r["variant"], "metric": metric,
                         "value": float(r[metric])})  # fmt: skip
    rows.append({"table": "sizes", "n_cells": big, "variant": "store file (default)", "metric": "file_bytes",
                 "value": float(file_bytes)})  # fmt: skip

    # build throughput at the default settings: a slice, projected to the whole grid
    slice_n = 64 if quick else 256
    from store import Grid

    g = Grid(slice_n)
    n_goals = 1 if quick else 4
    goal_cells = g.cells[:: max(1, len(g.cells) // n_goals)][:n_goals].tolist()
    try:
        import ga.polish  # noqa: F401

        default = ("default GA (dense term + polish)", GASettings.default())
    except ImportError:  # the polish is optional: measure the dense term alone and say so
        default = ("default GA without polish (ga.polish missing)", GASettings.default(polish=False))
    for label, settings in (default, ("plain GA (paper)", GASettings.paper())):
        if quick:
            settings = dataclasses.replace(settings, generations=10)
        sl, wall = _build(slice_n, "time", settings, goals=goal_cells, workers=workers)
        moving = int((sl.table["start"] != sl.table["goal"]).sum())
        total = len(g.cells) * (len(g.cells) - 1)
        build_rows.append({
            "n_cells": slice_n, "variant": f"{label}, slice of {len(goal_cells)} goals", "pairs": moving,
            "wall_s": wall, "pairs_per_s": moving / wall, "peak_rss_mb": _peak_rss_mb(), "workers": workers,
            "ga_settings": repr(dataclasses.asdict(settings)), "projected_full_s": total / (moving / wall),
            "ga_feasible_rate": float(sl.table["feasible"][sl.table["start"] != sl.table["goal"]].mean()),
            "smooth_feasible_rate": float(sl.table["smooth_feasible"][sl.table["start"] != sl.table["goal"]].mean()),
            # tree answers' duration with the per-interval factors over that with the uniform one
            "retimed_duration_ratio": float(sl.info()["median_retimed_duration_ratio"]),
        })  # fmt: skip
    tick()
    for r in build_rows:
        for metric in (
            "pairs",
            "wall_s",
            "pairs_per_s",
            "peak_rss_mb",
            "projected_full_s",
            "ga_feasible_rate",
            "smooth_feasible_rate",
            "retimed_duration_ratio",
        ):
            if metric in r:
                rows.append({"table": "build", "n_cells": r["n_cells"], "variant": r["variant"], "metric": metric,
                             "value": float(r[metric])})  # fmt: skip

    df = pd.DataFrame(rows)
    lat = df[df.table == "latency"].pivot_table(index=["n_cells", "variant"], columns="metric", values="value")
    lat.reset_index().to_csv(out_dir / "store_latency.csv", index=False)
    pd.DataFrame(size_rows).to_csv(out_dir / "store_sizes.csv", index=False)
    pd.DataFrame(build_rows).to_csv(out_dir / "store_build.csv", index=False)
    if os.environ.get("R2OPT_BENCH_DASK") and not quick:  # opt-in: about a minute more
        dk = dask_scaling(out_dir)
        for _, r in dk.iterrows():
            df.loc[len(df)] = {"table": "dask", "n_cells": int(r["n_cells"]), "variant": f"{int(r['workers'])} workers",
                               "metric": "pairs_per_s", "value": float(r["pairs_per_s"])}  # fmt: skip
    df.to_csv(out_dir / "store_bench.csv", index=False)
    return df


def dask_scaling(out_dir: Path, n_cells: int = 1024, n_goals: int = 2, workers=(1, 2), settings=None) -> pd.DataFrame:
    """Build time and pairs/s of a slice of an n_C-cell build on a local Dask cluster of 1 and 2
    workers (one thread each), and the projected time of the whole grid on N such workers.

    Writes ``store_dask.csv``. The slice is every start cell with ``n_goals`` goal cells (the
    build's batches are per start cell, so every worker gets whole batches); the projection
    assumes the pairs/s of the 2-worker run scale linearly with the worker count.
    """
    from distributed import Client, LocalCluster

    from ga import GASettings
    from store import Grid, build_store

    settings = settings or GASettings.paper()
    g = Grid(n_cells)
    goals = g.cells[:: max(1, len(g.cells) // n_goals)][:n_goals].tolist()
    total = len(g.cells) * (len(g.cells) - 1)
    rows = []
    for nw in workers:
        with LocalCluster(n_workers=nw, threads_per_worker=1, processes=True, host="127.0.0.1",
                          dashboard_address=None) as cluster, Client(cluster) as client:  # fmt: skip
            client.run(lambda: None)  # workers up before the clock starts
            t0 = time.perf_counter()
            st = build_store(n_cells, "time", settings, seed=0, goals=goals, scheduler=cluster.scheduler_address)
            wall = time.perf_counter() - t0
        pairs = int((st.table["start"] != st.table["goal"]).sum())
        rate = pairs / wall
        rows.append({"n_cells": n_cells, "workers": nw, "slice_pairs": pairs, "wall_s": wall, "pairs_per_s": rate,
                     "projected_full_s_on_these_workers": total / rate,
                     "ga_settings": repr(dataclasses.asdict(settings))})  # fmt: skip
    df = pd.DataFrame(rows)
    if len(df) >= 2:
        per_worker = df["pairs_per_s"].iloc[-1] / df["workers"].iloc[-1]
        df["speedup_vs_1_worker"] = df["pairs_per_s"] / df["pairs_per_s"].iloc[0]
        for n in (8, 32, 128):
            df[f"projected_full_s_on_{n}_workers"] = total / (per_worker * n)
    Path(out_dir).mkdir(parents=True, exist_ok=True)
    df.to_csv(Path(out_dir) / "store_dask.csv", index=False)
    return df


def measure(store, n_queries: int = 20000, n_checked: int = 400, seed: int = 0) -> dict:
    """Latency (both layouts, both reconstructions), dense feasibility of random answers and the
    node counts of every reduction, for one store (the figures of docs/store.md)."""
    from r2opt import dense_figures
    from store import Reductions

    rng = np.random.default_rng(seed)
    reach = store.grid.arm.reach
    starts, goals = _random_points(rng, n_queries, reach), _random_points(rng, n_queries, reach)
    out: dict = {"n_cells": store.grid.n_cells, "pairs": store.n_pairs, "file_bytes": len(store.to_bytes())}
    for layout in ("flat", "trie"):
        pl = store.planner(layout)
        for method in ("smoothed", "paper"):
            lat = _latency(pl, starts, goals, method)
            key = f"{layout}_{method}"
            out[f"{key}_median_us"] = float(np.median(lat))
            out[f"{key}_p99_us"] = float(np.percentile(lat, 99))
    pl = store.planner()
    ok = sum(dense_figures(pl.query(a, b, "smoothed").trajectory, store.grid.arm).feasible
             for a, b in zip(starts[:n_checked].tolist(), goals[:n_checked].tolist()))  # fmt: skip
    out["random_answers_feasible_1ms"] = ok / n_checked
    t = store.table
    mv = t["start"] != t["goal"]
    out["smooth_feasible_rate"] = float(t["smooth_feasible"][mv].mean())
    out["ga_feasible_rate"] = float(t["feasible"][mv].mean())
    out["scale_p10_p50_p90_p99"] = np.percentile(t["scale"][mv], [10, 50, 90, 99]).round(3).tolist()
    for name, red in (
        ("unpruned_concat", Reductions.none("concat")),
        ("paper_concat", Reductions.paper("concat")),
        ("merge_absorb_morton4", Reductions("morton4", True, True, False)),
        ("all_concat", Reductions("concat", True, True, True)),
    ):
        s = store.with_reductions(red).tries.stats
        out[f"nodes_{name}"] = s["nodes"]
    out["nodes_default"] = store.tries.stats["nodes"]
    out["reduction_vs_unpruned"] = out["nodes_unpruned_concat"] / out["nodes_default"]
    out["trie_bytes_default"] = store.tries.nbytes
    return out


def reconstruction_variants(store, n_pairs: int = 300, seed: int = 0) -> dict:
    """Median time-scaling factor each smoothed-reconstruction variant would need, on random pairs.

    Variants: the GA's own answer; a knot per visited cell through the clamped spline (with and
    without four [1, 2, 1]/4 passes); the cell curve resampled at 9 and 5 knots (spline); at 9
    knots through the shape-preserving Hermite curve.
    """
    from r2opt import Trajectory, string_trajectory
    from r2opt.dense_fast import min_time_scale
    from store.reconstruct import SCALE_MARGIN, path_configs, pchip_curve, smooth_knots

    g = store.grid
    t = store.table
    paths = store.paths()
    rows = np.random.default_rng(seed).choice(np.flatnonzero(t["start"] != t["goal"]), n_pairs, replace=False)
    res: dict[str, list[float]] = {}

    def add(name, traj):
        res.setdefault(name, []).append(min_time_scale(traj, g.arm, 1e-3, SCALE_MARGIN)[0])

    for r in rows.tolist():
        p = paths[r]
        add("ga_answer", string_trajectory(t["x"][r], g.configs[p.cells[0], 0], g.configs[p.cells[-1], 0]))
        counts = p.counts
        start = np.concatenate([[0], np.cumsum(counts)[:-1]])
        tk = (start + 0.5 * (counts - 1)) * store.sample_period
        tk[0], tk[-1] = 0.0, (counts.sum() - 1) * store.sample_period
        qk = path_configs(p, g.configs)
        add("knot_per_cell_spline", Trajectory.from_samples(tk, qk))
        q4 = qk.copy()
        for _ in range(4):
            if len(q4) > 2:
                q4[1:-1] = 0.25 * q4[:-2] + 0.5 * q4[1:-1] + 0.25 * q4[2:]
        add("knot_per_cell_spline_4_passes", Trajectory.from_samples(tk, q4))
        for k in (9, 5):
            add(
                f"resampled_{k}_spline",
                Trajectory.from_samples(*smooth_knots(p, g.configs, store.sample_period, 1.0, k)),
            )
        add("resampled_9_hermite", pchip_curve(*smooth_knots(p, g.configs, store.sample_period, 1.0, 9), "h"))
    return {f"median_scale_{k}": float(np.median(v)) for k, v in res.items()}


if __name__ == "__main__":  # python -m studies.bench_store STORE.npz [--variants]: one store's figures as JSON
    import json
    import sys

    from store import Store

    st = Store.load(sys.argv[1])
    print(json.dumps(reconstruction_variants(st) if "--variants" in sys.argv else measure(st), indent=1))
