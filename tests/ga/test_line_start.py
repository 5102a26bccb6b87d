"""The joint line as a second start of the polish (``GASettings.line_start``, r2opt's default)."""

import numpy as np
import pytest

import r2opt
from ga import LINE_DTS, GASettings, line_starts, solve, solve_many

ARM = r2opt.Arm()
QS = np.array([[2.80, 1.32], [0.59, 1.32], [1.15, 2.42], [-1.99, 2.42]])
QG = np.array([[0.79, 0.00], [-1.99, 2.42], [2.72, 2.42], [1.15, 2.42]])
SMALL = dict(population=24, generations=10)


def test_line_starts_lie_on_the_joint_line_at_the_best_grid_dt():
    s = GASettings.default()
    spec = s.spec("time")
    X = line_starts(QS, QG, s, ARM, spec)
    assert X.shape == (4, 15)
    lo, hi = s.dt_bounds
    grid = np.geomspace(lo, hi, LINE_DTS)
    np.testing.assert_allclose(grid, lo * (hi / lo) ** (np.arange(LINE_DTS) / (LINE_DTS - 1)), rtol=1e-15)
    for p in range(4):
        q = X[p, 1:].reshape(7, 2)
        np.testing.assert_allclose(q, QS[p] + np.arange(1, 8)[:, None] / 8 * (QG[p] - QS[p]), rtol=0, atol=1e-15)
        cand = np.column_stack([grid, np.repeat(X[p, 1:][None], LINE_DTS, 0)])
        f = np.ravel(r2opt.evaluate_strings(cand, QS[p], QG[p], ARM, spec).f)
        assert X[p, 0] == grid[np.argmin(f)]  # the lowest f of the grid, the first one on ties
    np.testing.assert_array_equal(line_starts(QS, QG, s, ARM, spec), X)  # no random stream: the same every call
    np.testing.assert_array_equal(line_starts(QS[2:3], QG[2:3], s, ARM, spec), X[2:3])  # per problem, any batch
    assert line_starts(QS[:0], QG[:0], s, ARM, spec).shape == (0, 15)


def test_joint_line_is_the_one_rule_of_the_line_and_of_the_multistart():
    from ga.lines import joint_line
    from ga.polish import multistart_strings

    q = joint_line(QS, QG, 7)
    assert q.shape == (4, 14)
    np.testing.assert_array_equal(joint_line(QS[1], QG[1], 7), q[1])
    starts = multistart_strings(np.random.default_rng(0), 0, QS[1], QG[1], n_lines=3)
    np.testing.assert_array_equal(starts[:, 1:], np.repeat(q[1][None], 3, 0))


@pytest.mark.parametrize("criterion", ["time", "energy"])
def test_the_answer_is_the_better_polish_and_never_worse_than_without(criterion):
    seeds = [5, 6, 7, 8]
    # without the feasibility pass, which re-polishes the chosen answer (tests/ga/test_tighten.py)
    with_line = solve_many(QS, QG, criterion, GASettings.default(tighten_rounds=0, **SMALL), seeds, ARM)
    without = solve_many(QS, QG, criterion, GASettings.default(line_start=False, tighten_rounds=0, **SMALL), seeds, ARM)
    # the GA itself is untouched: same strings before the polish, same polish of them
    np.testing.assert_array_equal(with_line.breakdown_before_polish.f, without.breakdown_before_polish.f)
    assert np.all(with_line.breakdown.f <= without.breakdown.f)
    spec = GASettings.default().spec(criterion)
    for r, r0 in zip(with_line, without):
        np.testing.assert_array_equal(r.polish.x, r0.polish.x)
        assert r.line_polish is not None and r0.line_polish is None and not r0.from_line
        f_line = float(np.ravel(r2opt.evaluate_strings(r.line_polish.x[None], r.q_start, r.q_goal, ARM, spec).f)[0])
        if r.from_line:
            np.testing.assert_array_equal(r.x, r.line_polish.x)
            assert r.f == f_line < r0.f
        else:
            np.testing.assert_array_equal(r.x, r0.x)
            assert f_line >= r0.f
    assert with_line.from_line.any()


@pytest.mark.parametrize("criterion", ["time", "energy"])  # energy: the GA's answer is kept on 3 of the 4
def test_solve_equals_solve_many_with_the_line_start(criterion):
    batch = solve_many(QS, QG, criterion, GASettings.default(**SMALL), [1, 2, 3, 4], ARM)
    for p in range(4):
        r = solve(QS[p], QG[p], criterion, GASettings.default(**SMALL), seed=p + 1, arm=ARM, configurations=True)
        np.testing.assert_array_equal(r.x, batch.x[p])
        assert r.from_line == bool(batch.from_line[p])
    if criterion == "energy":
        assert not batch.from_line.all()


def test_the_default_ga_comes_close_to_the_collocation_minimum_time_on_the_paper_query():
    """Measured: T = 1.208 s against the collocation's 1.108 s (+9 %), dense-feasible; without the line start 2.29 s
    (+107 %); without the feasibility pass 1.196 s, breaking joint 2's limit by 1.5 % between the samples."""
    from baselines import collocate

    r = solve((-1.0, -0.2), (1.4, 1.4), "time", GASettings.default(), seed=0, arm=ARM)
    best = collocate((-1.0, -0.2), (1.4, 1.4), "time").objective
    assert r.from_line
    assert r.breakdown.T == pytest.approx(1.20816137, rel=1e-6)
    assert r.breakdown.T <= 1.10 * best
    # f_ot samples 3 points an interval: between them the polished answer breaks joint 2's limit by 1.47 %; the
    # feasibility pass re-polished it on tightened limits, and it passes the 1 ms check
    assert r.tightened
    assert r2opt.dense_figures(r.trajectory, ARM).peak_ratio <= 1.0
    loose = solve((-1.0, -0.2), (1.4, 1.4), "time", GASettings.default(tighten_rounds=0), seed=0, arm=ARM)
    assert loose.breakdown.T == pytest.approx(1.19594418, rel=1e-6)
    assert r2opt.dense_figures(loose.trajectory, ARM).peak_ratio == pytest.approx(1.0147, abs=1e-4)


def test_line_start_settings():
    assert GASettings.default().line_start is True
    assert GASettings.default(polish=False).line_start is False
    assert GASettings().line_start is False and GASettings.paper().line_start is False
    with pytest.raises(ValueError, match="line_start"):
        GASettings(line_start=1)
    # without the polish it does nothing
    a = solve(QS[0], QG[0], "time", GASettings(polish=False, line_start=True, **SMALL), seed=3, configurations=True)
    b = solve(QS[0], QG[0], "time", GASettings(polish=False, **SMALL), seed=3, configurations=True)
    np.testing.assert_array_equal(a.x, b.x)
    assert a.line_polish is None and not a.from_line
