import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from r2opt import Trajectory, inverse
from store import CellPath, Grid, cell_path, erase_loops
from store.paths import sample_times


def test_erase_loops_by_hand():
    cells = [1, 1, 2, 2, 3, 2, 2, 4]
    path = erase_loops(np.array(cells), np.ones(len(cells)))
    # 1 x2, then 2 is left for 3 and revisited: the loop 2-3-2 collapses into 2 (2 + 1 + 2 samples)
    assert path.cells.tolist() == [1, 2, 4]
    assert path.counts.tolist() == [2, 5, 1]
    assert path.n_samples == len(cells)


def test_erase_nested_loops_and_branches():
    cells = np.array([5, 6, 7, 6, 8, 5, 9, 9])
    br = np.array([1, -1, -1, -1, 1, 1, -1, -1])
    path = erase_loops(cells, br)
    assert path.cells.tolist() == [5, 9]
    assert path.counts.tolist() == [6, 2]
    assert path.branches.tolist() == [1, -1]  # first cell: first sample's branch, last: last's


def test_cell_path_rejects_repeats():
    with pytest.raises(ValueError, match="repeat"):
        CellPath(np.array([1, 2, 1]), np.array([1, 1, 1]), np.array([1, 1, 1]))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 6), min_size=1, max_size=60))
def test_loop_erasure_properties(seq):
    cells = np.array(seq)
    path = erase_loops(cells, np.ones(len(seq)))
    assert len(set(path.cells.tolist())) == len(path.cells)
    assert path.n_samples == len(seq)
    assert path.cells[0] == seq[0] and path.cells[-1] == seq[-1]
    # consecutive path cells were consecutive somewhere in the sequence (the path follows the samples)
    pairs = set(zip(seq[:-1], seq[1:]))
    for a, b in zip(path.cells[:-1].tolist(), path.cells[1:].tolist()):
        assert (a, b) in pairs


def test_sample_times():
    t = sample_times(1.0, 0.02)
    assert len(t) == 51 and t[0] == 0.0 and t[-1] == 1.0
    assert sample_times(0.0, 0.02).tolist() == [0.0]
    assert len(sample_times(0.001, 0.02)) == 2
    with pytest.raises(ValueError):
        sample_times(1.0, 0.0)


def test_trajectory_that_revisits_a_cell_is_loop_erased():
    g = Grid(16)
    arm = g.arm
    # tip goes from cell (3,1) up into (3,2) and back down to (3,1), then left into (2,1)
    pts = np.array([[1.5, -0.5], [1.5, 0.5], [1.5, -0.5], [0.5, -0.5]])
    q = inverse(arm, pts)
    traj = Trajectory.from_samples(np.array([0.0, 0.3, 0.6, 0.9]), q)
    raw = g.cells_of_unchecked(traj.path(arm, t=sample_times(traj.duration, 0.02)))
    assert g.cell_of(np.array([1.5, 0.5])) in raw  # the excursion really happens
    path = cell_path(traj, g, 0.02)
    assert path.cells.tolist() == [g.cell_of(np.array([1.5, -0.5])), g.cell_of(np.array([0.5, -0.5]))]
    assert path.n_samples == len(raw)


def test_turns_follow_q1_across_pi():
    g = Grid(64)
    # the arm sweeps through q1 = pi (pointing along -x, elbow up): q1 runs from 2.6 to 3.6 rad
    q1 = np.linspace(2.6, 3.6, 60)
    q = np.stack([q1, np.full_like(q1, 0.4)], axis=1)
    path = cell_path_of_samples_for(q, g)
    assert path.turns[0] == 0 and path.turns[-1] == 0
    ref = g.configs[path.cells, 0, 0] + 2 * np.pi * path.turns
    # every kept cell's configuration is the copy of q1 near the motion: no 2 pi jump in the middle
    assert np.all(np.abs(np.diff(ref[:-1])) < 1.0)
    assert (path.turns[1:-1] == 1).any()


def cell_path_of_samples_for(q, g):
    from store.paths import cell_path_of_samples

    return cell_path_of_samples(q, g)


def test_revisiting_trajectory_is_stored_and_answered_loop_erased():
    from store import Reductions, Store
    from store.store import PAIR_COLUMNS

    g = Grid(16)
    pts = np.array([[1.5, -0.5], [1.5, 0.5], [1.5, -0.5], [0.5, -0.5]])
    traj = Trajectory.from_samples(np.array([0.0, 0.3, 0.6, 0.9]), inverse(g.arm, pts))
    path = cell_path(traj, g, 0.02)
    s, e = int(path.cells[0]), int(path.cells[-1])
    table = {c: np.zeros(1, dtype=np.dtype(dt)) for c, dt in PAIR_COLUMNS.items() if c != "x"}
    table.update(start=np.array([s], np.int32), goal=np.array([e], np.int32), x=np.zeros((1, 15)),
                 scale=np.ones(1))  # fmt: skip
    meta = {"criterion": "time", "ga_settings": None, "seed": 0, "goals": None,
            "build": {"sample_period": 0.02, "dense_dt": 1e-3, "knots": 9, "reductions": {}}}  # fmt: skip
    st = Store.from_paths(g, meta, table, [path], Reductions())
    for layout in ("flat", "trie"):
        ans = st.planner(layout).query_cells(s, e, "paper")
        assert ans.cells.tolist() == path.cells.tolist() == [s, e]
        assert len(ans.t) == path.n_samples  # the erased samples are kept: the duration is unchanged
