"""Mixed stores (``BuildSettings.branch`` = (1, −1)), answers run backwards in time, and planners holding them."""

from __future__ import annotations

import numpy as np
import pytest

from r2opt import dense_figures_fast, inverse
from store import BuildSettings, Planner
from store.adapt import reverse

END_TOL = 1e-9


def _random_points(arm, rng, n):
    r = arm.reach * np.sqrt(rng.uniform(0.01, 1.0, n))
    th = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def test_mixed_branch_settings():
    assert BuildSettings(branch=(1, -1)).branches == (1, -1)
    assert BuildSettings(branch=[1, -1]).branch == (1, -1)
    assert BuildSettings(branch=(1, -1)).to_dict()["branch"] == [1, -1]
    assert (
        BuildSettings(branch=(-1, -1)).branch == -1
        and BuildSettings(branch=(1, 1)).to_dict() == BuildSettings().to_dict()
    )
    with pytest.raises(ValueError, match="reversed in time"):
        BuildSettings(branch=(-1, 1))
    for bad in ((True, -1), (1, -1, 1), (1, 0), "1,-1"):
        with pytest.raises(ValueError, match="branch"):
            BuildSettings(branch=bad)


def test_a_mixed_store_solves_every_pair_a_cells_pair_with_itself_included(store16_mixed):
    st = store16_mixed
    grid = st.grid
    assert st.branches == (1, -1) and st.info()["branch"] == [1, -1]
    assert st.n_pairs == len(grid.cells) ** 2
    pl = st.planner()
    for c in grid.cells.tolist()[::3]:
        row = st.row_of(c, c)
        assert st.table["T"][row] > 0.0  # the elbow flips: a motion, not the arm held
        ans = pl.query_cells(c, c, "adapted")
        assert np.max(np.abs(ans.q[0] - grid.config(c, 1))) <= END_TOL
        assert np.max(np.abs(ans.q[-1] - grid.config(c, -1))) <= END_TOL
        straight = np.array_equal(grid.config(c, 1), grid.config(c, -1))  # a representative point on the reach circle
        assert (ans.duration == 0.0) == straight and dense_figures_fast(ans.trajectory, grid.arm).feasible


def test_an_answer_run_backwards_is_the_motion_reversed_in_time(planner16):
    """reverse(): q_r(t) = q(T − t), q̇_r = −q̇, q̈_r = q̈ and τ_r = τ (the inverse dynamics are even in q̇), so the
    same T, peaks and E_a; reversed twice, the answer itself."""
    arm = planner16.store.grid.arm
    rng = np.random.default_rng(9)
    K = planner16._K
    for A, B in _random_points(arm, rng, 40).reshape(20, 2, 2):
        ans = planner16.query(A, B)
        if ans.duration == 0.0:
            continue
        out = reverse(ans._out, K)
        back = type(ans)("adapted", planner16, ans._row, (B, A), None, out)
        assert back.duration == ans.duration and back.how["reversed"] and not ans.how["reversed"]
        assert np.array_equal(back.q[0], ans.q[-1]) and np.array_equal(back.q[-1], ans.q[0])
        ts = np.linspace(0.0, ans.duration, 53)
        f, b = np.array([ans.sample(t) for t in ts]), np.array([back.sample(ans.duration - t) for t in ts])
        assert np.allclose(b[:, 1:3], f[:, 1:3], atol=1e-9)  # q
        assert np.allclose(b[:, 3:5], -f[:, 3:5], atol=1e-7)  # q̇
        assert np.allclose(b[:, 5:7], f[:, 5:7], rtol=1e-6, atol=1e-6)  # q̈
        assert np.allclose(b[:, 7:9], f[:, 7:9], rtol=1e-6, atol=1e-6)  # τ
        # on a fine grid: the dense instants fall elsewhere on the reversed motion, whose torque jumps where the time
        # law's s̈ does (at 1 ms the two E_a differ by up to 0.1 %)
        fa, fb = (dense_figures_fast(x.trajectory, arm, 2e-5) for x in (ans, back))
        assert fb.feasible == fa.feasible and fb.E_a == pytest.approx(fa.E_a, rel=1e-3)
        assert max(fb.peak_ratio1, fb.peak_ratio2) == pytest.approx(max(fa.peak_ratio1, fa.peak_ratio2), rel=1e-4)
        twice = type(ans)("adapted", planner16, ans._row, (A, B), None, reverse(out, K))
        assert not twice.how["reversed"] and np.array_equal(twice.q, ans.q)
        assert np.allclose([twice.sample(t)[1:7] for t in ts], f[:, 1:7], rtol=1e-7, atol=1e-7)


