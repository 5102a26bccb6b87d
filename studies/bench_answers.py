"""Benchmark of the planner's adapted answers: exact ends, dense feasibility, gap to the optimum, latency.

For each grid n_C (full stores of the default preset, built once into the store cache) and criterion,
on random query points (uniform on the reachable annulus, seeded; not cell representative points):

* every query: the adapted answer (:meth:`store.Planner.query`), checked on the 1 ms dense grid
  (feasibility, peak ratios, joint range) and its end configurations against the points' inverse
  kinematics;
* latency, all in the same run, in three passes that each time every variant's queries in one block, the
  variants in turn (the fastest pass counts per call): the adapted answer with the points as
  tuples and as numpy arrays, the adapted answer of the points' own pair only
  (``AnswerSettings(neighbours=0)``) and that answer timed uniformly (``segments=0``: no timing along the path,
  the fastest adapted answer), the smoothed and the paper's tree reconstructions (tuples), and
  sampling an answer at one instant from Python (one answer at 20 successive instants, as a control loop
  samples it, for 50 answers) and at 10,000 instants in one call;
* on the first ``reference_pairs`` queries: :func:`baselines.reference` between the same points,
  the refined answer (:meth:`store.Planner.refine`, its wall time), and one barrier polish of the
  stored GA string of the answer's seed pair (the cost the refinement is compared with; none where
  the seed is a cell's pair with itself, which holds no string); the gap of the
  adapted answer, of the own pair's adapted answers and of the refined answer to the reference (T,
  or dense E_a), with bootstrap 95 % intervals of the medians in the summary; under minimum time also the
  answer refined with shooting (``refine(..., shooting=True)``, :mod:`store.bang_bang`): its gap, wall time (and
  its ratio to the one polish), status and which motion it kept;
* every query again on the other branch settings (both ends elbow-down, an elbow-up start and an elbow-down goal,
  and the converse): dense feasibility, exact ends, and whether the answer is the mirror image of an elbow-up one
  (``AnswerSettings.mirror``) or a mixed store's answer reversed in time; for the criteria of ``branch_stores`` the
  same queries also answered by a planner with an elbow-down and a mixed store beside the elbow-up one
  (``Planner(store, elbow_down=..., mixed=...)``, the stores built with ``BuildSettings(branch=-1)`` and
  ``branch=(1, -1)``), their latency included; on the first ``elbow_down_pairs`` queries the gap of the elbow-down
  answers and of the elbow-up-start, elbow-down-goal answers to :func:`baselines.reference` between the same
  configurations, the elbow-down ones split by whether the elbow-up store's answer is a mirror image.

Writes ``answers_queries.csv``, ``answers_latency.csv``, ``answers_gaps.csv`` and
``answers_summary.csv``; :func:`run` returns the summary.
"""

from __future__ import annotations

import dataclasses
import logging
import pathlib
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from baselines import reference
from r2opt import Arm, dense_figures_fast, inverse
from store import AnswerSettings, cached_store

from .parallel import default_workers, map_jobs
from .points import random_points
from .settings import build_settings_for, ga_settings_for
from .stats import bootstrap_median

__all__ = ["run", "summarise"]

log = logging.getLogger(__name__)

#: (grids, criteria, queries, reference pairs per criterion) at the default setting and the quick one
DEFAULT = {
    "cells": (64, 256),
    "criteria": ("time", "energy"),
    "queries": 1000,
    "reference_pairs": {"time": 30, "energy": 15},
    "elbow_down_pairs": {"time": 30},
    "branch_stores": ("time",),
}
QUICK = {
    "cells": (16,),
    "criteria": ("time",),
    "queries": 40,
    "reference_pairs": {"time": 2, "energy": 0},
    "elbow_down_pairs": {"time": 1},
    "branch_stores": ("time",),
    "generations": 20,
}
#: the store seed of the benchmark's stores
STORE_SEED = 0


def _latencies(calls: dict, repeats: int = 3) -> dict[str, np.ndarray]:
    """Per-call wall times [µs] of each ``fn(*a)`` over its ``args`` (``calls``: name → (fn, args)), the fastest of
    ``repeats`` passes per call. Each pass times every name's calls in one block, the names in turn (their order
    rotated from pass to pass), so each name's passes spread over the whole run: a change of the machine's speed
    falls on every name alike, while a block's calls run as a user's repeated calls of one method do."""
    for fn, args in calls.values():
        for a in args[:50]:  # compilation and caches
            fn(*a)
    clock = time.perf_counter_ns
    best = {name: np.full(len(args), np.inf) for name, (_, args) in calls.items()}
    names = list(calls)
    for p in range(repeats):
        for name in names[p % len(names) :] + names[: p % len(names)]:
            fn, args = calls[name]
            b = best[name]
            for i, a in enumerate(args):
                t0 = clock()
                fn(*a)
                b[i] = min(b[i], clock() - t0)
    return {name: b / 1e3 for name, b in best.items()}


