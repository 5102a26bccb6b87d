"""One way the studies run independent jobs: in order, on worker processes or in this one."""

from __future__ import annotations

import os
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any, TypeVar

__all__ = ["default_workers", "map_jobs"]

T = TypeVar("T")


def default_workers(workers: int | None) -> int:
    """``workers``, or 2 (1 on a one-core machine) when it is ``None``."""
    return min(2, os.cpu_count() or 1) if workers is None else workers


def map_jobs(
    fn: Callable[[Any], T],
    jobs: Sequence[Any],
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> list[T]:
    """``[fn(job) for job in jobs]``, in the jobs' order, on ``workers`` processes when there are several
    (``fn`` and the jobs must then pickle) and in this process otherwise; ``progress(done, total)`` after each.

    Each job computes its result from its own inputs, so the results do not depend on the worker count.
    """
    workers = default_workers(workers)
    results: list[T] = []
    if workers > 1 and len(jobs) > 1:
        with ProcessPoolExecutor(max_workers=workers) as ex:
            for i, r in enumerate(ex.map(fn, jobs)):
                results.append(r)
                if progress:
                    progress(i + 1, len(jobs))
    else:
        for i, job in enumerate(jobs):
            results.append(fn(job))
            if progress:
                progress(i + 1, len(jobs))
    return results
