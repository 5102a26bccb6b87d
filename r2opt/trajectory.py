"""Joint-space trajectories q(t) on [0, T], held as one piecewise polynomial.

Every producer hands over its own continuous interpolant: bare samples (a GA string, a tree answer)
become a clamped cubic spline with zero velocity at both ends (:meth:`Trajectory.from_samples`, the
one rule for samples); TOPP-RA's output is piecewise-constant acceleration
(:meth:`Trajectory.from_constant_acceleration`); a collocation polynomial is any
:class:`scipy.interpolate.PPoly` (:meth:`Trajectory.from_ppoly`). Velocities, accelerations and
torques are exact derivatives of that interpolant, so the dense checks see what the producer meant.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PPoly

from .arm import Arm
from .dynamics import inverse_dynamics
from .kinematics import forward
from .spline import clamped_spline

__all__ = ["Trajectory", "Samples", "DEFAULT_DENSE_DT"]

#: the most samples a uniform grid of one motion may take (:meth:`Trajectory.grid`, the answers' ``export``)
MAX_SAMPLES = 10_000_000

#: default resampling period for dense figures [s]
DEFAULT_DENSE_DT = 1e-3


@dataclass(frozen=True)
class Samples:
    """A trajectory resampled on a grid: times (N,), q, q̇, q̈ (N, 2)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


