"""Stores built on first use into a cache folder (the main job's way to avoid an hour's wait).

A store depends on the arm, the grid, the criterion, the GA settings, the seed and the build
settings; shipping prebuilt files inside the package would fix all of them at packaging time and
go stale whenever the GA changes. Instead :func:`cached_store` builds a store the first time it is
asked for (with the build's progress callback, and a journal so that an interrupted first build
resumes) and loads the file afterwards. The cache folder is ``$R2OPT_CACHE`` or
``~/.cache/r2opt/stores``; the file name carries a hash of everything that decides the answers
(the batch solver's identity among them: :mod:`store.solver`).
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from collections.abc import Callable, Iterable
from pathlib import Path

from ga import GASettings
from r2opt import Arm

from .build import BuildSettings, build_identity, build_store
from .solver import BatchSolver, batch_solver
from .store import Store

__all__ = ["cache_dir", "cached_store", "store_key"]

log = logging.getLogger(__name__)


def cache_dir() -> Path:
    """``$R2OPT_CACHE`` or ``~/.cache/r2opt/stores``."""
    env = os.environ.get("R2OPT_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "r2opt" / "stores"


def store_key(
    n_cells: int, criterion: str, solver: BatchSolver | GASettings, seed: int, arm: Arm, goals, settings: BuildSettings
) -> str:
    """A short hash of everything that decides a store's contents."""
    ident = build_identity(n_cells, criterion, batch_solver(solver), seed, arm, settings)
    ident["goals"] = None if goals is None else sorted(int(g) for g in goals)
    return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]


def cached_store(
    n_cells: int,
    criterion: str,
    solver: BatchSolver | GASettings,
    seed: int = 0,
    arm: Arm = Arm(),
    *,
    goals: Iterable[int] | None = None,
    directory: str | os.PathLike | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    settings: BuildSettings = BuildSettings(),
) -> Store:
    """Load the store from the cache folder, building (and caching) it on first use.

    ``solver``: a :class:`ga.GASettings` or any :class:`store.BatchSolver`, as for :func:`store.build_store`.
    """
    goals = None if goals is None else sorted({int(g) for g in goals})
    folder = Path(directory) if directory is not None else cache_dir()
    folder.mkdir(parents=True, exist_ok=True)
    key = store_key(n_cells, criterion, solver, seed, arm, goals, settings)
    tag = "all" if goals is None else f"g{len(goals)}"
    path = folder / f"store-{n_cells}-{criterion}-{tag}-{key}.npz"
    if path.exists():
        try:
            return Store.load(path)
        except ValueError as exc:
            log.warning("cached store %s refused (%s): building it again", path, exc)
    journal = folder / f"{path.stem}.journal.sqlite"
    st = build_store(n_cells, criterion, solver, seed, arm, goals=goals, workers=workers, journal=journal,
                     progress=progress, settings=settings)  # fmt: skip
    st.save(path)
    for suffix in ("", "-wal", "-shm"):
        Path(str(journal) + suffix).unlink(missing_ok=True)
    return st
