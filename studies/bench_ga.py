"""Benchmark of the GA: fitness and GA throughput (reference vs fast, same run), convergence curve.

``run(out_dir, quick)`` writes ``ga_throughput.csv`` (evaluations per second, wall and CPU clock,
medians of repeats, and fast/reference ratios measured in the same run, for the paper's and the
dense torque term), ``ga_line_start.csv`` (:func:`line_start_gain`) and ``ga_convergence.csv`` (median over a seeded set of 16-cell pairs of the
best f per generation and of its gap to the best f at the last generation, both criteria, both
torque terms). ``quick=True`` shrinks repeats, problems and generations to run in seconds.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path

import numba
import numpy as np
import pandas as pd

import r2opt
from ga import GASettings, solve_many
from ga import streams as S
from ga.fast import evolve_fast
from ga.reference import evolve_reference
from r2opt import kernel as K

__all__ = ["run", "cells16", "convergence_problems", "line_start_gain"]

log = logging.getLogger(__name__)
ARM = r2opt.Arm()


def cells16() -> np.ndarray:
    """Representative points of the 16-cell grid (centres; outside the disc, the nearest edge point)."""
    c = np.array([-1.5, -0.5, 0.5, 1.5])
    p = np.array([(x, y) for x in c for y in c])
    r = np.hypot(p[:, 0], p[:, 1])
    return np.where((r > ARM.reach)[:, None], p / r[:, None] * ARM.reach, p)


def convergence_problems(count: int, seed: int = 2024) -> tuple[np.ndarray, np.ndarray]:
    """q_start, q_goal of ``count`` ordered pairs of distinct 16-cell representatives (seeded draw)."""
    pts = cells16()
    pairs = [(a, b) for a in range(16) for b in range(16) if a != b]
    sel = np.random.default_rng(seed).choice(len(pairs), count, replace=False)
    return (r2opt.inverse(ARM, pts[[pairs[i][0] for i in sel]]), r2opt.inverse(ARM, pts[[pairs[i][1] for i in sel]]))


@numba.njit
def _repeat_kernel(Z, prm, amom, coef, out, M, E, parts, work, reps):
    for _ in range(reps):
        K.fitness_f(Z, 1, Z.shape[1], prm, amom, coef, out, M, E, parts, work)


def _timed(fn: Callable[[], object], repeats: int) -> tuple[float, float]:
    """Median wall and CPU seconds of ``fn()``."""
    wall, cpu = [], []
    for _ in range(repeats):
        w0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - w0)
        cpu.append(time.process_time() - c0)
    return float(np.median(wall)), float(np.median(cpu))


#: strings per call of the numpy scorer in the fitness-alone rows (the batch of the scorer's throughput figure)
SCORER_BATCH = 10_000


def _strings(n: int, rng: np.random.Generator) -> np.ndarray:
    x = np.empty((n, 15))
    x[:, 0] = rng.uniform(0.05, 1.6, n)
    x[:, 1:] = rng.uniform(-np.pi, np.pi, (n, 14))
    return x


def throughput(quick: bool = False, progress=None) -> pd.DataFrame:
    """Evaluations per second of the reference and the fast fitness and GA, per torque term."""
    reps = 3 if quick else 7
    rows = []
    qs, qg = convergence_problems(64)
    rng = np.random.default_rng(0)
    for term in ("paper", "dense"):
        s = GASettings(torque_term=term, polish=False)
        spec = s.spec("time")
        kd = K.kernel_data(ARM, spec)
        # fitness alone: the scorer on one batch of 10,000 strings (one numpy call), the kernel on
        # populations of 100 strings
        x = _strings(SCORER_BATCH, rng)
        ref_w, ref_c = _timed(lambda: r2opt.evaluate_strings(x, qs[0], qg[0], ARM, spec), reps)
        Z = K.columns_from_strings(x[:100], qs[0], qg[0])
        sc = K.Scratch(spec.n, 100)
        out = np.empty(100)
        kreps = 500 if quick else 3000
        args = (Z, kd.prm, kd.amom, kd.coef, out, sc.M, sc.E, sc.parts, sc.work)
        _repeat_kernel(*args, 1)
        fast_w, fast_c = _timed(lambda: _repeat_kernel(*args, kreps), reps)
        n_ref, n_fast = SCORER_BATCH, kreps * 99
        rows.append(dict(what="fitness", term=term, path="reference", evaluations=n_ref,
                         evals_per_s_wall=n_ref / ref_w, evals_per_s_cpu=n_ref / ref_c))  # fmt: skip
        rows.append(dict(what="fitness", term=term, path="fast", evaluations=n_fast,
                         evals_per_s_wall=n_fast / fast_w, evals_per_s_cpu=n_fast / fast_c))  # fmt: skip
        # the whole GA, operators included
        G_ref = 20 if quick else 60
        P_ref, P_fast = 4, (16 if quick else 64)
        sr = s.with_(generations=G_ref)

        def ref_ga():
            evolve_reference(S.stream_states(range(P_ref)), qs[:P_ref], qg[:P_ref], ARM, spec, sr)

        def fast_ga(threads=1, P=P_fast):
            evolve_fast(S.stream_states(range(P)), qs[:P], qg[:P], ARM, spec, s, threads=threads)

        gr_w, gr_c = _timed(ref_ga, 1 if quick else 3)
        fast_ga(P=2)  # compile or load the cache
        gf_w, gf_c = _timed(fast_ga, reps)
        g2_w, g2_c = _timed(lambda: fast_ga(threads=2), reps)
        n_r, n_f = P_ref * sr.evaluations(), P_fast * s.evaluations()
        rows.append(dict(what="GA", term=term, path="reference", evaluations=n_r,
                         evals_per_s_wall=n_r / gr_w, evals_per_s_cpu=n_r / gr_c))  # fmt: skip
        rows.append(dict(what="GA", term=term, path="fast", evaluations=n_f,
                         evals_per_s_wall=n_f / gf_w, evals_per_s_cpu=n_f / gf_c))  # fmt: skip
        rows.append(dict(what="GA", term=term, path="fast, 2 threads", evaluations=n_f,
                         evals_per_s_wall=n_f / g2_w, evals_per_s_cpu=n_f / g2_c))  # fmt: skip
        if progress is not None:
            progress(1 if term == "paper" else 2, 3)
    df = pd.DataFrame(rows)
    ref = df[df.path == "reference"].set_index(["what", "term"])
    df["ratio_to_reference_wall"] = [
        r.evals_per_s_wall / ref.loc[(r.what, r.term), "evals_per_s_wall"] for r in df.itertuples()
    ]
    df["ratio_to_reference_cpu"] = [
        r.evals_per_s_cpu / ref.loc[(r.what, r.term), "evals_per_s_cpu"] for r in df.itertuples()
    ]
    return df


def _has_polish(what: str) -> bool:
    """Whether ga.polish (CasADi) imports; logs that the ``what`` figures are left out if not."""
    try:
        import ga.polish  # noqa: F401
    except ImportError:
        log.info("ga.polish is not available: no %s figures", what)
        return False
    return True


def polish_time(quick: bool = False) -> pd.DataFrame:
    """Time per problem of each polisher (barrier, IPOPT) on the default GA's best strings."""
    if not _has_polish("polish"):
        return pd.DataFrame()
    P = 8 if quick else 32
    qs, qg = convergence_problems(P, seed=7)
    rows = []
    for polisher in ("barrier", "ipopt"):
        for criterion in ("time", "energy"):
            b = solve_many(qs, qg, criterion, GASettings.default(polisher=polisher), list(range(P)))
            for r in b.polish:
                rows.append(dict(polisher=polisher, criterion=criterion, f_before=r.f_before, f_after=r.f_after,
                                 time=r.time, iterations=r.iterations, status=r.status, success=r.success))  # fmt: skip
    return pd.DataFrame(rows)


