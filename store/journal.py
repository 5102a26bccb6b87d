"""The build's SQLite journal: finished pairs kept as they complete, so a killed build resumes.

One database per build identity (everything that decides the answers: arm, grid, criterion, GA
settings, seed, build settings; not the goal subset, the executor or the worker count). The file
is in WAL mode; each finished batch of pairs is one transaction, so a build killed at any moment
leaves whole batches only. Records:

* ``rec``  float64 bytes: x (1 + 2m), f, T, E_a, peak_ratio_1, peak_ratio_2, feasible, scale,
  smooth_feasible, answer_scale, then the K − 1 interval factors knot_scale
* ``path`` int64 bytes: the cells, counts, branches and turns of the loop-erased path (4 × L)
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np

__all__ = ["Journal"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS pairs (
    start INTEGER NOT NULL, goal INTEGER NOT NULL, rec BLOB NOT NULL, path BLOB NOT NULL,
    PRIMARY KEY (start, goal)
) WITHOUT ROWID;
"""


class Journal:
    """SQLite journal of finished pairs (module docstring)."""

    def __init__(self, path, identity: dict) -> None:
        self.path = Path(path)
        self.conn = sqlite3.connect(str(self.path), timeout=60.0)
        self.conn.execute("PRAGMA journal_mode=WAL")
        self.conn.execute("PRAGMA synchronous=NORMAL")
        self.conn.executescript(_SCHEMA)
        ident = json.dumps(identity, sort_keys=True)
        row = self.conn.execute("SELECT value FROM meta WHERE key = 'identity'").fetchone()
        if row is None:
            with self.conn:
                self.conn.execute("INSERT INTO meta (key, value) VALUES ('identity', ?)", (ident,))
        elif row[0] != ident:
            self.conn.close()
            raise ValueError(
                f"journal {self.path} belongs to another build (different grid, criterion, settings or seed); "
                "use another journal path or delete it"
            )

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def done(self) -> set[tuple[int, int]]:
        """The pairs already finished."""
        return {(int(s), int(g)) for s, g in self.conn.execute("SELECT start, goal FROM pairs")}

    def add_batch(self, rows: list[tuple[int, int, np.ndarray, np.ndarray]]) -> None:
        """Insert a finished batch (start, goal, rec, path) in one transaction."""
        with self.conn:
            self.conn.executemany(
                "INSERT OR REPLACE INTO pairs (start, goal, rec, path) VALUES (?, ?, ?, ?)",
                [
                    (int(s), int(g), np.ascontiguousarray(r, "<f8").tobytes(), np.ascontiguousarray(p, "<i8").tobytes())
                    for s, g, r, p in rows
                ],
            )

    def read(self, pairs: set[tuple[int, int]] | None = None) -> dict[tuple[int, int], tuple[np.ndarray, np.ndarray]]:
        """(rec, path) of the finished pairs (all, or those in ``pairs``)."""
        out = {}
        for s, g, rec, path in self.conn.execute("SELECT start, goal, rec, path FROM pairs"):
            key = (int(s), int(g))
            if pairs is not None and key not in pairs:
                continue
            out[key] = (np.frombuffer(rec, "<f8"), np.frombuffer(path, "<i8").reshape(4, -1))
        return out
