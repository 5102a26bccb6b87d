"""The planner's adapted answers (store.adapt): exact end points, dense feasibility, seeds, timing, refine."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from store_helpers import build_settings

import r2opt
from ga import GASettings
from r2opt import dense_figures_fast, inverse
from r2opt.sampling import SAMPLE_FIELDS
from store import AnswerSettings, Planner, build_store, crosses_pi, neighbourhood, substore_goals

END_TOL = 1e-9


def _polar(r_frac: float, theta: float, reach: float) -> tuple[float, float]:
    r = reach * r_frac
    return (r * np.cos(theta), r * np.sin(theta))


def check_answer(ans, arm, qa, qb, criterion="time"):
    """Exact ends at rest, dense-feasible at 1 ms (torques and joint range)."""
    assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL and np.max(np.abs(ans.q[-1] - qb)) <= END_TOL
    traj = ans.trajectory
    assert np.allclose(traj.qd(np.array([0.0, traj.duration])), 0.0, atol=1e-12)
    figs = dense_figures_fast(traj, arm)
    assert figs.feasible, (figs.peak_ratio1, figs.peak_ratio2, figs.joint_range_ok)
    return figs


point = st.tuples(st.floats(0.0, 1.0), st.floats(-np.pi, np.pi))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(a=point, b=point)
def test_adapted_answers_reach_the_points_and_meet_the_limits(planner16, a, b):
    arm = planner16.store.grid.arm
    A, B = _polar(*a, arm.reach), _polar(*b, arm.reach)
    ans = planner16.query(A, B)
    assert ans.method == "adapted" and ans.offset == (0.0, 0.0)
    check_answer(ans, arm, inverse(arm, np.array(A)), inverse(arm, np.array(B)))


def _edge_points(grid):
    """Points on cell boundaries (both axes), on the outer reach, near the origin and on the axes."""
    w, R = grid.width, grid.reach
    pts = [(-R + i * w, 0.3) for i in range(1, grid.side)] + [(0.3, -R + i * w) for i in range(1, grid.side)]
    pts += [(-R + w, -R + 2 * w), (0.0, 0.0), (1e-7, -1e-7), (0.0, R), (-R, 0.0), (R * np.cos(2.0), R * np.sin(2.0))]
    pts += [(-1.0, 1e-9), (-1.0, -1e-9), (-1.5, 1e-3), (-1.5, -1e-3)]  # q1 on either side of ±π
    return [p for p in pts if r2opt.reachable(grid.arm, np.array(p))]


def test_boundary_reach_origin_and_pi_points(planner16):
    grid = planner16.store.grid
    arm = grid.arm
    pts = _edge_points(grid)
    for A in pts:
        for B in pts:
            ans = planner16.query(A, B)
            check_answer(ans, arm, inverse(arm, np.array(A)), inverse(arm, np.array(B)))


@pytest.mark.parametrize("neighbours", [0, 1])
def test_goal_across_pi_from_its_cell_seeds_from_a_neighbour(store16, neighbours):
    """A goal whose q1 lies across ±π from its cell's representative: no 2π swing of q1, whether the seed is
    the own pair's rule (r = 0) or the best of the candidates (r = 1)."""
    planner16 = store16.planner(answer=AnswerSettings(neighbours=neighbours))
    grid = planner16.store.grid
    arm = grid.arm
    cells = [c for c in grid.cells.tolist() if crosses_pi(grid, c)]
    assert cells, "a 16-cell grid has cells crossed by q1's ±π line"
    rng = np.random.default_rng(5)
    found = 0
    for c in cells:
        x0, x1, y0, y1 = grid.bounds(c)
        for _ in range(200):
            B = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if not r2opt.reachable(arm, B) or grid.cell_of(B) != c:
                continue
            qb = inverse(arm, B)
            if abs(qb[0] - grid.config(c)[0]) <= np.pi:
                continue
            found += 1
            A = np.array([0.2, 1.5])
            ans = planner16.query(A, B)
            seed_goal = ans.how["seed"][1]
            assert seed_goal != c and seed_goal in neighbourhood(grid, c)
            assert abs(qb[0] - grid.config(seed_goal)[0]) <= np.pi
            check_answer(ans, arm, inverse(arm, A), qb)
            # q1 travels no more than its straight distance plus the seed's own detour: never a 2π swing
            q1 = ans.trajectory.q(np.linspace(0.0, ans.duration, 400))[:, 0]
            assert np.ptp(q1) < 2 * np.pi - 0.5
            break
    assert found > 0


