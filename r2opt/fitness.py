r"""The paper's fitness (eq. 2–8) of GA strings: the readable numpy reference.

A string is ``x = [Δt, q^1 … q^m]`` (m = 7 by default, 1 + 2m numbers). The fixed start q^0 and
goal q^{n} (n = m + 1) come from inverse kinematics, so the whole string is Q = q^0 … q^n with n
intervals of length Δt and T = n Δt. Motions are rest to rest. **Every rule the project uses to
score a string is stated here and nowhere else**; the compiled kernel (:mod:`r2opt.kernel`) is
checked against this module to round-off.

Finite differences (all indices run over the whole string q^0 … q^n, ends included):

* interval velocity        v^j = (q^j − q^{j−1}) / Δt,                    j = 1 … n
* rest padding             v^0 = v^{n+1} = 0  (at rest before q^0 and after q^n)
* configuration velocity   w^j = (v^j + v^{j+1}) / 2,  j = 1 … m;   w^0 = w^n = 0 (rest)
* configuration accel.     a^j = (v^{j+1} − v^j) / Δt,                    j = 0 … n
* torque                   τ^j = τ(q^j, w^j, a^j)  by eq. (9),            j = 0 … n
* Cartesian points         p^j = FK(q^j),  d_j = |p^j − p^{j−1}|,         j = 1 … n

Indices:

* f_MC, time    T   = n Δt                                                    (3)
* f_MC, energy  E_a = Σ_{j=1..n} Σ_i |τ̄_i^j Δq_i^j|,  τ̄^j = (τ^{j−1} + τ^j)/2,  Δq^j = q^j − q^{j−1}   (3)
* q̇   = Σ_{j=1..n} Σ_i (v_i^j)²                                               (4)
* q̈   = Σ_{j=0..n} Σ_i (a_i^j)²                                               (5)
* ṗ   = Σ_{j=1..n} d_j²                                                       (6)
* p̈   = Σ_{j=2..n} (d_j − d_{j−1})²                                           (7)
* f_ot, "paper" = Σ_{j=1..m} Σ_i max(0, |τ_i^j| − τ_i,max)   (the string's own configurations; 8)
* f_ot, "dense" = (1/(S+1)) Σ_{k} Σ_i max(0, |τ_i(t_k)| − τ_i,max) over t_k = (j + s/(S+1)) Δt,
  j = 0 … n−1, s = 0 … S, and t = T: the ends and S points inside every interval, with q, q̇, q̈
  taken exactly from the clamped cubic spline through Q (zero velocity at both ends), which is
  the continuous rule of :meth:`r2opt.Trajectory.from_samples`. The 1/(S+1) keeps it on the
  paper's per-configuration scale, so one β6 serves both variants.

Fitness: f = β1 f_MC + β2 q̇ + β3 q̈ + β4 ṗ + β5 p̈ + β6 f_ot                 (2)

Default weights β (:meth:`Weights.default`) are chosen so that each criterion does what its name
says, measured on multi-start IPOPT optima of f (dense torque term) for A → B and 10 random pairs
(docs/polish.md, ``python -m studies.bench_polish --weights``):

* time:   β = (1, 1e-5, 1e-7, 1e-3, 1e-3, 10); the smoothing terms are 0.25 % of f and move T by
  < 0.1 %; β6 = 10 already drives f_ot to 0 (β6 = 100 gives the same optima).
* energy: β = (1, 10, 1e-5, 10, 1e-2, 100); the discrete E_a above can be driven far below the
  continuous energy ∫Σ|τ_i q̇_i| dt (below the |ΔV| bound), and only strong q̇ and ṗ terms stop it:
  the optimum's dense E_a is then a median 10 % above the string family's minimum; against these
  terms β6 = 10 left f_ot > 0 on one problem, β6 = 100 leaves it 0 on all.
"""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields
from functools import lru_cache
from typing import Literal

import numpy as np
from scipy.interpolate import CubicSpline

from .arm import Arm
from .dynamics import inverse_dynamics
from .kinematics import forward
from .trajectory import Trajectory

__all__ = [
    "Criterion",
    "TorqueTerm",
    "Weights",
    "FitnessSpec",
    "FitnessBreakdown",
    "PART_NAMES",
    "evaluate_strings",
    "string_configurations",
    "string_trajectory",
    "score_trajectory",
    "spline_stencil",
]

Criterion = Literal["time", "energy"]
TorqueTerm = Literal["paper", "dense"]
CRITERIA: tuple[str, ...] = ("time", "energy")
TORQUE_TERMS: tuple[str, ...] = ("paper", "dense")
#: names of the six fitness parts, in the order of eq. (2)
PART_NAMES: tuple[str, ...] = ("f_mc", "qd", "qdd", "pd", "pdd", "f_ot")


