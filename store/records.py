"""The per-pair record: one schema for the journal's records, the store's table and the store file's columns.

A pair (start cell, goal cell) keys one record. :data:`RECORD_COLUMNS` lists the record's fields
in order, with their numpy dtypes and shapes; everything else derives from it:

* :func:`record_dtype` — the numpy structured dtype of a record (packed, little-endian), for a
  string length 1 + 2m and K knots: what a worker fills, the journal stores as raw bytes
  (``record.tobytes()``) and the assembly stacks;
* :func:`table_from_records` — the store's per-pair table, one contiguous array per column;
* :data:`PAIR_COLUMNS` — the store file's per-pair members and their dtypes (the key, then the
  record's fields, in order);
* :func:`record_layout` — a JSON-able description of the layout, part of the journal's identity, so
  that a journal written with another layout is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Column",
    "KEY_COLUMNS",
    "RECORD_COLUMNS",
    "PAIR_COLUMNS",
    "record_dtype",
    "record_layout",
    "empty_records",
    "table_from_records",
]


@dataclass(frozen=True)
class Column:
    """One per-pair column.

    Attributes
    ----------
    name : str
    dtype : str
        numpy dtype string ("<f8", "<i4", "|b1").
    shape : "" | "string" | "intervals"
        A scalar per pair, the string's 1 + 2m values, or the K − 1 knot intervals' values.
    doc : str
    """

    name: str
    dtype: str
    shape: str
    doc: str


#: the pair's key (not part of a record: the journal keeps it in its own columns)
KEY_COLUMNS: tuple[Column, ...] = (
    Column("start", "<i4", "", "start cell"),
    Column("goal", "<i4", "", "goal cell"),
)

#: the record of a pair, in order
RECORD_COLUMNS: tuple[Column, ...] = (
    Column("x", "<f8", "string", "the solver's best string [Δt, q^1 … q^m]"),
    Column("f", "<f8", "", "f of the stored answer (the string run answer_scale times slower)"),
    Column("T", "<f8", "", "duration of the stored answer [s] (dense check)"),
    Column("E_a", "<f8", "", "its absolute mechanical energy [J] (dense check)"),
    Column("peak_ratio_1", "<f8", "", "its peak |τ1| / τ1max (dense check)"),
    Column("peak_ratio_2", "<f8", "", "its peak |τ2| / τ2max (dense check)"),
    Column("feasible", "|b1", "", "the stored answer passes the dense check"),
    Column("scale", "<f8", "", "uniform time-scaling factor of the smoothed reconstruction"),
    Column("smooth_feasible", "|b1", "", "the smoothed reconstruction, so timed, passes the dense check"),
    Column("answer_scale", "<f8", "", "k of the stored answer: the string with Δt·k (1 when unscaled)"),
    Column("knot_scale", "<f8", "intervals", "per-interval time-scaling factors of the smoothed reconstruction"),
)

#: the store file's per-pair members and their dtypes, in order
PAIR_COLUMNS: dict[str, str] = {c.name: c.dtype for c in KEY_COLUMNS + RECORD_COLUMNS}


def _shape(col: Column, string_length: int, knots: int) -> tuple[int, ...]:
    return {"": (), "string": (string_length,), "intervals": (knots - 1,)}[col.shape]


def record_dtype(string_length: int, knots: int) -> np.dtype:
    """The structured dtype of one record for strings of ``string_length`` values and ``knots`` knots."""
    if not (isinstance(string_length, int) and string_length >= 1 and isinstance(knots, int) and knots >= 2):
        raise ValueError(f"a record needs string_length >= 1 and knots >= 2, got {string_length!r}, {knots!r}")
    return np.dtype([(c.name, c.dtype, _shape(c, string_length, knots)) for c in RECORD_COLUMNS])


def record_layout() -> list[list[str]]:
    """The record's layout as JSON-able data: [name, dtype, shape] per field, in order."""
    return [[c.name, c.dtype, c.shape] for c in RECORD_COLUMNS]


def empty_records(n: int, string_length: int, knots: int) -> np.ndarray:
    """``n`` zeroed records (a structured array (n,) of :func:`record_dtype`), to be filled field by field."""
    return np.zeros(n, dtype=record_dtype(string_length, knots))


def table_from_records(start: np.ndarray, goal: np.ndarray, records: np.ndarray) -> dict[str, np.ndarray]:
    """The per-pair table: ``start``, ``goal`` and each record field as one contiguous array (dtypes of
    :data:`PAIR_COLUMNS`), rows in the order given."""
    table = {
        "start": np.ascontiguousarray(start, dtype=np.dtype(PAIR_COLUMNS["start"])),
        "goal": np.ascontiguousarray(goal, dtype=np.dtype(PAIR_COLUMNS["goal"])),
    }
    for c in RECORD_COLUMNS:
        table[c.name] = np.ascontiguousarray(records[c.name], dtype=np.dtype(c.dtype))
    return table
