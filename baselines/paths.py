r"""Geometric paths for retiming: the joint line, a Trajectory seen as a path, and s(t) composition.

A path is q(s) for s in [0, S]; any :class:`r2opt.Trajectory` is one (with s its own time).
TOPP-RA returns the time law s(t) as piecewise-constant path acceleration on its grid
s_0 … s_N (``ParametrizeConstAccel``)::

    on [t_i, t_{i+1}]:  s(t) = s_i + ṡ_i τ + ½ u_i τ²,   u_i = (ṡ²_{i+1} − ṡ²_i) / (2 (s_{i+1} − s_i)),
                        t_{i+1} − t_i = 2 (s_{i+1} − s_i) / (ṡ_i + ṡ_{i+1})

and the retimed motion is q(s(t)). When the grid contains every breakpoint of a polynomial path,
each grid segment lies inside one polynomial piece and q(s(t)) is, exactly, a polynomial in τ of
twice the path's degree: :func:`compose_time_law` builds that piecewise polynomial, so the dense
scorer checks TOPP-RA's output itself, not a resampled copy.
"""

from __future__ import annotations

import numpy as np
from scipy.interpolate import PPoly

from r2opt import Trajectory

__all__ = ["straight_line", "TrajectoryPath", "compose_time_law", "path_grid"]


def straight_line(q_start: np.ndarray, q_goal: np.ndarray, duration: float = 1.0) -> Trajectory:
    """The joint line q(t) = q_start + (q_goal − q_start) t / duration (a path; not rest to rest).

    Parameters
    ----------
    q_start, q_goal : arrays (2,)
        Joint configurations.
    duration : float
        Its length in its own parameter (any positive value: TOPP-RA retimes it anyway).
    """
    q_start = np.asarray(q_start, dtype=float)
    q_goal = np.asarray(q_goal, dtype=float)
    for name, q in (("q_start", q_start), ("q_goal", q_goal)):
        if q.shape != (2,):
            raise ValueError(f"{name} must be a joint configuration of shape (2,), got shape {q.shape}")
        if not np.isfinite(q).all():
            raise ValueError(f"{name} {tuple(q)} is not finite (NaN or inf)")
    if not (isinstance(duration, (int, float)) and np.isfinite(duration) and duration > 0):
        raise ValueError(f"duration must be a positive finite number, got {duration!r}")
    c = np.stack([(q_goal - q_start) / duration, q_start])[:, None, :]
    return Trajectory(PPoly(c, np.array([0.0, float(duration)])), "straight-line")


class TrajectoryPath:
    """A Trajectory as a TOPP-RA geometric path (duck-typed ``AbstractGeometricPath``).

    q(s), q'(s), q''(s) are the Trajectory's exact derivatives; s runs over [0, T].
    """

    def __init__(self, traj: Trajectory) -> None:
        self.traj = traj
        self._d = [traj.poly, traj.poly.derivative(1), traj.poly.derivative(2)]

    @property
    def dof(self) -> int:
        return 2

    @property
    def path_interval(self) -> np.ndarray:
        return np.array([0.0, self.traj.duration])

    @property
    def waypoints(self):
        return None

    def __call__(self, ss, order: int = 0) -> np.ndarray:
        if order not in (0, 1, 2):
            raise ValueError(f"path derivative order must be 0, 1 or 2, got {order!r}")
        s = np.clip(np.asarray(ss, dtype=float), 0.0, self.traj.duration)
        return self._d[order](s)

    def eval(self, ss):
        return self(ss, 0)

    def evald(self, ss):
        return self(ss, 1)

    def evaldd(self, ss):
        return self(ss, 2)


def path_grid(traj: Trajectory, n: int) -> np.ndarray:
    """n uniform grid intervals on [0, T], merged with the path's breakpoints.

    A uniform point closer than 1e-6 of a uniform step to a breakpoint is dropped (the breakpoint
    stays), so every grid segment lies inside one polynomial piece.
    """
    if not (isinstance(n, int) and n >= 2):
        raise ValueError(f"grid intervals must be an integer >= 2, got {n!r}")
    T = traj.duration
    uniform = np.linspace(0.0, T, n + 1)
    knots = traj.knots
    gap = np.min(np.abs(uniform[:, None] - knots[None, :]), axis=1)
    keep = gap > 1e-6 * T / n
    return np.union1d(knots, uniform[keep])


def compose_time_law(traj: Trajectory, s: np.ndarray, sd: np.ndarray, label: str = "") -> Trajectory:
    """q(s(t)) for the constant-path-acceleration time law through (s_i, ṡ_i) (module docstring).

    Every grid segment [s_i, s_{i+1}] must lie inside one piece of ``traj`` (see :func:`path_grid`).
    """
    s = np.asarray(s, dtype=float)
    sd = np.asarray(sd, dtype=float)
    if s.ndim != 1 or sd.shape != s.shape or len(s) < 2:
        raise ValueError(f"s and sd must be 1-d arrays of the same length >= 2, got {s.shape}, {sd.shape}")
    if np.any(sd < 0) or not np.isfinite(sd).all():
        raise ValueError("path velocities must be finite and non-negative")
    ds = np.diff(s)
    speed = sd[:-1] + sd[1:]
    if np.any(speed <= 0):
        raise ValueError("a grid segment has zero path velocity at both ends: the time law never crosses it")
    dt = 2.0 * ds / speed
    u = 0.5 * (sd[1:] ** 2 - sd[:-1] ** 2) / ds
    t = np.concatenate([[0.0], np.cumsum(dt)])

    knots = traj.knots
    c = np.asarray(traj.poly.c)  # (K+1, pieces, 2), highest power first
    piece = np.clip(np.searchsorted(knots, s[:-1] + 0.5 * ds, side="right") - 1, 0, c.shape[1] - 1)
    # r(τ) = s_i − x_j + ṡ_i τ + ½ u_i τ², lowest power first, shape (3, segments)
    r = np.stack([s[:-1] - knots[piece], sd[:-1], 0.5 * u])
    deg = c.shape[0] - 1
    coef = c[:, piece, :]  # (K+1, segments, 2)
    P = np.zeros((2 * deg + 1,) + coef.shape[1:])  # lowest power first
    P[0] = coef[0]
    for k in range(1, deg + 1):  # Horner: P ← P·r + c_k
        new = r[0][:, None] * P
        new[1:] += r[1][:, None] * P[:-1]
        new[2:] += r[2][:, None] * P[:-2]
        new[0] += coef[k]
        P = new
    return Trajectory(PPoly(P[::-1].copy(), t), label)
