"""The compiled walk (store/walk.py) on synthetic tries, without the GA: cell snapping and key checks.

The tries hold smooth-step joint motions between every pair of the 16-cell grid (as in
test_store_trie.py), reduced with r2opt's defaults (merge, absorb, share), so many leaves carry check bits.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from store import Grid, Reductions, build_tries
from store import walk as W
from store.paths import cell_path_of_samples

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
