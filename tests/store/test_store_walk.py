"""The compiled walk (store/walk.py) on synthetic tries, without the GA: cell snapping and key checks.

The tries hold smooth-step joint motions between every pair of the 16-cell grid (as in
test_store_trie.py), reduced with r2opt's defaults (merge, absorb, share), so many leaves carry check bits.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from r2opt import Arm
from store import Grid, Reductions, build_tries
from store import walk as W
from store.paths import CellPath, cell_path_of_samples

GRID = Grid(16)
R, WIDTH = GRID.reach, GRID.width


def synthetic_paths(g, delta=0.02):
    out = []
    for s in g.cells.tolist():
        for e in g.cells.tolist():
            qs, qe = g.config(s), g.config(e)
            T = 0.5 + 0.5 * np.linalg.norm(qe - qs)
            N = max(2, int(round(T / delta)) + 1) if s != e else 1
            u = np.linspace(0, 1, N)[:, None]
            out.append((s, e, cell_path_of_samples(qs + (qe - qs) * (3 * u**2 - 2 * u**3), g)))
    return out


PATHS = synthetic_paths(GRID)
TRIES = build_tries(PATHS, GRID.k, Reductions())
PAIR_ROW = np.full((16, 16), -1, dtype=np.int64)
for _row, (_s, _e, _) in enumerate(PATHS):
    PAIR_ROW[_s, _e] = _row
I, F = W.pack(TRIES, PAIR_ROW, GRID.configs, np.ones((len(PATHS), 8)), 0.02, R, GRID.arm.inner_reach, WIDTH, GRID.side)


def leaf_of(I, cell, key):
    """Index in I of the leaf that the descent of ``key`` reaches in ``cell``'s tree (layout of store/trie.py)."""
    nb, o_roots, o_child, o_leaves = I[1], I[3], I[4], I[5]
    ref = I[o_roots + cell]
    depth = 0
    while ref >= 0:
        ref = I[o_child + 2 * ref + ((key >> (nb - 1 - depth)) & 1)]
        depth += 1
    return None if ref == -1 else o_leaves + 3 * (-2 - ref)


def key_of(s, e):
    return int(TRIES.key_a[s] | TRIES.key_b[e])


def test_every_pair_walks_to_its_path():
    for s, e, p in PATHS:
        status, _, cells, counts, bits = W.walk_cells(I, s, e)
        assert status == W.OK
        assert cells.tolist() == p.cells.tolist() and counts.tolist() == p.counts.tolist()
    # check bits in use: walks that cross a leaf which absorbed some of the key's bits
    assert sum(any((I[leaf_of(I, c, key_of(s, e)) + 2] & 31) > 0 for c in p.cells.tolist()) for s, e, p in PATHS) > 50


def _snapped_pair(p0, p1):
    status, row, _ = W.query_points(I, F, p0[0], p0[1], p1[0], p1[1], False)
    assert status == W.OK
    s, e, _ = PATHS[row]
    return s, e


BOUNDS = [-R + i * WIDTH for i in range(GRID.side + 1)]  # −2, −1, 0, 1, 2


@pytest.mark.parametrize("u", BOUNDS)
@pytest.mark.parametrize("v", [-1.5, -0.3, 0.0, 0.7, 1.0])
def test_points_on_both_axes_boundaries_snap_like_the_grid(u, v):
    goal = np.array([0.3, 0.4])
    for p in (np.array([u, v]), np.array([v, u])):  # on an x boundary, then on a y boundary
        if math.hypot(*p) > R:
            continue
        assert _snapped_pair(p, goal) == (GRID.cell_of(p), GRID.cell_of(goal))
        assert _snapped_pair(goal, p) == (GRID.cell_of(goal), GRID.cell_of(p))


@pytest.mark.parametrize("p, cell", [
    ((0.0, 0.0), 5), ((1.0, 1.0), 10), ((-2.0, 0.0), 1), ((0.0, -2.0), 4), ((-1.0, 0.5), 2),
    ((0.5, -1.0), 8), ((1.0, -0.5), 9), ((-0.5, 1.0), 6), ((2.0, 0.0), 13), ((0.0, 2.0), 7),
])  # fmt: skip
def test_boundary_points_belong_to_the_lower_cell(p, cell):
    # ]lo, hi] on both axes: index ⌈(u + R)/w⌉ − 1, the outer edge −R in the first cell
    assert GRID.cell_of(np.array(p)) == cell
    assert _snapped_pair(p, (0.3, 0.4))[0] == cell