def _objective(planner, a, b, criterion: str, arm: Arm) -> float:
    """T or dense E_a of ``planner``'s adapted answer a → b, NaN where it is not dense-feasible."""
    f = dense_figures_fast(planner.query(tuple(a), tuple(b)).trajectory, arm)
    return (f.T if criterion == "time" else f.E_a) if f.feasible else float("nan")


#: the branch variants of every query: (name, both ends' branches, answered with the elbow-down and mixed stores);
#: the reference pairs of the names in _BRANCH_REFERENCES are solved on the first ``elbow_down_pairs`` queries
_BRANCH_VARIANTS = (
    ("down", (-1, -1), False),
    ("mixed", (1, -1), False),
    ("mixed_rev", (-1, 1), False),
    ("down_store", (-1, -1), True),
    ("mixed_store", (1, -1), True),
    ("mixed_store_rev", (-1, 1), True),
)
_BRANCH_LABELS = {
    "down": "both ends elbow-down",
    "mixed": "start elbow-up, goal elbow-down",
    "mixed_rev": "start elbow-down, goal elbow-up",
    "down_store": "both ends elbow-down, elbow-down store",
    "mixed_store": "start elbow-up, goal elbow-down, mixed store",
    "mixed_store_rev": "start elbow-down, goal elbow-up, mixed store",
}
#: reference branches → the variants compared with them
_BRANCH_REFERENCES = {"down": ("down", "down_store"), "mixed": ("mixed", "mixed_store")}


def _reference_job(job: tuple) -> dict:
    arm, criterion, qa, qb = job
    ref = reference(tuple(qa), tuple(qb), criterion, arm, configurations=True)
    return {"ref_objective": ref.objective if ref.success else float("nan"), "ref_success": ref.success,
            "ref_time_s": ref.total_time}  # fmt: skip