def test_only_the_end_across_pi_leaves_its_cell(store16):
    """With r = 0, a start across ±π from its cell's representative moves the seed's start cell only."""
    planner16 = store16.planner(answer=AnswerSettings(neighbours=0))
    grid = planner16.store.grid
    arm = grid.arm
    rng = np.random.default_rng(9)
    B = np.array([1.2, 0.4])
    checked = 0
    for c in (c for c in grid.cells.tolist() if crosses_pi(grid, c)):
        x0, x1, y0, y1 = grid.bounds(c)
        for _ in range(200):
            A = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if r2opt.reachable(arm, A) and grid.cell_of(A) == c and abs(inverse(arm, A)[0] - grid.config(c)[0]) > np.pi:
                seed = planner16.query(A, B).how["seed"]
                assert seed[0] in neighbourhood(grid, c) and seed[0] != c and seed[1] == grid.cell_of(B)
                checked += 1
                break
    assert checked > 0


def test_two_points_in_one_cell_move_between_them(planner16, store16):
    grid = planner16.store.grid
    arm = grid.arm
    c = grid.cell_of(np.array([1.2, 0.4]))
    A, B = (1.1, 0.3), (1.3, 0.45)
    assert grid.cell_of(np.array(B)) == c
    own = store16.planner(answer=AnswerSettings(neighbours=0)).query(A, B)
    assert own.how["seed"] == (c, c) and own.duration > 0.0 and own.how["candidates"] == 1
    check_answer(own, arm, inverse(arm, np.array(A)), inverse(arm, np.array(B)))
    ans = planner16.query(A, B)
    assert ans.duration > 0.0 and set(ans.how["seed"]) <= set(neighbourhood(grid, c))
    check_answer(ans, arm, inverse(arm, np.array(A)), inverse(arm, np.array(B)))
    held = planner16.query(A, A)
    assert held.duration == 0.0 and np.array_equal(held.q[0], held.q[-1])
    assert held.sample(0.0)[7:] == pytest.approx(tuple(r2opt.gravity(arm, held.q[0])), abs=1e-12)


def test_configuration_queries_on_either_branch_chain(planner16):
    arm = planner16.store.grid.arm
    q0 = inverse(arm, np.array([-1.0, -0.2]), branch=-1)
    q1 = inverse(arm, np.array([1.4, 1.4]))
    q2 = inverse(arm, np.array([0.3, 1.1]), branch=-1)
    first = planner16.query_configurations(q0, q1)
    second = planner16.query_configurations(first.q[-1], q2)
    assert np.array_equal(first.q[-1], second.q[0])
    check_answer(first, arm, q0, q1)
    check_answer(second, arm, q1, q2)
    by_points = planner16.query((-1.0, -0.2), (1.4, 1.4), branch=(-1, 1))
    assert np.array_equal(by_points.q, first.q) and np.array_equal(by_points.t, first.t)


@pytest.mark.parametrize(
    "q,match",
    [
        ((np.nan, 0.0), "not finite"),
        ((0.0, np.inf), "not finite"),
        ((3.2, 0.0), "joint range"),
        ((0.0, -np.pi - 1e-9), "joint range"),
        ((0.0, 1.0, 2.0), "two angles"),
        ("ab", "two angles"),
    ],
)
def test_bad_configurations(planner16, q, match):
    with pytest.raises(ValueError, match=match):
        planner16.query_configurations(q, (0.0, 0.5))
    with pytest.raises(ValueError, match=match):
        planner16.query_configurations((0.0, 0.5), q)


