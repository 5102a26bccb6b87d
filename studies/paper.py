"""``r2opt study paper``: the paper's section 8 on r2opt's defaults.

For the paper's query A → B (Table 1), each criterion and each GA preset ("plain": the paper's GA
as published; "default": r2opt's dense-aware torque term, 100 generations and the barrier polish from the GA's best string
and from the straight joint line):

* the continuous answer (the GA on A → B itself, the paper's "n_C = ∞"),
* the tree answers for n_C ∈ ``cells``: the paper's reconstruction (each visited cell's
  configuration held for its sample count), r2opt's smoothed one (both between the cells'
  representative points) and the planner's adapted answer between A and B themselves, from stores
  of the pairs into B's cell and the cells around it, whose pairs the adapted answer screens
  (:func:`store.substore_goals`; answers are those of the full store),
* every answer scored by the one scorer (f and its six parts, T, E_a, the dense torque check) and
  the energy error criteria of Tables 2–3 against the continuous answer.

Outputs (README, "CSV columns"): ``table1.csv``, ``fitness.csv``, ``energy_errors.csv``, PNG figures
``<criterion>_<preset>_<kind>.png``, ``summary.md`` and ``manifest.json``.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

import ga
import r2opt
from store import Grid, cached_store, substore_goals

from . import paper_values as PV
from .figures import paper_figures
from .manifest import write_manifest
from .scoring import trajectory_row
from .settings import PaperSettings, build_settings_for, ga_settings_for, settings_dict
from .summary import paper_summary

__all__ = ["run_paper", "table1"]

log = logging.getLogger(__name__)

ProgressFactory = Callable[[str], Callable[[int, int], None] | None]


def table1(cells, start, goal, arm: r2opt.Arm) -> pd.DataFrame:
    """Table 1: the representative points of A's and B's cells per n_C, ours beside the paper's."""
    rows = []
    for n in cells:
        grid = Grid(n, arm)
        a = grid.representative(grid.cell_of(np.asarray(start)))
        b = grid.representative(grid.cell_of(np.asarray(goal)))
        pa, pb = PV.TABLE1.get(n, ((np.nan, np.nan), (np.nan, np.nan)))
        rows.append(
            dict(
                n_cells=n,
                A_x=a[0],
                A_y=a[1],
                B_x=b[0],
                B_y=b[1],
                paper_A_x=pa[0],
                paper_A_y=pa[1],
                paper_B_x=pb[0],
                paper_B_y=pb[1],
                code_A=grid.code(grid.cell_of(np.asarray(start))),
                code_B=grid.code(grid.cell_of(np.asarray(goal))),
            )
        )
    rows.append(
        dict(
            n_cells=None,
            A_x=start[0],
            A_y=start[1],
            B_x=goal[0],
            B_y=goal[1],
            paper_A_x=PV.TABLE1[None][0][0],
            paper_A_y=PV.TABLE1[None][0][1],
            paper_B_x=PV.TABLE1[None][1][0],
            paper_B_y=PV.TABLE1[None][1][1],
            code_A="",
            code_B="",
        )
    )
    df = pd.DataFrame(rows)
    df["max_abs_diff"] = np.nanmax(
        np.abs(
            df[["A_x", "A_y", "B_x", "B_y"]].to_numpy(float)
            - df[["paper_A_x", "paper_A_y", "paper_B_x", "paper_B_y"]].to_numpy(float)
        ),
        axis=1,
    )
    df["n_cells"] = df["n_cells"].astype("Int64")
    return df


