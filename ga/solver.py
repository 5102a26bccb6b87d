"""``solve`` (one problem) and ``solve_many`` (a batch): validation, streams, backend, polish."""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence

import numpy as np

import r2opt

from . import streams as S
from .fast import evolve_fast
from .lines import line_starts
from .polish import get_polisher, polisher_settings, tighten
from .reference import evolve_reference
from .result import GABatch, GAResult
from .settings import GASettings

__all__ = ["solve", "solve_many"]

log = logging.getLogger(__name__)


def _configurations(q: np.ndarray, what: str, n: int | None = None) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 1:
        q = q[None, :]
    if q.ndim != 2 or q.shape[1] != 2:
        raise ValueError(f"{what} must have shape (P, 2) of joint configurations (q1, q2), got {q.shape}")
    if n is not None and q.shape[0] != n:
        raise ValueError(f"{what} has {q.shape[0]} rows, expected {n}")
    bad = ~np.isfinite(q).all(axis=1)
    if bad.any():
        raise ValueError(f"{what} row {int(bad.argmax())} is not finite: {q[bad.argmax()].tolist()}")
    out = np.abs(q) > np.pi  # the string's bounds: an end outside them could never be joined within them
    if out.any():
        i = int(out.any(axis=1).argmax())
        raise ValueError(f"{what} row {i} {q[i].tolist()} lies outside the joint range [-pi, pi]")
    return np.ascontiguousarray(q)


def _check_criterion(criterion: str) -> None:
    if criterion not in ("time", "energy"):
        raise ValueError(f"criterion must be 'time' or 'energy', got {criterion!r}")


def solve(
    start,
    goal,
    criterion: str = "time",
    settings: GASettings = GASettings.default(),
    seed=0,
    arm: r2opt.Arm = r2opt.Arm(),
    *,
    configurations: bool = False,
    branch: int = 1,
) -> GAResult:
    """Run the GA on one problem.

    Parameters
    ----------
    start, goal : array (2,)
        Points (x, y) [m] (inverse kinematics on elbow ``branch``), or joint configurations when
        ``configurations=True``.
    criterion : "time" | "energy"
    settings : GASettings
    seed : int, numpy.random.SeedSequence or numpy.random.Generator
        The problem's random stream (:mod:`ga.streams`).
    arm : r2opt.Arm

    Returns
    -------
    GAResult — equal, bit for bit, to ``solve_many`` on this one problem.
    """
    if configurations:
        qs, qg = _configurations(start, "start"), _configurations(goal, "goal")
        if qs.shape[0] != 1 or qg.shape[0] != 1:
            raise ValueError("solve takes one start and one goal configuration")
    else:
        qs = r2opt.inverse(arm, np.array(r2opt.as_point(start, "start point")), branch=branch)[None, :]
        qg = r2opt.inverse(arm, np.array(r2opt.as_point(goal, "goal point")), branch=branch)[None, :]
    return solve_many(qs, qg, criterion, settings, [seed], arm)[0]


def solve_many(
    q_start,
    q_goal,
    criterion: str = "time",
    settings: GASettings = GASettings.default(),
    seeds: Sequence = (),
    arm: r2opt.Arm = r2opt.Arm(),
    progress: Callable[[int, int], None] | None = None,
) -> GABatch:
    """Run the GA on P independent problems, each with its own random stream.

    Parameters
    ----------
    q_start, q_goal : array (P, 2)
        Fixed end configurations.
    criterion : "time" | "energy"
    settings : GASettings
    seeds : sequence of P ints, SeedSequences or Generators
        (the store passes ``SeedSequence(seed, spawn_key=(s, g))``).
    arm : r2opt.Arm
    progress : callable(done, total) or None
        Called with the number of problems finished.

    Returns
    -------
    GABatch; ``batch[i]`` equals ``solve`` on problem i alone, bit for bit.
    """
    if not isinstance(settings, GASettings):
        raise ValueError(f"settings must be a GASettings, got {type(settings).__name__}")
    if not isinstance(arm, r2opt.Arm):
        raise ValueError(f"arm must be an r2opt.Arm, got {type(arm).__name__}")
    _check_criterion(criterion)
    qs = _configurations(q_start, "q_start")
    qg = _configurations(q_goal, "q_goal", qs.shape[0])
    seeds = tuple(seeds)
    P = qs.shape[0]
    if len(seeds) != P:
        raise ValueError(f"seeds has {len(seeds)} entries for {P} problems")
    states = S.stream_states(seeds)
    spec = settings.spec(criterion)
    t0 = time.perf_counter()
    if settings.backend == "reference":
        x_ga, _, hb, hm = evolve_reference(states, qs, qg, arm, spec, settings)
        if progress is not None:
            progress(P, P)
    else:
        x_ga, _, hb, hm = evolve_fast(states, qs, qg, arm, spec, settings, progress)
    before = r2opt.evaluate_strings(x_ga, qs, qg, arm, spec)
    x, after, pol, line_pol = x_ga, before, None, None
    from_line = np.zeros(P, dtype=bool)
    tightened = np.zeros(P, dtype=bool)
    if settings.polish and P:
        polisher = get_polisher(arm, spec, dt_bounds=settings.dt_bounds, settings=polisher_settings(settings.polisher))
        pol = list(polisher.polish_many(x_ga, qs, qg))
        x = np.stack([np.asarray(r.x, dtype=float) for r in pol])
        after = r2opt.evaluate_strings(x, qs, qg, arm, spec)
        worse = after.f > before.f
        if worse.any():  # the polisher promises f_after <= f_before; keep the GA's string if not
            log.warning("polish ended worse than it started on %d problem(s); keeping the GA's strings", worse.sum())
            x = np.where(worse[:, None], x_ga, x)
            after = r2opt.evaluate_strings(x, qs, qg, arm, spec)
        if settings.line_start:
            line_pol = list(polisher.polish_many(line_starts(qs, qg, settings, arm, spec), qs, qg))
            x_line = np.stack([np.asarray(r.x, dtype=float) for r in line_pol])
            f_line = r2opt.evaluate_strings(x_line, qs, qg, arm, spec).f
            from_line = f_line < after.f  # strictly better, so a tie keeps the GA's answer
            if from_line.any():
                x = np.where(from_line[:, None], x_line, x)
                after = r2opt.evaluate_strings(x, qs, qg, arm, spec)
        if settings.tighten_rounds:
            tight = tighten(polisher, x, qs, qg, settings.tighten_rounds)
            tightened = tight.changed
            if tightened.any():
                x = tight.x
                after = r2opt.evaluate_strings(x, qs, qg, arm, spec)
    wall = time.perf_counter() - t0
    return GABatch(
        x=x,
        q_start=qs,
        q_goal=qg,
        criterion=criterion,
        seeds=seeds,
        settings=settings,
        breakdown=after,
        breakdown_before_polish=before,
        history_best=hb,
        history_mean=hm,
        evaluations=np.full(P, settings.evaluations(), dtype=np.int64),
        wall_time=wall,
        polish=pol,
        line_polish=line_pol,
        from_line=from_line,
        tightened=tightened,
    )