def test_bad_methods_and_branches(planner16):
    with pytest.raises(ValueError, match="method must be one of 'adapted', 'smoothed', 'paper'"):
        planner16.query((0.5, 0.5), (1.0, 1.0), method="hold")
    for bad in (0, (1, 2), "x", True):
        with pytest.raises(ValueError, match="branch"):
            planner16.query((0.5, 0.5), (1.0, 1.0), branch=bad)
    for bad in ((1.9, -1.2), (1.5, 1), "11", 0.5, (1, -1, 1), np.array([1.0, -0.9]), (True, 1)):  # never rounded
        with pytest.raises(ValueError, match="branch"):
            planner16.query((0.5, 0.5), (1.0, 1.0), branch=bad)
    for method in ("smoothed", "paper"):  # the tree methods run on branch +1, but a bad branch is still an error
        with pytest.raises(ValueError, match="branch"):
            planner16.query((0.5, 0.5), (1.0, 1.0), method, branch=5)
    ref = planner16.query((0.5, 0.5), (1.0, 1.0), branch=(1, -1))._out
    for ok in ((np.int8(1), -1), [1, -1], (1.0, -1.0), np.sign([0.3, -0.2])):  # numbers equal to ±1 are branches
        assert np.array_equal(planner16.query((0.5, 0.5), (1.0, 1.0), branch=ok)._out, ref)
    planner16.query((0.5, 0.5), (1.0, 1.0), branch=np.int64(-1))
    for bad in (1.7, "1", True):
        with pytest.raises(ValueError, match="start cell must be an integer"):
            planner16.query_cells(bad, 3)
    for ok in (np.int64(1), 1.0, np.array(1)):
        assert planner16.query_cells(ok, 3).pair == (1, 3)
    with pytest.raises(ValueError, match="AnswerSettings.points"):
        AnswerSettings(points=0)
    with pytest.raises(ValueError, match="AnswerSettings.margin"):
        AnswerSettings(margin=-1.0)


def test_sampling_and_export_take_real_instants_and_periods_only(planner16):
    """``sample``: a number of any real type (numpy's and 0-d arrays included) gives one tuple; NaN, inf, a bool
    or a string is a ValueError, and so is an array holding NaN. ``export``: any positive real period, none that
    would make more than MAX_SAMPLES rows."""
    from r2opt.trajectory import MAX_SAMPLES

    ans = planner16.query((-1.0, -0.2), (1.4, 1.4))
    one = ans.sample(0.3)
    for t in (np.float32(0.3), np.float64(0.3), np.array(0.3), 0.3):
        assert isinstance(ans.sample(t), tuple) and np.allclose(ans.sample(t), one, atol=1e-6)
    assert ans.sample(np.int64(0)) == ans.sample(0.0) == ans.sample(0)
    for bad in (float("nan"), float("inf"), np.float64("nan"), True, "0.3", np.array(np.nan)):
        with pytest.raises(ValueError, match="sample takes"):
            ans.sample(bad)
    with pytest.raises(ValueError, match="NaN or inf"):
        ans.sample(np.array([0.1, np.nan]))
    assert np.array_equal(ans.export(np.float32(0.01)), ans.export(float(np.float32(0.01))))
    assert len(ans.export(np.int64(1))) >= 2
    for bad in (0, -1.0, float("nan"), True, "0.01"):
        with pytest.raises(ValueError, match="export period"):
            ans.export(bad)
    with pytest.raises(ValueError, match="choose a longer period"):
        ans.export(ans.duration / (2 * MAX_SAMPLES))
    with pytest.raises(ValueError, match="choose a longer dt"):
        ans.trajectory.sample(ans.duration / (2 * MAX_SAMPLES))


