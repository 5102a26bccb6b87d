"""The optimiser the build hands each batch of pairs to: the :class:`BatchSolver` protocol and the GA's.

:func:`store.build_store` solves every ordered pair of cells with a batch solver it is given.
:class:`GASolver` (the default) runs :func:`ga.solve_many` with a :class:`ga.GASettings`; any
other object with the same three members works the same way (a test double, another optimiser):

* ``identity`` — JSON-able data that decides the solver's answers (the GA's settings). It is part
  of the journal's identity and the cache key, and the store file records it (``ga_settings``).
* ``spec(criterion)`` — the :class:`r2opt.FitnessSpec` the solver minimises: the build scores the
  slowed-down answers with it, and its ``string_length`` is the length of a stored string.
* ``__call__(q_start, q_goal, criterion, seeds, arm)`` — strings x (P, 1 + 2m) and their f (P,) of
  P problems q_start → q_goal (P, 2), one seed (a :class:`numpy.random.SeedSequence`) per problem.
  Problem i's answer must depend on its own ends and seed only: the store is then the same bit for
  bit whatever the batching and the executor.

A batch solver must pickle: the build sends it to worker processes.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, runtime_checkable

import numpy as np

from ga import GASettings, solve_many
from r2opt import Arm, FitnessSpec

__all__ = ["BatchSolver", "GASolver", "batch_solver"]


@runtime_checkable
class BatchSolver(Protocol):
    """What the build needs of the optimiser that answers its pairs (module docstring)."""

    identity: Any

    def spec(self, criterion: str) -> FitnessSpec:
        """The fitness the solver minimises under ``criterion``."""
        ...

    def __call__(
        self, q_start: np.ndarray, q_goal: np.ndarray, criterion: str, seeds: Sequence, arm: Arm
    ) -> tuple[np.ndarray, np.ndarray]:
        """Strings x (P, 1 + 2m) and their f (P,) of P problems, one seed each."""
        ...


def _jsonable(obj):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        d = {f.name: _jsonable(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
        d["__class__"] = type(obj).__name__
        return d
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.floating,)):
        return float(obj)
    if obj is None or isinstance(obj, (bool, int, float, str)):
        return obj
    return repr(obj)


@dataclass(frozen=True)
class GASolver:
    """The GA as the build's batch solver: :func:`ga.solve_many` with ``settings``.

    Parameters
    ----------
    settings : ga.GASettings
        ``GASettings.default()`` (dense torque term, polish) or ``GASettings.paper()`` (the paper's
        plain GA). The identity is the settings' fields (with ``"__class__": "GASettings"``).
    """

    settings: GASettings = field(default_factory=GASettings.default)

    def __post_init__(self) -> None:
        if not isinstance(self.settings, GASettings):
            raise ValueError(f"GASolver needs a ga.GASettings, got {type(self.settings).__name__}")

    @property
    def identity(self) -> dict:
        return _jsonable(self.settings)

    def spec(self, criterion: str) -> FitnessSpec:
        return self.settings.spec(criterion)

    def __call__(
        self, q_start: np.ndarray, q_goal: np.ndarray, criterion: str, seeds: Sequence, arm: Arm
    ) -> tuple[np.ndarray, np.ndarray]:
        batch = solve_many(q_start, q_goal, criterion, self.settings, seeds, arm=arm)
        return np.asarray(batch.x, dtype=float), np.asarray(batch.f, dtype=float)


def batch_solver(solver: BatchSolver | GASettings) -> BatchSolver:
    """``solver`` as a :class:`BatchSolver`: a :class:`ga.GASettings` becomes a :class:`GASolver`."""
    if isinstance(solver, GASettings):
        return GASolver(solver)
    if isinstance(solver, BatchSolver):
        return solver
    raise ValueError(
        "the solver must be a ga.GASettings or a store.BatchSolver (identity, spec(criterion), __call__), "
        f"got {type(solver).__name__}"
    )
