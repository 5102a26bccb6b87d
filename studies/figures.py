"""PNG figures of the studies (matplotlib is imported here only, inside the functions)."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

import r2opt

__all__ = ["paper_figures", "gap_figure", "FIGURE_KINDS", "GAP_METHODS"]

#: the paper's figures 3–10, per criterion: {x, y} path, q(t), q̇(t), τ(t), E_a(t)
FIGURE_KINDS: tuple[str, ...] = ("path", "positions", "velocities", "torques", "energy")


def _pyplot():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def paper_figures(
    curves: Mapping[str, r2opt.Trajectory], arm: r2opt.Arm, out_dir: Path, prefix: str, title: str, dt: float = 2e-3
) -> list[Path]:
    """Write the five figure kinds for the labelled trajectories; returns the PNG paths.

    Parameters
    ----------
    curves : label → Trajectory, drawn in the given order (e.g. "n_C=∞", "n_C=4", …)
    prefix : file-name prefix, e.g. ``"time_plain"`` → ``time_plain_torques.png``
    """
    plt = _pyplot()
    out_dir = Path(out_dir)
    samples = {}
    for label, traj in curves.items():
        s = traj.sample(dt)
        tau = r2opt.inverse_dynamics(arm, s.q, s.qd, s.qdd)
        p = r2opt.forward(arm, s.q)
        e = r2opt.cumulative_energy(traj, arm, s.t)
        samples[label] = (s, tau, p, e)
    paths = []
    for kind in FIGURE_KINDS:
        if kind == "path":
            fig, ax = plt.subplots(figsize=(5.5, 5.5))
            th = np.linspace(0, 2 * np.pi, 400)
            ax.plot(arm.reach * np.cos(th), arm.reach * np.sin(th), color="0.8", lw=1, label="reach")
            for label, (_s, _tau, p, _e) in samples.items():
                ax.plot(p[:, 0], p[:, 1], label=label)
                ax.plot(p[0, 0], p[0, 1], "o", color=ax.lines[-1].get_color(), ms=3)
            ax.set_aspect("equal")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
            axes = [ax]
        else:
            n_ax = 1 if kind == "energy" else 2
            fig, axs = plt.subplots(n_ax, 1, figsize=(7, 2.6 * n_ax + 0.6), sharex=True, squeeze=False)
            axes = list(axs[:, 0])
            for label, (s, tau, _p, e) in samples.items():
                if kind == "energy":
                    axes[0].plot(s.t, e, label=label)
                    continue
                data = {"positions": s.q, "velocities": s.qd, "torques": tau}[kind]
                for j in range(2):
                    axes[j].plot(s.t, data[:, j], label=label)
            unit = {"positions": "rad", "velocities": "rad/s", "torques": "Nm", "energy": "J"}[kind]
            sym = {"positions": "q", "velocities": "q̇", "torques": "τ"}.get(kind)
            if kind == "energy":
                axes[0].set_ylabel(f"E_a(t) ({unit})")
            else:
                for j in range(2):
                    axes[j].set_ylabel(f"{sym}{j + 1} ({unit})")
                    if kind == "torques":
                        lim = arm.tau_max[j]
                        for sgn in (1, -1):
                            axes[j].axhline(sgn * lim, color="k", ls="--", lw=0.8)
            axes[-1].set_xlabel("t (s)")
        for ax in axes:
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7, loc="best")
        fig.suptitle(f"{title}: {kind}", fontsize=10)
        fig.tight_layout()
        path = out_dir / f"{prefix}_{kind}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


#: the methods drawn by :func:`gap_figure`, when present
GAP_METHODS: tuple[str, ...] = (
    "tree-adapted/default",
    "tree-refined/default",
    "tree-refined-shooting/default",
    "tree-smoothed/default",
    "ga/default",
    "collocation-cold",
    "retime-line",
)


def gap_figure(summary, out_dir: Path, methods: tuple[str, ...] = GAP_METHODS) -> Path:
    """``compare_gap.png``: per criterion, each method's median T (or dense E_a) over the reference against n_C.

    ``summary`` is the compare study's summary table (columns criterion, n_cells, method, gap_median).
    """
    plt = _pyplot()
    crits = [c for c in ("time", "energy") if c in set(summary["criterion"])]
    fig, axs = plt.subplots(1, len(crits), figsize=(5.2 * len(crits), 4.0), squeeze=False)
    for ax, crit in zip(axs[0], crits):
        s = summary[summary["criterion"] == crit]
        for m in methods:
            g = s[s["method"] == m].sort_values("n_cells")
            if len(g) and np.isfinite(g["gap_median"]).any():
                ax.plot(g["n_cells"], 1.0 + g["gap_median"], "o-", label=m, ms=4)
        ax.set_xscale("log", base=2)
        ax.set_yscale("log")
        ax.set_xlabel("n_C (cells)")
        ax.set_ylabel("median T / reference" if crit == "time" else "median dense E_a / reference")
        ax.set_title(f"minimum {crit}")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    fig.tight_layout()
    path = Path(out_dir) / "compare_gap.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