def test_a_build_refuses_an_arm_that_cannot_hold_itself_before_solving(tmp_path):
    """An arm whose gravity torque at some cells' representative configurations exceeds its limits: every motion
    from or to them starts or ends beyond the limit at rest, so the build refuses it at once, naming the cells."""
    arm = r2opt.Arm(l1=1.0, l2=0.5, tau1_max=9.0)
    journal = tmp_path / "j.sqlite"
    with pytest.raises(ValueError, match=r"cannot hold itself at rest .* 4 of the 16 reachable cells"):
        build_store(16, "time", GASettings.default(generations=2), seed=0, workers=0, arm=arm, journal=journal)
    assert not journal.exists()


def test_adapted_answers_are_deterministic(store16, planner16):
    other = Planner(store16)
    rng = np.random.default_rng(11)
    for _ in range(30):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        a, b = planner16.query(A, B), other.query(tuple(A), tuple(B))
        assert np.array_equal(a._out, b._out)


def test_path_timing_is_never_slower_than_the_uniform_one(store16):
    """Of one seed (r = 0: the candidates' choice depends on the timing)."""
    uniform = store16.planner(answer=AnswerSettings(segments=0, neighbours=0))
    timed = store16.planner(answer=AnswerSettings(neighbours=0))
    rng = np.random.default_rng(2)
    shorter = 0
    for _ in range(40):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        u, t = uniform.query(A, B), timed.query(A, B)
        assert t.duration <= u.duration * (1 + 1e-12)
        assert np.array_equal(u.q, t.q)  # the same knots, timed differently
        shorter += t.duration < u.duration * (1 - 1e-3)
    assert shorter >= 10


def test_sample_is_the_motion_and_its_inverse_dynamics(planner16):
    arm = planner16.store.grid.arm
    ans = planner16.query((-1.0, -0.2), (1.4, 1.4))
    traj = ans.trajectory
    ts = np.linspace(-0.1, ans.duration + 0.1, 57)
    rows = ans.sample(ts)
    assert rows.shape == (57, len(SAMPLE_FIELDS))
    tc = np.clip(ts, 0.0, ans.duration)
    assert np.allclose(rows[:, 1:3], traj.q(tc), atol=1e-12)
    assert np.allclose(rows[:, 3:5], traj.qd(tc), atol=1e-10)
    assert np.allclose(rows[:, 5:7], traj.qdd(tc), atol=1e-9)
    tau = r2opt.inverse_dynamics(arm, traj.q(tc), traj.qd(tc), traj.qdd(tc))
    assert np.allclose(rows[:, 7:9], tau, atol=1e-9)
    one = ans.sample(0.37)
    assert one == pytest.approx(tuple(ans.sample(np.array([0.37]))[0]), abs=0)
    # a vectorised call walks its pieces forward over increasing instants and bisects otherwise: the same rows, bit
    # for bit, as one instant at a time, in any order, at the breakpoints themselves and outside [0, T]
    x = ans.trajectory.poly.x
    rng = np.random.default_rng(3)
    inst = np.concatenate([np.sort(rng.uniform(-0.1, ans.duration + 0.1, 300)), x, x[::-1], rng.permutation(x)])
    rows = ans.sample(inst)
    assert np.array_equal(rows, np.array([ans.sample(float(t)) for t in inst]))
    ex = ans.export(0.01)
    assert ex[0, 0] == 0.0 and ex[-1, 0] == pytest.approx(ans.duration, abs=0)
    assert np.allclose(np.diff(ex[:-1, 0]), 0.01)
    with pytest.raises(ValueError, match="period"):
        ans.export(0.0)
    smooth = planner16.query((-1.0, -0.2), (1.4, 1.4), "smoothed")
    t_s = np.linspace(0.0, smooth.duration, 11)
    assert np.allclose(smooth.sample(t_s)[:, 1:3], smooth.trajectory.q(t_s), atol=1e-12)


