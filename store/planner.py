"""The real-time planner: queries by points or cells answered by the compiled walk.

``Planner.query`` hands the two points straight to :func:`store.walk.query_points`, which checks
them, snaps them to their cells and walks the trees; the answer's times and configurations come
back as arrays. Everything else an :class:`Answer` offers (the continuous trajectory, the visited
cells, what the store knows of the pair, the snapping offset) is computed on first access.

A planner reads its store through :class:`PlannerStore` (what :class:`store.Store` offers), so this
module does not import the store's: :mod:`store.store` imports this one (``Store.planner``).
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from r2opt import Trajectory, as_point, check_point

from . import walk as W
from .grid import Grid
from .reconstruct import smooth_curve

__all__ = [
    "Planner", "PlannerStore", "Answer", "WalkError", "MissingKeyError", "CycleError", "StepLimitError",
    "PairNotStoredError",
]  # fmt: skip


class PlannerStore(Protocol):
    """What a :class:`Planner` reads of its store (a :class:`store.Store` has all of it)."""

    grid: Grid
    table: dict

    @property
    def goals(self) -> frozenset | None:
        """The goal cells of a sub-store, None for all."""
        ...

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """The two flat arrays of :mod:`store.walk`."""
        ...

    def stored(self, row: int) -> dict:
        """The stored figures of the pair in table row ``row``."""
        ...


class WalkError(ValueError):
    """The trees do not lead from the start cell to the goal cell."""


class MissingKeyError(WalkError):
    """A tree on the way has no leaf for the query's key."""


class CycleError(WalkError):
    """The walk came back to a cell it had visited."""


class StepLimitError(WalkError):
    """The walk took more steps than there are cells."""


class PairNotStoredError(ValueError):
    """The store holds no answer for this pair of cells (for example a goal outside a sub-store)."""


