"""The verified collocation solve: dense re-check, refinement by tightened bounds, the re-solve limit, energy quadrature."""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from baselines import Collocation, CollocationSettings, NLPLayout, VerifySettings, interval_peaks
from baselines import transcription as tr
from baselines.verify import RESOLVE_LIMIT_STATUS
from r2opt import Arm, dense_figures, inverse, inverse_dynamics

ARM = Arm()
# a pair on which the default transcription's time optimum breaks τ limits between check points (1.6 %)
Q_START = np.array([1.1560187742271595, 0.7261457798795])
Q_GOAL = np.array([-2.3598605211552384, 1.2818571344971441])
SMALL = CollocationSettings(intervals=12, torque_points=2)


@pytest.fixture(scope="module")
def default_time():
    return Collocation(ARM, "time", CollocationSettings())


@pytest.fixture(scope="module")
def small_time():
    return Collocation(ARM, "time", SMALL)


def test_the_unverified_answer_breaks_the_limits_and_the_verified_one_does_not(default_time):
    raw = default_time.solve(Q_START, Q_GOAL, verify=False)
    assert raw.success and raw.verified is None and raw.checks == ()
    assert raw.figures.peak_ratio > 1.01  # between the check points
    assert raw.node_peak_ratio <= 1 + 1e-6  # while the check points meet the limit
    v = default_time.solve(Q_START, Q_GOAL)
    assert v.success and v.verified and v.status == "Solve_Succeeded"
    assert v.figures.feasible and v.figures.peak_ratio <= 1 + 1e-3
    assert len(v.checks) >= 2 and not v.checks[0].passed and v.checks[-1].passed
    assert v.checks[0].peak_ratio == pytest.approx(raw.figures.peak_ratio, rel=1e-9)
    assert v.checks[0].tightened > 0 and v.checks[-1].tightened == 0
    assert v.iterations > raw.iterations and v.verify_time > 0
    assert v.solver.endswith("+verify")
    # tightening costs a little time, never gains any: T within 0.5 % above the unverified optimum
    assert raw.objective <= v.objective <= raw.objective * 1.005
    # the verified answer still goes where it was asked, at rest
    np.testing.assert_allclose(v.trajectory.start, Q_START, atol=1e-8)
    np.testing.assert_allclose(v.trajectory.end, Q_GOAL, atol=1e-8)
    np.testing.assert_allclose(v.trajectory.qd([0.0, v.trajectory.duration]), 0.0, atol=1e-8)


def test_the_resolve_limit_is_reported_never_hidden(small_time):
    r = small_time.solve(Q_START, Q_GOAL, verify=False)
    assert r.figures.peak_ratio > 1.001  # a coarse transcription: the dense check fails
    c = Collocation(
        ARM, "time", CollocationSettings(intervals=12, torque_points=2, verify_settings=VerifySettings(resolves=0))
    )
    v = c.solve(Q_START, Q_GOAL)
    assert v.status == RESOLVE_LIMIT_STATUS and not v.success and v.verified is False
    assert v.converged_status == "Solve_Succeeded"
    assert len(v.checks) == 1 and not v.checks[0].passed
    assert v.objective == pytest.approx(r.objective, rel=1e-12)


