"""Result objects of the GA: one problem (:class:`GAResult`) and a batch (:class:`GABatch`)."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import r2opt

from .settings import GASettings

__all__ = ["GAResult", "GABatch"]


@dataclass(frozen=True, eq=False)
class GAResult:
    """The GA's answer to one problem.

    Attributes
    ----------
    x : array (1 + 2m,)
        The best string ``[Δt, q^1 … q^m]`` (after the polish when it ran).
    q_start, q_goal : array (2,)
        The fixed end configurations.
    criterion : "time" | "energy"
    seed : int, SeedSequence or Generator, as given
    settings : GASettings
    breakdown : r2opt.FitnessBreakdown
        f and its six parts of ``x`` by :func:`r2opt.evaluate_strings` (scalars).
    breakdown_before_polish : r2opt.FitnessBreakdown
        The same for the GA's own best string (equal to ``breakdown`` without polish).
    history_best, history_mean : array (G + 1,)
        Best and mean f of the population after each generation (0 = the initial population).
    evaluations : int
        Fitness evaluations of the GA (the polish's own are not counted).
    wall_time : float
        Seconds; in a batch, the batch's time divided by its size.
    polish : PolishResult or None
        The polish of the GA's best string.
    line_polish : PolishResult or None
        The polish of the joint-line start (``settings.line_start``).
    from_line : bool
        Whether ``x`` is the joint line's polished string (strictly lower f than the GA's answer after its own
        polish, or than the GA's string where that polish ended worse).
    tightened : bool
        Whether ``x`` is the feasibility pass's re-polished string (``settings.tighten_rounds``,
        :mod:`ga.polish.tighten`): the polished answer broke a limit on the 1 ms check, this one passes.
    """

    x: np.ndarray
    q_start: np.ndarray
    q_goal: np.ndarray
    criterion: str
    seed: Any
    settings: GASettings
    breakdown: r2opt.FitnessBreakdown
    breakdown_before_polish: r2opt.FitnessBreakdown
    history_best: np.ndarray
    history_mean: np.ndarray
    evaluations: int
    wall_time: float
    polish: Any = None
    line_polish: Any = None
    from_line: bool = False
    tightened: bool = False
    trajectory: r2opt.Trajectory = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "trajectory", r2opt.string_trajectory(self.x, self.q_start, self.q_goal, label="ga"))

    @property
    def f(self) -> float:
        """Fitness of the answer."""
        return float(self.breakdown.f)

    @property
    def dt(self) -> float:
        """Δt of the answer [s]."""
        return float(self.x[0])


@dataclass(frozen=True, eq=False)
class GABatch:
    """The GA's answers to P problems: arrays with a leading axis of P.

    ``len(batch)``, iteration and ``batch[i]`` give :class:`GAResult` views of single problems.
    """

    x: np.ndarray  # (P, 1 + 2m)
    q_start: np.ndarray  # (P, 2)
    q_goal: np.ndarray  # (P, 2)
    criterion: str
    seeds: tuple
    settings: GASettings
    breakdown: r2opt.FitnessBreakdown  # shape (P,)
    breakdown_before_polish: r2opt.FitnessBreakdown
    history_best: np.ndarray  # (P, G + 1)
    history_mean: np.ndarray  # (P, G + 1)
    evaluations: np.ndarray  # (P,) int
    wall_time: float  # seconds for the whole batch
    polish: list | None = None
    line_polish: list | None = None  # the polish from the joint line (``line_start``)
    from_line: np.ndarray | None = None  # (P,) bool: the answer is the joint line's polish
    tightened: np.ndarray | None = None  # (P,) bool: the answer is the feasibility pass's re-polish

    @property
    def f(self) -> np.ndarray:
        return self.breakdown.f

    def __len__(self) -> int:
        return int(self.x.shape[0])

    def __getitem__(self, i: int) -> GAResult:
        n = len(self)
        if not isinstance(i, (int, np.integer)):
            raise TypeError("GABatch index must be an integer")
        if not -n <= i < n:
            raise IndexError(f"problem {i} out of range for a batch of {n}")
        i = int(i) % n
        return GAResult(
            x=self.x[i].copy(),
            q_start=self.q_start[i].copy(),
            q_goal=self.q_goal[i].copy(),
            criterion=self.criterion,
            seed=self.seeds[i],
            settings=self.settings,
            breakdown=self.breakdown[i],
            breakdown_before_polish=self.breakdown_before_polish[i],
            history_best=self.history_best[i].copy(),
            history_mean=self.history_mean[i].copy(),
            evaluations=int(self.evaluations[i]),
            wall_time=self.wall_time / max(n, 1),
            polish=None if self.polish is None else self.polish[i],
            line_polish=None if self.line_polish is None else self.line_polish[i],
            from_line=False if self.from_line is None else bool(self.from_line[i]),
            tightened=False if self.tightened is None else bool(self.tightened[i]),
        )

    def __iter__(self) -> Iterator[GAResult]:
        for i in range(len(self)):
            yield self[i]
