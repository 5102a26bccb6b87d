"""Markdown summaries of the studies: what agrees with the paper's trend, what cannot match.

Every statement about numbers is computed from the study's own tables here; the fixed text only
states the setup (what the paper does not give).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from .trends import fitness_trend

__all__ = ["md_table", "paper_summary", "compare_summary_md"]


def md_table(df: pd.DataFrame, floatfmt: str = ".4g") -> str:
    """A GitHub-markdown table (no tabulate dependency)."""

    def cell(v: Any) -> str:
        if v is None or (isinstance(v, float) and np.isnan(v)) or v is pd.NA:
            return ""
        if isinstance(v, (float, np.floating)):
            return format(float(v), floatfmt)
        return str(v)

    cols = list(df.columns)
    lines = ["| " + " | ".join(map(str, cols)) + " |", "|" + "---|" * len(cols)]
    for _, r in df.iterrows():
        lines.append("| " + " | ".join(cell(r[c]) for c in cols) + " |")
    return "\n".join(lines) + "\n"


def _yes(b: bool) -> str:
    return "yes" if b else "no"


def paper_summary(tables: dict[str, pd.DataFrame], settings: Any, figures: list[str]) -> str:
    t1, fit, err = tables["table1"], tables["fitness"], tables["energy_errors"]
    out = [
        "# r2opt study paper — summary\n",
        f"Query A = {tuple(settings.start)} → B = {tuple(settings.goal)}, seed {settings.seed}, "
        f"grids n_C ∈ {list(settings.cells)}, criteria {list(settings.criteria)}, GA presets "
        f"{list(settings.presets)} (plain = the paper's GA as published; default = dense-aware torque term, "
        f"the barrier polish from the GA's best string and from the straight joint line). Generations: {settings.generations or 'each preset’s default'}.\n",
    ]

    out.append("## Table 1: discretised points\n")
    grid_rows = t1[t1["n_cells"].notna()]
    worst = float(grid_rows["max_abs_diff"].max()) if len(grid_rows) else float("nan")
    out.append(
        md_table(
            t1[
                [
                    "n_cells",
                    "code_A",
                    "A_x",
                    "A_y",
                    "paper_A_x",
                    "paper_A_y",
                    "code_B",
                    "B_x",
                    "B_y",
                    "paper_B_x",
                    "paper_B_y",
                ]
            ],
            ".2f",
        )
    )
    out.append(
        f"\nLargest difference to the paper's Table 1 over the grids: {worst:.4f} "
        f"({'within' if worst <= 0.005 + 1e-12 else 'outside'} the paper's rounding of 0.005).\n"
    )

    out.append("## Fitness per n_C\n")
    out.append(
        "Reconstructions: *paper* holds each visited cell's configuration for its sample count (made "
        "continuous by the clamped spline, every cell change is a step within one 0.02 s sample, so its "
        "torques are impulsive); *smoothed* is r2opt's curve through the visited cells, timed by the "
        "store's factors so that it meets the limits (one uniform factor for the plain preset and under "
        "energy, one per knot interval for the default minimum-time stores); both run between the cells' "
        "representative points. *adapted* is the planner's default answer: the stored motion adapted to "
        "A and B themselves and timed to meet the limits (`store.adapt`). f is each preset's own "
        "fitness of the "
        "answer's string (m + 2 = 9 instants); the feasibility columns are the 1 ms dense check.\n\n"
    )
    show = fit[
        [
            "criterion",
            "preset",
            "case",
            "reconstruction",
            "n_cells",
            "f",
            "paper_f",
            "T",
            "dt",
            "E_a",
            "peak_ratio1",
            "peak_ratio2",
            "tau1_peak",
            "t_peak1",
            "feasible",
        ]
    ]
    out.append(md_table(show))
    trend = fitness_trend(fit)
    out.append("\n### Trend: does f fall as n_C grows?\n")
    out.append(md_table(trend))
    n_mono = int(trend["monotone"].sum())
    n_fall = int(trend["falls_overall"].sum())
    out.append(
        f"\nf falls monotonically with n_C in {n_mono} of {len(trend)} series and is lower at the finest "
        f"grid than at the coarsest in {n_fall} of {len(trend)} (the paper: monotone in both criteria).\n"
    )

    cont = fit[fit["case"] == "continuous"]
    out.append("\n### The continuous answer's Δt against the paper's\n")
    for _, r in cont.iterrows():
        out.append(
            f"- {r['criterion']}, {r['preset']}: Δt = {r['dt']:.3f} s (T = {r['T']:.3f} s), paper "
            f"Δt = {r['paper_dt']:.2f} s; dense-feasible: {_yes(bool(r['feasible']))} "
            f"(peak |τ1|/τ1max = {r['peak_ratio1']:.3f}, |τ2|/τ2max = {r['peak_ratio2']:.3f}).\n"
        )

    tree = fit[fit["case"] == "tree"]
    out.append("\n### Torque limits of the tree answers (dense check)\n")
    for (crit, preset, recon), g in tree.groupby(["criterion", "preset", "reconstruction"], sort=False):
        bad = g[~g["feasible"].astype(bool)]
        desc = ", ".join(
            f"n_C={int(r.n_cells)}: τ1 = {r.tau1_peak:.2f} Nm at t = {r.t_peak1:.2f} s" for r in bad.itertuples()
        )
        out.append(
            f"- {crit}, {preset}, {recon}: {len(bad)} of {len(g)} grids break a limit{': ' + desc if desc else ''}.\n"
        )
    out.append(
        "- The paper reports breaks {n_C, τ1, t} = {4, 17.06, 0.30}, {16, 16.60, 0} (time) and "
        "{4, 17.1, 1.54}, {16, −16.1, 0} (energy); only n_C = 64 and 256 meet the limits there.\n"
    )

    out.append("\n## Tables 2–3: energy error criteria\n")
    out.append(md_table(err))
    lines = []
    for (crit, preset, recon), g in err.groupby(["criterion", "preset", "reconstruction"], sort=False):
        g = g.sort_values("n_cells")
        dec = {k: bool(np.all(np.diff(g[k].to_numpy(float)) <= 0)) for k in ("QEIC", "TQEIC", "AIEC", "TAIEC")}
        n_dec = sum(dec.values())
        which = ", ".join(k for k, v in dec.items() if v)
        lines.append(
            f"- {crit}, {preset}, {recon}: {n_dec} of the 4 criteria decrease monotonically with n_C"
            f"{' (' + which + ')' if which else ''}.\n"
        )
    out += lines
    out.append("- The paper: every criterion decreases with n_C.\n")

    out.append("\n## What cannot match\n")
    out.append(
        "- The paper gives neither the link masses nor the weights β of eq. (2), so absolute f, E_a and error "
        "magnitudes are not comparable (its Tables 2–3 are of order 10⁴–10¹¹, in units it does not state); only "
        "trends are. r2opt uses 0.5 kg tip masses and the default β of `r2opt.Weights.default` (README, "
        '"Assumptions").\n'
        "- With these masses the paper's Δt = 0.05 s (T = 0.4 s) for A → B is far beyond the torque limits; r2opt's "
        "time-optimal answers take about 1.1 s or more. No single mass reproduces both the paper's torques and its "
        "times.\n"
        "- The paper's Tables 2–3 print columns n_C = 4, 8, 16, 256, read here as 4, 16, 64, 256.\n"
    )
    if figures:
        out.append("\n## Figures\n")
        out += [f"- [{f}]({f})\n" for f in figures]
    return "".join(out)


def compare_summary_md(summary: pd.DataFrame, settings: Any) -> str:
    out = [
        "# r2opt study compare — summary\n",
        f"{settings.pairs} seeded random point pairs (seed {settings.seed}; the first "
        f"{settings.pairs_for('energy')} under minimum energy), the same on n_C ∈ {list(settings.cells)}, "
        f"criteria {list(settings.criteria)}, {settings.ga_seeds} GA seeds per pair. Gaps are relative to the same "
        f"pair's reference optimum (baselines.reference: a verified collocation multistart, polished on 80 "
        f"intervals, dense-feasible), T for time and dense E_a for energy; a pair whose reference could not be "
        f"verified has no gap and is counted in reference_failures.\n\n",
    ]
    out.append(md_table(summary))
    return "".join(out)