@st.composite
def disc_points(draw):
    r = draw(st.floats(0.0, 1.999))
    a = draw(st.floats(-math.pi, math.pi))
    return np.array([r * math.cos(a), r * math.sin(a)])


@settings(max_examples=200, deadline=None)
@given(disc_points(), disc_points())
def test_random_points_snap_like_the_grid(p0, p1):
    assert _snapped_pair(p0, p1) == (GRID.cell_of(p0), GRID.cell_of(p1))


def test_bad_points_are_start_and_goal_errors():
    assert W.query_points(I, F, 3.0, 0.0, 0.3, 0.4, False)[0] == W.ERR_START
    assert W.query_points(I, F, 0.3, 0.4, math.nan, 0.0, False)[0] == W.ERR_GOAL
    assert W.query_points(I, F, 0.3, 0.4, 0.0, math.inf, True)[0] == W.ERR_GOAL


def test_a_redirected_next_pointer_is_a_missing_key_never_a_wrong_path():
    """Point a leaf's next cell at a cell the pair never visits: that cell's tree has no leaf for the key,
    and its descent may end on a leaf of another key (absorbed bits): the check bits must refuse it."""
    tried = found = 0
    for s, e, p in PATHS:
        if len(p.cells) < 2:
            continue
        on_path = set(p.cells.tolist())
        leaf = leaf_of(I, s, key_of(s, e))
        for c in GRID.cells.tolist():
            if c in on_path:
                continue
            J = I.copy()
            J[leaf + 1] = c
            status, info, cells, _, _ = W.walk_cells(J, s, e)
            tried += 1
            assert status != W.OK, (s, e, c, cells)
            if leaf_of(J, c, key_of(s, e)) is not None:  # the descent found a leaf: refused by its check bits
                assert status == W.ERR_MISSING and info == c
                found += 1
            else:  # the descent ends on nothing (−1): a missing key at c, after the start cell
                assert status == W.ERR_MISSING and info == c and cells.tolist() == [s]
    assert tried > 500 and found > 100


def test_damaged_check_bits_are_a_missing_key():
    J = I.copy()
    o_leaves, o_ka = int(I[5]), int(I[6])
    chk = J[o_leaves + 2 : o_ka : 3]
    has = (chk & 31) > 0
    chk[has] ^= 1 << 5  # flip the first stored check bit of every leaf that has any
    broken = ok = 0
    for s, e, p in PATHS:
        uses = any((I[leaf_of(I, c, key_of(s, e)) + 2] & 31) > 0 for c in p.cells.tolist())
        status, info, *_ = W.walk_cells(J, s, e)
        if uses:
            assert status == W.ERR_MISSING
            broken += 1
        else:
            assert status == W.OK
            ok += 1
    assert broken > 50 and ok > 0


def test_walk_errors_on_a_pair_that_is_not_stored_and_a_step_limit():
    J = I.copy()
    J[J[8] + 3 * 16 + 7] = -1  # pair (3, 7) not stored
    assert W.walk_cells(J, 3, 7)[0] == W.ERR_PAIR
    assert W.query_cells(J, F, 3, 7, False)[0] == W.ERR_PAIR
    assert W.walk_cells(I, -1, 7)[0] == W.ERR_PAIR and W.walk_cells(I, 3, 16)[0] == W.ERR_PAIR
    long = max(PATHS, key=lambda t: len(t[2].cells))
    J = I.copy()
    J[2] = len(long[2].cells) - 1
    assert W.walk_cells(J, long[0], long[1])[0] == W.ERR_STEPS
    J[2] = len(long[2].cells)
    assert W.walk_cells(J, long[0], long[1])[0] == W.OK


def test_hold_answer_repeats_each_cell_configuration_count_times():
    s, e, p = max(PATHS, key=lambda t: len(t[2].cells))
    status, row, out = W.query_cells(I, F, s, e, False)
    assert status == W.OK and PATHS[row][:2] == (s, e)
    assert len(out) == p.counts.sum()
    np.testing.assert_allclose(out[:, 0], 0.02 * np.arange(len(out)), rtol=0, atol=1e-15)
    q = np.repeat(np.stack([GRID.config(c, -1 if b < 0 else 1) for c, b in zip(p.cells, p.branches)]), p.counts, axis=0)
    turns = np.repeat(p.turns, p.counts)
    q[:, 0] = np.clip(q[:, 0] + 2 * np.pi * turns, -np.pi, np.pi)
    np.testing.assert_allclose(out[:, 1:], q, atol=1e-15)