def run_paper(
    settings: PaperSettings, out_dir: Path, *, cache: str | Path | None = None, progress: ProgressFactory | None = None
) -> dict[str, pd.DataFrame]:
    """Run the paper study into ``out_dir``; returns its tables by name (also written as CSV).

    Every solve, store and score uses ``settings.arm``.
    """
    started = time.time()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = settings.arm
    A, B = np.asarray(settings.start, float), np.asarray(settings.goal, float)
    r2opt.check_point(arm, A, "start")
    r2opt.check_point(arm, B, "goal")
    prog = progress or (lambda label: None)

    t1 = table1(settings.cells, A, B, arm)
    rows: list[dict[str, Any]] = []
    eec_rows: list[dict[str, Any]] = []
    figures: list[str] = []
    seeds: dict[str, int] = {}
    for criterion in settings.criteria:
        for preset in settings.presets:
            gs = ga_settings_for(preset, settings.generations)
            spec = gs.spec(criterion)
            t0 = time.perf_counter()
            cont = ga.solve(A, B, criterion, gs, seed=settings.seed, arm=arm)
            base = dict(criterion=criterion, preset=preset)
            rows.append(
                {
                    **base,
                    "n_cells": None,
                    "case": "continuous",
                    "reconstruction": "ga",
                    **trajectory_row(cont.trajectory, arm, spec),
                    "time_s": time.perf_counter() - t0,
                    "paper_f": PV.FITNESS[criterion][None],
                    "paper_dt": PV.DT[criterion],
                    "cells_visited": None,
                }
            )
            seeds[f"{criterion}/{preset}/continuous"] = settings.seed
            curves = {"n_C=∞ (GA)": cont.trajectory}
            for n in settings.cells:
                grid = Grid(n, arm)
                st = cached_store(
                    n,
                    criterion,
                    gs,
                    settings.seed,
                    goals=substore_goals(grid, [B]),
                    arm=arm,
                    workers=settings.workers,
                    directory=cache,
                    settings=build_settings_for(preset),
                    progress=prog(f"build n_C={n} {criterion} {preset}"),
                )
                planner = st.planner()
                for recon in ("paper", "smoothed", "adapted"):
                    t0 = time.perf_counter()
                    ans = planner.query(A, B, method=recon)
                    latency = time.perf_counter() - t0
                    traj = ans.trajectory
                    brk = PV.TORQUE_BREAKS[criterion].get(n, (np.nan, np.nan))
                    rows.append(
                        {
                            **base,
                            "n_cells": n,
                            "case": "tree",
                            "reconstruction": recon,
                            **trajectory_row(traj, arm, spec),
                            "time_s": latency,
                            "paper_f": PV.FITNESS[criterion].get(n, np.nan),
                            "paper_dt": np.nan,
                            "paper_tau1_break": brk[0],
                            "paper_t_break": brk[1],
                            "cells_visited": len(ans.cells),
                        }
                    )
                    eec = r2opt.energy_error_criteria(traj, cont.trajectory, arm)
                    eec_rows.append(
                        {
                            **base,
                            "n_cells": n,
                            "reconstruction": recon,
                            **eec,
                            **{f"paper_{k}": PV.ENERGY_ERRORS[criterion][k].get(n, np.nan) for k in eec},
                        }
                    )
                    if recon == "adapted":
                        curves[f"n_C={n}"] = traj
            if settings.figures:
                title = f"{criterion} optimisation, {preset} GA (trees: adapted answers)"
                figures += [p.name for p in paper_figures(curves, arm, out_dir, f"{criterion}_{preset}", title)]
    fitness = pd.DataFrame(rows)
    fitness["n_cells"] = fitness["n_cells"].astype("Int64")
    errors = pd.DataFrame(eec_rows)
    tables = {"table1": t1, "fitness": fitness, "energy_errors": errors}
    for name, df in tables.items():
        df.to_csv(out_dir / f"{name}.csv", index=False)
    (out_dir / "summary.md").write_text(paper_summary(tables, settings, figures))
    write_manifest(
        out_dir,
        "paper",
        settings_dict(settings),
        started,
        {
            "seeds": seeds,
            "figures": figures,
            "arm": arm.to_dict(),
            "ga_settings": {p: settings_dict(ga_settings_for(p, settings.generations)) for p in settings.presets},
        },
    )
    log.info("paper study written to %s", out_dir)
    return tables
