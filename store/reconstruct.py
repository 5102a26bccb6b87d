r"""Reconstructions of a cell path (section 7, step 6) and the feasibility time-scaling factors.

Given the visited cells c_1 … c_L with counts n_i and branches b_i, their configurations
q(c_i) = IK(representative(c_i), b_i), the sample period δ, S_i = n_1 + … + n_{i−1} and
N = Σ n_i:

* :func:`hold_samples` — the paper's reconstruction: N samples, q_j = q(c_i) for
  S_i ≤ j < S_i + n_i, at t_j = j δ; made continuous by the project's one rule for samples (the
  clamped cubic spline, :meth:`r2opt.Trajectory.from_samples`).
* :func:`smooth_knots` — the *cell curve*: q(c_i) at t_i = (S_i + (n_i − 1)/2) δ (the middle of
  the cell's samples) with t_1 = 0 and t_L = (N − 1) δ, times multiplied by k, joined by straight
  segments, resampled at K equally spaced instants (``BuildSettings.knots``, 9 = m + 2 by
  default: as many configurations as a GA string), the end configurations kept exactly — or, with
  per-interval factors f, the resampled knots at t_{j+1} = t_j + f_j s (s the unscaled step); made
  continuous by the same clamped cubic spline, or — where that spline would leave the joint
  range — by a shape-preserving Hermite curve (:func:`smooth_curve`). A knot per visited cell
  makes the motion follow the zig-zag between neighbouring cells' representative points, which
  the tight τ2 limit of the default arm punishes (measured at n_C = 256: median time-scaling
  factor 32 with a knot per cell, 7.5 with K = 9; docs/store.md); equal steps also keep the
  spline from swinging far out of the joint range, as it did through knots as unevenly spaced
  as the cells' dwell times.

q(c_i) includes the cell's turn: q1 moved by 2π w_i and kept in the joint range [−π, π]
(:mod:`store.paths`): a cell whose representative's q1 lies across ±π from the motion gets q1 = ±π
instead of a jump of 2π.

These mirror the compiled walk of :mod:`store.walk` operation for operation (tested).

**Time scaling.** Running a motion k times slower, q_k(t) = q(t/k), scales q̇ by 1/k and q̈ by
1/k²; the inverse dynamics τ = M(q) q̈ + C(q, q̇) q̇ + G(q) then become
τ_k = G + (τ − G)/k². With u = 1/k² ∈ (0, 1], every dense point and joint gives a linear bound
|G_i + d_i u| ≤ τ_i,max (1 − margin), d = τ − G; the largest u meeting all of them gives the
smallest k ≥ 1 (:func:`feasibility_scale`). Gravity alone stays inside the limits for the default
arm, so such a k always exists (:func:`r2opt.dense_fast.min_time_scale`). The factor is then
checked on the scaled motion by the compiled dense check (:func:`r2opt.dense_fast.dense_figures_fast`,
equal to :func:`r2opt.dense_figures` to round-off), and raised by 0.5 % steps if that still fails.
One dense check per pair when no scaling is needed, one more torque evaluation when it is.

**Per-interval time scaling** (:func:`retime_knots`, :mod:`store._retime`): each knot interval its
own factor, found from the uniform answer by a damped compiled iteration and kept only when the
curve a query builds from it passes the dense check and is shorter.
"""

from __future__ import annotations

import numpy as np

from r2opt import DEFAULT_DENSE_DT, FEASIBILITY_TOL, Arm, Trajectory
from r2opt.dense_fast import dense_figures_fast, min_time_scale
from r2opt.kernel_params import arm_params

from ._retime import _RANGE_MARGIN, _RANGE_POINTS, knot_times, retime_loop
from .paths import CellPath
from .walk import resample_knots

__all__ = [
    "hold_samples",
    "smooth_knots",
    "smooth_curve",
    "hold_trajectory",
    "smooth_trajectory",
    "feasibility_scale",
    "retime_knots",
    "scale_to_feasible",
    "path_configs",
    "pchip_curve",
]

#: the time-scaling factor aims this far (relative) inside the torque limits
SCALE_MARGIN = 5e-4


def path_configs(path: CellPath, configs: np.ndarray) -> np.ndarray:
    """The configurations (L, 2) of a cell path's cells: each cell's configuration on the path's elbow branch,
    q1 shifted by the path's 2π turns (clipped to [−π, π])."""
    q = configs[path.cells, np.where(path.branches > 0, 0, 1)].copy()
    q[:, 0] = np.minimum(np.maximum(q[:, 0] + path.turns * (2.0 * np.pi), -np.pi), np.pi)
    return q


def hold_samples(path: CellPath, configs: np.ndarray, sample_period: float) -> tuple[np.ndarray, np.ndarray]:
    """(t (N,), q (N, 2)) of the paper's hold reconstruction (module docstring)."""
    q = np.repeat(path_configs(path, configs), path.counts, axis=0)
    return np.arange(len(q)) * sample_period, q