def _two_pair_store(reductions):
    """Pairs 5 → 6 (cells 5, 6) and 5 → 7 (cells 5, 6, 7) under the paper's key [s:g]: their keys
    0101 0110 and 0101 0111 differ in the last bit only, and both leaves of cell 5 hold (3 samples,
    next 6), so merge joins them one level up and absorb then lifts that leaf to the root with the
    7 bits above the merge as check bits. Pair rows also for (5, 4) and (5, 5), which no tree holds."""
    one = np.ones(3, dtype=np.int64)
    paths = [
        (5, 6, CellPath(np.array([5, 6]), np.array([3, 2]), one[:2])),
        (5, 7, CellPath(np.array([5, 6, 7]), np.array([3, 2, 4]), one)),
    ]
    tries = build_tries(paths, GRID.k, reductions)
    rows = np.full((16, 16), -1, dtype=np.int64)
    rows[5, 6], rows[5, 7], rows[5, 4], rows[5, 5] = 0, 1, 2, 3
    return W.pack(tries, rows, GRID.configs, np.ones((4, 8)), 0.02, R, GRID.arm.inner_reach, WIDTH, GRID.side)[0]


def test_a_merged_leaf_compares_the_check_bits_above_its_merged_subtree():
    J = _two_pair_store(Reductions(key_order="concat"))
    root = J[J[3] + 5]
    assert root <= -2  # cell 5's tree is one leaf
    chk = J[J[5] + 3 * (-2 - root) + 2]
    assert chk & 31 == 7 and chk >> 5 == 0b0101011  # 7 check bits, the key bit under them not checked
    for g, cells in ((6, [5, 6]), (7, [5, 6, 7])):
        status, info, c, n, _ = W.walk_cells(J, 5, g)
        assert (status, c.tolist(), n.tolist()) == (W.OK, cells, [3, 2, 4][: len(cells)])
    for g in (4, 5):  # 0101 0100, 0101 0101: refused by the check bits at the start cell
        assert W.walk_cells(J, 5, g)[:2] == (W.ERR_MISSING, 5)


def test_a_key_without_a_branch_in_the_tree_is_a_missing_key():
    J = _two_pair_store(Reductions(key_order="concat", merge=False, absorb=False))
    for g in (4, 5):  # cell 5's tree splits at the last key bit only: 0101 010x ends on nothing (−1)
        status, info, cells, counts, _ = W.walk_cells(J, 5, g)
        assert (status, info, len(cells)) == (W.ERR_MISSING, 5, 0)
        assert W.query_cells(J, F, 5, g, False)[:2] == (W.ERR_MISSING, 5)
    # a next pointer to a cell without a tree (cell 0) and to cells past the grid
    s, e, p = max(PATHS, key=lambda t: len(t[2].cells))
    leaf = leaf_of(I, s, key_of(s, e))
    for nxt in (16, 17, 1000):
        K = I.copy()
        K[leaf + 1] = nxt
        assert W.walk_cells(K, s, e)[:2] == (W.ERR_MISSING, nxt)
    assert W.walk_cells(J, 5, 7)[0] == W.OK
    K = J.copy()
    K[leaf_of(J, 5, 5 << 4 | 7) + 1] = 0  # cell 5's leaf of 5 → 7 now points at cell 0
    assert W.walk_cells(K, 5, 7)[:2] == (W.ERR_MISSING, 0)


def test_cells_past_the_grid_are_not_a_pair():
    for s, g in ((16, 0), (16, 15), (0, 16), (15, 16), (16, 16), (-1, 0), (0, -1)):
        assert W.walk_cells(I, s, g)[0] == W.ERR_PAIR, (s, g)
        assert W.query_cells(I, F, s, g, False)[0] == W.ERR_PAIR, (s, g)


