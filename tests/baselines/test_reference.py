"""The reference optimum: a verified multistart, polished on a finer transcription."""

import math

import numpy as np
import pytest

from baselines import CollocationSettings, ReferenceSettings, detour_start, reference
from baselines.reference import WIDE_STARTS
from r2opt import Arm, Trajectory, inverse

ARM = Arm()
A = np.array([-1.00, -0.20])
B = np.array([1.40, 1.40])
SMALL = ReferenceSettings(
    coarse=CollocationSettings(intervals=16, torque_points=3),
    fine=CollocationSettings(intervals=24, torque_points=3),
    T_guesses=(1.0, 3.0),
    detours=((0.0, 1.0), (-1.0, 0.0)),
)


@pytest.fixture(scope="module")
def small_ref():
    return reference(A, B, "time", settings=SMALL)


def test_the_reference_is_the_best_verified_start_polished(small_ref):
    r = small_ref
    assert r.success and r.result.verified and r.result.figures.feasible
    names = [s.name for s in r.starts]
    assert names == ["line-1", "line-3", "detour-+0,+1", "detour--1,+0"]
    ok = [s.objective for s in r.starts if s.success]
    assert ok and r.best_start in names
    assert r.coarse_objective == min(ok)
    if r.refined:  # the fine NLP's answer, never worse than the best coarse one
        assert r.objective <= r.coarse_objective
    assert r.result.starts == 4 and r.total_time >= sum(s.solve_time for s in r.starts)
    qa, qb = inverse(ARM, A), inverse(ARM, B)
    np.testing.assert_allclose(r.trajectory.start, qa, atol=1e-8)
    np.testing.assert_allclose(r.trajectory.end, qb, atol=1e-8)
    rows = r.start_table()
    assert sum(row["best"] for row in rows) == 1


def test_a_warm_start_joins_the_multistart_and_configurations_work(small_ref):
    qa, qb = inverse(ARM, A), inverse(ARM, B)
    r = reference(qa, qb, "time", settings=SMALL, warm_starts=(small_ref.trajectory,), configurations=True)
    assert [s.name for s in r.starts][-1] == "warm-0"
    assert r.success
    # the previous reference as a start: the result is at least as good as that start's coarse solve
    assert r.coarse_objective <= min(s.objective for s in r.starts if s.success)
    assert r.objective == pytest.approx(small_ref.objective, rel=5e-3)


def test_bad_input_is_a_value_error():
    with pytest.raises(ValueError, match="out of reach"):
        reference((3.0, 0.0), B, "time", settings=SMALL)
    with pytest.raises(ValueError, match="not finite"):
        reference((math.nan, 0.0), B, "time", settings=SMALL)
    with pytest.raises(ValueError, match="criterion"):
        reference(A, B, "speed", settings=SMALL)
    with pytest.raises(ValueError, match="Trajectory"):
        reference(A, B, "time", settings=SMALL, warm_starts=("fast",))
    with pytest.raises(ValueError, match="joint range"):
        reference((4.0, 0.0), (0.0, 0.0), "time", settings=SMALL, configurations=True)
    with pytest.raises(ValueError, match="verify"):
        ReferenceSettings(coarse=CollocationSettings(verify=False))
    with pytest.raises(ValueError, match="T_guesses"):
        ReferenceSettings(T_guesses=(0.0,))


def test_detour_start_goes_through_its_midpoint_at_rest():
    qs, qg = np.array([-0.5, 1.0]), np.array([1.0, 0.5])
    d = detour_start(qs, qg, (0.0, 1.0), T=2.0)
    assert isinstance(d, Trajectory) and d.duration == pytest.approx(2.0)
    np.testing.assert_allclose(d.start, qs, atol=1e-12)
    np.testing.assert_allclose(d.end, qg, atol=1e-12)
    np.testing.assert_allclose(d.qd([0.0, 2.0]), 0.0, atol=1e-12)
    np.testing.assert_allclose(d.q(1.0), 0.5 * (qs + qg) + [0.0, 1.0], atol=1e-9)  # s(½) = ½
    # clipped inside the joint range
    far = detour_start(np.array([3.0, 0.0]), np.array([3.0, 0.5]), (1.0, 0.0), T=1.0)
    assert np.all(np.abs(far.q(np.linspace(0, 1, 101))) <= math.pi)


def test_the_wide_multistart_has_at_least_24_starts():
    T, d = WIDE_STARTS
    assert len(T) + len(d) >= 24
    w = ReferenceSettings.wide()
    assert w.T_guesses == T and w.detours == d


@pytest.mark.slow
def test_paper_query_reference_is_within_two_tenths_of_a_percent_of_the_continuous_optimum():
    """Finer transcriptions and multiple shooting agree on 1.101–1.102 s for A → B (docs/baselines.md)."""
    r = reference(A, B, "time")
    assert r.success and r.refined
    assert 1.1005 <= r.objective <= 1.102 * 1.002
    assert r.result.figures.feasible
