"""Stores the studies need, built on first use into a cache folder and reused afterwards.

Why a cache and not prebuilt files in the package: a store depends on the arm, the GA settings, the
seed and the r2opt version; shipping files would pin all of them (and bloat the wheel), while a
build of the pairs a study needs takes seconds to a minute. Builds are journaled (SQLite), so an
interrupted study resumes its build where it stopped. The cache folder is ``$R2OPT_CACHE`` or
``~/.cache/r2opt``; each file's name carries a hash of everything that made it.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from collections.abc import Callable, Iterable
from pathlib import Path

import r2opt

from .settings import json_ready

__all__ = ["cache_dir", "cached_store"]

log = logging.getLogger(__name__)


def cache_dir(explicit: str | Path | None = None) -> Path:
    if explicit is not None:
        return Path(explicit)
    env = os.environ.get("R2OPT_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "r2opt"


def _key(n_cells: int, criterion: str, ga_settings, seed: int, goals: tuple[int, ...] | None, arm: r2opt.Arm) -> str:
    import dataclasses

    blob = json.dumps(json_ready({
        "n_cells": n_cells, "criterion": criterion, "ga": dataclasses.asdict(ga_settings), "seed": seed,
        "goals": goals, "arm": arm.to_dict(), "r2opt": r2opt.__version__,
    }), sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def cached_store(n_cells: int, criterion: str, ga_settings, seed: int = 0, *, goals: Iterable[int] | None = None,
                 arm: r2opt.Arm = r2opt.Arm(), workers: int | None = None, cache: str | Path | None = None,
                 progress: Callable[[int, int], None] | None = None):
    """The store for these arguments: loaded from the cache, or built (resumably) and cached."""
    from store import Store, build_store

    goals_t = tuple(sorted(set(int(g) for g in goals))) if goals is not None else None
    folder = cache_dir(cache)
    folder.mkdir(parents=True, exist_ok=True)
    key = _key(n_cells, criterion, ga_settings, seed, goals_t, arm)
    path = folder / f"store-{n_cells}-{criterion}-{key}.r2s"
    if path.exists():
        try:
            return Store.load(path)
        except ValueError as exc:  # a damaged cache file is rebuilt, never trusted
            log.warning("cached store %s refused (%s); rebuilding it", path, exc)
            path.unlink()
    journal = path.with_suffix(".journal.sqlite")
    st = build_store(n_cells, criterion, ga_settings, seed, arm, goals=goals_t, workers=workers,
                     journal=journal, progress=progress)
    tmp = path.with_suffix(".tmp")
    st.save(tmp)
    os.replace(tmp, path)
    for p in folder.glob(journal.name + "*"):
        p.unlink()
    return st
