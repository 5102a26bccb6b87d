"""Reference optima solved once and read back: a cache of :class:`studies.methods.ReferenceRun` answers.

A reference (:func:`baselines.reference` with the GA's answer as one more start) costs seconds per
pair (minimum time) to tens of seconds (minimum energy), against microseconds to milliseconds for
the answers it measures, so a study of hundreds of pairs would spend most of its time solving the
same references again. The compare study therefore keeps each reference in a file of the
``references/`` folder of its store cache (``$R2OPT_CACHE/references`` or
``~/.cache/r2opt/stores/references`` by default), named by a hash of everything that decides it:

* the arm (every field), the criterion and the two configurations, bit for bit (``float.hex``);
* the :class:`baselines.ReferenceSettings` and the GA settings of its extra start;
* :data:`REFERENCE_VERSION` and the versions of casadi and numpy.

A file holds the trajectory's breakpoints and coefficients and the row's columns (status,
iterations, the solve's own wall time, ``success``, ``objective``, ``best_start``, ``refined``) and
repeats its key; a file that cannot be read or carries another key is solved again and rewritten
(with a warning), never trusted. Writes go through a temporary file and :func:`os.replace`, so a run
killed half way leaves whole files only.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from collections.abc import Callable, Mapping
from dataclasses import asdict
from importlib.metadata import version
from pathlib import Path
from typing import Any

import numpy as np
from scipy.interpolate import PPoly

from r2opt import Arm, Trajectory

__all__ = ["REFERENCE_VERSION", "reference_key", "cached_solve", "load_reference", "save_reference"]

log = logging.getLogger(__name__)

#: the version of the reference algorithm; a change that moves references bumps it
REFERENCE_VERSION = 1


def reference_key(
    arm: Arm, criterion: str, q_start: np.ndarray, q_goal: np.ndarray, settings: Any, ga_settings: Any
) -> str:
    """A short hash (16 hex digits) of everything that decides a reference (module docstring)."""
    ident = {
        "version": REFERENCE_VERSION,
        "arm": {k: float(v) for k, v in asdict(arm).items()},
        "criterion": criterion,
        "q_start": [float(v).hex() for v in np.asarray(q_start, dtype=float)],
        "q_goal": [float(v).hex() for v in np.asarray(q_goal, dtype=float)],
        "settings": repr(settings),
        "ga": repr(ga_settings),
        "casadi": version("casadi"),
        "numpy": np.__version__,
    }
    return hashlib.sha256(json.dumps(ident, sort_keys=True).encode()).hexdigest()[:16]


def save_reference(path: Path, key: str, trajectory: Trajectory | None, columns: Mapping[str, Any]) -> None:
    """Write one reference file atomically (a temporary file in the same folder, then :func:`os.replace`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {"meta": np.array(json.dumps({"key": key, "columns": dict(columns)}))}
    if trajectory is not None:
        arrays["x"] = np.asarray(trajectory.poly.x)
        arrays["c"] = np.asarray(trajectory.poly.c)
        arrays["label"] = np.array(trajectory.label)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=path.stem, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, **arrays)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_reference(path: Path, key: str) -> tuple[Trajectory | None, dict[str, Any]]:
    """Read one reference file; :class:`ValueError` when it cannot be read or holds another key."""
    try:
        with np.load(path, allow_pickle=False) as z:
            meta = json.loads(str(z["meta"]))
            traj = None
            if "x" in z.files:
                traj = Trajectory(PPoly(z["c"], z["x"]), str(z["label"]))
    except (OSError, ValueError, KeyError, json.JSONDecodeError) as exc:
        raise ValueError(f"unreadable reference file {path}: {exc}") from exc
    if meta.get("key") != key:
        raise ValueError(f"reference file {path} holds key {meta.get('key')!r}, not {key!r}")
    return traj, dict(meta["columns"])


def cached_solve(
    folder: Path, key: str, criterion: str, solve: Callable[[], tuple[Trajectory | None, dict[str, Any]]]
) -> tuple[Trajectory | None, dict[str, Any], bool]:
    """The reference of ``key`` from ``folder``, or ``solve()`` written there; returns (trajectory, columns, hit).

    ``solve`` returns the trajectory (``None`` when none was found) and the row's columns, all
    JSON-serialisable. A reference that failed is cached too: the same inputs fail the same way.
    """
    path = Path(folder) / f"ref-{criterion}-{key}.npz"
    if path.exists():
        try:
            traj, columns = load_reference(path, key)
            return traj, columns, True
        except ValueError as exc:
            log.warning("cached reference refused (%s): solving it again", exc)
    traj, columns = solve()
    save_reference(path, key, traj, columns)
    return traj, columns, False
