r"""The straight joint line between a problem's ends, as strings: the polish's deterministic starts.

The line's m inner configurations are q^j = q^0 + j (q^{m+1} − q^0)/(m + 1), j = 1 … m
(:func:`joint_line`). The GA answers the better of its own polished string and the polished line
(``GASettings.line_start``, :func:`line_starts`); the multistart polish starts from the line at
several Δt (:func:`ga.polish.multistart_strings`). This module depends on r2opt alone, so the GA
and the polish both import it.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

import r2opt

__all__ = ["joint_line", "line_starts", "LINE_DTS", "LineSettings"]

#: how many Δt values (geometric on ``dt_bounds``, both bounds included) :func:`line_starts` scores
LINE_DTS = 16


class LineSettings(Protocol):
    """What :func:`line_starts` reads of the GA's settings (a :class:`ga.GASettings` has both)."""

    m: int
    dt_bounds: tuple[float, float]


def joint_line(q_start: np.ndarray, q_goal: np.ndarray, m: int) -> np.ndarray:
    """The straight joint line's m inner configurations q^j = q^0 + j (q^{m+1} − q^0)/(m + 1), j = 1 … m, of P
    problems: shape (P, 2m) for (P, 2) ends, (2m,) for (2,) ends (inside the string's bounds whenever both ends are)."""
    qs, qg = np.asarray(q_start, dtype=float), np.asarray(q_goal, dtype=float)
    frac = np.arange(1, m + 1)[:, None] / (m + 1)
    line = qs[..., None, :] + frac * (qg - qs)[..., None, :]
    return line.reshape(*qs.shape[:-1], 2 * m)


def line_starts(
    q_start: np.ndarray, q_goal: np.ndarray, settings: LineSettings, arm: r2opt.Arm, spec: r2opt.FitnessSpec
) -> np.ndarray:
    r"""The joint-line strings of P problems (P, 1 + 2m): the second start of the polish (``line_start``).

    The configurations are :func:`joint_line`; Δt is the one of ``LINE_DTS`` values
    Δt_k = lo (hi/lo)^{k/(K−1)}, k = 0 … K − 1 (``numpy.geomspace`` on ``settings.dt_bounds`` = (lo, hi)) with the
    lowest f (``spec``; a non-finite f counts as +inf), the first such on ties. Deterministic: no random stream is
    drawn.
    """
    qs = np.asarray(q_start, dtype=float).reshape(-1, 2)
    qg = np.asarray(q_goal, dtype=float).reshape(-1, 2)
    P, m, K = qs.shape[0], settings.m, LINE_DTS
    X = np.empty((P, K, 1 + 2 * m))
    if P == 0:
        return X[:, 0]
    X[:, :, 0] = np.geomspace(*settings.dt_bounds, K)[None, :]
    X[:, :, 1:] = joint_line(qs, qg, m)[:, None, :]
    f = np.asarray(
        r2opt.evaluate_strings(X.reshape(P * K, 1 + 2 * m), np.repeat(qs, K, 0), np.repeat(qg, K, 0), arm, spec).f,
        dtype=float,
    ).reshape(P, K)
    f = np.where(np.isfinite(f), f, np.inf)
    return X[np.arange(P), np.argmin(f, axis=1)]
