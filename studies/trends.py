"""The paper's trend in a study's tables: does the fitness fall as the grid is refined?"""

from __future__ import annotations

import numpy as np
import pandas as pd

__all__ = ["fitness_trend"]


def fitness_trend(fitness: pd.DataFrame) -> pd.DataFrame:
    """Per (criterion, preset, reconstruction) of the tree rows of ``fitness``: does f fall as n_C grows?

    Columns: ``cells`` and ``f`` (the series, comma-separated, by n_C), ``monotone`` (f_{k+1} ≤ f_k for
    every consecutive pair of grids), ``falls_overall`` (f at the finest grid < f at the coarsest; false
    for a single grid) and ``f_continuous`` (the continuous answer's f of that criterion and preset).
    """
    out = []
    tree = fitness[fitness["case"] == "tree"]
    for (crit, preset, recon), g in tree.groupby(["criterion", "preset", "reconstruction"], sort=False):
        g = g.sort_values("n_cells")
        f = g["f"].to_numpy(float)
        cont = fitness[
            (fitness["case"] == "continuous") & (fitness["criterion"] == crit) & (fitness["preset"] == preset)
        ]
        out.append(
            dict(
                criterion=crit,
                preset=preset,
                reconstruction=recon,
                cells=",".join(str(int(c)) for c in g["n_cells"]),
                f=",".join(f"{v:.4g}" for v in f),
                monotone=bool(np.all(np.diff(f) <= 0)),
                falls_overall=bool(f[-1] < f[0]) if len(f) > 1 else False,
                f_continuous=float(cont["f"].iloc[0]) if len(cont) else np.nan,
            )
        )
    return pd.DataFrame(out)