class Answer:
    """One query's answer.

    Attributes
    ----------
    t : ndarray (k,)
        Times [s]: the knots of the smoothed reconstruction (time-scaled if stored so), or the
        N sample instants j δ of the paper's hold reconstruction.
    q : ndarray (k, 2)
        Configurations at ``t``.
    smooth : bool
    """

    __slots__ = ("t", "q", "smooth", "_planner", "_row", "_points", "_cells", "_cache")

    def __init__(self, out: np.ndarray, smooth: bool, planner: Planner, row: int, points, cells) -> None:
        self.t = out[:, 0]
        self.q = out[:, 1:]
        self.smooth = smooth
        self._planner = planner
        self._row = row
        self._points = points
        self._cells = cells
        self._cache = None

    def __repr__(self) -> str:
        kind = "smooth" if self.smooth else "hold"
        s, g = self.pair
        return f"Answer({kind}, cells {s}->{g}, {len(self.t)} points, T={self.duration:.3f} s)"

    @property
    def duration(self) -> float:
        """T of the reconstruction [s]."""
        return float(self.t[-1])

    @property
    def pair(self) -> tuple[int, int]:
        """(start cell, goal cell)."""
        if self._cells is None:
            grid = self._planner.store.grid
            self._cells = (grid.cell_of(self._points[0]), grid.cell_of(self._points[1]))
        return self._cells

    def _lazy(self) -> dict:
        if self._cache is None:
            self._cache = {}
        return self._cache

    @property
    def trajectory(self) -> Trajectory:
        """The continuous motion through (t, q).

        Hold: the clamped cubic spline through the samples (r2opt's rule for samples). Smoothed:
        :func:`store.reconstruct.smooth_curve` (that spline, or a shape-preserving Hermite curve
        where the spline would leave the joint range).
        """
        c = self._lazy()
        if "trajectory" not in c:
            s, g = self.pair
            label = f"store {'smooth' if self.smooth else 'hold'} {s}->{g}"
            if self.smooth:
                c["trajectory"] = smooth_curve(self.t, self.q, label=label)
            else:
                c["trajectory"] = Trajectory.from_samples(self.t, self.q, label=label)
        return c["trajectory"]

    def _walk(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        c = self._lazy()
        if "walk" not in c:
            c["walk"] = self._planner.walk(*self.pair)
        return c["walk"]

    @property
    def cells(self) -> np.ndarray:
        """The visited cells, start to goal."""
        return self._walk()[0]

    @property
    def counts(self) -> np.ndarray:
        """The sample counts of the visited cells."""
        return self._walk()[1]

    @property
    def branches(self) -> np.ndarray:
        """The elbow branch (±1) of each visited cell's configuration."""
        return self._walk()[2]

    @property
    def turns(self) -> np.ndarray:
        """The 2π turns of q1 of each visited cell's configuration (:mod:`store.paths`)."""
        return self._walk()[3]

    @property
    def stored(self) -> dict:
        """What the store knows of the pair (its GA answer's figures and the time-scaling factor)."""
        return self._planner.store.stored(self._row)

    @property
    def offset(self) -> tuple[float, float]:
        """Distances [m] between the requested start/goal points and their cells' representative points."""
        if self._points is None:
            return (0.0, 0.0)
        grid = self._planner.store.grid
        s, g = self.pair
        return (
            float(np.hypot(*(np.asarray(self._points[0], float) - grid.representative(s)))),
            float(np.hypot(*(np.asarray(self._points[1], float) - grid.representative(g)))),
        )


class Planner:
    """Answers queries from a :class:`store.Store` in microseconds (section 7).

    Build one with :meth:`store.Store.planner`.

    Parameters
    ----------
    store : Store (any :class:`PlannerStore`)
    layout : "flat" | "trie"
        ``"trie"`` walks the trees at every query (the paper's six steps, :mod:`store.walk`);
        ``"flat"`` (default) walks every stored pair once when the planner is made and keeps the
        walks' output as per-pair flat answers, so a query reads one contiguous run of memory.
        Both give identical answers (tested); the benchmark measures both.
    """

    def __init__(self, store: PlannerStore, layout: str = "flat") -> None:
        if layout not in ("flat", "trie"):
            raise ValueError(f"layout must be 'flat' or 'trie', got {layout!r}")
        self.store = store
        self.layout = layout
        I, self._F = store.packed()
        if layout == "flat":
            I = W.with_flat_answers(I, store.table["start"], store.table["goal"])
        self._I = I

    def __repr__(self) -> str:
        return f"Planner({self.store!r}, layout={self.layout!r})"

    # ------------------------------------------------------------------ queries
    def query(self, start, goal, smooth: bool = True) -> Answer:
        """Answer a query between two points (x, y) [m]; each is snapped to its cell.

        A point that is NaN, inf or out of reach is a ``ValueError``; a pair the store does not
        hold is a :class:`PairNotStoredError`; broken trees raise a :class:`WalkError`.
        """
        x0, y0 = as_point(start, "start point")
        x1, y1 = as_point(goal, "goal point")
        status, row, out = W.query_points(self._I, self._F, x0, y0, x1, y1, bool(smooth))
        if status:
            self._raise(status, row, points=(start, goal))
        return Answer(out, smooth, self, row, (start, goal), None)

    def query_cells(self, c_start: int, c_goal: int, smooth: bool = True) -> Answer:
        """Answer a query between two cells (indices, i.e. codes read in binary)."""
        s, g = int(c_start), int(c_goal)
        status, row, out = W.query_cells(self._I, self._F, s, g, bool(smooth))
        if status:
            self._raise(status, row, cells=(s, g))
        return Answer(out, smooth, self, row, None, (s, g))

    def query_many(self, starts, goals, smooth: bool = True) -> list[Answer]:
        """Answer K queries between points, ``starts`` and ``goals`` of shape (K, 2)."""
        starts = np.asarray(starts, dtype=float)
        goals = np.asarray(goals, dtype=float)
        if starts.ndim != 2 or starts.shape[1] != 2 or goals.shape != starts.shape:
            raise ValueError(
                f"query_many needs starts and goals of the same shape (K, 2), got {starts.shape}, {goals.shape}"
            )
        check_point(self.store.grid.arm, starts, "start point")
        check_point(self.store.grid.arm, goals, "goal point")
        return [self.query(s, g, smooth) for s, g in zip(starts.tolist(), goals.tolist())]

    def walk(self, s: int, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(cells, counts, branches ±1, turns) visited from cell s to cell g, walking the trees."""
        status, info, cells, counts, bits = W.walk_cells(self._I, int(s), int(g))
        if status:
            self._raise(status, info, cells=(int(s), int(g)))
        return (
            cells.astype(np.int64),
            counts.astype(np.int64),
            np.where(bits & 1, -1, 1),
            ((bits >> 1) - 1).astype(np.int64),
        )

    # ------------------------------------------------------------------ errors
    def _raise(self, status: int, info: int, points=None, cells=None) -> None:
        grid = self.store.grid
        if status == W.ERR_START:
            check_point(grid.arm, np.asarray(points[0], dtype=float), "start point")
            raise ValueError(f"start point {points[0]!r} is not a valid point")
        if status == W.ERR_GOAL:
            check_point(grid.arm, np.asarray(points[1], dtype=float), "goal point")
            raise ValueError(f"goal point {points[1]!r} is not a valid point")
        if cells is None:
            cells = (grid.cell_of(np.asarray(points[0], float)), grid.cell_of(np.asarray(points[1], float)))
        s, g = cells
        what = f"pair [{s}:{g}]"
        if 0 <= s < grid.n_cells and 0 <= g < grid.n_cells:
            what = f"pair [{grid.code(s)}:{grid.code(g)}] (cells {s} -> {g})"
        if status == W.ERR_PAIR:
            for c, name in ((s, "start"), (g, "goal")):
                if not 0 <= c < grid.n_cells:
                    raise PairNotStoredError(f"{name} cell {c} is outside the {grid.n_cells}-cell grid")
                if not grid.is_reachable(c):
                    raise PairNotStoredError(f"{name} cell {c} ({grid.code(c)}) does not meet the reachable workspace")
            goals = self.store.goals
            if goals is not None and g not in goals:
                raise PairNotStoredError(
                    f"{what} is not in this store: it was built for goal cells {sorted(goals)} only"
                )
            raise PairNotStoredError(f"{what} is not in this store")
        if status == W.ERR_MISSING:
            raise MissingKeyError(f"walk of {what}: the tree of cell {info} has no leaf for its key")
        if status == W.ERR_CYCLE:
            raise CycleError(f"walk of {what}: cycle, cell {info} is visited twice")
        if status == W.ERR_STEPS:
            raise StepLimitError(f"walk of {what}: more steps than the {grid.n_cells} cells")
        raise WalkError(f"walk of {what}: unknown status {status}")  # pragma: no cover
