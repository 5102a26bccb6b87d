"""The multistart polish: many start strings (joint lines and random ones), each polished, the best kept."""

from __future__ import annotations

import numpy as np

from ..lines import joint_line
from .base import PolisherBase
from .result import PolishResult

__all__ = ["multistart_strings", "multistart"]


def multistart_strings(
    rng: np.random.Generator,
    n_random: int,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    m: int = 7,
    dt_bounds: tuple[float, float] = (0.05, 1.6),
    n_lines: int = 6,
) -> np.ndarray:
    """Start strings for a multi-start polish, shape (n_lines + n_random, 1 + 2m).

    ``n_lines`` straight lines in joint space q^j = q^0 + (j/n)(q^n − q^0) (:func:`ga.lines.joint_line`) with Δt
    geometrically spaced over ``dt_bounds``, then ``n_random`` strings drawn like the GA's initial population
    (Δt uniform in ``dt_bounds``, angles uniform in [−π, π]) from ``rng``.
    """
    if n_random < 0 or n_lines < 0 or n_random + n_lines == 0:
        raise ValueError(f"need at least one start string, got n_random={n_random}, n_lines={n_lines}")
    inner = joint_line(q_start, q_goal, m)
    lines = [np.r_[dt, inner] for dt in np.geomspace(dt_bounds[0], dt_bounds[1], n_lines)] if n_lines else []
    rand = np.concatenate(
        [rng.uniform(dt_bounds[0], dt_bounds[1], (n_random, 1)), rng.uniform(-np.pi, np.pi, (n_random, 2 * m))], axis=1
    )
    return np.vstack(lines + [rand])


def multistart(
    polisher: PolisherBase,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    rng: np.random.Generator,
    n_random: int = 40,
    n_lines: int = 6,
) -> tuple[PolishResult, list[PolishResult]]:
    """Polish many start strings (:func:`multistart_strings`) and keep the best: a proxy of f's global optimum.

    Returns ``(best, all_results)``; the best is the lowest f_after (the first of equals).
    """
    X = multistart_strings(rng, n_random, q_start, q_goal, polisher.spec.m, polisher.dt_bounds, n_lines)
    results = polisher.polish_many(X, q_start, q_goal)
    best = min(results, key=lambda r: r.f_after)
    return best, results
