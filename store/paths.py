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


def _erase(cells: np.ndarray, branches: np.ndarray, q1: np.ndarray | None) -> tuple[CellPath, np.ndarray]:
    """Loop erasure; also the mean of ``q1`` over the samples credited to each kept cell."""
    cells = np.asarray(cells, dtype=np.int64)
    branches = np.asarray(branches)
    if cells.ndim != 1 or cells.shape != branches.shape or len(cells) == 0:
        raise ValueError("erase_loops needs equally long, non-empty 1-d cell and branch sequences")
    path: list[list] = []  # [cell, count, n_plus, n_minus, sum of q1]
    where: dict[int, int] = {}
    # runs first: the loop below then touches each run once
    change = np.flatnonzero(np.diff(cells)) + 1
    starts = np.concatenate([[0], change])
    ends = np.concatenate([change, [len(cells)]])
    plus = np.concatenate([[0], np.cumsum(branches > 0)])
    qsum = np.concatenate([[0.0], np.cumsum(np.zeros(len(cells)) if q1 is None else np.asarray(q1, float))])
    for a, b in zip(starts.tolist(), ends.tolist()):
        c = int(cells[a])
        n_plus = int(plus[b] - plus[a])
        n_minus = (b - a) - n_plus
        qs = float(qsum[b] - qsum[a])
        i = where.get(c)
        if i is None:
            where[c] = len(path)
            path.append([c, b - a, n_plus, n_minus, qs])
            continue
        keep = path[i]
        for run in path[i + 1 :]:
            del where[run[0]]
            for j in range(1, 5):
                keep[j] += run[j]
        del path[i + 1 :]
        keep[1] += b - a
        keep[2] += n_plus
        keep[3] += n_minus
        keep[4] += qs
    arr = np.array([r[:4] for r in path], dtype=np.int64)
    br = np.where(arr[:, 2] >= arr[:, 3], 1, -1)
    br[0] = 1 if branches[0] > 0 else -1
    br[-1] = 1 if branches[-1] > 0 else -1
    mean_q1 = np.array([r[4] for r in path]) / arr[:, 1]
    return CellPath(arr[:, 0].copy(), arr[:, 1].copy(), br.astype(np.int64)), mean_q1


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