def test_a_planner_with_a_mixed_store_answers_one_end_on_each_branch_from_it(store16, store16_mixed):
    """(1, −1) queries are the mixed store's answers, (−1, 1) ones its answers from the goal to the start reversed
    (exact ends, dense-feasible, ``how["reversed"]``); configuration queries alike; the others stay with the
    elbow-up store; refining a reversed answer never loses."""
    both = Planner(store16, mixed=store16_mixed)
    up, mixed = store16.planner(), store16_mixed.planner()
    arm = store16.grid.arm
    rng = np.random.default_rng(6)
    for i, (A, B) in enumerate(_random_points(arm, rng, 60).reshape(30, 2, 2)):
        fwd = both.query(A, B, branch=(1, -1))
        assert np.array_equal(fwd._out, mixed.query(A, B)._out) and not fwd.how["reversed"]
        back = both.query(A, B, branch=(-1, 1))
        assert back.how["reversed"] and back.how["store_branches"] == (1, -1)
        assert np.array_equal(back._out, reverse(mixed.query(B, A)._out, mixed._K))
        for ans, br in ((fwd, (1, -1)), (back, (-1, 1))):
            qa, qb = inverse(arm, A, br[0]), inverse(arm, B, br[1])
            assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL and np.max(np.abs(ans.q[-1] - qb)) <= END_TOL
            traj = ans.trajectory
            assert np.max(np.abs(traj.q(0.0) - qa)) <= END_TOL and np.max(np.abs(traj.q(ans.duration) - qb)) <= END_TOL
            assert dense_figures_fast(traj, arm).feasible
            by_q = both.query_configurations(qa, qb)
            assert by_q.how["reversed"] == ans.how["reversed"]
            assert by_q.duration == pytest.approx(ans.duration, rel=1e-9, abs=1e-12)
        for br in (1, -1):
            assert np.array_equal(both.query(A, B, branch=br)._out, up.query(A, B, branch=br)._out)
        if i < 4 and back.duration > 0.0:
            ref = both.refine(back)
            assert ref.duration <= back.duration and dense_figures_fast(ref.trajectory, arm).feasible
            assert np.max(np.abs(ref.q[0] - inverse(arm, A, -1))) <= END_TOL
    with pytest.raises(ValueError, match="mixed needs an elbow-up store and a mixed one"):
        Planner(store16, mixed=store16)
    with pytest.raises(ValueError, match="tree methods"):
        mixed.query((0.6, 1.1), (-1.2, 0.4), "smoothed", branch=(-1, 1))
    assert both.query((0.6, 1.1), (-1.2, 0.4), "smoothed", branch=(1, -1)).how["store_branches"] == (1, -1)


