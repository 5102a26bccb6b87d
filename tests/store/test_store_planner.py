import numpy as np
import pytest
from store_helpers import TEST_DENSE_DT, build_settings

import r2opt
from r2opt import dense_figures, string_trajectory
from store import (
    CycleError,
    MissingKeyError,
    PairNotStoredError,
    Reductions,
    StepLimitError,
    build_store,
)
from store.paths import cell_path
from store.reconstruct import hold_samples, smooth_curve, smooth_knots


def test_every_pair_follows_its_loop_erased_ga_path(store16, planner16):
    st, pl = store16, planner16
    g = st.grid
    t = st.table
    for row, (s, e) in enumerate(zip(t["start"].tolist(), t["goal"].tolist())):
        ans = pl.query_cells(s, e)
        assert ans.cells[0] == s and ans.cells[-1] == e
        if s == e:
            assert ans.cells.tolist() == [s] and ans.duration == 0.0
            continue
        traj = string_trajectory(t["x"][row], g.configs[s, 0], g.configs[e, 0])
        path = cell_path(traj, g, st.sample_period)
        assert ans.cells.tolist() == path.cells.tolist()
        assert ans.counts.tolist() == path.counts.tolist()
        assert ans.branches.tolist() == path.branches.tolist()
        # the answers are the documented reconstructions, to the bit
        assert ans.turns.tolist() == path.turns.tolist()
        ts, qs = smooth_knots(path, g.configs, st.sample_period, knots=st.knots, factors=t["knot_scale"][row])
        assert np.array_equal(ans.t, ts) and np.array_equal(ans.q, qs)
        hold = pl.query_cells(s, e, "paper")
        th, qh = hold_samples(path, g.configs, st.sample_period)
        assert np.array_equal(hold.t, th) and np.array_equal(hold.q, qh)
        assert len(hold.t) == path.n_samples
        assert np.allclose(r2opt.forward(g.arm, ans.q[0]), g.representative(s))
        assert np.allclose(r2opt.forward(g.arm, ans.q[-1]), g.representative(e))


def test_pruned_and_unpruned_tries_answer_the_same(store16):
    full = store16.planner()
    for red in (Reductions.none(), Reductions.paper(), Reductions("concat", True, True, False)):
        other = store16.with_reductions(red)
        assert other.tries.stats["nodes"] >= store16.tries.stats["nodes"]
        pl = other.planner()
        for s, e in zip(store16.table["start"].tolist(), store16.table["goal"].tolist()):
            for method in ("smoothed", "paper"):
                a, b = full.query_cells(s, e, method), pl.query_cells(s, e, method)
                assert np.array_equal(a.t, b.t) and np.array_equal(a.q, b.q)


