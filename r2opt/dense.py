r"""Continuous figures of any trajectory on a dense resampling, and the energy error criteria.

Every trajectory, whatever produced it, is judged here on its own interpolant sampled every
``dt`` (1 ms by default), plus its breakpoints (where a piecewise interpolant can peak):

* T                      its duration
* E_a = ∫ Σ_i |τ_i q̇_i| dt            (trapezoid rule on the dense grid)
* peak ratio_i = max_t |τ_i(t)| / τ_i,max, with the signed torque and the time of the peak
* excess = ∫ Σ_i max(0, |τ_i| − τ_i,max) dt,   and its largest instantaneous value
* joint range: both angles inside [−π, π] all along
* feasible: peak ratio_i ≤ 1 + tol on both joints and the joint range kept

Energy error criteria of Tables 2–3: with E(t) = ∫_0^t Σ_i |τ_i q̇_i| dt for the quantised (tree)
trajectory E_q and the continuous (GA) one E_c on a common grid (the shorter held at its final
value), e(t) = E_q(t) − E_c(t) and

    QEIC = ∫ e² dt,  TQEIC = ∫ t e² dt,  AIEC = ∫ |e| dt,  TAIEC = ∫ t |e| dt.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .arm import Arm
from .dynamics import inverse_dynamics
from .trajectory import DEFAULT_DENSE_DT, Trajectory

__all__ = [
    "DenseFigures",
    "dense_figures",
    "cumulative_energy",
    "energy_error_criteria",
    "FEASIBILITY_TOL",
]

#: relative slack on the torque limits for "feasible" (0.1 %): solvers meet limits to round-off
FEASIBILITY_TOL = 1e-3
#: absolute slack of the joint-range test |q| ≤ π + RANGE_SLACK (round-off of angles at ±π)
RANGE_SLACK = 1e-9


@dataclass(frozen=True)
class DenseFigures:
    """Continuous figures of one trajectory (see the module docstring)."""

    T: float
    E_a: float
    peak_ratio1: float
    peak_ratio2: float
    tau1_peak: float
    tau2_peak: float
    t_peak1: float
    t_peak2: float
    excess_integral: float
    excess_max: float
    joint_range_ok: bool
    feasible: bool

    @property
    def peak_ratio(self) -> float:
        """max over joints of |τ_i| / τ_i,max."""
        return max(self.peak_ratio1, self.peak_ratio2)

    def as_dict(self) -> dict[str, float | bool]:
        return asdict(self)


def _dense_grid(traj: Trajectory, dt: float) -> np.ndarray:
    return np.union1d(traj.grid(dt), traj.knots)


def dense_figures(
    traj: Trajectory, arm: Arm, dt: float = DEFAULT_DENSE_DT, tol: float = FEASIBILITY_TOL
) -> DenseFigures:
    """Dense continuous figures of ``traj`` for ``arm`` (module docstring)."""
    t = _dense_grid(traj, dt)
    s = traj.sample(t=t)
    tau = inverse_dynamics(arm, s.q, s.qd, s.qdd)
    tau_max = np.array(arm.tau_max)
    power = np.abs(tau * s.qd).sum(axis=-1)
    ratio = np.abs(tau) / tau_max
    k = ratio.argmax(axis=0)
    excess = np.maximum(np.abs(tau) - tau_max, 0.0).sum(axis=-1)
    range_ok = bool(np.all(np.abs(s.q) <= np.pi + RANGE_SLACK))
    peak = ratio.max(axis=0)
    return DenseFigures(
        T=traj.duration,
        E_a=float(np.trapezoid(power, t)) if len(t) > 1 else 0.0,
        peak_ratio1=float(peak[0]),
        peak_ratio2=float(peak[1]),
        tau1_peak=float(tau[k[0], 0]),
        tau2_peak=float(tau[k[1], 1]),
        t_peak1=float(t[k[0]]),
        t_peak2=float(t[k[1]]),
        excess_integral=float(np.trapezoid(excess, t)) if len(t) > 1 else 0.0,
        excess_max=float(excess.max()),
        joint_range_ok=range_ok,
        feasible=bool(range_ok and np.all(peak <= 1.0 + tol)),
    )


def cumulative_energy(traj: Trajectory, arm: Arm, t: np.ndarray) -> np.ndarray:
    """E(t) = ∫_0^t Σ|τ_i q̇_i| on the grid ``t`` (held at its final value past the duration)."""
    t = np.asarray(t, dtype=float)
    inside = _dense_grid(traj, (t[1] - t[0]) if len(t) > 1 else DEFAULT_DENSE_DT)
    s = traj.sample(t=inside)
    power = np.abs(inverse_dynamics(arm, s.q, s.qd, s.qdd) * s.qd).sum(axis=-1)
    e = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(inside))])
    return np.interp(t, inside, e)  # constant (final value) beyond the duration


def energy_error_criteria(
    quantised: Trajectory, continuous: Trajectory, arm: Arm, dt: float = DEFAULT_DENSE_DT
) -> dict[str, float]:
    """QEIC, TQEIC, AIEC, TAIEC of e(t) = E_q(t) − E_c(t) (module docstring)."""
    horizon = max(quantised.duration, continuous.duration)
    n = max(int(np.ceil(horizon / dt)), 1)
    t = np.linspace(0.0, horizon, n + 1)
    e = cumulative_energy(quantised, arm, t) - cumulative_energy(continuous, arm, t)
    return {
        "QEIC": float(np.trapezoid(e * e, t)),
        "TQEIC": float(np.trapezoid(t * e * e, t)),
        "AIEC": float(np.trapezoid(np.abs(e), t)),
        "TAIEC": float(np.trapezoid(t * np.abs(e), t)),
    }