def line_start_gain(quick: bool = False) -> pd.DataFrame:
    """What the joint-line start of the polish (``GASettings.line_start``) gives and costs, per problem.

    The default GA with and without it on the same problems and seeds (``convergence_problems``, 8 or 120
    ordered pairs of 16-cell representatives), both criteria. Per problem: f of the GA's polished best
    (``f_ga``), f of the answer (``f``), their ratio, ``from_line``, T and E_a of both; per criterion the batch's
    wall time with and without the line start (``wall_line``, ``wall_without``: medians of 3 alternating runs
    after a warm-up, 1 with ``quick``).
    """
    if not _has_polish("line-start"):
        return pd.DataFrame()
    P = 8 if quick else 120
    qs, qg = convergence_problems(P, seed=11)
    rows = []
    for criterion in ("time", "energy"):
        with_line, without = GASettings.default(), GASettings.default(line_start=False)
        solve_many(qs[:1], qg[:1], criterion, with_line, [0])  # warm-up (compilation, polisher build)
        walls: dict[bool, list[float]] = {True: [], False: []}
        for rep in range(1 if quick else 3):  # alternating, so drifts of a shared machine hit both alike
            for line in (True, False) if rep % 2 == 0 else (False, True):
                t0 = time.perf_counter()
                batch = solve_many(qs, qg, criterion, with_line if line else without, list(range(P)))
                walls[line].append(time.perf_counter() - t0)
                if line:
                    b = batch
                else:
                    b0 = batch
        wall_line, wall_without = float(np.median(walls[True])), float(np.median(walls[False]))
        for p in range(P):
            rows.append(dict(criterion=criterion, problem=p, f=float(b.breakdown.f[p]), f_ga=float(b0.breakdown.f[p]),
                             f_ratio=float(b.breakdown.f[p] / b0.breakdown.f[p]), from_line=bool(b.from_line[p]),
                             T=float(b.breakdown.T[p]), T_ga=float(b0.breakdown.T[p]), E_a=float(b.breakdown.E_a[p]),
                             E_a_ga=float(b0.breakdown.E_a[p]), wall_line=wall_line, wall_without=wall_without))  # fmt: skip
    return pd.DataFrame(rows)