def test_branch_stores_under_minimum_energy(ga_settings):
    """Nothing in the branch stores is minimum time's own: 16-cell minimum-energy elbow-up, elbow-down and mixed
    stores answer all four branch settings exactly and dense-feasibly, and a reversed answer costs the energy of its
    forward twin (E_a is even in q̇ too)."""
    from store_helpers import build_settings

    from store import build_store

    up, down, mixed = (build_store(16, "energy", ga_settings, seed=4, workers=0, settings=build_settings(branch=b))
                       for b in (1, -1, (1, -1)))  # fmt: skip
    pl = Planner(up, elbow_down=down, mixed=mixed)
    arm = up.grid.arm
    rng = np.random.default_rng(2)
    for A, B in _random_points(arm, rng, 24).reshape(12, 2, 2):
        for br in ((1, 1), (-1, -1), (1, -1), (-1, 1)):
            ans = pl.query(A, B, branch=br)
            assert np.max(np.abs(ans.q[0] - inverse(arm, A, br[0]))) <= END_TOL
            assert np.max(np.abs(ans.q[-1] - inverse(arm, B, br[1]))) <= END_TOL
            assert dense_figures_fast(ans.trajectory, arm).feasible
        back, fwd = pl.query(A, B, branch=(-1, 1)), pl.query(B, A, branch=(1, -1))
        assert back.how["reversed"] and back.duration == fwd.duration
        e_back, e_fwd = (dense_figures_fast(x.trajectory, arm, 2e-5).E_a for x in (back, fwd))
        assert e_back == pytest.approx(e_fwd, rel=1e-3)


def test_branch_store_edges(store16, store16_down, store16_mixed, ga_settings):
    """What a review found at the edges: tree answers by configurations keep the ends' branches (refused where no
    store holds them, as ``query`` refuses them); a mixed store's info counts its cells' pairs with themselves as
    motions; its gravity check counts cells, not configurations; a reversed query to a sub-store names the
    reversal; numpy integers as branches, non-stores and boolean points are handled."""
    from store_helpers import build_settings

    import r2opt
    from store import PairNotStoredError, build_store

    arm = store16.grid.arm
    qa, qb = inverse(arm, np.array([0.9, -1.0]), -1), inverse(arm, np.array([-0.8, 1.3]), -1)
    with pytest.raises(ValueError, match="tree methods"):
        store16.planner().query_configurations(qa, qb, "smoothed")
    both = Planner(store16, elbow_down=store16_down, mixed=store16_mixed)
    tree = both.query_configurations(qa, qb, "smoothed")
    assert tree.how["store_branches"] == (-1, -1) and np.array_equal(tree.q, store16_down.planner().query_cells(
        *tree.pair).q)  # fmt: skip
    with pytest.raises(ValueError, match="tree methods"):
        both.query_configurations(qa, inverse(arm, np.array([-0.8, 1.3]), 1), "paper")
    info = store16_mixed.info()
    assert info["moving_pairs"] == store16_mixed.n_pairs == 256
    from store.reconstruct import SCALE_MARGIN

    weak = r2opt.Arm(tau1_max=11.0)
    grid = store16.grid
    lim = np.array(weak.tau_max) * (1.0 - SCALE_MARGIN)
    expected = sum(any(np.any(np.abs(r2opt.gravity(weak, grid.config(c, b))) > lim) for b in (1, -1))
                   for c in grid.cells.tolist())  # fmt: skip
    assert 0 < expected <= len(grid.cells)
    with pytest.raises(ValueError, match=f"configurations of {expected} of the {len(grid.cells)} reachable cells"):
        build_store(16, "time", ga_settings, seed=3, arm=weak, workers=0, settings=build_settings(branch=(1, -1)))
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=[5, 6, 9, 10],
                      settings=build_settings(branch=(1, -1)))  # fmt: skip
    pl = Planner(store16, mixed=sub)
    A, B = store16.grid.representative(15), store16.grid.representative(5)
    assert pl.query(B, A, branch=(-1, 1)).how["reversed"]  # from a goal cell of the sub-store: its pair 15 -> 5
    with pytest.raises(PairNotStoredError, match="from the goal to the start, run backwards"):
        pl.query(A, B, branch=(-1, 1))
    assert BuildSettings(branch=np.int64(-1)).branch == -1
    with pytest.raises(ValueError, match="elbow_down must be a store"):
        Planner(store16, elbow_down="s16-down.npz")
    with pytest.raises(ValueError, match="booleans"):
        store16.planner().query(np.array([True, True]), (0.5, 0.5))
