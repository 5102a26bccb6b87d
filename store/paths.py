"""From a continuous trajectory to the cell path the trees store: sampling, runs and loop erasure.

A trajectory q(t) on [0, T] is *discretised* (the paper's word) at the store-wide sample period δ:
N = max(2, round(T/δ) + 1) samples at t_j = j T/(N − 1) (both ends included, so the first sample
is in the start cell and the last in the goal cell; a zero-length motion has one sample). Each
sample's tip position p_j = FK(q_j) falls in a cell (:class:`store.Grid`), and its elbow branch is
b_j = +1 if q2_j ≥ 0 else −1.

Consecutive samples in the same cell form a *run*. A trajectory that leaves a cell and comes back
cannot be stored with one leaf per cell, so the run sequence is **loop-erased** chronologically:
when a run enters a cell already on the path, the path is cut back to that cell's first visit and
every sample of the erased stretch (and of the new run) is added to that cell's count. The path
therefore goes from the first visit of each kept cell to its last, has no repeated cell, and keeps
the total sample count N (so the duration N·δ is kept).

Each kept cell has a count n_i (Σ n_i = N) and a branch: the majority branch of the samples
credited to it (ties: +1); the first cell takes the first sample's branch and the last cell the
last sample's, so reconstruction starts and ends on the GA's own end configurations.

Each kept cell also has a *turn* w_i ∈ {−1, 0, 1}: its configuration for reconstruction is the
representative's inverse kinematics (angles in ]−π, π]) with q1 moved by 2π w_i, the copy nearest
to the mean q1 of the samples credited to the cell, kept inside the joint range [−π, π] by the
reconstruction. Without it a motion that runs near q1 = ±π (the arm pointing along −x) through a
cell whose representative lies across the −x axis would be rebuilt with a jump of 2π; the end
cells keep w = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from r2opt import Trajectory, forward

from .grid import Grid

__all__ = ["CellPath", "sample_times", "erase_loops", "cell_path", "cell_path_of_samples"]


@dataclass(frozen=True, eq=False)
class CellPath:
    """A loop-erased cell path: cells (L,), counts n_i (L,), branches ±1 (L,), turns (L,) in {−1, 0, 1}."""

    cells: np.ndarray
    counts: np.ndarray
    branches: np.ndarray
    turns: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.turns is None:
            object.__setattr__(self, "turns", np.zeros(len(self.cells), dtype=np.int64))
        if len(self.turns) != len(self.cells) or np.any(np.abs(self.turns) > 1):
            raise ValueError("a cell path's turns are one of -1, 0, 1 per cell")
        if not (len(self.cells) == len(self.counts) == len(self.branches) and len(self.cells) >= 1):
            raise ValueError("a cell path needs equally long, non-empty cells, counts and branches")
        if len(set(self.cells.tolist())) != len(self.cells):  # (a set: ~10x np.unique's speed on short paths)
            raise ValueError(f"a cell path must not repeat a cell: {self.cells.tolist()}")
        if np.any(self.counts < 1):
            raise ValueError("every cell of a path holds at least one sample")

    @property
    def n_samples(self) -> int:
        return int(self.counts.sum())

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, CellPath)
            and np.array_equal(self.cells, other.cells)
            and np.array_equal(self.counts, other.counts)
            and np.array_equal(self.branches, other.branches)
            and np.array_equal(self.turns, other.turns)
        )

    def __repr__(self) -> str:
        items = ", ".join(f"{c}x{n}{'+' if b > 0 else '-'}" for c, n, b in zip(self.cells, self.counts, self.branches))
        return f"CellPath[{items}]"


def sample_times(duration: float, sample_period: float) -> np.ndarray:
    """N = max(2, round(T/δ) + 1) instants j T/(N − 1), or [0] for a zero-length motion."""
    if not (sample_period > 0 and np.isfinite(sample_period)):
        raise ValueError(f"sample period must be positive and finite, got {sample_period!r}")
    if not (duration >= 0 and np.isfinite(duration)):
        raise ValueError(f"duration must be finite and non-negative, got {duration!r}")
    if duration <= 1e-9:
        return np.zeros(1)
    n = max(2, int(round(duration / sample_period)) + 1)
    return np.linspace(0.0, duration, n)


def erase_loops(cells: np.ndarray, branches: np.ndarray) -> CellPath:
    """Loop-erase a per-sample cell sequence (module docstring) into a :class:`CellPath` (turns 0)."""
    return _erase(cells, branches, None)[0]


@numba.njit(cache=True)
def _erase_core(cells, plus, qsum, n_cells):
    """The loop of :func:`_erase` over runs of equal cells: (kept cells, counts, n⁺, n⁻, Σ q1)."""
    L = cells.shape[0]
    where = np.full(n_cells, -1, dtype=np.int64)
    pc = np.empty(L, dtype=np.int64)
    cnt = np.empty(L, dtype=np.int64)
    npl = np.empty(L, dtype=np.int64)
    nmi = np.empty(L, dtype=np.int64)
    qs = np.empty(L)
    m = 0
    a = 0
    while a < L:
        c = cells[a]
        b = a + 1
        while b < L and cells[b] == c:
            b += 1
        n_plus = plus[b] - plus[a]
        n_minus = (b - a) - n_plus
        q = qsum[b] - qsum[a]
        i = where[c]
        if i < 0:
            where[c] = m
            pc[m] = c
            cnt[m] = b - a
            npl[m] = n_plus
            nmi[m] = n_minus
            qs[m] = q
            m += 1
        else:
            for r in range(i + 1, m):  # the loop's cells are erased; their samples go to the kept cell
                where[pc[r]] = -1
                cnt[i] += cnt[r]
                npl[i] += npl[r]
                nmi[i] += nmi[r]
                qs[i] += qs[r]
            m = i + 1
            cnt[i] += b - a
            npl[i] += n_plus
            nmi[i] += n_minus
            qs[i] += q
        a = b
    return pc[:m].copy(), cnt[:m].copy(), npl[:m].copy(), nmi[:m].copy(), qs[:m].copy()


def _erase(cells: np.ndarray, branches: np.ndarray, q1: np.ndarray | None) -> tuple[CellPath, np.ndarray]:
    """Loop erasure; also the mean of ``q1`` over the samples credited to each kept cell."""
    cells = np.asarray(cells, dtype=np.int64)
    branches = np.asarray(branches)
    if cells.ndim != 1 or cells.shape != branches.shape or len(cells) == 0:
        raise ValueError("erase_loops needs equally long, non-empty 1-d cell and branch sequences")
    if cells.min() < 0:
        raise ValueError("cell indices must be non-negative")
    plus = np.concatenate([[0], np.cumsum(branches > 0)]).astype(np.int64)
    qsum = np.concatenate([[0.0], np.cumsum(np.zeros(len(cells)) if q1 is None else np.asarray(q1, float))])
    kept, counts, n_plus, n_minus, qs = _erase_core(cells, plus, qsum, int(cells.max()) + 1)
    br = np.where(n_plus >= n_minus, 1, -1)
    br[0] = 1 if branches[0] > 0 else -1
    br[-1] = 1 if branches[-1] > 0 else -1
    return CellPath(kept, counts, br.astype(np.int64)), qs / counts


def cell_path_of_samples(q: np.ndarray, grid: Grid) -> CellPath:
    """Loop-erased cell path of configuration samples q (N, 2), with branches and turns."""
    q = np.asarray(q, dtype=float)
    p = forward(grid.arm, q)
    cells = grid.cells_of_unchecked(p)
    branches = np.where(q[:, 1] >= 0.0, 1, -1)
    path, mean_q1 = _erase(cells, branches, q[:, 0])
    ref = grid.configs[path.cells, np.where(path.branches > 0, 0, 1), 0]
    turns = np.clip(np.round((mean_q1 - ref) / (2 * np.pi)), -1, 1).astype(np.int64)
    turns[0] = turns[-1] = 0
    return CellPath(path.cells, path.counts, path.branches, turns)


def cell_path(traj: Trajectory, grid: Grid, sample_period: float) -> CellPath:
    """Discretise a trajectory at period δ and loop-erase its cell sequence (module docstring)."""
    t = sample_times(traj.duration, sample_period)
    return cell_path_of_samples(traj.q(t), grid)
