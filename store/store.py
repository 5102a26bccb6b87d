"""The store: grid, per-pair table and the reduced tries, and its file format.

**Per-pair table** (sorted by start cell, then goal cell; the columns of :mod:`store.records`): the
solver's best string ``x`` (1 + 2m),
its fitness ``f``, its dense figures ``T``, ``E_a``, ``peak_ratio_1``, ``peak_ratio_2`` and
``feasible`` (r2opt's dense check of the GA trajectory), the uniform time-scaling factor ``scale`` of
the pair's smoothed reconstruction, the per-interval factors ``knot_scale`` (K − 1 per pair) a query
applies (:mod:`store._retime`; all equal to ``scale`` when the build did not retime) and
``smooth_feasible`` (that reconstruction, so timed, passes the dense check). The paths themselves
live only in the tries.

**File format** (version :data:`FORMAT_VERSION`): an ``.npz`` archive (a zip of ``.npy`` members,
read with ``allow_pickle=False``) written with fixed timestamps so that equal stores give equal
bytes. Members, in this order:

* ``header`` — UTF-8 JSON as uint8: ``format`` ("r2opt-store"), ``version``, ``arm``,
  ``n_cells``, ``criterion``, ``ga_settings``, ``seed``, ``build`` (sample period, dense step,
  reductions), ``goals`` (null: all), ``stats`` (node counts), ``members`` (the array names);
* the arrays of the tries (``roots``, ``child``, ``leaves``) and of the per-pair table;
* ``checksum`` — the SHA-256 (hex, uint8) of the header bytes and, for each member in order, its
  name, dtype, shape and raw bytes;

and the archive comment ``r2opt-store-sha256:<64 hex digits>``: the SHA-256 of every byte of the
file before those 64 digits, so that no byte of the file (zip headers included) can change
unnoticed.

Loading refuses (``ValueError``) a file that is not a zip, not an r2opt store, of a newer
version, truncated, altered (zip CRC or checksum) or internally inconsistent (a reference out of
range), so a damaged file never gives an answer.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import io
import json
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from r2opt import Arm

from .grid import Grid
from .paths import CellPath
from .planner import AnswerSettings, Planner
from .records import PAIR_COLUMNS
from .trie import Reductions, Tries, build_tries, key_tables
from .walk import pack, walk_cells

__all__ = ["Store", "FORMAT_NAME", "FORMAT_VERSION", "PAIR_COLUMNS"]

FORMAT_NAME = "r2opt-store"
#: the version of the file layout; a file of another version is refused (an older one with a rebuild hint)
FORMAT_VERSION = 4
_TRIE_MEMBERS = ("roots", "child", "leaves")


class _RefusedError(ValueError):
    """A store file refused for a stated reason."""


_ZIP_DATE = (1980, 1, 1, 0, 0, 0)
_FILE_TAG = b"r2opt-store-sha256:"


@dataclass(frozen=True, eq=False)
class Store:
    """A built store (see the module docstring); make a :class:`store.Planner` with :meth:`planner`.

    Parameters
    ----------
    grid : Grid
    meta : dict
        criterion, ga_settings (dict), seed, build (dict), goals (sorted list or None).
    table : dict of arrays
        The per-pair table, sorted by (start, goal).
    tries : Tries
    """

    grid: Grid
    meta: dict
    table: dict
    tries: Tries
    _cache: dict = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_paths(cls, grid: Grid, meta: dict, table: dict, paths: list[CellPath], reductions: Reductions) -> Store:
        """Insert the pairs' paths (in table order) into reduced tries."""
        start, goal = table["start"], table["goal"]
        order = np.lexsort((goal, start))
        if not np.array_equal(order, np.arange(len(start))):
            raise ValueError("the per-pair table must be sorted by (start, goal)")
        tries = build_tries(zip(start.tolist(), goal.tolist(), paths), grid.k, reductions)
        return cls(grid, dict(meta), table, tries)

    def with_reductions(self, reductions: Reductions) -> Store:
        """The same answers in tries with other reductions (for example the unpruned ones).

        The header records the new reductions: a saved copy rebuilds its key tables from them.
        """
        meta = copy.deepcopy(self.meta)
        meta.setdefault("build", {})["reductions"] = dataclasses.asdict(reductions)
        return Store.from_paths(self.grid, meta, self.table, self.paths(), reductions)

    def __repr__(self) -> str:
        return (
            f"Store(n_cells={self.grid.n_cells}, criterion={self.criterion!r}, pairs={self.n_pairs}, "
            f"nodes={self.tries.stats.get('nodes')})"
        )

    # ------------------------------------------------------------------ properties
    @property
    def criterion(self) -> str:
        return self.meta["criterion"]

    @property
    def sample_period(self) -> float:
        return float(self.meta["build"]["sample_period"])

    @property
    def branches(self) -> tuple[int, int]:
        """The elbow branches (±1) of the start's and the goal's representative configurations its pairs join:
        (1, 1) elbow-up, (−1, −1) elbow-down, (1, −1) mixed (``BuildSettings.branch``)."""
        b = self.meta["build"].get("branch", 1)
        return (int(b[0]), int(b[1])) if isinstance(b, (list, tuple)) else (int(b), int(b))

    @property
    def knots(self) -> int:
        """K, the knots of the smoothed reconstruction."""
        return int(self.meta["build"]["knots"])

    @property
    def n_pairs(self) -> int:
        return len(self.table["start"])

    @property
    def goals(self) -> frozenset | None:
        g = self.meta.get("goals")
        if g is None:
            return None
        if "goals" not in self._cache:
            self._cache["goals"] = frozenset(int(v) for v in g)
        return self._cache["goals"]

    def pair_row(self) -> np.ndarray:
        """(n_C, n_C) int32: row of pair (s, g) in the table, −1 when not stored."""
        if "pair_row" not in self._cache:
            n = self.grid.n_cells
            row = np.full((n, n), -1, dtype=np.int32)
            row[self.table["start"], self.table["goal"]] = np.arange(self.n_pairs, dtype=np.int32)
            self._cache["pair_row"] = row
        return self._cache["pair_row"]

    def row_of(self, s: int, g: int) -> int:
        r = int(self.pair_row()[s, g])
        if r < 0:
            raise KeyError(f"pair ({s}, {g}) is not stored")
        return r

    def stored(self, row: int) -> dict:
        """The stored figures of one pair."""
        t = self.table
        return {
            "start": int(t["start"][row]),
            "goal": int(t["goal"][row]),
            "f": float(t["f"][row]),
            "T": float(t["T"][row]),
            "E_a": float(t["E_a"][row]),
            "peak_ratio_1": float(t["peak_ratio_1"][row]),
            "peak_ratio_2": float(t["peak_ratio_2"][row]),
            "feasible": bool(t["feasible"][row]),
            "scale": float(t["scale"][row]),
            "smooth_feasible": bool(t["smooth_feasible"][row]),
            "answer_scale": float(t["answer_scale"][row]),
            "knot_scale": t["knot_scale"][row].tolist(),
        }

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """The two flat arrays of :mod:`store.walk`."""
        if "packed" not in self._cache:
            g = self.grid
            self._cache["packed"] = pack(
                self.tries, self.pair_row(), g.configs, self.table["knot_scale"], self.sample_period,
                g.arm.reach, g.arm.inner_reach, g.width, g.side, self.knots,
            )  # fmt: skip
        return self._cache["packed"]

    def planner(
        self,
        layout: str = "flat",
        answer: AnswerSettings | None = None,
        elbow_down: Store | None = None,
        mixed: Store | None = None,
    ) -> Planner:
        """A :class:`store.Planner` over this store (``layout``: "flat" or "trie"; ``answer``: how adapted
        answers are seeded and timed, :class:`store.AnswerSettings`; ``elbow_down``, ``mixed``: an elbow-down and a
        mixed store beside this elbow-up one; see there)."""
        return Planner(self, layout, AnswerSettings() if answer is None else answer, elbow_down, mixed)

    def paths(self) -> list[CellPath]:
        """Every stored pair's cell path, in table order, read back from the tries."""
        I, _ = self.packed()
        out = []
        for s, g in zip(self.table["start"].tolist(), self.table["goal"].tolist()):
            status, info, cells, counts, br = walk_cells(I, s, g)
            if status:
                raise ValueError(f"pair ({s}, {g}): walk failed with status {status} at cell {info}")
            out.append(
                CellPath(
                    cells.astype(np.int64),
                    counts.astype(np.int64),
                    np.where(br & 1, -1, 1),
                    ((br >> 1) - 1).astype(np.int64),
                )
            )
        return out

    def info(self) -> dict:
        """Grid, criterion, settings, pair count, sizes and feasibility rates."""
        t = self.table
        n = max(self.n_pairs, 1)
        # a cell's pair with itself is the arm held, except in a mixed store, where the elbow flips
        moving = (t["start"] != t["goal"]) | (self.branches[0] != self.branches[1])
        nm = max(int(moving.sum()), 1)
        stats = dict(self.tries.stats)
        un = stats.get("unpruned_nodes") or 0
        return {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "n_cells": self.grid.n_cells,
            "reachable_cells": int(len(self.grid.cells)),
            "arm": self.grid.arm.to_dict(),
            "criterion": self.criterion,
            "branch": self.meta["build"].get("branch", 1),
            "seed": self.meta.get("seed"),
            "ga_settings": self.meta.get("ga_settings"),
            "build": self.meta.get("build"),
            "goals": self.meta.get("goals"),
            "pairs": self.n_pairs,
            "moving_pairs": int(moving.sum()),
            "nodes": stats,
            "node_reduction": (un / stats["nodes"]) if stats.get("nodes") else None,
            "bytes_in_memory": int(sum(a.nbytes for a in self.packed())),
            "trie_bytes": self.tries.nbytes,
            "ga_feasible_rate": float(t["feasible"][moving].sum() / nm),
            "smooth_feasible_rate": float(t["smooth_feasible"][moving].sum() / nm),
            "scaled_pairs": int((t["scale"] > 1.0).sum()),
            "median_scale_of_scaled": float(np.median(t["scale"][t["scale"] > 1.0]))
            if (t["scale"] > 1.0).any()
            else 1.0,
            # the smoothed answer's duration with its interval factors over that with the uniform one
            "median_retimed_duration_ratio": float(np.median(t["knot_scale"][moving].mean(axis=1) / t["scale"][moving]))
            if moving.any()
            else 1.0,
            "mean_T": float(t["T"][moving].mean()) if moving.any() else 0.0,
            "pairs_total": n,
        }

    # ------------------------------------------------------------------ file format
    def _members(self) -> dict[str, np.ndarray]:
        arrays = {"roots": self.tries.roots, "child": self.tries.child, "leaves": self.tries.leaves}
        for name, dt in PAIR_COLUMNS.items():
            arrays[name] = np.ascontiguousarray(self.table[name], dtype=np.dtype(dt))
        return arrays

    def header(self) -> dict:
        return {
            "format": FORMAT_NAME,
            "version": FORMAT_VERSION,
            "arm": self.grid.arm.to_dict(),
            "n_cells": self.grid.n_cells,
            "criterion": self.criterion,
            "ga_settings": self.meta.get("ga_settings"),
            "seed": self.meta.get("seed"),
            "build": self.meta.get("build"),
            "goals": self.meta.get("goals"),
            "stats": self.tries.stats,
            "members": list(_TRIE_MEMBERS) + list(PAIR_COLUMNS),
        }

    def to_bytes(self) -> bytes:
        header = json.dumps(self.header(), sort_keys=True, separators=(",", ":")).encode()
        arrays = self._members()
        digest = _digest(header, arrays)
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w") as zf:
            _write_member(zf, "header", np.frombuffer(header, dtype=np.uint8))
            for name, arr in arrays.items():
                _write_member(zf, name, arr)
            _write_member(zf, "checksum", np.frombuffer(digest.encode(), dtype=np.uint8))
            zf.comment = _FILE_TAG + b"0" * 64
        data = buf.getvalue()
        return data[:-64] + hashlib.sha256(data[:-64]).hexdigest().encode()

    def save(self, path) -> Path:
        """Write the store file (module docstring); returns the path."""
        path = Path(path)
        data = self.to_bytes()
        tmp = path.with_name(path.name + ".tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path) -> Store:
        """Read a store file, refusing anything damaged, foreign or newer (``ValueError``)."""
        path = Path(path)
        if path.is_dir():
            raise ValueError(f"store file {path} is a directory")
        if not path.is_file():
            raise ValueError(f"store file {path} does not exist")
        return cls.from_bytes(path.read_bytes(), str(path))

    @classmethod
    def from_bytes(cls, data: bytes, name: str = "<bytes>") -> Store:
        tail = data[-64 - len(_FILE_TAG) :]
        if len(data) > 64 + len(_FILE_TAG) and tail.startswith(_FILE_TAG):
            if hashlib.sha256(data[:-64]).hexdigest().encode() != data[-64:]:
                raise ValueError(f"{name}: file checksum mismatch, the store file was altered or damaged")
        else:
            try:
                zipfile.ZipFile(io.BytesIO(data)).close()
            except Exception:  # noqa: BLE001
                raise ValueError(f"{name} is not an r2opt store file (not a zip/npz archive, or truncated)") from None
            raise ValueError(f"{name} is not an r2opt store file (no r2opt file checksum), or it is truncated")
        try:
            zf = zipfile.ZipFile(io.BytesIO(data))
        except Exception:  # noqa: BLE001 - any failure to open is a refusal
            raise ValueError(f"{name} is not an r2opt store file (not a zip/npz archive, or truncated)") from None
        try:
            with zf:
                names = zf.namelist()
                if "header.npy" not in names:
                    raise _RefusedError(f"{name} is not an r2opt store file (no header member)")
                header_bytes = _read_member(zf, "header", name).tobytes()
                try:
                    header = json.loads(header_bytes.decode())
                except (UnicodeDecodeError, json.JSONDecodeError):
                    raise _RefusedError(f"{name}: the store header is not valid JSON (file altered?)") from None
                if not isinstance(header, dict) or header.get("format") != FORMAT_NAME:
                    raise _RefusedError(f"{name} is not an r2opt store file (format {header.get('format')!r})")
                version = header.get("version")
                if not isinstance(version, int) or version < 1:
                    raise _RefusedError(f"{name}: bad store version {version!r}")
                if version < FORMAT_VERSION:
                    raise _RefusedError(
                        f"{name}: store file version {version} is older than this r2opt reads (version "
                        f"{FORMAT_VERSION}); rebuild it with r2opt build"
                    )
                if version > FORMAT_VERSION:
                    raise _RefusedError(
                        f"{name}: store file version {version} is newer than this r2opt reads (version {FORMAT_VERSION})"
                    )
                members = header.get("members")
                if members != list(_TRIE_MEMBERS) + list(PAIR_COLUMNS):
                    raise _RefusedError(f"{name}: unexpected member list {members!r}")
                arrays = {m: _read_member(zf, m, name) for m in members}
                digest = _read_member(zf, "checksum", name).tobytes().decode("ascii", "replace")
        except _RefusedError:
            raise
        except Exception as exc:  # noqa: BLE001 - zlib, zip, struct or npy errors: a damaged file
            raise ValueError(f"{name}: store file is truncated or damaged ({type(exc).__name__}: {exc})") from None
        if digest != _digest(header_bytes, arrays):
            raise ValueError(f"{name}: checksum mismatch, the store file was altered or damaged")
        return cls._assemble(header, arrays, name)

    @classmethod
    def _assemble(cls, header: dict, arrays: dict, name: str) -> Store:
        try:
            arm = Arm.from_dict(header["arm"])
            grid = Grid(int(header["n_cells"]), arm)
            build = header["build"]
            red = Reductions(**build["reductions"])
        except (KeyError, TypeError) as exc:
            raise ValueError(f"{name}: incomplete store header ({exc})") from None
        for col, dt in PAIR_COLUMNS.items():
            if arrays[col].dtype != np.dtype(dt):
                raise ValueError(f"{name}: member {col} has dtype {arrays[col].dtype}, expected {dt}")
        table = {c: arrays[c] for c in PAIR_COLUMNS}
        try:
            knots = int(build["knots"])
        except (KeyError, TypeError, ValueError) as exc:
            raise ValueError(f"{name}: incomplete store header ({exc})") from None
        if header.get("criterion") not in ("time", "energy"):
            raise ValueError(f"{name}: inconsistent store contents (criterion {header.get('criterion')!r})")
        if build.get("branch", 1) not in (1, -1, [1, -1]):
            raise ValueError(f"{name}: inconsistent store contents (elbow branch {build.get('branch')!r})")
        m = (header.get("ga_settings") or {}).get("m")
        _validate(grid, table, arrays, name, knots, None if m is None else 1 + 2 * int(m))
        key_a, key_b = key_tables(grid.k, red.key_order)
        tries = Tries(
            grid.k,
            red,
            arrays["roots"],
            arrays["child"],
            arrays["leaves"],
            key_a,
            key_b,
            dict(header.get("stats") or {}),
        )
        meta = {k: header.get(k) for k in ("criterion", "ga_settings", "seed", "build", "goals")}
        return cls(grid, meta, table, tries)


def _write_member(zf: zipfile.ZipFile, name: str, arr: np.ndarray) -> None:
    info = zipfile.ZipInfo(name + ".npy", date_time=_ZIP_DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.ascontiguousarray(arr), allow_pickle=False)
    zf.writestr(info, buf.getvalue(), compresslevel=6)


def _read_member(zf: zipfile.ZipFile, name: str, fname: str) -> np.ndarray:
    try:
        raw = zf.read(name + ".npy")
    except KeyError:
        raise _RefusedError(f"{fname}: store member {name!r} is missing") from None
    try:
        return np.lib.format.read_array(io.BytesIO(raw), allow_pickle=False)
    except Exception as exc:  # noqa: BLE001
        raise _RefusedError(f"{fname}: store member {name!r} is not a plain array ({exc})") from None


def _digest(header: bytes, arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    h.update(header)
    for name, arr in arrays.items():
        a = np.ascontiguousarray(arr)
        h.update(f"|{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def _validate(grid: Grid, table: dict, arrays: dict, name: str, knots: int, string_length: int | None) -> None:
    """Structural checks that keep the compiled walk inside its arrays, and the stored answers' numbers sane (finite
    strings of the solver's length with angles in [−π, π] and Δt ≥ 0, slow-downs ≥ 1, finite figures)."""
    n = grid.n_cells
    roots, child, leaves = arrays["roots"], arrays["child"], arrays["leaves"]
    bad = []
    if roots.shape != (n,) or roots.dtype != np.int32:
        bad.append("roots")
    if child.ndim != 1 or child.dtype != np.int32 or len(child) % 2:
        bad.append("child")
    if leaves.ndim != 2 or leaves.shape[1:] != (3,) or leaves.dtype != np.int32:
        bad.append("leaves")
    if not bad:
        n_int, n_leaf = len(child) // 2, len(leaves)
        refs = np.concatenate([roots, child])
        ok = (refs == -1) | ((refs >= 0) & (refs < n_int)) | ((refs <= -2) & (-2 - refs < n_leaf))
        if not ok.all():
            bad.append("references")
        if n_leaf and (
            np.any(leaves[:, 0] < 8)
            or np.any(((leaves[:, 0] >> 1) & 3) > 2)
            or np.any(leaves[:, 1] < -1)
            or np.any(leaves[:, 1] >= n)
        ):
            bad.append("leaf contents")
        if n_leaf and np.any((leaves[:, 2] & 31) > 4 * grid.k):
            bad.append("leaf check bits")
    P = len(table["start"])
    for col in PAIR_COLUMNS:
        if len(table[col]) != P:
            bad.append(f"length of {col}")
    if not bad:
        s, g = table["start"], table["goal"]
        if P and (s.min() < 0 or s.max() >= n or g.min() < 0 or g.max() >= n):
            bad.append("pair cells")
        elif P and not (np.all(grid._reachable[s]) and np.all(grid._reachable[g])):
            bad.append("pair cells off the workspace")
        elif P and np.any(np.diff(s.astype(np.int64) * n + g) <= 0):
            bad.append("pair order")
        if np.any(~np.isfinite(table["scale"])) or np.any(table["scale"] < 1.0):
            bad.append("time-scaling factors")
        ks = table["knot_scale"]
        if ks.shape != (P, knots - 1) or np.any(~np.isfinite(ks)) or np.any(ks <= 0.0):
            bad.append("interval time-scaling factors")
        x = table["x"]
        if x.ndim != 2 or x.shape[0] != P or x.shape[1] < 3 or x.shape[1] % 2 == 0:
            bad.append("string shape")
        elif string_length is not None and x.shape[1] != string_length:
            bad.append(f"string length {x.shape[1]} against the solver's {string_length}")
        elif not np.isfinite(x).all() or np.any(x[:, 0] < 0.0) or np.any(np.abs(x[:, 1:]) > np.pi + 1e-9):
            bad.append("strings (not finite, Δt < 0 or angles outside [-pi, pi])")
        a = table["answer_scale"]
        if np.any(~np.isfinite(a)) or np.any(a < 1.0):
            bad.append("answer time-scaling factors")
        for col in ("f", "T", "E_a"):
            v = table[col]
            if np.any(~np.isfinite(v)) or (col != "f" and np.any(v < 0.0)):
                bad.append(f"stored {col}")
    if bad:
        raise ValueError(f"{name}: inconsistent store contents ({', '.join(bad)})")