# the same tries on the grid of an arm with unequal links: R = 1.9, w = 0.95, inner radius 0.7
GRID2 = Grid(16, Arm(l1=1.3, l2=0.6))
I2, F2 = W.pack(
    TRIES,
    PAIR_ROW,
    GRID2.configs,
    np.ones((len(PATHS), 8)),
    0.02,
    GRID2.reach,
    GRID2.arm.inner_reach,
    GRID2.width,
    GRID2.side,
)


def _snapped_pair2(p0, p1):
    status, row, _ = W.query_points(I2, F2, p0[0], p0[1], p1[0], p1[1], False)
    assert status == W.OK, (p0, p1, status)
    return PATHS[row][:2]


@st.composite
def annulus_points(draw):
    r = draw(st.floats(0.7, 1.9))
    a = draw(st.floats(-math.pi, math.pi))
    return np.array([r * math.cos(a), r * math.sin(a)])


@settings(max_examples=100, deadline=None)
@given(annulus_points(), annulus_points())
def test_points_snap_like_the_grid_of_an_arm_with_unequal_links(p0, p1):
    if not (GRID2.arm.inner_reach <= math.hypot(*p0) <= GRID2.arm.reach):
        p0 = p0 * (1 - 1e-9) if math.hypot(*p0) > 1 else p0 * (1 + 1e-9)
    if not (GRID2.arm.inner_reach <= math.hypot(*p1) <= GRID2.arm.reach):
        p1 = p1 * (1 - 1e-9) if math.hypot(*p1) > 1 else p1 * (1 + 1e-9)
    assert _snapped_pair2(p0, p1) == (GRID2.cell_of(p0), GRID2.cell_of(p1))


def test_the_workspace_slack_edges_are_valid_points_and_snap_into_the_grid():
    arm = GRID2.arm
    outer, inner = arm.reach * (1 + 1e-12), arm.inner_reach * (1 - 1e-12) - 1e-12
    assert (F2[4], F2[5]) == (outer, inner)
    goal = np.array([0.3, 0.9])
    edges = [(outer, 0.0), (0.0, outer), (-outer, 0.0), (0.0, -outer), (inner, 0.0), (0.0, -inner)]
    for p in map(np.array, edges):
        assert _snapped_pair2(p, goal) == (GRID2.cell_of(p), GRID2.cell_of(goal)), p
        assert _snapped_pair2(goal, p) == (GRID2.cell_of(goal), GRID2.cell_of(p)), p
    assert GRID2.cell_of(np.array([outer, 0.0])) == 13 and GRID2.cell_of(np.array([0.0, outer])) == 7
    for p in ((arm.reach * (1 + 3e-12), 0.0), (0.0, arm.inner_reach - 3e-12), (0.0, 0.0), (0.2, -0.3)):
        assert W.query_points(I2, F2, *p, *goal, False)[0] == W.ERR_START, p
        assert W.query_points(I2, F2, *goal, *p, True)[0] == W.ERR_GOAL, p


def test_a_descent_ending_on_nothing_never_reads_the_entries_ahead_of_the_leaves():
    """On the tries of the first 134 pairs the last child entry is a node reference ≡ 0 mod 32, i.e. the
    three int32 ahead of the leaf section look like a leaf without check bits: a descent that ends on
    nothing (−1) is still a missing key at that cell, with only the cells walked so far."""
    sub = PATHS[:134]
    tries = build_tries(sub, GRID.k, Reductions())
    assert tries.child[-1] >= 0 and tries.child[-1] & 31 == 0
    rows = np.full((16, 16), -1, dtype=np.int64)
    for row, (s, e, _) in enumerate(sub):
        rows[s, e] = row
    J = W.pack(tries, rows, GRID.configs, np.ones((len(sub), 8)), 0.02, R, GRID.arm.inner_reach, WIDTH, GRID.side)[0]
    tried = 0
    for s, e, p in sub:
        if len(p.cells) < 2:
            continue
        key = key_of(s, e)
        leaf = leaf_of(J, s, key)
        for c in sorted(set(GRID.cells.tolist()) - set(p.cells.tolist())):
            if leaf_of(J, c, key) is not None:
                continue
            K = J.copy()
            K[leaf + 1] = c
            status, info, cells, counts, _ = W.walk_cells(K, s, e)
            assert (status, info, cells.tolist(), counts.tolist()) == (W.ERR_MISSING, c, [s], [p.counts[0]])
            tried += 1
    assert tried > 100