@dataclass(frozen=True)
class Weights:
    """The weights β1 … β6 of eq. (2)."""

    mc: float
    qd: float
    qdd: float
    pd: float
    pdd: float
    ot: float

    def __post_init__(self) -> None:
        for f in fields(self):
            v = getattr(self, f.name)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v >= 0):
                raise ValueError(f"Weights.{f.name} must be a finite non-negative number, got {v!r}")

    @classmethod
    def default(cls, criterion: Criterion) -> Weights:
        """Project defaults per criterion (README, "Assumptions")."""
        _check_criterion(criterion)
        return _DEFAULT_WEIGHTS[criterion]

    def as_array(self) -> np.ndarray:
        return np.array(astuple(self), dtype=float)


# Measured by the weights study of ``studies/bench_polish.py`` (docs/polish.md): multi-start IPOPT
# optima of f with the dense torque term on A -> B and 10 random pairs, judged at 1 ms.
_DEFAULT_WEIGHTS = {
    # T within 0.3 % of the string minimum time (median), smoothing 0.25 % of f
    "time": Weights(mc=1.0, qd=1e-5, qdd=1e-7, pd=1e-3, pdd=1e-3, ot=10.0),
    # the discrete E_a can be gamed far below the true energy; q̇ and ṗ at these weights stop that
    "energy": Weights(mc=1.0, qd=10.0, qdd=1e-5, pd=10.0, pdd=1e-2, ot=100.0),
}


def _check_criterion(criterion: str) -> None:
    if criterion not in CRITERIA:
        raise ValueError(f"criterion must be one of {CRITERIA}, got {criterion!r}")


@dataclass(frozen=True)
class FitnessSpec:
    """What a fitness value means: criterion, weights, torque term, string length.

    Parameters
    ----------
    criterion : "time" | "energy"
        f_MC = T or E_a.
    weights : Weights or None
        β; None takes :meth:`Weights.default` for the criterion.
    torque_term : "paper" | "dense"
        The paper's f_ot (string configurations j = 1 … m only) or the dense-aware one.
    points_per_interval : int
        S, the interior points of every interval the dense f_ot samples.
    m : int
        Configurations in a string (paper: 7).
    """

    criterion: Criterion = "time"
    weights: Weights | None = None
    torque_term: TorqueTerm = "dense"
    points_per_interval: int = 3
    m: int = 7

    def __post_init__(self) -> None:
        _check_criterion(self.criterion)
        if self.torque_term not in TORQUE_TERMS:
            raise ValueError(f"torque_term must be one of {TORQUE_TERMS}, got {self.torque_term!r}")
        if not (isinstance(self.m, int) and self.m >= 1):
            raise ValueError(f"m must be an integer >= 1, got {self.m!r}")
        if not (isinstance(self.points_per_interval, int) and self.points_per_interval >= 0):
            raise ValueError(f"points_per_interval must be an integer >= 0, got {self.points_per_interval!r}")
        if self.weights is None:
            object.__setattr__(self, "weights", Weights.default(self.criterion))

    @property
    def beta(self) -> np.ndarray:
        """β1 … β6 as an array."""
        return self.weights.as_array()

    @property
    def n(self) -> int:
        """Intervals in a string, m + 1."""
        return self.m + 1

    @property
    def string_length(self) -> int:
        """1 + 2m numbers."""
        return 1 + 2 * self.m


@dataclass(frozen=True)
class FitnessBreakdown:
    """f and its six parts (unweighted), each an array of the batch shape."""

    f: np.ndarray
    f_mc: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    pd: np.ndarray
    pdd: np.ndarray
    f_ot: np.ndarray
    T: np.ndarray
    E_a: np.ndarray

    @property
    def parts(self) -> np.ndarray:
        """The six unweighted indices stacked on a last axis, in the order of eq. (2)."""
        return np.stack([getattr(self, n) for n in PART_NAMES], axis=-1)

    def __getitem__(self, idx) -> FitnessBreakdown:
        return FitnessBreakdown(**{f.name: getattr(self, f.name)[idx] for f in fields(self)})

    def as_dict(self) -> dict[str, float]:
        """Scalar breakdown as floats (for one string)."""
        return {f.name: float(getattr(self, f.name)) for f in fields(self)}