@dataclass(frozen=True, eq=False)
class Trajectory:
    """q(t) for t in [0, T] as a piecewise polynomial with values of shape (2,).

    Parameters
    ----------
    poly : scipy.interpolate.PPoly
        Breakpoints ``poly.x`` from 0 to T; coefficients ``poly.c`` of shape (k, n, 2).
    label : str
        What produced it (for tables and plots).
    """

    poly: PPoly
    label: str = ""
    _derivs: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        x, c = np.asarray(self.poly.x), np.asarray(self.poly.c)
        if c.ndim != 3 or c.shape[-1] != 2:
            raise ValueError(f"Trajectory needs a PPoly with values of shape (2,), got c.shape={c.shape}")
        if not (np.isfinite(x).all() and np.isfinite(c).all()):
            raise ValueError("Trajectory has non-finite breakpoints or coefficients")
        if x[0] != 0.0:
            raise ValueError(f"Trajectory must start at t = 0, starts at {x[0]}")
        if not np.all(np.diff(x) > 0):
            raise ValueError("Trajectory breakpoints must be strictly increasing")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_samples(cls, t: np.ndarray, q: np.ndarray, label: str = "") -> Trajectory:
        """Clamped cubic spline through samples (t_j, q_j) with q̇ = 0 at both ends (rest to rest).

        This is the project's one rule for turning bare samples into a continuous motion. With
        uniform spacing it is exactly what the dense torque term of the fitness evaluates.
        """
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        _check_samples(t, q)
        if len(t) == 1:
            return cls.hold(q[0], 0.0, label)
        t = t - t[0]
        return cls(PPoly(clamped_spline(t, q), t), label)  # CubicSpline(bc_type="clamped"), compiled

    @classmethod
    def from_constant_acceleration(cls, t: np.ndarray, q: np.ndarray, qd: np.ndarray, label: str = "") -> Trajectory:
        """Piecewise-constant acceleration between knots (TOPP-RA's own interpolant).

        On [t_k, t_{k+1}]: q = q_k + q̇_k τ + ½ a_k τ², a_k = (q̇_{k+1} − q̇_k)/(t_{k+1} − t_k).
        """
        t = np.asarray(t, dtype=float)
        q = np.asarray(q, dtype=float)
        qd = np.asarray(qd, dtype=float)
        _check_samples(t, q)
        if qd.shape != q.shape:
            raise ValueError(f"qd shape {qd.shape} differs from q shape {q.shape}")
        h = np.diff(t)[:, None]
        a = np.diff(qd, axis=0) / h
        c = np.stack([0.5 * a, qd[:-1], q[:-1]], axis=0)
        return cls(PPoly(c, t - t[0]), label)

    @classmethod
    def from_ppoly(cls, poly: PPoly, label: str = "") -> Trajectory:
        """Any piecewise polynomial (for example a collocation polynomial), shifted to start at 0."""
        x = np.asarray(poly.x, dtype=float)
        return cls(PPoly(np.asarray(poly.c, dtype=float), x - x[0]), label)

    @classmethod
    def hold(cls, q: np.ndarray, duration: float, label: str = "") -> Trajectory:
        """The arm held still at ``q`` for ``duration`` seconds (a zero-length motion if 0)."""
        q = np.asarray(q, dtype=float).reshape(1, 1, 2)
        return cls(PPoly(q.copy(), np.array([0.0, max(float(duration), 1e-9)])), label)

    # ------------------------------------------------------------------ properties
    @property
    def duration(self) -> float:
        """T [s]."""
        return float(self.poly.x[-1])

    @property
    def knots(self) -> np.ndarray:
        """Breakpoints of the interpolant (0 … T)."""
        return np.asarray(self.poly.x)

    @property
    def start(self) -> np.ndarray:
        return self.q(0.0)

    @property
    def end(self) -> np.ndarray:
        return self.q(self.duration)

    def _deriv(self, order: int) -> PPoly:
        if order == 0:
            return self.poly
        if order not in self._derivs:
            self._derivs[order] = self.poly.derivative(order)
        return self._derivs[order]

    # ------------------------------------------------------------------ evaluation
    def _eval(self, order: int, t: np.ndarray | float) -> np.ndarray:
        tt = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        return self._deriv(order)(tt)

    def q(self, t: np.ndarray | float) -> np.ndarray:
        """Joint positions at times ``t`` (clipped to [0, T]); shape ``t.shape + (2,)``."""
        return self._eval(0, t)

    def qd(self, t: np.ndarray | float) -> np.ndarray:
        """Joint velocities at ``t``."""
        return self._eval(1, t)

    def qdd(self, t: np.ndarray | float) -> np.ndarray:
        """Joint accelerations at ``t``."""
        return self._eval(2, t)

    def grid(self, dt: float = DEFAULT_DENSE_DT) -> np.ndarray:
        """Uniform grid 0 … T with spacing at most ``dt`` (both ends included)."""
        if not (dt > 0 and np.isfinite(dt)):
            raise ValueError(f"dt must be positive and finite, got {dt!r}")
        n = self.duration / dt
        if n > MAX_SAMPLES:
            raise ValueError(
                f"a {self.duration:.4g} s motion sampled every {dt:g} s would take {n:.3g} samples, more than "
                f"{MAX_SAMPLES:,}: choose a longer dt"
            )
        n = max(int(np.ceil(n - 1e-9)), 1)
        return np.linspace(0.0, self.duration, n + 1)

    def sample(self, dt: float = DEFAULT_DENSE_DT, t: np.ndarray | None = None) -> Samples:
        """Resample on a uniform grid (or on given times ``t``)."""
        tt = self.grid(dt) if t is None else np.asarray(t, dtype=float)
        return Samples(tt, self.q(tt), self.qd(tt), self.qdd(tt))

    def torques(self, arm: Arm, t: np.ndarray | None = None, dt: float = DEFAULT_DENSE_DT) -> np.ndarray:
        """τ(t) by the inverse dynamics along the interpolant."""
        s = self.sample(dt, t)
        return inverse_dynamics(arm, s.q, s.qd, s.qdd)

    def path(self, arm: Arm, t: np.ndarray | None = None, dt: float = DEFAULT_DENSE_DT) -> np.ndarray:
        """End-effector positions p(t), shape (N, 2)."""
        tt = self.grid(dt) if t is None else np.asarray(t, dtype=float)
        return forward(arm, self.q(tt))

    # ------------------------------------------------------------------ transformations
    def time_scaled(self, k: float) -> Trajectory:
        """The same path run ``k`` times slower: q_k(t) = q(t / k), duration k·T.

        Velocities scale by 1/k and accelerations by 1/k²; a power-of-k rescaling of the
        coefficients keeps the interpolant exact.
        """
        if not (k > 0 and np.isfinite(k)):
            raise ValueError(f"time-scaling factor must be positive and finite, got {k!r}")
        c = np.asarray(self.poly.c)
        order = c.shape[0] - 1
        powers = k ** -(order - np.arange(order + 1, dtype=float))
        return Trajectory(PPoly(c * powers[:, None, None], self.knots * k), self.label)

    def string(self, m: int = 7) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The GA string this motion would be: configurations at m+2 equally spaced instants.

        Returns ``(x, q_start, q_goal)`` with ``x = [Δt, q^1 … q^m]`` and Δt = T/(m+1).
        """
        t = np.linspace(0.0, self.duration, m + 2)
        qs = self.q(t)
        x = np.concatenate([[self.duration / (m + 1)], qs[1:-1].ravel()])
        return x, qs[0], qs[-1]

    def with_label(self, label: str) -> Trajectory:
        return Trajectory(self.poly, label)


def _check_samples(t: np.ndarray, q: np.ndarray) -> None:
    if t.ndim != 1 or q.ndim != 2 or q.shape != (len(t), 2):
        raise ValueError(f"samples need t of shape (N,) and q of shape (N, 2), got {t.shape}, {q.shape}")
    if len(t) == 0:
        raise ValueError("a trajectory needs at least one sample")
    if not (np.isfinite(t).all() and np.isfinite(q).all()):
        raise ValueError("trajectory samples contain NaN or inf")
    if len(t) > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("sample times must be strictly increasing")
