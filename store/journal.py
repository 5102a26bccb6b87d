"""The build's SQLite journal: finished pairs kept as they complete, so a killed build resumes.

One database per build identity (everything that decides the answers: arm, grid, criterion, GA
settings, seed, build settings; not the goal subset, the executor or the worker count). The file
is in WAL mode; each finished batch of pairs is one transaction, so a build killed at any moment
leaves whole batches only. Records:

* ``rec``  the raw bytes of one pair's record, a numpy structured scalar of
  :func:`store.records.record_dtype` (the schema of :mod:`store.records`)
* ``path`` int64 bytes: the cells, counts, branches and turns of the loop-erased path (4 × L)

The identity includes the record layout (``identity["record"]``): a journal written with another
layout is refused with the advice to delete it and build again.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path

import numpy as np

__all__ = ["Journal", "JournalMismatchError"]

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS pairs (
    start INTEGER NOT NULL, goal INTEGER NOT NULL, rec BLOB NOT NULL, path BLOB NOT NULL,
    PRIMARY KEY (start, goal)
) WITHOUT ROWID;
"""


class JournalMismatchError(ValueError):
    """The journal belongs to another build, or holds records of another layout."""


class Journal:
    """SQLite journal of finished pairs (module docstring).

    Parameters
    ----------
    path : path
    identity : dict
        Everything that decides the records (:func:`store.build.build_identity`).
    dtype : numpy.dtype
        The records' structured dtype (:func:`store.records.record_dtype`).
    """

    def __init__(self, path, identity: dict, dtype: np.dtype) -> None:
        self.path = Path(path)
        self.dtype = np.dtype(dtype)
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
            raise JournalMismatchError(self._mismatch(row[0], identity))

    def _mismatch(self, stored: str, identity: dict) -> str:
        try:
            old = json.loads(stored).get("record")
        except (json.JSONDecodeError, AttributeError):
            old = None
        if old != identity.get("record"):
            version = old.get("format_version") if isinstance(old, dict) else None
            return (
                f"journal {self.path} holds records of another layout (store format {version}, this r2opt writes "
                f"{identity.get('record', {}).get('format_version')}); delete it and build again"
            )
        return (
            f"journal {self.path} belongs to another build (different grid, criterion, settings or seed); "
            "use another journal path or delete it"
        )

    def close(self) -> None:
        self.conn.close()

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def done(self) -> set[tuple[int, int]]:
        """The pairs already finished."""
        return {(int(s), int(g)) for s, g in self.conn.execute("SELECT start, goal FROM pairs")}

    def add_batch(self, rows: list[tuple[int, int, np.void, np.ndarray]]) -> None:
        """Insert a finished batch (start, goal, record, path) in one transaction."""
        out = []
        for s, g, r, p in rows:
            rec = np.asarray(r)
            if rec.dtype != self.dtype:
                raise ValueError(f"record of pair ({s}, {g}) has dtype {rec.dtype}, the journal's is {self.dtype}")
            out.append((int(s), int(g), rec.tobytes(), np.ascontiguousarray(p, "<i8").tobytes()))
        with self.conn:
            self.conn.executemany("INSERT OR REPLACE INTO pairs (start, goal, rec, path) VALUES (?, ?, ?, ?)", out)

    def read(self, pairs: set[tuple[int, int]] | None = None) -> dict[tuple[int, int], tuple[np.void, np.ndarray]]:
        """(record, path) of the finished pairs (all, or those in ``pairs``)."""
        out = {}
        for s, g, rec, path in self.conn.execute("SELECT start, goal, rec, path FROM pairs"):
            key = (int(s), int(g))
            if pairs is not None and key not in pairs:
                continue
            if len(rec) != self.dtype.itemsize:
                raise JournalMismatchError(
                    f"journal {self.path}: the record of pair {key} has {len(rec)} bytes, "
                    f"a record is {self.dtype.itemsize}; delete it and build again"
                )
            out[key] = (np.frombuffer(rec, self.dtype)[0], np.frombuffer(path, "<i8").reshape(4, -1))
        return out