def test_refine_is_never_worse_and_reports_its_status(planner16):
    arm = planner16.store.grid.arm
    rng = np.random.default_rng(4)
    improved = 0
    for _ in range(6):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        ans = planner16.query(A, B)
        ref = planner16.refine(ans)
        r = ref.refinement
        assert ref.method == "refined" and isinstance(r.status, str) and r.status
        assert r.objective_after <= r.objective_before
        figs = check_answer(ref, arm, ans.q[0], ans.q[-1])
        assert figs.T == pytest.approx(r.objective_after, rel=1e-12)
        improved += r.improved
        assert planner16.refine(ref).refinement.objective_after <= r.objective_after
    assert improved >= 3
    with pytest.raises(ValueError, match="adapted answer"):
        planner16.refine(planner16.query((0.5, 0.5), (1.0, 1.0), "smoothed"))


@pytest.fixture(scope="module")
def energy_store4(ga_settings):
    return build_store(4, "energy", ga_settings, seed=2, workers=0, settings=build_settings())


def test_energy_answers_are_only_ever_slowed_down(energy_store4):
    pl = energy_store4.planner()
    arm = energy_store4.grid.arm
    rng = np.random.default_rng(8)
    for _ in range(25):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        ans = pl.query(A, B)
        assert ans.how["time_scale"] >= 1.0 and ans.how["timing"] == "uniform"
        check_answer(ans, arm, inverse(arm, A), inverse(arm, B), "energy")


@pytest.mark.parametrize("neighbours", [0, 1])
def test_sub_store_of_substore_goals_answers_like_the_full_store(store16, ga_settings, neighbours, caplog):
    """A sub-store holding ``substore_goals`` answers its goals' queries bit for bit as the full store: for a
    goal cell crossed by q1's ±π line (whose seed may move to a neighbour) and for one far from it; its planner
    does not warn of missing candidates."""
    grid = store16.grid
    crossing = [c for c in grid.cells.tolist() if crosses_pi(grid, c)]
    plain = next(c for c in grid.cells.tolist() if not crosses_pi(grid, c) and len(neighbourhood(grid, c)) < 9)
    goals = substore_goals(grid, [grid.representative(crossing[0]), grid.representative(plain)], neighbours)
    expect = set(neighbourhood(grid, crossing[0])) | set(neighbourhood(grid, plain, neighbours))
    assert set(goals) == expect
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=goals, settings=build_settings())
    answer = AnswerSettings(neighbours=neighbours)
    full_pl, sub_pl = store16.planner(answer=answer), sub.planner(answer=answer)
    rng = np.random.default_rng(3)
    checked = 0
    for c in (crossing[0], plain):
        x0, x1, y0, y1 = grid.bounds(c)
        here = 0
        for _ in range(300):
            A = rng.uniform(-1.3, 1.3, 2)
            G = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            if not r2opt.reachable(grid.arm, G):
                continue
            with caplog.at_level(logging.WARNING, logger="store.planner"):
                assert np.array_equal(full_pl.query(A, G)._out, sub_pl.query(A, G)._out)
            here += 1
            if here == 12:
                break
        checked += here
    assert checked == 24
    assert not [r for r in caplog.records if r.name == "store.planner"]


def test_sub_store_answers_elbow_down_goals_like_the_full_store(store16, ga_settings):
    """A goal cell whose points' q1 lies more than π from its representative's on the elbow-down branch only (the
    seed rule moves such a goal to a neighbour): ``substore_goals`` holds that neighbour, and the own-pair planner
    of the sub-store answers elbow-down goals in the cell bit for bit as the full store's."""
    grid = store16.grid
    arm = grid.arm
    c, G = None, None
    rng = np.random.default_rng(11)
    for cell in grid.cells.tolist():
        x0, x1, y0, y1 = grid.bounds(cell)
        pts = np.column_stack([rng.uniform(x0, x1, 400), rng.uniform(y0, y1, 400)])
        pts = pts[r2opt.reachable(arm, pts)]
        pts = pts[[grid.cell_of(p) == cell for p in pts]]
        up = np.abs(inverse(arm, pts)[:, 0] - grid.config(cell)[0]) > np.pi
        down = np.abs(inverse(arm, pts, -1)[:, 0] - grid.config(cell)[0]) > np.pi
        if not up.any() and down.sum() >= 3:
            c, G = cell, pts[down][:3]
            break
    assert c is not None, "a 16-cell grid has a cell crossed by q1's ±π line on the elbow-down branch only"
    assert crosses_pi(grid, c)
    goals = substore_goals(grid, [grid.representative(c)], 0)
    assert set(goals) == set(neighbourhood(grid, c))
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=goals, settings=build_settings())
    answer = AnswerSettings(neighbours=0)
    full_pl, sub_pl = store16.planner(answer=answer), sub.planner(answer=answer)
    A = (0.3, -1.1)
    for g in G:
        ans = full_pl.query(A, g, branch=(1, -1))
        assert ans.how["seed"][1] != c
        assert np.array_equal(ans._out, sub_pl.query(A, g, branch=(1, -1))._out)


