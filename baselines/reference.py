r"""The reference optimum between two configurations: the best verified collocation answer found.

The collocation NLPs are non-convex, so one solve gives *a* local optimum; and a coarse
transcription is a few tenths of a percent above the continuous optimum. :func:`reference`
therefore runs a documented multistart on a coarse NLP, polishes the best verified answer on a
fine one, and verifies that too:

1. **Starts** (each a verified solve of ``settings.coarse``, :mod:`baselines.verify`):

   * ``line-T`` — the cold guess, the straight joint line q_s → q_g on the smoothstep time law
     s(σ) = 3σ² − 2σ³, for each duration T in ``T_guesses``;
   * ``detour-…`` — a motion through another posture: the quadratic Bézier curve in joint space
     B(s) = (1 − s)² q_s + 2 s (1 − s) c + s² q_g whose midpoint B(½) = (q_s + q_g)/2 + δ, for each
     offset δ in ``detours`` (clipped inside the joint range), on the same time law over
     ``detour_T``;
   * ``warm-j`` — every trajectory handed in as ``warm_starts`` (for example the GA run on the
     exact points; any producer's :class:`r2opt.Trajectory`, so this module imports nothing of ga).

   No start depends on a store or a grid, so a reference does not depend on which grids a study
   includes.
2. **Best**: the verified answer with the lowest objective (T, or the Simpson energy).
3. **Polish**: that answer warm-starts a verified solve of ``settings.fine`` (more intervals:
   the transcription error of the time optimum on the paper's query is 0.6 % at 40 intervals and
   0.1 % at 80); the fine answer is the reference when it is verified and no worse, else the coarse
   one stays (``refined`` says which).

A reference that no start could verify has ``success = False`` and must not be used as a gap
reference; studies count it.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from r2opt import Arm, Trajectory

from .collocation import CollocationSettings, end_configurations, shared_collocation
from .result import CollocationResult

__all__ = ["ReferenceSettings", "ReferenceResult", "StartOutcome", "reference", "detour_start", "WIDE_STARTS"]

logger = logging.getLogger(__name__)

#: offsets δ (rad) of the detour midpoints: joint 2 folded / opened, joint 1 swung either way
DEFAULT_DETOURS: tuple[tuple[float, float], ...] = ((0.0, 1.0), (0.0, -1.0), (1.0, 0.0), (-1.0, 0.0))


@dataclass(frozen=True)
class ReferenceSettings:
    """Settings of :func:`reference` (module docstring).

    Parameters
    ----------
    coarse : CollocationSettings
        The NLP every start is solved on (verified).
    fine : CollocationSettings or None
        The NLP the best start is polished on (verified); None keeps the coarse answer.
    T_guesses : tuple of float
        Durations of the ``line-T`` starts [s].
    detours : tuple of (float, float)
        Midpoint offsets δ of the ``detour`` starts [rad].
    detour_T : float
        Duration of the detour starts [s].
    """

    coarse: CollocationSettings = CollocationSettings()
    fine: CollocationSettings | None = CollocationSettings(intervals=80)
    T_guesses: tuple[float, ...] = (1.0, 2.0, 4.0)
    detours: tuple[tuple[float, float], ...] = DEFAULT_DETOURS
    detour_T: float = 2.0

    def __post_init__(self) -> None:
        if not isinstance(self.coarse, CollocationSettings):
            raise ValueError("ReferenceSettings.coarse must be a CollocationSettings")
        if self.fine is not None and not isinstance(self.fine, CollocationSettings):
            raise ValueError("ReferenceSettings.fine must be a CollocationSettings or None")
        for s in (self.coarse, self.fine):
            if s is not None and not s.verify:
                raise ValueError("a reference is verified: its CollocationSettings need verify=True")
        T = tuple(float(t) for t in self.T_guesses)
        if not all(math.isfinite(t) and t > 0 for t in T):
            raise ValueError(f"T_guesses must be positive finite durations, got {self.T_guesses!r}")
        object.__setattr__(self, "T_guesses", T)
        d = tuple((float(a), float(b)) for a, b in self.detours)
        if not all(math.isfinite(a) and math.isfinite(b) for a, b in d):
            raise ValueError(f"detours must be finite offsets, got {self.detours!r}")
        object.__setattr__(self, "detours", d)
        if not (math.isfinite(self.detour_T) and self.detour_T > 0):
            raise ValueError(f"detour_T must be a positive finite duration, got {self.detour_T!r}")
        if not (T or d):
            raise ValueError("a reference needs at least one line or detour start")

    def start_names(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """The names of the line starts (``line-T``) and of the detour starts (``detour-δ1,δ2``)."""
        return (tuple(f"line-{T:g}" for T in self.T_guesses), tuple(f"detour-{a:+g},{b:+g}" for a, b in self.detours))

    @classmethod
    def wide(cls, **kw) -> ReferenceSettings:
        """The wide multistart (25 starts) the default set is measured against."""
        return cls(T_guesses=WIDE_STARTS[0], detours=WIDE_STARTS[1], **kw)


def _wide_starts() -> tuple[tuple[float, ...], tuple[tuple[float, float], ...]]:
    T = (0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 6.0, 8.0)
    d = []
    for a in (0.5, 1.0, 1.5):
        d += [(0.0, a), (0.0, -a), (a, 0.0), (-a, 0.0)]
    d += [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
    return T, tuple(d)


#: durations and detour offsets of :meth:`ReferenceSettings.wide`: 9 lines and 16 detours
WIDE_STARTS = _wide_starts()


@dataclass(frozen=True)
class StartOutcome:
    """One start of a reference multistart: its name, status, verified objective and cost."""

    name: str
    status: str
    success: bool
    objective: float
    iterations: int
    solve_time: float


@dataclass(frozen=True)
class ReferenceResult:
    """The reference between two configurations (module docstring).

    Attributes
    ----------
    result : CollocationResult
        The reference solve itself (fine when ``refined``, else the best coarse start).
    starts : tuple of StartOutcome
        Every coarse start, in order.
    best_start : str
        The start whose answer became the reference ("" when none was verified).
    refined : bool
        The fine polish was verified, no worse, and is the reference.
    total_time : float
        Wall time of the whole multistart and polish [s].
    """

    result: CollocationResult
    starts: tuple[StartOutcome, ...]
    best_start: str
    refined: bool
    total_time: float
    coarse_objective: float = field(default=float("nan"))

    @property
    def success(self) -> bool:
        """A verified reference was found (only then may it serve as a gap reference)."""
        return bool(self.result.success and self.result.verified)

    @property
    def objective(self) -> float:
        return self.result.objective

    @property
    def trajectory(self) -> Trajectory | None:
        return self.result.trajectory

    def start_table(self) -> list[dict]:
        """The starts as rows (for a DataFrame)."""
        return [vars(s) | {"best": s.name == self.best_start} for s in self.starts]


def detour_start(
    q_start: np.ndarray,
    q_goal: np.ndarray,
    offset: Sequence[float],
    T: float,
    joint_limit: float = math.pi,
    samples: int = 33,
) -> Trajectory:
    """The detour start: B(s(σ)) through the midpoint (q_s + q_g)/2 + δ (module docstring).

    The midpoint is clipped to 0.05 rad inside the joint range; the curve is sampled at
    ``samples`` instants and made continuous by r2opt's rule (a clamped spline, rest at both ends).
    """
    qs, qg = np.asarray(q_start, float), np.asarray(q_goal, float)
    mid = np.clip(0.5 * (qs + qg) + np.asarray(offset, float), -joint_limit + 0.05, joint_limit - 0.05)
    c = 2.0 * mid - 0.5 * (qs + qg)
    sigma = np.linspace(0.0, 1.0, samples)
    s = (3.0 * sigma**2 - 2.0 * sigma**3)[:, None]
    q = (1 - s) ** 2 * qs + 2 * s * (1 - s) * c + s**2 * qg
    q = np.clip(q, -joint_limit, joint_limit)
    return Trajectory.from_samples(sigma * T, q, label="detour")


def _better(a: CollocationResult, b: CollocationResult | None) -> bool:
    ok = a.success and a.verified and math.isfinite(a.objective)
    return ok and (b is None or a.objective < b.objective)


def reference(
    start: np.ndarray,
    goal: np.ndarray,
    criterion: str = "time",
    arm: Arm = Arm(),
    settings: ReferenceSettings = ReferenceSettings(),
    warm_starts: Sequence[Trajectory] = (),
    configurations: bool = False,
    branch: int = 1,
) -> ReferenceResult:
    """The best verified collocation answer from ``start`` to ``goal`` (module docstring).

    Parameters
    ----------
    start, goal : array (2,)
        Cartesian points [m] (inverse kinematics on ``branch``), or joint configurations if
        ``configurations=True``.
    criterion : "time" | "energy"
    arm : Arm
    settings : ReferenceSettings
    warm_starts : sequence of Trajectory
        Extra starts (``warm-0``, ``warm-1``, …), e.g. the GA on the exact points.

    Raises
    ------
    ValueError
        Unreachable or non-finite points, configurations outside the joint range, bad criterion.
    """
    t0 = time.perf_counter()
    coarse = shared_collocation(arm, criterion, settings.coarse)  # checks the criterion
    q_start, q_goal = end_configurations(arm, start, goal, configurations, branch, settings.coarse.joint_limit)
    for w in warm_starts:
        if not isinstance(w, Trajectory):
            raise ValueError(f"warm_starts must hold r2opt.Trajectory objects, got {type(w).__name__}")
    line_names, detour_names = settings.start_names()
    jobs: list[tuple[str, dict]] = [(n, {"T_guess": T}) for n, T in zip(line_names, settings.T_guesses)]
    for n, d in zip(detour_names, settings.detours):
        jobs.append(
            (n, {"warm_start": detour_start(q_start, q_goal, d, settings.detour_T, settings.coarse.joint_limit)})
        )
    jobs += [(f"warm-{j}", {"warm_start": w}) for j, w in enumerate(warm_starts)]
    outcomes, best, best_name, first = [], None, "", None
    for name, kw in jobs:
        r = coarse.solve(q_start, q_goal, **kw)
        first = r if first is None else first
        ok = bool(r.success and r.verified)
        outcomes.append(StartOutcome(name, r.status, ok, r.objective if ok else math.nan, r.iterations, r.solve_time))
        if _better(r, best):
            best, best_name = r, name
    refined = False
    coarse_obj = best.objective if best is not None else math.nan
    if best is None:
        result = first  # nothing verified: the first start's result is reported, never a reference
        logger.warning("reference (%s) %s -> %s: no start verified", criterion, q_start, q_goal)
    else:
        result = best
        if settings.fine is not None:
            fine = shared_collocation(arm, criterion, settings.fine).solve(q_start, q_goal, warm_start=best.trajectory)
            if fine.success and fine.verified and fine.objective <= best.objective * (1 + 1e-9):
                result, refined = fine, True
            else:
                logger.info(
                    "reference (%s) %s -> %s: fine polish kept the coarse answer (%s)",
                    criterion,
                    q_start,
                    q_goal,
                    fine.status,
                )
    total = time.perf_counter() - t0
    result = replace(result, starts=len(jobs), total_solve_time=total)
    return ReferenceResult(
        result=result,
        starts=tuple(outcomes),
        best_start=best_name,
        refined=refined,
        total_time=total,
        coarse_objective=coarse_obj,
    )