def _grid_rows(n: int, criterion: str, cfg: dict, seed: int, arm: Arm, workers: int, cache) -> tuple[list, list, list]:
    from ga.polish import get_polisher

    gs = ga_settings_for("default", cfg.get("generations"))
    st = cached_store(n, criterion, gs, STORE_SEED, arm=arm, workers=workers, settings=build_settings_for("default"),
                      directory=cache)  # fmt: skip
    planner = st.planner()
    both = None  # the planner with an elbow-down and a mixed store beside the elbow-up one
    if criterion in cfg.get("branch_stores", ()):
        down, mixed = (cached_store(n, criterion, gs, STORE_SEED, arm=arm, workers=workers,
                                    settings=dataclasses.replace(build_settings_for("default"), branch=b),
                                    directory=cache) for b in (-1, (1, -1)))  # fmt: skip
        both = st.planner(elbow_down=down, mixed=mixed)
    own = st.planner(answer=AnswerSettings(neighbours=0))
    uniform = st.planner(answer=AnswerSettings(neighbours=0, segments=0))
    pts = random_points(arm, 2 * cfg["queries"], seed + n + (0 if criterion == "time" else 1))
    starts, goals = pts[0::2], pts[1::2]
    q_rows = []
    answers = []
    for i, (a, b) in enumerate(zip(starts, goals)):
        ans = planner.query(tuple(a), tuple(b))
        answers.append(ans)
        f = dense_figures_fast(ans.trajectory, arm)
        qa, qb = inverse(arm, a), inverse(arm, b)
        q_rows.append({
            "n_cells": n, "criterion": criterion, "query": i, "T": f.T, "E_a_dense": f.E_a,
            "peak_ratio1": f.peak_ratio1, "peak_ratio2": f.peak_ratio2, "joint_range_ok": f.joint_range_ok,
            "feasible": f.feasible, "end_error_rad": float(max(np.abs(ans.q[0] - qa).max(), np.abs(ans.q[-1] - qb).max())),
            "curve": ans.how["curve"], "time_scale": ans.how["time_scale"],
            "seed_is_own_pair": ans.how["seed"] == ans.pair, "candidates": ans.how["candidates"],
            "stored_T": ans.stored["T"],
        })  # fmt: skip
        for name, (b0, b1), stores in _BRANCH_VARIANTS:
            if stores and both is None:
                continue
            other = (both if stores else planner).query(tuple(a), tuple(b), branch=(b0, b1))
            fo = dense_figures_fast(other.trajectory, arm)
            ea, eb = inverse(arm, a, b0), inverse(arm, b, b1)
            q_rows[-1].update({
                f"{name}_T": fo.T, f"{name}_E_a_dense": fo.E_a, f"{name}_feasible": fo.feasible,
                f"{name}_mirrored": other.how["mirrored"],
                f"{name}_end_error_rad": float(max(np.abs(other.q[0] - ea).max(), np.abs(other.q[-1] - eb).max())),
            })  # fmt: skip
    tuples = [(tuple(a), tuple(b)) for a, b in zip(starts.tolist(), goals.tolist())]
    arrays = [(np.array(a), np.array(b)) for a, b in tuples]
    ts = np.linspace(0.0, 1.0, 10_000)
    # sampling as a control loop does: one answer at successive instants (20 of each of 50 answers); the vectorised
    # call on 100 answers
    instants = [(x, (k + 0.5) / 20 * x.duration) for x in answers[:50] for k in range(20)]
    lat = _latencies({
        "adapted (tuples)": (planner.query, tuples),
        "adapted (numpy points)": (planner.query, arrays),
        "adapted, own pair only (tuples)": (own.query, tuples),
        "adapted, own pair, uniform timing (tuples)": (uniform.query, tuples),
        **({} if both is None else {
            f"adapted, {_BRANCH_LABELS[name]} (tuples)": ((lambda a, b, br=br: both.query(a, b, branch=br)), tuples)
            for name, br, stores in _BRANCH_VARIANTS if stores}),
        "smoothed (tuples)": (lambda a, b: planner.query(a, b, "smoothed"), tuples),
        "paper (tuples)": (lambda a, b: planner.query(a, b, "paper"), tuples),
        "sample one instant": (lambda ans, t: ans.sample(t), instants),
        "vectorised": (lambda ans: ans.sample(ts * ans.duration), [(x,) for x in answers[:100]]),
    })  # fmt: skip
    vec = lat.pop("vectorised") / len(ts) * 1e3
    l_rows = [{"n_cells": n, "criterion": criterion, "what": k, "median_us": float(np.median(v)),
               "p99_us": float(np.percentile(v, 99)), "calls": len(v)} for k, v in lat.items()]  # fmt: skip
    l_rows.append({"n_cells": n, "criterion": criterion, "what": "sample 10,000 instants, per instant",
                   "median_us": float(np.median(vec)) / 1e3, "p99_us": float(np.percentile(vec, 99)) / 1e3,
                   "calls": len(vec)})  # fmt: skip
    k = cfg["reference_pairs"].get(criterion, 0)
    jobs = [(arm, criterion, inverse(arm, starts[i]), inverse(arm, goals[i])) for i in range(min(k, len(starts)))]
    refs = map_jobs(_reference_job, jobs, workers)
    polisher = get_polisher(arm, gs.spec(criterion))
    g_rows = []
    for i, ref in enumerate(refs):
        ans = answers[i]
        refined = planner.refine(ans, polisher=polisher)
        r = refined.refinement
        s, g = ans.how["seed"]
        row = st.row_of(s, g)
        polish_s = float("nan")  # a cell's pair with itself holds no motion to polish
        if s != g:
            t0 = time.perf_counter()
            polisher.polish(np.asarray(st.table["x"][row], dtype=float), st.grid.config(s), st.grid.config(g))
            polish_s = time.perf_counter() - t0
        value = q_rows[i]["T"] if criterion == "time" else q_rows[i]["E_a_dense"]
        rf = dense_figures_fast(refined.trajectory, arm)
        shoot = {}
        if criterion == "time":  # the bang-bang refinement (minimum time only)
            shot = planner.refine(ans, polisher=polisher, shooting=True)
            sf = dense_figures_fast(shot.trajectory, arm)
            shoot = {"shot": sf.T, "shot_feasible": sf.feasible, "shooting_status": shot.refinement.shooting,
                     "shot_source": shot.refinement.source, "shoot_time_s": shot.refinement.time,
                     "gap_shot": sf.T / ref["ref_objective"] - 1.0}  # fmt: skip
        own_value, uniform_value = (_objective(p, starts[i], goals[i], criterion, arm) for p in (own, uniform))
        g_rows.append({
            "n_cells": n, "criterion": criterion, "query": i, "branch": "up", **ref, "adapted": value,
            "refined": rf.T if criterion == "time" else rf.E_a, "refined_feasible": rf.feasible,
            "refine_status": r.status, "refine_improved": r.improved, "refine_time_s": r.time,
            "stored_polish_time_s": polish_s,
            "gap_adapted": value / ref["ref_objective"] - 1.0,
            "gap_own_pair": own_value / ref["ref_objective"] - 1.0,
            "gap_own_uniform": uniform_value / ref["ref_objective"] - 1.0,
            "gap_refined": (rf.T if criterion == "time" else rf.E_a) / ref["ref_objective"] - 1.0, **shoot,
        })  # fmt: skip
    kd = min(cfg.get("elbow_down_pairs", {}).get(criterion, 0), len(starts))
    branches = {name: br for name, br, _ in _BRANCH_VARIANTS}
    jobs = [(ref_branch, i) for ref_branch in _BRANCH_REFERENCES for i in range(kd)]
    refs = map_jobs(_reference_job, [(arm, criterion, inverse(arm, starts[i], branches[rb][0]),
                                      inverse(arm, goals[i], branches[rb][1])) for rb, i in jobs], workers)  # fmt: skip
    for (ref_branch, i), ref in zip(jobs, refs):
        row = {"n_cells": n, "criterion": criterion, "query": i, "branch": ref_branch, **ref,
               "mirrored": q_rows[i][f"{ref_branch}_mirrored"]}  # fmt: skip
        for name in _BRANCH_REFERENCES[ref_branch]:
            if f"{name}_feasible" not in q_rows[i]:
                continue
            value = q_rows[i][f"{name}_T" if criterion == "time" else f"{name}_E_a_dense"]
            value = value if q_rows[i][f"{name}_feasible"] else float("nan")
            row[f"adapted_{name}"] = value
            row[f"gap_{name}"] = value / ref["ref_objective"] - 1.0
        g_rows.append(row)
    return q_rows, l_rows, g_rows


