"""Small statistics of the studies' summaries."""

from __future__ import annotations

import numpy as np

__all__ = ["bootstrap_median"]


def bootstrap_median(x: np.ndarray, seed: int = 0, n: int = 2000) -> tuple[float, float]:
    """The bootstrap 95 % interval (percentile method, ``n`` resamples, seeded) of the median of ``x``."""
    x = np.asarray(x, dtype=float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return (float("nan"), float("nan"))
    rng = np.random.default_rng(seed)
    meds = np.median(rng.choice(x, size=(n, len(x)), replace=True), axis=1)
    lo, hi = np.percentile(meds, [2.5, 97.5])
    return float(lo), float(hi)