def test_a_sub_store_lacking_its_goals_neighbours_warns_once(ga_settings, caplog):
    """A sub-store built for one goal cell only, queried by an adapted planner whose candidates read the cells
    around it, warns once (naming store.substore_goals) and still answers; with neighbours=0 it needs only its
    own goal cell (one not crossed by q1's ±π line) and does not warn."""
    from store import Grid

    grid = Grid(16)
    g = next(c for c in grid.cells.tolist() if not crosses_pi(grid, c) and len(neighbourhood(grid, c)) > 1)
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=[g], settings=build_settings())
    G = grid.representative(g)
    A = (0.3, -1.1)
    with caplog.at_level(logging.WARNING, logger="store.planner"):
        sub.planner(answer=AnswerSettings(neighbours=0)).query(A, G)
        assert not [r for r in caplog.records if r.name == "store.planner"]
        pl = sub.planner()
        answers = [
            pl.query(A, G),
            pl.query(A, G),
            pl.query_configurations(inverse(grid.arm, np.array(A)), pl.query(A, G).q[-1]),
        ]
    warned = [r for r in caplog.records if r.name == "store.planner"]
    assert len(warned) == 1 and "substore_goals" in warned[0].getMessage()
    check_answer(answers[0], grid.arm, inverse(grid.arm, np.array(A)), inverse(grid.arm, np.asarray(G)))


def test_candidates_come_from_the_blocks_and_timing_more_of_them_is_never_slower(store16):
    """The seed lies in the 3 × 3 blocks around the points' cells; timing the best two ranked candidates in full
    is never slower than timing the best one (the fastest of them is kept), four never slower than two;
    and on random queries the candidates beat the own pair's answer in the median."""
    grid = store16.grid
    arm = grid.arm
    planners = {k: store16.planner(answer=AnswerSettings(neighbours=1, timed=k)) for k in (1, 2, 4)}
    own = store16.planner(answer=AnswerSettings(neighbours=0))
    rng = np.random.default_rng(11)
    ratios = []
    faster = 0
    for _ in range(40):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        if not (r2opt.reachable(arm, A) and r2opt.reachable(arm, B)):
            continue
        T = {}
        for k, pl in planners.items():
            ans = pl.query(A, B)
            s, g = ans.how["seed"]
            assert s in neighbourhood(grid, grid.cell_of(A)) and g in neighbourhood(grid, grid.cell_of(B))
            assert 1 <= ans.how["candidates"] <= 81
            T[k] = ans.duration
        assert T[2] <= T[1] and T[4] <= T[2]
        faster += T[2] < T[1]
        ratios.append(T[2] / own.query(A, B).duration)
    assert len(ratios) > 20 and np.median(ratios) < 1.0
    assert faster > 0  # timing the second candidate matters on some queries