def summarise(queries: pd.DataFrame, latency: pd.DataFrame, gaps: pd.DataFrame) -> pd.DataFrame:
    """One row per grid, criterion and figure: value (median where it is one), its bootstrap interval."""
    rows = []
    for (n, crit), q in queries.groupby(["n_cells", "criterion"]):
        base = {"n_cells": n, "criterion": crit}
        rows.append({**base, "figure": "dense-feasible share", "value": q["feasible"].mean(), "count": len(q)})
        rows.append({**base, "figure": "max end error [rad]", "value": q["end_error_rad"].max(), "count": len(q)})
        rows.append({**base, "figure": "hermite curve share", "value": (q["curve"] == "hermite").mean(),
                     "count": len(q)})  # fmt: skip
        for name, label in _BRANCH_LABELS.items():
            if f"{name}_feasible" not in q or q[f"{name}_feasible"].isna().all():
                continue
            rows.append({**base, "figure": f"{label}: dense-feasible share", "value": q[f"{name}_feasible"].mean(),
                         "count": len(q)})  # fmt: skip
            rows.append({**base, "figure": f"{label}: max end error [rad]", "value": q[f"{name}_end_error_rad"].max(),
                         "count": len(q)})  # fmt: skip
            rows.append({**base, "figure": f"{label}: mirrored share", "value": q[f"{name}_mirrored"].mean(),
                         "count": len(q)})  # fmt: skip
        lat = latency[(latency["n_cells"] == n) & (latency["criterion"] == crit)].set_index("what")
        ref_med = lat.loc["smoothed (tuples)", "median_us"]
        for what, r in lat.iterrows():
            rows.append(
                {**base, "figure": f"latency median [µs]: {what}", "value": r["median_us"], "count": r["calls"]}
            )
            rows.append({**base, "figure": f"latency p99 [µs]: {what}", "value": r["p99_us"], "count": r["calls"]})
        for what in ("adapted (tuples)", "adapted (numpy points)", "adapted, own pair only (tuples)",
                     "adapted, own pair, uniform timing (tuples)",
                     *(f"adapted, {_BRANCH_LABELS[v[0]]} (tuples)" for v in _BRANCH_VARIANTS if v[2])):  # fmt: skip
            if what not in lat.index:
                continue
            rows.append({**base, "figure": f"latency median ratio to smoothed: {what}",
                         "value": lat.loc[what, "median_us"] / ref_med, "count": lat.loc[what, "calls"]})  # fmt: skip
        g = gaps[(gaps["n_cells"] == n) & (gaps["criterion"] == crit)] if len(gaps) else gaps
        if len(g):
            for ref_branch, names in _BRANCH_REFERENCES.items():
                sub = g[(g["branch"] == ref_branch) & g["ref_success"].astype(bool)]
                for name in names:
                    col = f"gap_{name}"
                    if col not in sub or sub[col].isna().all():
                        continue
                    m = sub["mirrored"].to_numpy(bool)  # whether the elbow-up store's answer is a mirror image
                    for sel, label in ((np.ones(len(sub), bool), "all"), (m, "mirrored"), (~m, "not mirrored")):
                        r = 1.0 + sub[col].to_numpy()[sel]
                        r = r[np.isfinite(r)]
                        if len(r) and (label == "all" or ref_branch == "down"):
                            rows.append({**base, "figure": f"{_BRANCH_LABELS[name]} / reference ({label}): median",
                                         "value": float(np.median(r)), "count": len(r)})  # fmt: skip
            g = g[g["branch"] == "up"]
        ok = g[g["ref_success"].astype(bool)] if len(g) else g
        for col, label in (
            ("gap_adapted", "adapted"),
            ("gap_own_pair", "adapted, own pair only"),
            ("gap_own_uniform", "adapted, own pair, uniform timing"),
            ("gap_refined", "refined"),
            ("gap_shot", "refined with shooting"),
        ):
            if len(ok) == 0 or col not in ok:
                continue
            ratio = 1.0 + ok[col].to_numpy()
            ratio = ratio[np.isfinite(ratio)]  # an infeasible answer has no gap
            if len(ratio) == 0:
                continue
            lo, hi = bootstrap_median(ratio)
            rows.append({**base, "figure": f"{label} / reference: median", "value": float(np.median(ratio)),
                         "ci_low": lo, "ci_high": hi, "count": len(ratio)})  # fmt: skip
            rows.append({**base, "figure": f"{label} / reference: 90th percentile",
                         "value": float(np.percentile(ratio, 90)), "count": len(ratio)})  # fmt: skip
        if len(ok):
            rows.append(
                {
                    **base,
                    "figure": "refine time / one barrier polish of the stored string: median",
                    # a seed pair of a cell with itself holds no string to polish: no ratio there
                    "value": float(np.nanmedian(ok["refine_time_s"] / ok["stored_polish_time_s"])),
                    "count": len(ok),
                }
            )
            rows.append({**base, "figure": "refine time [ms]: median", "value": 1e3 * float(ok["refine_time_s"].median()),
                         "count": len(ok)})  # fmt: skip
            rows.append({**base, "figure": "refined answers dense-feasible", "value": ok["refined_feasible"].mean(),
                         "count": len(ok)})  # fmt: skip
        if len(ok) and "shoot_time_s" in ok and ok["shoot_time_s"].notna().all():
            rows.append({**base, "figure": "refine with shooting time / one barrier polish of the stored string: median",
                         "value": float(np.nanmedian(ok["shoot_time_s"] / ok["stored_polish_time_s"])),
                         "count": len(ok)})  # fmt: skip
            rows.append({**base, "figure": "refine with shooting time [ms]: median",
                         "value": 1e3 * float(ok["shoot_time_s"].median()), "count": len(ok)})  # fmt: skip
            rows.append({**base, "figure": "refined with shooting: bang-bang motion kept",
                         "value": float((ok["shot_source"] == "shooting").mean()), "count": len(ok)})  # fmt: skip
            rows.append({**base, "figure": "refined with shooting: dense-feasible",
                         "value": float(ok["shot_feasible"].astype(bool).mean()), "count": len(ok)})  # fmt: skip
    return pd.DataFrame(rows)