def string_configurations(x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> np.ndarray:
    """Q = q^0 … q^n of strings ``x`` (..., 1 + 2m), shape (..., m + 2, 2)."""
    x = np.asarray(x, dtype=float)
    if x.shape[-1] < 3 or (x.shape[-1] - 1) % 2:
        raise ValueError(f"a string has 1 + 2m entries, got last axis {x.shape[-1]}")
    m = (x.shape[-1] - 1) // 2
    batch = x.shape[:-1]
    inner = x[..., 1:].reshape(batch + (m, 2))
    qs = np.broadcast_to(np.asarray(q_start, dtype=float), batch + (2,))[..., None, :]
    qg = np.broadcast_to(np.asarray(q_goal, dtype=float), batch + (2,))[..., None, :]
    return np.concatenate([qs, inner, qg], axis=-2)


@lru_cache(maxsize=32)
def spline_stencil(n: int, points_per_interval: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Linear maps from knot values to the clamped spline's q, q̇·Δt, q̈·Δt² at the dense points.

    For n uniform intervals of length Δt, the clamped (zero end slope) cubic spline through knot
    values Q is linear in Q and scales with Δt: q(t_k) = W0 Q, q̇(t_k) = W1 Q / Δt,
    q̈(t_k) = W2 Q / Δt². Returns ``(s, W0, W1, W2)`` with s the dense points in units of Δt.
    """
    per = points_per_interval + 1
    s = np.concatenate([np.arange(n * per) / per, [float(n)]])
    knots = np.arange(n + 1, dtype=float)
    spline = CubicSpline(knots, np.eye(n + 1), axis=0, bc_type="clamped")
    w = [spline(s, nu).copy() for nu in range(3)]
    for arr in w:
        arr.setflags(write=False)
    s.setflags(write=False)
    return s, w[0], w[1], w[2]


def evaluate_strings(
    x: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    arm: Arm,
    spec: FitnessSpec = FitnessSpec(),
) -> FitnessBreakdown:
    """Fitness of eq. (2)–(8) for one string or any batch of strings (the rules of this module).

    Parameters
    ----------
    x : array (..., 1 + 2m)
        Strings ``[Δt, q1^1, q2^1, …, q1^m, q2^m]``.
    q_start, q_goal : array broadcastable to (..., 2)
        Fixed end configurations (one pair per problem broadcasts over a population).
    arm : Arm
    spec : FitnessSpec

    Returns
    -------
    FitnessBreakdown with arrays of the batch shape ``x.shape[:-1]``.
    """
    x = np.asarray(x, dtype=float)
    if x.shape[-1] != spec.string_length:
        raise ValueError(f"strings of length {x.shape[-1]} do not match m = {spec.m} (need {spec.string_length})")
    Q = string_configurations(x, q_start, q_goal)
    dt = x[..., 0][..., None, None]
    n = spec.n
    tau_max = np.array(arm.tau_max)

    dQ = np.diff(Q, axis=-2)  # (..., n, 2)
    v = dQ / dt  # v^1 … v^n
    zero = np.zeros(v.shape[:-2] + (1, 2))
    vpad = np.concatenate([zero, v, zero], axis=-2)  # v^0 … v^{n+1}
    a = np.diff(vpad, axis=-2) / dt  # a^0 … a^n
    w = 0.5 * (vpad[..., :-1, :] + vpad[..., 1:, :])  # w^0 … w^n
    w[..., 0, :] = 0.0
    w[..., -1, :] = 0.0
    tau = inverse_dynamics(arm, Q, w, a)  # τ^0 … τ^n

    T = n * x[..., 0]
    tau_bar = 0.5 * (tau[..., :-1, :] + tau[..., 1:, :])
    E_a = np.abs(tau_bar * dQ).sum(axis=(-2, -1))
    qd_idx = (v * v).sum(axis=(-2, -1))
    qdd_idx = (a * a).sum(axis=(-2, -1))
    P = forward(arm, Q)
    d = np.linalg.norm(np.diff(P, axis=-2), axis=-1)  # d_1 … d_n
    pd_idx = (d * d).sum(axis=-1)
    pdd_idx = (np.diff(d, axis=-1) ** 2).sum(axis=-1)

    if spec.torque_term == "paper":
        excess = np.maximum(np.abs(tau[..., 1:-1, :]) - tau_max, 0.0)
        f_ot = excess.sum(axis=(-2, -1))
    else:
        _, W0, W1, W2 = spline_stencil(n, spec.points_per_interval)
        qk = np.einsum("pk,...kc->...pc", W0, Q)
        qdk = np.einsum("pk,...kc->...pc", W1, Q) / dt
        qddk = np.einsum("pk,...kc->...pc", W2, Q) / (dt * dt)
        tk = inverse_dynamics(arm, qk, qdk, qddk)
        excess = np.maximum(np.abs(tk) - tau_max, 0.0)
        f_ot = excess.sum(axis=(-2, -1)) / (spec.points_per_interval + 1)

    f_mc = T if spec.criterion == "time" else E_a
    beta = spec.beta
    f = (
        beta[0] * f_mc + beta[1] * qd_idx + beta[2] * qdd_idx
        + beta[3] * pd_idx + beta[4] * pdd_idx + beta[5] * f_ot
    )  # fmt: skip
    return FitnessBreakdown(f, f_mc, qd_idx, qdd_idx, pd_idx, pdd_idx, f_ot, T, E_a)


def string_trajectory(x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, label: str = "") -> Trajectory:
    """The continuous motion of one string: the clamped cubic spline through Q at spacing Δt."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise ValueError("string_trajectory takes one string")
    Q = string_configurations(x, q_start, q_goal)
    t = x[0] * np.arange(Q.shape[0])
    return Trajectory.from_samples(t, Q, label)


def score_trajectory(traj: Trajectory, arm: Arm, spec: FitnessSpec = FitnessSpec()) -> FitnessBreakdown:
    """The paper's fitness of any trajectory: its configurations at m + 2 equally spaced instants.

    This is how a GA string, a tree answer, a collocation or a TOPP-RA result get comparable f.
    """
    x, qs, qg = traj.string(spec.m)
    return evaluate_strings(x, qs, qg, arm, spec)
