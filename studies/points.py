"""Random query points of the studies: uniform by area on the arm's reachable annulus."""

from __future__ import annotations

import numpy as np

from r2opt import Arm

__all__ = ["random_points"]


def random_points(arm: Arm, n: int, seed: int | np.random.Generator) -> np.ndarray:
    """``n`` points uniform (by area) on the reachable annulus r_in ≤ |p| ≤ r_out, shape (n, 2).

    r = √U(r_in², r_out²) (shrunk by 1e-9 to stay inside the reach), θ = U(−π, π); ``seed`` is a seed
    or a :class:`numpy.random.Generator` to draw from (the radii of all n points first, then the angles).
    """
    rng = np.random.default_rng(seed)
    lo, hi = arm.inner_reach, arm.reach
    r = np.sqrt(rng.uniform(lo * lo, hi * hi, n)) * (1 - 1e-9)
    th = rng.uniform(-np.pi, np.pi, n)
    return np.stack([r * np.cos(th), r * np.sin(th)], axis=-1)
