"""Elbow-down stores (``BuildSettings.branch`` = −1) and planners that hold one beside an elbow-up store."""

from __future__ import annotations

import numpy as np
import pytest
from store_helpers import build_settings

from r2opt import dense_figures_fast, inverse
from store import BuildSettings, Planner, Store, build_store
from store.cache import store_key

END_TOL = 1e-9
FLIP = np.array([-1.0, 1.0])


def _random_points(arm, rng, n):
    r = arm.reach * np.sqrt(rng.uniform(0.01, 1.0, n))
    th = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def test_the_branch_enters_the_identity_of_elbow_down_stores_only(ga_settings):
    """An elbow-up build's identity (its journal's and cache key) does not mention the branch, so the stores cached
    by a build that had none stay valid; an elbow-down build's does, so neither is taken for the other."""
    from r2opt import Arm

    assert "branch" not in BuildSettings().to_dict()
    assert BuildSettings(branch=-1).to_dict()["branch"] == -1
    up = store_key(16, "time", ga_settings, 3, Arm(), None, BuildSettings())
    assert up == store_key(16, "time", ga_settings, 3, Arm(), None, BuildSettings(branch=1))
    assert up != store_key(16, "time", ga_settings, 3, Arm(), None, BuildSettings(branch=-1))
    for bad in (0, 2, 1.0, -1.0, True, "-1", None):
        with pytest.raises(ValueError, match="branch"):
            BuildSettings(branch=bad)


def test_an_elbow_down_store_joins_the_cells_elbow_down_configurations(store16_down, tmp_path):
    """Its pairs start and end at the cells' elbow-down representative configurations, its tree answers run on that
    branch, and the branch survives the file."""
    st = store16_down
    grid = st.grid
    assert st.branches == (-1, -1) and st.info()["branch"] == -1
    assert Store.load(st.save(tmp_path / "down.npz")).branches == (-1, -1)
    pl = st.planner()
    moving = [(s, g) for s, g in zip(st.table["start"].tolist(), st.table["goal"].tolist()) if s != g]
    for s, g in moving[::7]:
        ans = pl.query_cells(s, g, "adapted")
        assert np.max(np.abs(ans.q[0] - grid.config(s, -1))) <= END_TOL
        assert np.max(np.abs(ans.q[-1] - grid.config(g, -1))) <= END_TOL
        assert not ans.how["mirrored"] and ans.how["store_branches"] == (-1, -1)
        tree = pl.query_cells(s, g, "smoothed")
        assert np.allclose(tree.q[0], grid.config(s, -1), atol=1e-9)
        assert tree.how["store_branches"] == (-1, -1)
    # the tree answers between points run on the store's branch by default, and refuse the other one
    A, B = np.array([0.6, 1.1]), np.array([-1.2, 0.4])
    tree = pl.query(A, B, "smoothed")
    assert np.allclose(tree.q[[0, -1]], [grid.config(c, -1) for c in tree.pair], atol=1e-9)
    with pytest.raises(ValueError, match=r"elbow branches \(-1, -1\)"):
        pl.query(A, B, "paper", branch=1)


