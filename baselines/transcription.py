r"""The collocation's transcription: piecewise-linear acceleration, exactly integrated.

N uniform intervals of length h = T/N carry node values q_k, q̇_k, q̈_k (k = 0 … N). On interval k,
with τ = t − t_k ∈ [0, h] and the jerk j_k = (q̈_{k+1} − q̈_k)/h, the motion is the cubic

    q(τ)  = q_k + q̇_k τ + ½ q̈_k τ² + ⅙ j_k τ³
    q̇(τ)  = q̇_k + q̈_k τ + ½ j_k τ²
    q̈(τ)  = q̈_k + j_k τ                                         (linear acceleration)

and the collocation defects are the exact integrals of that linear acceleration
(trapezoidal for q̇, its matching cubic for q)::

    q̇_{k+1} = q̇_k + h (q̈_k + q̈_{k+1}) / 2
    q_{k+1} = q_k + h q̇_k + h² (2 q̈_k + q̈_{k+1}) / 6

So the states (q, q̇) are continuous, q is a C² cubic spline, and the torques are the inverse
dynamics τ = τ(q, q̇, q̈) of eq. (9) evaluated on that very cubic: the dynamics hold exactly at
every instant, and the only thing sampled is the torque *limit*, checked at ``points`` instants
inside each interval (σ = 0, 1/K, …, (K−1)/K, plus the last node). :func:`to_ppoly` hands the
same cubic to :class:`r2opt.Trajectory`, so the dense scorer sees what IPOPT optimised.

The formulas are plain arithmetic: they evaluate numpy arrays and CasADi symbols alike.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.interpolate import PPoly

__all__ = ["defects", "interval_point", "to_ppoly", "check_fractions", "simpson_rule"]


def defects(q0: Any, v0: Any, a0: Any, q1: Any, v1: Any, a1: Any, h: Any) -> tuple[Any, Any]:
    """The two collocation defects of one interval (zero when the nodes are consistent).

    Returns ``(dq, dv)`` with dq = q_k + h q̇_k + h²(2q̈_k + q̈_{k+1})/6 − q_{k+1} and
    dv = q̇_k + h (q̈_k + q̈_{k+1})/2 − q̇_{k+1}.
    """
    dq = q0 + h * v0 + h * h * (2.0 * a0 + a1) / 6.0 - q1
    dv = v0 + 0.5 * h * (a0 + a1) - v1
    return dq, dv


def interval_point(q0: Any, v0: Any, a0: Any, a1: Any, h: Any, sigma: float) -> tuple[Any, Any, Any]:
    """q, q̇, q̈ of the interval's cubic at τ = σ h (σ in [0, 1])."""
    tau = sigma * h
    jerk_tau = (a1 - a0) * sigma  # j_k τ
    q = q0 + v0 * tau + 0.5 * a0 * tau * tau + jerk_tau * tau * tau / 6.0
    qd = v0 + a0 * tau + 0.5 * jerk_tau * tau
    qdd = a0 + jerk_tau
    return q, qd, qdd


def check_fractions(points: int) -> np.ndarray:
    """σ = 0, 1/K, …, (K−1)/K: where each interval's torque limits are imposed (K = ``points``)."""
    if not (isinstance(points, int) and points >= 1):
        raise ValueError(f"torque check points per interval must be an integer >= 1, got {points!r}")
    return np.arange(points) / points


def simpson_rule(panels: int) -> tuple[np.ndarray, np.ndarray]:
    """Composite Simpson on one interval with P panels: σ_j = j/(2P), weights (1, 4, 2, …, 4, 1)/(6P) of h."""
    if not (isinstance(panels, int) and panels >= 1):
        raise ValueError(f"Simpson panels per interval must be an integer >= 1, got {panels!r}")
    sigma = np.arange(2 * panels + 1) / (2 * panels)
    w = np.where(np.arange(2 * panels + 1) % 2 == 1, 4.0, 2.0)
    w[0] = w[-1] = 1.0
    return sigma, w / (6.0 * panels)


def to_ppoly(T: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> PPoly:
    """The transcription's cubic as a :class:`scipy.interpolate.PPoly` on [0, T].

    Parameters
    ----------
    T : float
        Duration; the N intervals are uniform, h = T/N.
    q, qd, qdd : arrays (N+1, 2)
        Node values. The cubic of interval k starts from (q_k, q̇_k, q̈_k) and ends at q̈_{k+1}; it
        meets q_{k+1}, q̇_{k+1} exactly when the defects vanish (to IPOPT's tolerance otherwise).
    """
    q, qd, qdd = (np.asarray(a, dtype=float) for a in (q, qd, qdd))
    n = q.shape[0] - 1
    h = T / n
    jerk = np.diff(qdd, axis=0) / h
    c = np.stack([jerk / 6.0, 0.5 * qdd[:-1], qd[:-1], q[:-1]], axis=0)
    return PPoly(c, np.linspace(0.0, T, n + 1))