def test_energy_candidates_keep_the_lowest_screened_energy(energy_store4):
    """Under minimum energy the answer is the candidate of lowest screened E_a: its dense E_a is no higher than
    the own pair's on most queries (the screen is an estimate), and every answer is dense-feasible."""
    pl = energy_store4.planner()
    own = energy_store4.planner(answer=AnswerSettings(neighbours=0))
    arm = energy_store4.grid.arm
    rng = np.random.default_rng(4)
    better, moved = [], 0
    for _ in range(20):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        ans, base = pl.query(A, B), own.query(A, B)
        f = check_answer(ans, arm, inverse(arm, A), inverse(arm, B), "energy")
        f0 = dense_figures_fast(base.trajectory, arm)
        better.append(f.E_a <= f0.E_a * (1 + 1e-9))
        moved += ans.how["seed"] != base.how["seed"] and f.E_a < f0.E_a * (1 - 1e-6)
    assert np.mean(better) >= 0.75 and moved > 0


def test_answer_settings_reject_bad_neighbours_timed_shortlist_and_path_margin():
    bad_ones = (dict(neighbours=-1), dict(neighbours=4), dict(neighbours=True), dict(timed=0), dict(timed=1.5),
                dict(shortlist=-1), dict(shortlist=True), dict(path_margin=-0.1), dict(path_margin=0.5), dict(path_margin="x"))  # fmt: skip
    for bad in bad_ones:
        with pytest.raises(ValueError, match="AnswerSettings"):
            AnswerSettings(**bad)


@pytest.fixture(scope="module")
def default_store4():
    from ga import GASettings
    from store import BuildSettings

    return build_store(4, "time", GASettings.default(), seed=0, workers=0, settings=BuildSettings())


@pytest.mark.slow
@pytest.mark.parametrize(
    "a, b",
    [
        ((0.052784, 1.657992), (-0.280281, 0.205400)),
        ((0.849238, -0.169259), (-0.548519, 1.591186)),
    ],
)
def test_the_timing_certificate_catches_a_torque_swing_inside_one_segment(default_store4, a, b):
    """Two queries of the compare study whose time law swings joint torque across its range within one 14-24 ms
    segment; with 6 certificate instants a segment their peak ratios were 1.0025 and 1.0010."""
    arm = default_store4.grid.arm
    ans = default_store4.planner().query(a, b)
    assert ans.how["timing"] == "time-optimal along the path"
    check_answer(ans, arm, inverse(arm, np.array(a)), inverse(arm, np.array(b)))


def test_a_motion_too_long_to_check_is_not_certified_instead_of_allocating_its_instants():
    """The certificate's sampled bound gives up (u ≤ 0: not certified) rather than allocate instants for a motion
    that lasts for ever (a time law that crawls through a segment); the uniform timing's bound (no time spacing)
    is not capped, so a fine ``path_step`` still answers."""
    from r2opt.kernel_params import arm_params
    from store.adapt import _smallest_u, answer_table

    prm = answer_table(arm_params(r2opt.Arm()), np.zeros((0, 15)), 1.0, 0.05, 0.002)
    c = np.zeros((4, 1, 2))
    c[3, 0] = (0.1, 0.2)
    assert _smallest_u(np.array([0.0, 1e9]), c, prm, 2, 0.004, 1e-3) <= 0.0
    assert _smallest_u(np.array([0.0, 1.0]), c, prm, 2, 0.004, 1e-3) > 0.0
    assert _smallest_u(np.array([0.0, 1e9]), c, prm, 2, 0.004, 0.0) > 0.0


def test_queries_screen_every_pair_of_the_blocks_within_pi_and_refined_answers_count_one(store16):
    """A query screens every stored pair of the two 3 × 3 blocks whose representative configurations lie within π
    of the ends' q1 (counted here independently); a refined answer is made from one string, whether the
    refinement improved it or not."""
    grid = store16.grid
    arm = grid.arm
    pl = store16.planner()
    for A, B in (((0.45, 0.35), (-0.35, 0.5)), ((1.2, 0.4), (0.3, -1.1)), ((-1.0, -0.2), (1.4, 1.4))):
        qa, qb = inverse(arm, np.array(A)), inverse(arm, np.array(B))
        near = [
            (s, g)
            for s in neighbourhood(grid, grid.cell_of(np.array(A)))
            for g in neighbourhood(grid, grid.cell_of(np.array(B)))
            if abs(qa[0] - grid.config(s)[0]) <= np.pi and abs(qb[0] - grid.config(g)[0]) <= np.pi
        ]
        ans = pl.query(A, B)
        assert ans.how["candidates"] == len(near) and tuple(ans.how["seed"]) in near
        assert pl.refine(ans).how["candidates"] == 1
    fine = store16.planner(answer=AnswerSettings(path_step=1e-3)).query(A, B)
    check_answer(fine, arm, qa, qb)


