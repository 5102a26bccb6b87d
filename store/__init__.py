"""store: workspace grid, per-cell tries with pruning, real-time reconstruction and the offline build.

Sections 6–7 of the paper: the workspace is cut into n_C = 4^k cells (:class:`Grid`), every
ordered pair of cells is solved offline by the GA (:func:`build_store`), each trajectory's
loop-erased cell path goes into one binary trie per cell (:mod:`store.trie`, pruned losslessly),
and a :class:`Planner` answers a query by walking the tries (:mod:`store.walk`) in microseconds.
"""

from __future__ import annotations

import logging

from .build import BuildSettings, build_store
from .cache import cached_store
from .grid import Grid
from .paths import CellPath, cell_path, erase_loops
from .planner import (
    Answer,
    CycleError,
    MissingKeyError,
    PairNotStoredError,
    Planner,
    StepLimitError,
    WalkError,
)
from .store import FORMAT_VERSION, Store
from .trie import KEY_ORDERS, Reductions, Tries, build_tries

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "Answer",
    "BuildSettings",
    "CellPath",
    "CycleError",
    "FORMAT_VERSION",
    "Grid",
    "KEY_ORDERS",
    "MissingKeyError",
    "PairNotStoredError",
    "Planner",
    "Reductions",
    "StepLimitError",
    "Store",
    "Tries",
    "WalkError",
    "build_store",
    "build_tries",
    "cached_store",
    "cell_path",
    "erase_loops",
]
