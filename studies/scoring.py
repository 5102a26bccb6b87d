"""One row of figures for any trajectory: the paper's fitness (m + 2 instants) and the dense check.

Every study row of every method goes through :func:`trajectory_row`, so the columns mean the same
thing everywhere (README, "CSV columns").
"""

from __future__ import annotations

from typing import Any

import numpy as np

import r2opt

__all__ = ["FIGURE_COLUMNS", "samples_table", "trajectory_row"]

FIGURE_COLUMNS: tuple[str, ...] = (
    "f",
    *r2opt.PART_NAMES,
    "T",
    "E_a",
    "dt",
    "E_a_dense",
    "peak_ratio1",
    "peak_ratio2",
    "tau1_peak",
    "t_peak1",
    "tau2_peak",
    "t_peak2",
    "excess_max",
    "feasible",
)


def trajectory_row(traj: r2opt.Trajectory, arm: r2opt.Arm, spec: r2opt.FitnessSpec) -> dict[str, Any]:
    """f and its six parts from the trajectory's string (``spec``), T, E_a, Δt, and the dense figures.

    ``E_a`` is the string's E_a of eq. (3); ``E_a_dense`` is ∫Σ|τ_i q̇_i| dt on the 1 ms grid.
    """
    fb = r2opt.score_trajectory(traj, arm, spec)
    dense = r2opt.dense_figures(traj, arm)
    row: dict[str, Any] = {k: float(np.asarray(v)) for k, v in fb.as_dict().items()}
    row["dt"] = traj.duration / spec.n
    row.update(
        E_a_dense=dense.E_a,
        peak_ratio1=dense.peak_ratio1,
        peak_ratio2=dense.peak_ratio2,
        tau1_peak=dense.tau1_peak,
        t_peak1=dense.t_peak1,
        tau2_peak=dense.tau2_peak,
        t_peak2=dense.t_peak2,
        excess_max=dense.excess_max,
        feasible=dense.feasible,
    )
    return row


def samples_table(traj: r2opt.Trajectory, arm: r2opt.Arm, dt: float = 0.01):
    """The trajectory as a table of samples: t, q1, q2, x, y, tau1, tau2 (pandas DataFrame)."""
    import pandas as pd

    s = traj.sample(dt)
    tau = r2opt.inverse_dynamics(arm, s.q, s.qd, s.qdd)
    p = r2opt.forward(arm, s.q)
    return pd.DataFrame(
        {"t": s.t, "q1": s.q[:, 0], "q2": s.q[:, 1], "x": p[:, 0], "y": p[:, 1], "tau1": tau[:, 0], "tau2": tau[:, 1]}
    )