@pytest.mark.parametrize("path_margin", [0.002, 0.01])
def test_the_path_screen_times_the_shortlisted_candidate_of_shortest_path_duration(store16, path_margin):
    """Under minimum time the answer is the candidate of shortest coarse path timing (at twice the path margin, as
    the full timing aims) among the ``shortlist`` best of the uniform screen: the selection is recomputed here from
    each candidate's compiled screens, ties to rounding. A shortlist no longer than ``timed`` leaves the uniform
    screen's choice; on random queries the path screen's answer is faster than the uniform
    screen's more than twice as often as it is slower."""
    from store import adapt as AD
    from store.path_timing import path_duration

    grid = store16.grid
    arm = grid.arm
    shortlisted = store16.planner(answer=AnswerSettings(shortlist=6, timed=1, path_margin=path_margin))
    uniform = store16.planner(answer=AnswerSettings(shortlist=0, timed=1, path_margin=path_margin))
    assert np.array_equal(
        store16.planner(answer=AnswerSettings(shortlist=1, timed=1, path_margin=path_margin))
        .query((0.45, 0.35), (-0.35, 0.5))
        ._out,
        uniform.query((0.45, 0.35), (-0.35, 0.5))._out,
    )
    A_ = shortlisted._A
    K = AD.knot_count(A_)
    t, c, Q, w = np.empty(K), np.empty((4, K - 1, 2)), np.empty((K, 2)), np.empty((K, 2))
    rng = np.random.default_rng(5)
    ratios, checked = [], 0
    for _ in range(80):
        A, B = rng.uniform(-1.3, 1.3, 2), rng.uniform(-1.3, 1.3, 2)
        if not (r2opt.reachable(arm, A) and r2opt.reachable(arm, B)) or grid.cell_of(A) == grid.cell_of(B):
            continue
        qa, qb = inverse(arm, A), inverse(arm, B)
        screened = []
        for s in neighbourhood(grid, grid.cell_of(A)):
            for g in neighbourhood(grid, grid.cell_of(B)):
                row = AD._row_of(shortlisted._I, s, g)
                if row < 0 or abs(qa[0] - grid.config(s)[0]) > np.pi or abs(qb[0] - grid.config(g)[0]) > np.pi:
                    continue
                AD._candidate_curve(A_, shortlisted._F, row, s, g, *qa, *qb, True, t, c, Q, w)
                screened.append((AD._screen_value(t, c, A_, True, AnswerSettings().margin), len(screened), s, g, row))
        shortlist = sorted(screened)[:6]  # ties keep the screening order, as the compiled ranking does
        durations = []  # a candidate without a coarse timing ranks by its uniform duration
        for v, _, s, g, row in shortlist:
            AD._candidate_curve(A_, shortlisted._F, row, s, g, *qa, *qb, True, t, c, Q, w)
            d = path_duration(t, c, A_, AD._SCREEN_SEGMENTS, 2 * path_margin)
            durations.append(v if d == np.inf else d)
        ans = shortlisted.query(A, B)
        # the chosen one has the shortest duration (to rounding: a cell's pairs with itself are all the straight line)
        chosen = [(s, g) for _, _, s, g, _ in shortlist].index(tuple(ans.how["seed"]))
        assert durations[chosen] <= min(durations) * (1 + 1e-12)
        check_answer(ans, arm, qa, qb)
        ratios.append(ans.duration / uniform.query(A, B).duration)
        checked += 1
    ratios = np.array(ratios)
    assert checked > 40 and np.sum(ratios < 1 - 1e-9) > 2 * np.sum(ratios > 1 + 1e-9)