def test_a_planner_with_an_elbow_down_store_answers_elbow_down_queries_from_it(store16, store16_down):
    """Queries with both ends elbow-down go to the elbow-down store (its own planner's answer, bit for bit; exact
    ends, dense-feasible, never a mirror image); the others to the elbow-up store. Where the mirror cannot answer,
    the elbow-up motions flip the elbow on the way: the elbow-down store's answer is faster more than 1.2× on
    many of the queries, slower so on few."""
    both = Planner(store16, elbow_down=store16_down)
    up, down = store16.planner(), store16_down.planner()
    arm = store16.grid.arm
    rng = np.random.default_rng(5)
    faster = slower = 0
    for A, B in _random_points(arm, rng, 160).reshape(80, 2, 2):
        qa, qb = inverse(arm, A, -1), inverse(arm, B, -1)
        ans = both.query(A, B, branch=-1)
        assert np.array_equal(ans._out, down.query(A, B)._out)
        assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL and np.max(np.abs(ans.q[-1] - qb)) <= END_TOL
        assert dense_figures_fast(ans.trajectory, arm).feasible
        assert ans.how["store_branches"] == (-1, -1) and not ans.how["mirrored"]
        by_q = both.query_configurations(qa, qb)  # its tips by forward kinematics: equal to rounding
        assert by_q.how["store_branches"] == (-1, -1) and by_q.duration == pytest.approx(
            ans.duration, rel=1e-9, abs=1e-12
        )
        for branch in (1, (1, -1), (-1, 1)):
            assert np.array_equal(both.query(A, B, branch=branch)._out, up.query(A, B, branch=branch)._out)
        old = up.query(A, B, branch=-1)
        if old.duration > 0.0 and not old.how["mirrored"]:
            faster += ans.duration * 1.2 < old.duration
            slower += ans.duration > 1.2 * old.duration
    assert faster >= 8 and faster >= 2 * slower
    # the tree methods on branch −1: the elbow-down store's trees
    A, B = np.array([0.6, 1.1]), np.array([-1.2, 0.4])
    assert np.array_equal(both.query(A, B, "smoothed", branch=-1).q, down.query(A, B, "smoothed").q)
    with pytest.raises(ValueError, match="elbow_down"):
        up.query(A, B, "smoothed", branch=-1)


def test_an_elbow_down_store_answers_elbow_up_ends_by_the_mirror(store16_down):
    """The mirror works both ways: on an elbow-down store, two elbow-up ends are answered as the image of its answer
    between the mirrored points where that applies (the same duration, bit for bit), exact and feasible."""
    pl = store16_down.planner()
    arm = store16_down.grid.arm
    rng = np.random.default_rng(8)
    mirrored = 0
    for A, B in _random_points(arm, rng, 80).reshape(40, 2, 2):
        ans = pl.query(A, B, branch=1)
        assert np.max(np.abs(ans.q[0] - inverse(arm, A, 1))) <= END_TOL
        assert np.max(np.abs(ans.q[-1] - inverse(arm, B, 1))) <= END_TOL
        assert dense_figures_fast(ans.trajectory, arm).feasible
        if ans.how["mirrored"]:
            mirrored += 1
            assert ans.duration == pl.query(A * FLIP, B * FLIP).duration
    assert mirrored >= 5


def test_refining_an_elbow_down_answer_of_a_planner_with_both_stores(store16, store16_down):
    """refine hands an answer of the elbow-down store to that store's planner: never worse, feasible, exact."""
    both = Planner(store16, elbow_down=store16_down)
    down = store16_down.planner()
    arm = store16.grid.arm
    A, B = np.array([0.9, -1.0]), np.array([-0.8, 1.3])
    ans = both.query(A, B, branch=-1)
    ref = both.refine(ans)
    assert ref.method == "refined" and ref.duration <= ans.duration
    assert ref.duration == down.refine(down.query(A, B)).duration
    assert np.max(np.abs(ref.q[-1] - inverse(arm, B, -1))) <= END_TOL
    assert dense_figures_fast(ref.trajectory, arm).feasible
    with pytest.raises(ValueError, match="adapted answer of this planner"):
        store16.planner().refine(ans)


def test_a_planner_refuses_an_elbow_down_store_that_does_not_match(store16, store16_down, ga_settings):
    with pytest.raises(ValueError, match="elbow-up store and an elbow-down one"):
        Planner(store16, elbow_down=store16)
    with pytest.raises(ValueError, match="elbow-up store and an elbow-down one"):
        Planner(store16_down, elbow_down=store16_down)
    down4 = build_store(4, "time", ga_settings, seed=3, workers=0, settings=build_settings(branch=-1))
    with pytest.raises(ValueError, match="grid or arm"):
        Planner(store16, elbow_down=down4)
    up4 = build_store(4, "energy", ga_settings, seed=3, workers=0, settings=build_settings())
    with pytest.raises(ValueError, match="criterion"):
        Planner(up4, elbow_down=down4)


def test_an_elbow_down_build_is_the_same_whatever_the_worker_count(ga_settings):
    a = build_store(4, "time", ga_settings, seed=5, workers=0, settings=build_settings(branch=-1))
    b = build_store(4, "time", ga_settings, seed=5, workers=2, settings=build_settings(branch=-1, batch_size=1))
    assert a.to_bytes() == b.to_bytes()