def test_scaled_smooth_answers_pass_the_dense_check(store16, planner16):
    t = store16.table
    moving = np.flatnonzero(t["start"] != t["goal"])
    assert t["smooth_feasible"][moving].mean() >= 0.95
    for row in moving[:: max(1, len(moving) // 40)].tolist():
        ans = planner16.query_cells(int(t["start"][row]), int(t["goal"][row]))
        figs = dense_figures(ans.trajectory, store16.grid.arm, TEST_DENSE_DT)
        assert figs.feasible == bool(t["smooth_feasible"][row])
        if t["scale"][row] > 1.0 and figs.feasible:
            # the factors are (nearly) the smallest ones: a limit is binding, and running faster breaks it
            assert figs.peak_ratio >= 0.98  # within one 0.5 % raise of binding
            ts, qs = smooth_knots(
                store16.paths()[row],
                store16.grid.configs,
                store16.sample_period,
                knots=store16.knots,
                factors=t["knot_scale"][row] / 1.05,
            )
            faster = dense_figures(smooth_curve(ts, qs), store16.grid.arm, TEST_DENSE_DT)
            assert faster.peak_ratio > figs.peak_ratio


def test_answers_are_scoreable_and_carry_what_the_store_knows(store16, planner16):
    arm = store16.grid.arm
    a = planner16.query((-1.0, -0.2), (1.4, 1.4), "smoothed")
    s, e = a.pair
    assert (s, e) == (store16.grid.cell_of(np.array([-1.0, -0.2])), store16.grid.cell_of(np.array([1.4, 1.4])))
    fb = r2opt.score_trajectory(a.trajectory, arm)
    assert np.isfinite(fb.f)
    info = a.stored
    row = store16.row_of(s, e)
    assert info["f"] == store16.table["f"][row] and info["scale"] == store16.table["scale"][row]
    assert set(info) >= {"f", "T", "E_a", "peak_ratio_1", "peak_ratio_2", "feasible", "scale"}
    assert a.offset == pytest.approx((np.hypot(-1.0 + 1.5, -0.2 + 0.5), np.hypot(1.4 - 2**0.5, 1.4 - 2**0.5)))
    hold = planner16.query((-1.0, -0.2), (1.4, 1.4), "paper")
    assert hold.trajectory.duration == pytest.approx(hold.t[-1])
    assert hold.cells.tolist() == a.cells.tolist()


def test_query_many_answers_the_points_own_cells(planner16):
    rng = np.random.default_rng(1)
    r = 1.95 * np.sqrt(rng.random((20, 2)))
    a = rng.uniform(-np.pi, np.pi, (20, 2))
    starts = np.stack([r[:, 0] * np.cos(a[:, 0]), r[:, 0] * np.sin(a[:, 0])], axis=1)
    goals = np.stack([r[:, 1] * np.cos(a[:, 1]), r[:, 1] * np.sin(a[:, 1])], axis=1)
    many = planner16.query_many(starts, goals, "smoothed")
    assert len(many) == 20
    grid = planner16.store.grid
    for ans, s, g in zip(many, starts, goals):
        # each answer is the stored pair of the points' own cells, snapped by the grid's rule
        cs, cg = grid.cell_of(s), grid.cell_of(g)
        assert (int(ans.cells[0]), int(ans.cells[-1])) == (cs, cg)
        assert ans.offset == pytest.approx(
            (np.hypot(*(s - grid.representative(cs))), np.hypot(*(g - grid.representative(cg)))), abs=1e-12
        )
        assert ans.pair == (cs, cg)
    with pytest.raises(ValueError, match="same shape"):
        planner16.query_many(starts, goals[:3])


@pytest.mark.parametrize(
    "start,goal,match",
    [
        ((np.nan, 0.0), (1.0, 1.0), "not finite"),
        ((0.0, 0.0), (np.inf, 1.0), "not finite"),
        ((1.9, 1.9), (1.0, 1.0), "out of reach"),
        ((0.0, 1.0), (3.0, 0.0), "out of reach"),
    ],
)
def test_bad_points(planner16, start, goal, match):
    with pytest.raises(ValueError, match=match):
        planner16.query(start, goal)


def test_bad_cells(planner16):
    with pytest.raises(PairNotStoredError, match="outside"):
        planner16.query_cells(0, 99)
    with pytest.raises(PairNotStoredError):
        planner16.query_cells(-1, 3)


def _broken(store, edit):
    """A planner whose packed int array was edited (what a damaged layout would do)."""
    pl = store.planner("trie")
    I = pl._I.copy()
    edit(I)
    pl._I = I
    return pl


def test_walk_errors_say_which(store16):
    from store.walk import walk_cells

    st = store16
    s, e = 1, 14
    I, _ = st.packed()
    _, _, cells, _, _ = walk_cells(I, s, e)
    assert len(cells) >= 2
    o_roots = int(I[3])

    def drop_tree(I):  # the second cell's tree vanishes: its key is missing
        I[o_roots + cells[1]] = -1

    with pytest.raises(MissingKeyError, match=f"cell {cells[1]}"):
        _broken(st, drop_tree).query_cells(s, e)

    def loop_back(I):  # every leaf now points back to the start cell: a cycle
        o_leaves, o_ka = int(I[5]), int(I[6])
        nxt = I[o_leaves + 1 : o_ka : 3]
        nxt[nxt >= 0] = s

    with pytest.raises(CycleError, match=f"cell {s}"):
        _broken(st, loop_back).query_cells(s, e)

    def two_steps(I):
        I[2] = 1

    with pytest.raises(StepLimitError, match="more steps"):
        _broken(st, two_steps).query_cells(s, e)


def test_flat_answers_equal_the_walk(store16):
    flat, trie = store16.planner("flat"), store16.planner("trie")
    for s, e in zip(store16.table["start"].tolist(), store16.table["goal"].tolist()):
        for method in ("smoothed", "paper"):
            a, b = flat.query_cells(s, e, method), trie.query_cells(s, e, method)
            assert np.array_equal(a.t, b.t) and np.array_equal(a.q, b.q)
    with pytest.raises(ValueError, match="layout"):
        store16.planner("dict")


def test_flat_answers_refuse_broken_trees(store16):
    from store.walk import with_flat_answers

    I, _ = store16.packed()
    I = I.copy()
    I[int(I[3]) + 5] = -1  # cell 5 loses its tree
    with pytest.raises(ValueError, match="walk failed"):
        with_flat_answers(I, store16.table["start"], store16.table["goal"])


def test_sub_store_answers_like_the_full_store(store16, ga_settings):
    g = 14
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=[g], settings=build_settings())
    assert sub.n_pairs == len(store16.grid.cells)
    full_pl, sub_pl = store16.planner(), sub.planner()
    for s in store16.grid.cells.tolist():
        for method in ("smoothed", "paper"):
            a, b = full_pl.query_cells(s, g, method), sub_pl.query_cells(s, g, method)
            assert np.array_equal(a.t, b.t) and np.array_equal(a.q, b.q)
        assert a.stored == b.stored
    with pytest.raises(PairNotStoredError, match="built for goal cells \\[14\\] only"):
        sub_pl.query_cells(1, 13)
    with pytest.raises(ValueError, match="goals"):
        build_store(16, "time", ga_settings, workers=0, goals=[99])


def test_smooth_curve_stays_in_the_joint_range():
    from store.reconstruct import smooth_curve

    # knots that touch q1 = pi: the clamped spline would overshoot it, the fallback may not
    t = np.linspace(0.0, 1.6, 9)
    q = np.stack([np.array([0.0, 1.5, 2.8, np.pi, np.pi, 2.9, 2.0, 1.0, 0.5]), np.zeros(9)], axis=1)
    spline = r2opt.Trajectory.from_samples(t, q)
    assert np.abs(spline.sample(1e-3).q).max() > np.pi
    curve = smooth_curve(t, q)
    s = curve.sample(1e-3)
    assert np.abs(s.q).max() <= np.pi + 1e-12
    assert np.allclose(curve.q(t), q) and np.allclose(s.qd[[0, -1]], 0.0)
    # the same choice at any uniform time scaling, and the plain spline where it stays inside
    assert np.allclose(smooth_curve(3.7 * t, q).q(3.7 * t), q)
    inside = q * 0.5
    assert np.array_equal(smooth_curve(t, inside).poly.c, r2opt.Trajectory.from_samples(t, inside).poly.c)


def test_the_store_owns_the_planner_import_and_the_planner_imports_no_store_module():
    import ast
    from pathlib import Path

    import store.planner
    import store.store

    def imports(mod, top_only):
        tree = ast.parse(Path(mod.__file__).read_text())
        nodes = tree.body if top_only else list(ast.walk(tree))
        return {(n.level, n.module) for n in nodes if isinstance(n, ast.ImportFrom)}

    assert not {(1, "store"), (0, "store.store"), (0, "store")} & imports(store.planner, top_only=False)
    assert (1, "planner") in imports(store.store, top_only=True)