@settings(max_examples=6, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(st.floats(-2.5, 2.5), st.floats(0.3, 2.6), st.floats(-2.5, 2.5), st.floats(0.3, 2.6))
def test_a_verified_answer_passes_the_dense_check(small_time, a1, a2, b1, b2):
    qs, qg = np.array([a1, a2]), np.array([b1, b2])
    v = small_time.solve(qs, qg)
    if v.verified:
        assert v.success and v.figures.feasible
        assert v.figures.peak_ratio <= 1 + 1e-3 and v.figures.joint_range_ok
        assert v.checks[-1].passed
    else:
        assert not v.success and v.status in (RESOLVE_LIMIT_STATUS, v.converged_status)


def test_verify_off_is_the_plain_solve(small_time):
    a = small_time.solve(Q_START, Q_GOAL, verify=False)
    b = Collocation(ARM, "time", CollocationSettings(intervals=12, torque_points=2, verify=False)).solve(
        Q_START, Q_GOAL
    )
    assert a.objective == b.objective and a.iterations == b.iterations and b.verified is None


def test_interval_peaks_agree_with_the_dense_figures(default_time):
    r = default_time.solve(Q_START, Q_GOAL, verify=False)
    pk = interval_peaks(r.trajectory, ARM)
    f = dense_figures(r.trajectory, ARM)
    assert pk.ratio.shape == (40, 2) and pk.angle.shape == (40, 2)
    assert pk.ratio[:, 0].max() == f.peak_ratio1 and pk.ratio[:, 1].max() == f.peak_ratio2
    assert pk.energy == pytest.approx(f.E_a, rel=1e-12)
    # the interval of the peak holds the instant of the peak
    k = int(np.argmax(pk.ratio[:, 0]))
    knots = r.trajectory.knots
    assert knots[k] - 1e-12 <= f.t_peak1 <= knots[k + 1] + 1e-12


def test_minimum_energy_dense_energy_agrees_with_its_quadrature():
    c = Collocation(ARM, "energy", CollocationSettings())
    qa, qb = inverse(ARM, np.array([-1.0, -0.2])), inverse(ARM, np.array([1.4, 1.4]))
    v = c.solve(qa, qb)
    assert v.success and v.verified and v.figures.feasible
    gap = abs(v.figures.E_a - v.node_energy) / v.figures.E_a
    assert gap <= 5e-3
    assert v.checks[-1].quadrature_gap == pytest.approx(gap, rel=1e-6)
    # and the quadrature is the NLP's own objective
    assert v.objective == pytest.approx(v.node_energy, rel=1e-6)


def test_the_layout_names_the_rows_the_nlp_builds(small_time):
    """Torque rows read through NLPLayout equal τ/τmax computed independently at their instants."""
    lay = small_time.layout
    assert isinstance(lay, NLPLayout) and lay.intervals == 12 and lay.torque_points == 2
    rng = np.random.default_rng(0)
    n = lay.intervals
    T = 1.7
    q, qd, qdd = rng.uniform(-1, 1, (3, n + 1, 2))
    x = lay.pack_state(T, q, qd, qdd)
    T2, q2, qd2, qdd2 = lay.unpack(x)
    assert T2 == T and np.array_equal(q2, q) and np.array_equal(qd2, qd) and np.array_equal(qdd2, qdd)
    p = np.concatenate([q[0], q[-1]])
    g = small_time.constraint_values(x, p)
    assert g.shape == (lay.constraints,)
    h = T / n
    tau_max = np.asarray(ARM.tau_max)
    for k in (0, 5, n - 1):
        for i in (0, 1):
            rows = lay.torque_rows(k, i)
            expect = []
            for sigma in tr.check_fractions(lay.torque_points):
                qs, qds, qdds = tr.interval_point(q[k], qd[k], qdd[k], qdd[k + 1], h, float(sigma))
                expect.append(inverse_dynamics(ARM, qs, qds, qdds)[i] / tau_max[i])
            if k == n - 1:
                expect.append(inverse_dynamics(ARM, q[n], qd[n], qdd[n])[i] / tau_max[i])
            np.testing.assert_allclose(g[rows], expect, rtol=1e-12, atol=1e-12)
    # the end-configuration rows and the index helpers
    np.testing.assert_allclose(g[4 * n : 4 * n + 4], 0.0, atol=1e-15)
    assert x[lay.q_index(3, 1)] == q[3, 1] and x[lay.qd_index(n, 0)] == qd[n, 0]


def test_verify_settings_are_checked():
    with pytest.raises(ValueError, match="resolves"):
        VerifySettings(resolves=-1)
    with pytest.raises(ValueError, match="tol"):
        VerifySettings(tol=math.nan)
    with pytest.raises(ValueError, match="verify"):
        CollocationSettings(verify=1)