def smooth_knots(
    path: CellPath,
    configs: np.ndarray,
    sample_period: float,
    scale: float = 1.0,
    knots: int = 9,
    factors: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """(t (K,), q (K, 2)) of the smoothed reconstruction's knots (module docstring).

    ``scale``: one uniform factor k; ``factors`` (K − 1,): one per knot interval instead (the
    store's answer, :func:`retime_knots`), t_{j+1} = t_j + f_j s on the unscaled knot step s.
    """
    counts = path.counts.astype(np.int64)
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    step = (1.0 if factors is not None else scale) * sample_period
    t = (start + 0.5 * (counts - 1)) * step
    t[0] = 0.0
    t[-1] = (counts.sum() - 1) * step
    ck = np.concatenate([t[:, None], path_configs(path, configs)], axis=1)
    out = resample_knots(ck, knots)
    if factors is not None and len(out) >= 2:
        f = np.ascontiguousarray(factors, dtype=float)
        if f.shape != (knots - 1,):
            raise ValueError(f"factors must have shape ({knots - 1},), got {f.shape}")
        out[:, 0] = knot_times(out[-1, 0] / (knots - 1), f)
    return out[:, 0].copy(), out[:, 1:].copy()


def hold_trajectory(path: CellPath, configs: np.ndarray, sample_period: float, label: str = "hold") -> Trajectory:
    return Trajectory.from_samples(*hold_samples(path, configs, sample_period), label=label)


def pchip_curve(t: np.ndarray, q: np.ndarray, label: str) -> Trajectory:
    """Cubic Hermite through knots (t_i, q_i) with PCHIP slopes and q̇ = 0 at both ends.

    Interior slopes (per joint), h_i = t_{i+1} − t_i, d_i = (q_{i+1} − q_i)/h_i:
    m_i = 0 where d_{i−1} d_i ≤ 0, else (w1 + w2)/(w1/d_{i−1} + w2/d_i) with w1 = 2h_i + h_{i−1},
    w2 = h_i + 2h_{i−1}; m_1 = m_L = 0. The curve stays between neighbouring knot values.
    """
    t = np.asarray(t, dtype=float)
    q = np.asarray(q, dtype=float)
    if len(t) < 3:
        return Trajectory.from_samples(t, q, label=label)  # 1 point: hold; 2: the rest-to-rest cubic
    from scipy.interpolate import CubicHermiteSpline, PPoly

    h = np.diff(t)[:, None]
    d = np.diff(q, axis=0) / h
    m = np.zeros_like(q)
    w1 = 2 * h[1:] + h[:-1]
    w2 = h[1:] + 2 * h[:-1]
    same = (d[:-1] * d[1:]) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        hm = (w1 + w2) / (w1 / d[:-1] + w2 / d[1:])
    m[1:-1] = np.where(same, hm, 0.0)
    spl = CubicHermiteSpline(t - t[0], q, m, axis=0)
    return Trajectory(PPoly(spl.c, spl.x), label)


def _leaves_range(spline: Trajectory) -> bool:
    """|q| > π − 10⁻⁶ somewhere among 64 fixed fractions of every interval (fixed fractions, so the
    test does not depend on a uniform time scaling of the knots)."""
    x = np.asarray(spline.knots)
    frac = np.linspace(0.0, 1.0, _RANGE_POINTS + 1)
    pts = (x[:-1, None] + np.diff(x)[:, None] * frac[None, :]).ravel()
    return bool(np.abs(spline.poly(pts)).max() > np.pi - _RANGE_MARGIN)


def smooth_curve(t: np.ndarray, q: np.ndarray, label: str = "smooth") -> Trajectory:
    """The smoothed reconstruction's continuous motion through knots (t_i, q_i).

    The clamped cubic spline (r2opt's rule for samples) when it stays inside the joint range
    (|q| ≤ π − 10⁻⁶ at 64 fixed fractions of every interval); otherwise the shape-preserving
    cubic Hermite curve (PCHIP slopes, zero slopes at both ends), which never leaves the range of
    its knots. The test only looks at the path, so it gives the same choice for the knots at any
    uniform time scaling.
    """
    return _smooth_curve_and_kind(t, q, label)[0]


def _smooth_curve_and_kind(t: np.ndarray, q: np.ndarray, label: str = "smooth") -> tuple[Trajectory, bool]:
    """:func:`smooth_curve` and whether it is the clamped spline (False: the Hermite fallback)."""
    spline = Trajectory.from_samples(t, q, label=label)
    if len(t) < 3 or not _leaves_range(spline):
        return spline, True
    return pchip_curve(t, q, label), False


def smooth_trajectory(
    path: CellPath,
    configs: np.ndarray,
    sample_period: float,
    scale: float = 1.0,
    knots: int = 9,
    label: str = "smooth",
) -> Trajectory:
    return smooth_curve(*smooth_knots(path, configs, sample_period, scale, knots), label=label)


def feasibility_scale(
    path: CellPath,
    configs: np.ndarray,
    sample_period: float,
    arm: Arm,
    dense_dt: float = DEFAULT_DENSE_DT,
    tol: float = FEASIBILITY_TOL,
    knots: int = 9,
) -> tuple[float, bool]:
    """Smallest k ≥ 1 such that the smoothed reconstruction run k times slower passes the dense check.

    k comes from the linear bounds of the module docstring on the unscaled curve's dense grid,
    its knots and the left limits at its knots (q̈ of the C¹ curve jumps there); the motion run k
    times slower (equal to the curve through the knots a query returns, up to round-off) is then
    checked densely at the same points of the path as the unscaled check (the step k·dense_dt of
    :func:`r2opt.dense_figures` on :meth:`r2opt.Trajectory.time_scaled`), and k raised by 0.5 %
    while that check fails on torque (:func:`scale_to_feasible`). Returns ``(k, feasible)``;
    ``feasible`` is False only where no time scaling can help (the joint range is broken, or the
    check still fails after the raises). It is the uniform answer of :func:`retime_knots`.
    """
    _, k, ok = retime_knots(path, configs, sample_period, arm, dense_dt, tol, knots, iterations=0)
    return k, ok


def _unscaled_curve(path: CellPath, configs: np.ndarray, sample_period: float, knots: int):
    """(t, q, curve, is_spline) of the smoothed reconstruction with all interval factors 1 (the
    knot times a query builds, :func:`smooth_knots` with ``factors``)."""
    t, q = smooth_knots(path, configs, sample_period, knots=knots, factors=np.ones(knots - 1))
    curve, is_spline = _smooth_curve_and_kind(t, q)
    return t, q, curve, is_spline


def retime_knots(
    path: CellPath,
    configs: np.ndarray,
    sample_period: float,
    arm: Arm,
    dense_dt: float = DEFAULT_DENSE_DT,
    tol: float = FEASIBILITY_TOL,
    knots: int = 9,
    iterations: int = 12,
    points: int = 512,
) -> tuple[np.ndarray, float, bool]:
    """Per-interval time-scaling factors f (K − 1,) of the smoothed reconstruction, the uniform k, and feasibility.

    The uniform answer first (all f_j = k: :func:`scale_to_feasible` on the unscaled curve); then, for a curve that is
    the clamped spline, the per-interval retiming of :mod:`store._retime` (``iterations`` > 0, its
    bounds on ``points`` instants of each candidate). Its
    candidate is checked densely on the very curve a query builds (:func:`smooth_curve` through
    :func:`smooth_knots` with those factors), slowed down uniformly where that check asks for it,
    and kept only if it is feasible and shorter than the uniform answer. Returns
    ``(factors, k, feasible)``; ``feasible`` is that of the factors returned.
    """
    t0, q0, base, is_spline = _unscaled_curve(path, configs, sample_period, knots)
    if len(path.cells) < 2:
        return np.ones(knots - 1), 1.0, dense_figures_fast(base, arm, dense_dt, tol).feasible
    k, ok = scale_to_feasible(base, arm, dense_dt, tol)  # the uniform answer
    uniform = np.full(knots - 1, k)
    if iterations <= 0 or not ok or not is_spline:  # the shape-preserving curve keeps its uniform factor
        return uniform, k, ok
    step = t0[-1] / (knots - 1)
    f = retime_loop(np.ascontiguousarray(q0), step, k, arm_params(arm), float(points), SCALE_MARGIN, iterations)
    if not np.all(np.isfinite(f)) or f.sum() >= uniform.sum() * (1.0 - 1e-9):
        return uniform, k, ok
    curve = smooth_curve(*smooth_knots(path, configs, sample_period, knots=knots, factors=f))
    kf, okf = scale_to_feasible(curve, arm, dense_dt, tol)
    f = f * kf
    if not okf or f.sum() >= uniform.sum():
        return uniform, k, ok
    return f, k, True


def scale_to_feasible(
    base: Trajectory,
    arm: Arm,
    dense_dt: float = DEFAULT_DENSE_DT,
    tol: float = FEASIBILITY_TOL,
    max_raises: int = 40,
    torque_only: bool = False,
) -> tuple[float, bool]:
    """Smallest k ≥ 1 such that ``base`` run k times slower passes the dense check (any trajectory).

    The linear bounds of the module docstring give k; the scaled trajectory is then checked at the
    step k·dense_dt and k raised by 0.5 % while that check fails on torque. Returns
    ``(k, feasible)``; ``feasible`` is False where no time scaling helps (see
    :func:`feasibility_scale`). With ``torque_only`` the check is the torque limits alone (a
    motion that leaves the joint range still gets the k that makes its torques feasible).
    """
    k, figs = min_time_scale(base, arm, dense_dt, SCALE_MARGIN, tol)
    for _ in range(max_raises):
        # k times slower: the check's step grows with k, so it resolves the motion as finely as the
        # unscaled check (a 1 ms check of a motion slowed 30 times would cost 30 times as much)
        if k != 1.0:
            figs = dense_figures_fast(base, arm, dense_dt, tol, scale=k)
        if figs.feasible or (torque_only and figs.peak_ratio <= 1.0 + tol):
            return float(k), True
        if not figs.joint_range_ok and not torque_only:
            return float(k), False
        k *= 1.005
    return float(k), False
