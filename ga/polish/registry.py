"""The polish's solvers by name, one registry of (settings class, polisher class), and the process's polishers.

``GASettings(polisher=name)`` picks an entry of :data:`POLISHERS`; the polish runs the entry's
polisher class with the entry's default settings (:func:`polisher_settings`). A polisher is built
once per (arm, spec, Δt bounds, settings) and process (:func:`get_polisher`). Adding a solver is one
entry: a frozen settings dataclass and a :class:`ga.polish.PolisherBase` subclass taking
``(arm, spec, dt_bounds, settings)``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from functools import lru_cache
from types import MappingProxyType
from typing import Any

import numpy as np

from r2opt import Arm, FitnessSpec

from .barrier import BarrierPolisher, BarrierSettings
from .base import PolisherBase
from .ipopt import Polisher, PolishSettings
from .result import PolishResult

__all__ = ["PolisherEntry", "POLISHERS", "DEFAULT_POLISHER", "polisher_settings", "get_polisher", "polish"]


@dataclass(frozen=True)
class PolisherEntry:
    """One solver of the polish: its settings class (whose default instance is the solver's default) and its
    polisher class."""

    settings: type
    polisher: type[PolisherBase]


#: the polish's solvers by name: the compiled barrier method (:mod:`ga.polish.barrier`) and IPOPT
#: (:mod:`ga.polish.ipopt`)
POLISHERS: Mapping[str, PolisherEntry] = MappingProxyType({
    "barrier": PolisherEntry(BarrierSettings, BarrierPolisher),
    "ipopt": PolisherEntry(PolishSettings, Polisher),
})  # fmt: skip

#: the solver of ``GASettings()`` and of :func:`get_polisher` without settings
DEFAULT_POLISHER = "barrier"


def polisher_settings(name: str):
    """The default settings of the polisher called ``name`` (:data:`POLISHERS`):
    "barrier" → :class:`ga.polish.BarrierSettings`, "ipopt" → :class:`ga.polish.PolishSettings`."""
    if name not in POLISHERS:
        raise ValueError(f"unknown polisher {name!r}; choose one of {sorted(POLISHERS)}")
    return POLISHERS[name].settings()


def _entry_of(settings) -> PolisherEntry:
    for entry in POLISHERS.values():
        if type(settings) is entry.settings:
            return entry
    names = " or ".join(f"a {e.settings.__name__}" for e in POLISHERS.values())
    raise ValueError(f"settings must be {names}, got {type(settings).__name__}")


@lru_cache(maxsize=32)
def _cached_polisher(arm: Arm, spec: FitnessSpec, dt_bounds: tuple[float, float], settings) -> PolisherBase:
    return _entry_of(settings).polisher(arm, spec, dt_bounds, settings)


def get_polisher(
    arm: Arm = Arm(),
    spec: FitnessSpec = FitnessSpec(),
    dt_bounds: tuple[float, float] = (0.05, 1.6),
    settings=None,
) -> PolisherBase:
    """The process's one polisher for these arguments (built on first use, then cached).

    ``settings`` picks the solver by its class (:data:`POLISHERS`): a :class:`ga.polish.BarrierSettings`
    (the default, None) the compiled barrier method, a :class:`ga.polish.PolishSettings` IPOPT.
    """
    if settings is None:
        settings = polisher_settings(DEFAULT_POLISHER)
    _entry_of(settings)
    return _cached_polisher(arm, spec, tuple(float(b) for b in dt_bounds), settings)


def polish(
    x: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    arm: Arm = Arm(),
    spec: FitnessSpec = FitnessSpec(),
    **kw: Any,
) -> PolishResult:
    """Polish one string with the cached polisher; ``kw`` are ``dt_bounds`` and ``settings``."""
    unknown = set(kw) - {"dt_bounds", "settings"}
    if unknown:
        raise ValueError(f"unknown polish argument(s): {sorted(unknown)}")
    return get_polisher(arm, spec, **kw).polish(x, q_start, q_goal)
