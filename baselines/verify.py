r"""The dense verification of a collocation answer, and how its transcription is refined.

The collocation NLP imposes |τ_i| ≤ τ_i,max at K check points of each interval; between them the
torque of the cubic can exceed the limit, and the cubic can leave the joint range between nodes.
A *verified* solve checks the converged answer on r2opt's dense grid (1 ms and the breakpoints,
:func:`r2opt.dense_figures`'s rule) interval by interval:

    r_{k,i} = max_{t ∈ interval k} |τ_i(t)| / τ_i,max,      a_{k,i} = max_{t ∈ interval k} |q_i(t)|

and passes when max r ≤ 1 + tol (tol = 10⁻³, :data:`r2opt.FEASIBILITY_TOL`) and max a ≤ π + 10⁻⁹.
Otherwise the transcription is refined by tightening the bounds of the rows that exist, so the NLP
is not rebuilt: every torque row of a failing (k, i) gets its bound divided by
r_{k,i} (1 + margin) — the check points of that interval then keep the dense peak near the true
limit — and the node bounds of q_i at both ends of an interval that leaves the range are moved
inside by the excess. The solve continues warm from the answer (primal and multipliers) and is
checked again, up to ``resolves`` times. Tightened bounds belong to that one solve.

Minimum energy also needs the objective to be honest: the answer's dense energy
E_a = ∫ Σ|τ_i q̇_i| dt must agree with the NLP's Simpson quadrature within ``quadrature_tol``
(0.5 %); a disagreement cannot be fixed by a bound, so it fails the check with its own status.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from r2opt import FEASIBILITY_TOL, Arm, Trajectory, inverse_dynamics
from r2opt.dense import RANGE_SLACK
from r2opt.trajectory import DEFAULT_DENSE_DT

__all__ = ["VerifySettings", "IntervalPeaks", "interval_peaks", "RESOLVE_LIMIT_STATUS", "QUADRATURE_STATUS"]

#: the status of a verified solve whose answer still fails the dense check after its last re-solve
RESOLVE_LIMIT_STATUS = "Verify_Resolve_Limit"
#: the status of a minimum-energy answer whose dense energy disagrees with its quadrature
QUADRATURE_STATUS = "Verify_Quadrature_Mismatch"


@dataclass(frozen=True)
class VerifySettings:
    """Settings of the dense verification (module docstring).

    Parameters
    ----------
    resolves : int
        Re-solves allowed after the first solve (0: check only, never refine).
    tol : float
        Relative slack of the torque limits for passing (r2opt's rule, 10⁻³).
    margin : float
        A failing interval's bounds are divided by r (1 + margin): a little past the measured
        excess, so one re-solve usually suffices.
    dt : float
        Dense grid step [s].
    quadrature_tol : float
        Minimum energy: the largest accepted |E_dense − E_nodes| / E_dense.
    """

    resolves: int = 8
    tol: float = FEASIBILITY_TOL
    margin: float = 2e-4
    dt: float = DEFAULT_DENSE_DT
    quadrature_tol: float = 5e-3

    def __post_init__(self) -> None:
        if not (isinstance(self.resolves, int) and self.resolves >= 0):
            raise ValueError(f"VerifySettings.resolves must be an integer >= 0, got {self.resolves!r}")
        for name in ("tol", "dt", "quadrature_tol"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"VerifySettings.{name} must be a positive finite number, got {v!r}")
        if not (isinstance(self.margin, (int, float)) and 0.0 <= self.margin < 0.1):
            raise ValueError(f"VerifySettings.margin must lie in [0, 0.1), got {self.margin!r}")


@dataclass(frozen=True)
class IntervalPeaks:
    """Per-interval dense maxima of one collocation answer.

    Attributes
    ----------
    ratio : array (N, 2)
        r_{k,i} = max |τ_i|/τ_i,max over interval k.
    angle : array (N, 2)
        a_{k,i} = max |q_i| over interval k.
    energy : float
        Dense E_a = ∫ Σ|τ_i q̇_i| dt (trapezoid on the same grid as :func:`r2opt.dense_figures`).
    """

    ratio: np.ndarray
    angle: np.ndarray
    energy: float

    @property
    def peak_ratio(self) -> float:
        return float(self.ratio.max())

    def range_ok(self) -> bool:
        return bool(np.all(self.angle <= np.pi + RANGE_SLACK))


def interval_peaks(traj: Trajectory, arm: Arm, dt: float = DEFAULT_DENSE_DT) -> IntervalPeaks:
    """Dense maxima of ``traj`` per knot interval, on the grid of :func:`r2opt.dense_figures`.

    A grid point on a knot counts for both intervals that meet there.
    """
    knots = traj.knots
    n = len(knots) - 1
    t = np.union1d(traj.grid(dt), knots)
    s = traj.sample(t=t)
    tau = inverse_dynamics(arm, s.q, s.qd, s.qdd)
    ratio = np.abs(tau) / np.asarray(arm.tau_max)
    angle = np.abs(s.q)
    right = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, n - 1)  # the interval a point starts
    left = np.clip(np.searchsorted(knots, t, side="left") - 1, 0, n - 1)  # the interval a knot ends
    r = np.zeros((n, 2))
    a = np.zeros((n, 2))
    for idx in (right, left):
        np.maximum.at(r, idx, ratio)
        np.maximum.at(a, idx, angle)
    power = np.abs(tau * s.qd).sum(axis=-1)
    energy = float(np.trapezoid(power, t)) if len(t) > 1 else 0.0
    return IntervalPeaks(ratio=r, angle=a, energy=energy)