def run(
    out_dir: pathlib.Path,
    quick: bool = False,
    progress: Callable[[int, int], None] | None = None,
    seed: int = 2026,
    workers: int | None = None,
    arm: Arm = Arm(),
    cache=None,
    config: dict | None = None,
) -> pd.DataFrame:
    """Run the benchmark (module docstring) into ``out_dir``; returns the summary rows."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    cfg = config or (QUICK if quick else DEFAULT)
    workers = default_workers(workers)
    q_all, l_all, g_all = [], [], []
    tasks = [(n, c) for n in cfg["cells"] for c in cfg["criteria"]]
    for i, (n, crit) in enumerate(tasks):
        q, lat, g = _grid_rows(n, crit, cfg, seed, arm, workers, cache)
        q_all += q
        l_all += lat
        g_all += g
        if progress:
            progress(i + 1, len(tasks))
    queries, latency, gaps = pd.DataFrame(q_all), pd.DataFrame(l_all), pd.DataFrame(g_all)
    queries.to_csv(out_dir / "answers_queries.csv", index=False)
    latency.to_csv(out_dir / "answers_latency.csv", index=False)
    gaps.to_csv(out_dir / "answers_gaps.csv", index=False)
    summary = summarise(queries, latency, gaps)
    summary.to_csv(out_dir / "answers_summary.csv", index=False)
    return summary