def convergence(quick: bool = False, progress=None) -> pd.DataFrame:
    """Median best f per generation (and gap to the last generation's) over 16-cell pairs."""
    P = 8 if quick else 32
    G = 600 if quick else 3000
    qs, qg = convergence_problems(P)
    frames = []
    for term in ("paper", "dense"):
        for criterion in ("time", "energy"):
            s = GASettings(torque_term=term, polish=False, generations=G)
            b = solve_many(qs, qg, criterion, s, list(range(P)))
            h = b.history_best
            gap = (h - h[:, -1:]) / h[:, -1:]
            frames.append(pd.DataFrame(dict(
                term=term, criterion=criterion, generation=np.arange(G + 1),
                median_best_f=np.median(h, axis=0), median_gap_to_last=np.median(gap, axis=0),
                q75_gap_to_last=np.quantile(gap, 0.75, axis=0),
            )))  # fmt: skip
    if progress is not None:
        progress(3, 3)
    return pd.concat(frames, ignore_index=True)


def run(out_dir: Path, quick: bool = False, progress=None) -> pd.DataFrame:
    """Write ga_throughput.csv, ga_convergence.csv (and ga_polish.csv when the polish exists)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    tp = throughput(quick, progress)
    tp.to_csv(out_dir / "ga_throughput.csv", index=False)
    conv = convergence(quick, progress)
    conv.to_csv(out_dir / "ga_convergence.csv", index=False)
    pol = polish_time(quick)
    if len(pol):
        pol.to_csv(out_dir / "ga_polish.csv", index=False)
    line = line_start_gain(quick)
    if len(line):
        line.to_csv(out_dir / "ga_line_start.csv", index=False)
    return tp
