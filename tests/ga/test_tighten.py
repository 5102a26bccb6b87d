"""The feasibility pass (``ga.polish.tighten``, ``GASettings.tighten_rounds``): answers that pass the 1 ms check."""

import numpy as np
import pytest

import r2opt
from ga import TIGHTEN_ROUNDS, GASettings, solve_many
from ga.polish import BarrierPolisher, Polisher, get_polisher, polisher_settings, tighten
from r2opt.dense_fast import string_peaks
from r2opt.kernel_params import arm_params

ARM = r2opt.Arm()
# representative configurations of a 16-cell grid's pairs: polished minimum-time answers there break a limit
# between the dense term's samples, two of them leave the joint range (q1 near ±π)
QS = np.array([[2.80, 1.32], [0.59, 1.32], [1.15, 2.42], [-1.99, 2.42], [2.35, 0.76], [-2.60, 1.60]])
QG = np.array([[0.79, 0.00], [-1.99, 2.42], [2.72, 2.42], [1.15, 2.42], [-2.90, 0.45], [2.95, 0.90]])
SMALL = dict(population=30, generations=20)


def _polisher(criterion="time"):
    s = GASettings.default()
    return get_polisher(ARM, s.spec(criterion), dt_bounds=s.dt_bounds, settings=polisher_settings("barrier"))


@pytest.fixture(scope="module")
def polished():
    """Default-GA answers (small GA, polished from both starts, no pass) of the six problems."""
    return solve_many(QS, QG, "time", GASettings.default(tighten_rounds=0, **SMALL), list(range(6)), ARM).x


def _dense(x, qs, qg):
    return r2opt.dense_figures(r2opt.string_trajectory(x, qs, qg), ARM)


def test_string_peaks_are_the_dense_figures_interval_by_interval(polished):
    prm = arm_params(ARM)
    for x, qs, qg in zip(polished, QS, QG):
        pk = string_peaks(x, qs, qg, prm, 1e-3)
        assert pk.shape == (8, 4)
        f = _dense(x, qs, qg)
        assert pk[:, 0].max() == pytest.approx(f.peak_ratio1, rel=1e-12)
        assert pk[:, 1].max() == pytest.approx(f.peak_ratio2, rel=1e-12)
        traj = r2opt.string_trajectory(x, qs, qg)
        t = np.union1d(traj.grid(1e-3), traj.poly.x)
        q = traj.q(t)
        np.testing.assert_allclose(pk[:, 2:].max(axis=0), np.abs(q).max(axis=0), rtol=1e-12)
        # interval j's row sees only its own points: its peak is that of the samples inside [t_j, t_{j+1}]
        j = int(np.argmax(pk[:, 1]))
        inside = (t >= j * x[0] - 1e-12) & (t <= (j + 1) * x[0] + 1e-12)
        tau = r2opt.inverse_dynamics(ARM, traj.q(t[inside]), traj.qd(t[inside]), traj.qdd(t[inside]))
        assert pk[j, 1] == pytest.approx(np.abs(tau[:, 1]).max() / ARM.tau2_max, rel=1e-9)


def test_the_pass_makes_answers_dense_feasible_and_leaves_the_rest_alone(polished):
    before = [_dense(x, a, b) for x, a, b in zip(polished, QS, QG)]
    assert sum(not f.feasible for f in before) >= 4  # the polished answers break the limits between samples
    res = tighten(_polisher(), polished, QS, QG, TIGHTEN_ROUNDS)
    assert res.x.shape == polished.shape and res.passed.shape == (6,)
    assert res.passed.sum() >= 5
    for i in range(6):
        f = _dense(res.x[i], QS[i], QG[i])
        if res.passed[i]:  # the independent numpy check agrees: within the limits and the joint range
            assert f.feasible and f.joint_range_ok
            assert max(f.peak_ratio1, f.peak_ratio2) <= 1.0 + 1e-9
        if not res.changed[i]:
            np.testing.assert_array_equal(res.x[i], polished[i])  # what does not pass keeps its string
        passed_as_given = bool((string_peaks(polished[i], QS[i], QG[i], arm_params(ARM), 1e-3)[:, :2] <= 1.0).all()
                               and before[i].joint_range_ok)  # fmt: skip
        assert res.changed[i] == (res.passed[i] and not passed_as_given)  # only what failed is re-polished
        assert res.passed[i] or not res.changed[i]
    lo, hi = _polisher().box
    assert ((res.x >= lo) & (res.x <= hi)).all()


