"""store: workspace grid, per-cell tries with pruning, real-time reconstruction and the offline build.

Sections 6–7 of the paper: the workspace is cut into n_C = 4^k cells (:class:`Grid`), every
ordered pair of cells is solved offline (:func:`build_store`) by a :class:`BatchSolver` (the GA,
:class:`GASolver`, by default) into one record per pair (:mod:`store.records`), each trajectory's
loop-erased cell path goes into one binary trie per cell (:mod:`store.trie`, pruned losslessly),
and a :class:`Planner` answers a query by walking the tries (:mod:`store.walk`) in microseconds.
"""

from __future__ import annotations

import logging

from .adapt import candidate_goals, crosses_pi, neighbourhood, substore_goals
from .build import BuildSettings, build_store
from .cache import cache_dir, cached_store
from .grid import Grid
from .journal import JournalMismatchError
from .paths import CellPath, cell_path, erase_loops
from .planner import (
    METHODS,
    Answer,
    AnswerSettings,
    CycleError,
    MissingKeyError,
    PairNotStoredError,
    Planner,
    PlannerStore,
    Refinement,
    StepLimitError,
    WalkError,
)
from .records import PAIR_COLUMNS, RECORD_COLUMNS, record_dtype
from .solver import BatchSolver, GASolver, batch_solver
from .store import FORMAT_VERSION, Store
from .trie import KEY_ORDERS, Reductions, Tries, build_tries

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "METHODS",
    "Answer",
    "AnswerSettings",
    "Refinement",
    "candidate_goals",
    "crosses_pi",
    "neighbourhood",
    "substore_goals",
    "BatchSolver",
    "BuildSettings",
    "CellPath",
    "CycleError",
    "FORMAT_VERSION",
    "GASolver",
    "Grid",
    "JournalMismatchError",
    "KEY_ORDERS",
    "MissingKeyError",
    "PAIR_COLUMNS",
    "PairNotStoredError",
    "Planner",
    "PlannerStore",
    "RECORD_COLUMNS",
    "Reductions",
    "StepLimitError",
    "Store",
    "Tries",
    "WalkError",
    "batch_solver",
    "build_store",
    "build_tries",
    "cache_dir",
    "cached_store",
    "cell_path",
    "erase_loops",
    "record_dtype",
]