def test_the_pass_costs_little_time_and_zero_rounds_change_nothing(polished):
    res = tighten(_polisher(), polished, QS, QG, TIGHTEN_ROUNDS)
    T0, T1 = polished[:, 0], res.x[:, 0]
    assert np.all(T1[res.changed] / T0[res.changed] < 1.05)  # the re-polished motions last about as long
    none = tighten(_polisher(), polished, QS, QG, 0)
    np.testing.assert_array_equal(none.x, polished)
    assert not none.changed.any() and (none.rounds == 0).all()


def test_the_pass_is_deterministic_batched_or_one_by_one(polished):
    pol = _polisher()
    a = tighten(pol, polished, QS, QG, TIGHTEN_ROUNDS)
    b = tighten(pol, polished, QS, QG, TIGHTEN_ROUNDS)
    np.testing.assert_array_equal(a.x, b.x)
    for i in range(6):
        one = tighten(pol, polished[i], QS[i], QG[i], TIGHTEN_ROUNDS)
        np.testing.assert_array_equal(one.x[0], a.x[i])
        assert one.rounds[0] == a.rounds[i]


def test_a_ga_with_the_pass_answers_feasible_motions_and_says_which_it_changed():
    seeds = [3, 4, 5, 6]
    on = solve_many(QS[:4], QG[:4], "time", GASettings.default(**SMALL), seeds, ARM)
    off = solve_many(QS[:4], QG[:4], "time", GASettings.default(tighten_rounds=0, **SMALL), seeds, ARM)
    assert on.tightened.shape == (4,) and on.tightened.any()
    np.testing.assert_array_equal(on.x[~on.tightened], off.x[~on.tightened])
    for i in np.flatnonzero(on.tightened):
        assert _dense(on.x[i], QS[i], QG[i]).feasible
        f_off = _dense(off.x[i], QS[i], QG[i])  # the pass re-polished it: it broke a limit (or the range) at 1 ms
        assert max(f_off.peak_ratio1, f_off.peak_ratio2) > 1.0 or not f_off.joint_range_ok
        assert on[i].tightened and on.f[i] == pytest.approx(r2opt.evaluate_strings(on.x[i], QS[i], QG[i], ARM,
                                                                                  on.settings.spec("time")).f)  # fmt: skip
    one = solve_many(QS[:1], QG[:1], "time", GASettings.default(**SMALL), seeds[:1], ARM)
    np.testing.assert_array_equal(one.x[0], on.x[0])


def test_energy_answers_pass_too():
    """Under minimum energy too: some answers need the pass (the two near q1 = ±π here), and every answer passes."""
    s = GASettings.default(**SMALL)
    b = solve_many(QS, QG, "energy", s, [1, 2, 3, 4, 5, 6], ARM)
    assert b.tightened.any()
    for i in range(6):
        assert _dense(b.x[i], QS[i], QG[i]).feasible


def test_bad_settings_and_arguments_are_clear_errors(polished):
    with pytest.raises(ValueError, match="tighten_rounds must be an integer >= 0"):
        GASettings.default(tighten_rounds=-1)
    with pytest.raises(ValueError, match="tighten_rounds must be an integer >= 0"):
        GASettings.default(tighten_rounds=1.5)
    with pytest.raises(ValueError, match="needs polisher='barrier'"):
        GASettings.default(polisher="ipopt", tighten_rounds=2)
    assert GASettings.default(polisher="ipopt").tighten_rounds == 0
    with pytest.raises(ValueError, match="needs torque_term='dense'"):
        GASettings.default(torque_term="paper", tighten_rounds=2)
    assert GASettings.default(torque_term="paper").tighten_rounds == 0
    assert (
        GASettings.default().tighten_rounds == TIGHTEN_ROUNDS and GASettings.default(polish=False).tighten_rounds == 0
    )
    assert GASettings().tighten_rounds == 0 and GASettings.paper().tighten_rounds == 0
    pol = _polisher()
    with pytest.raises(ValueError, match="rounds must be an integer >= 0"):
        tighten(pol, polished, QS, QG, -1)
    with pytest.raises(ValueError, match="needs the barrier polisher"):
        tighten(Polisher(ARM, GASettings.default().spec("time")), polished, QS, QG, 1)
    paper = BarrierPolisher(ARM, r2opt.FitnessSpec(torque_term="paper"))
    with pytest.raises(ValueError, match="torque_term must be 'dense'"):
        tighten(paper, polished, QS, QG, 1)
    with pytest.raises(ValueError, match=r"torque_limits must have shape \(33, 2\)"):
        pol.solve_within(polished[0], QS[0], QG[0], np.ones((9, 2)), pol.box)
