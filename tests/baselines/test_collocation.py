"""Collocation on the paper's continuous query A = (−1.00, −0.20) → B = (1.40, 1.40)."""

import pickle

import numpy as np
import pytest

import baselines.collocation as colloc
from baselines import Collocation, CollocationSettings, collocate, retime, straight_line
from r2opt import Arm, Trajectory, dense_figures, inverse, potential_energy

ARM = Arm()
A = np.array([-1.00, -0.20])
B = np.array([1.40, 1.40])


@pytest.fixture(scope="module")
def min_time():
    return collocate(A, B, "time")


@pytest.fixture(scope="module")
def min_energy():
    return collocate(A, B, "energy")


def test_min_time_converges_and_meets_the_limits_densely(min_time):
    r = min_time
    assert r.success and r.status == "Solve_Succeeded"
    assert r.trajectory is not None and r.iterations > 0
    f = r.figures
    assert f.T == pytest.approx(r.objective, rel=1e-12)
    assert 0.4 < f.T < 12.8
    assert f.peak_ratio1 <= 1.01 and f.peak_ratio2 <= 1.01
    # time-optimal: the limits are reached (bang-bang), not merely respected
    assert max(f.peak_ratio1, f.peak_ratio2) >= 0.999
    assert f.joint_range_ok
    # rest to rest, ends on the IK configurations
    tr = r.trajectory
    np.testing.assert_allclose(tr.start, inverse(ARM, A), atol=1e-8)
    np.testing.assert_allclose(tr.end, inverse(ARM, B), atol=1e-8)
    np.testing.assert_allclose(tr.qd([0.0, tr.duration]), 0.0, atol=1e-8)
    # the figures are the scorer's own on the result's interpolant
    assert dense_figures(tr, ARM) == f


def test_min_time_is_faster_than_the_retimed_straight_line(min_time):
    line = retime(straight_line(inverse(ARM, A), inverse(ARM, B)))
    assert line.success
    assert min_time.objective < line.objective


def test_toppra_along_the_collocation_path_agrees(min_time):
    """Two independent methods: TOPP-RA on the collocation's own path gives nearly its time."""
    rt = retime(min_time.trajectory)
    assert rt.success
    assert rt.objective == pytest.approx(min_time.objective, rel=0.02)
    assert rt.figures.peak_ratio <= 1.01


def test_min_energy_is_bounded_by_the_potential_rise_and_dense_agrees(min_energy, min_time):
    r = min_energy
    assert r.success
    qa, qb = inverse(ARM, A), inverse(ARM, B)
    rise = float(potential_energy(ARM, qb) - potential_energy(ARM, qa))
    assert rise > 0
    assert r.objective > rise
    assert r.figures.E_a > rise
    # node (Simpson) and dense energies within 2 %
    assert r.figures.E_a == pytest.approx(r.node_energy, rel=0.02)
    assert r.objective == pytest.approx(r.node_energy, rel=1e-5)  # slacks = |power| at the optimum
    assert r.figures.peak_ratio1 <= 1.01 and r.figures.peak_ratio2 <= 1.01
    # minimum energy costs less energy and more time than minimum time
    assert r.figures.E_a < min_time.figures.E_a
    assert r.figures.T > min_time.figures.T


def test_warm_start_from_any_trajectory_reaches_the_same_optimum(min_time):
    qa, qb = inverse(ARM, A), inverse(ARM, B)
    # a GA-like answer: the clamped spline through 9 configurations of the optimum, 10 % slower
    x, qs, qg = min_time.trajectory.string(7)
    ga_like = Trajectory.from_samples(np.arange(9) * x[0] * 1.1, np.vstack([qs, x[1:].reshape(7, 2), qg]))
    warm = collocate(A, B, "time", warm_start=ga_like)
    assert warm.success and warm.warm
    assert warm.objective == pytest.approx(min_time.objective, rel=1e-6)
    line = retime(straight_line(qa, qb)).trajectory
    warm2 = collocate(A, B, "time", warm_start=line)
    assert warm2.success and warm2.objective == pytest.approx(min_time.objective, rel=1e-6)


def test_nlp_is_built_once_per_arm_criterion_settings(min_time):
    key = (ARM, "time", CollocationSettings())
    solver = colloc._CACHE[key]
    collocate(A, B, "time")
    assert colloc._CACHE[key] is solver
    assert CollocationSettings() == CollocationSettings(ipopt={})
    assert hash(CollocationSettings(ipopt={"max_iter": 10})) == hash(CollocationSettings(ipopt={"max_iter": 10}))


def test_results_pickle(min_time):
    back = pickle.loads(pickle.dumps(min_time))
    assert back.objective == min_time.objective
    np.testing.assert_array_equal(back.trajectory.poly.c, min_time.trajectory.poly.c)


def test_infeasible_time_bound_is_a_status_not_an_exception():
    # the fastest motion A→B takes about 1.1 s: T ≤ 0.5 s cannot meet the torque limits
    c = Collocation(ARM, "time", CollocationSettings(T_max=0.5, ipopt={"max_iter": 200}))
    r = c.solve(inverse(ARM, A), inverse(ARM, B))
    assert not r.success
    assert r.status != "Solve_Succeeded" and isinstance(r.status, str)
    assert r.iterations > 0


def test_iteration_limit_is_a_status():
    c = Collocation(ARM, "time", CollocationSettings(ipopt={"max_iter": 3}))
    r = c.solve(inverse(ARM, A), inverse(ARM, B))
    assert not r.success and r.status == "Maximum_Iterations_Exceeded"
    assert r.iterations == 3


def test_bad_input():
    with pytest.raises(ValueError, match="out of reach"):
        collocate(A, np.array([2.5, 0.0]))
    with pytest.raises(ValueError, match="not finite"):
        collocate(np.array([np.nan, 0.0]), B)
    with pytest.raises(ValueError, match="criterion"):
        collocate(A, B, "jerk")
    with pytest.raises(ValueError, match="joint range"):
        collocate(np.array([4.0, 0.0]), np.zeros(2), configurations=True)
    with pytest.raises(ValueError, match="shape"):
        collocate(np.zeros(3), np.zeros(2), configurations=True)
    with pytest.raises(ValueError, match="intervals"):
        CollocationSettings(intervals=1)
    with pytest.raises(ValueError, match="T_min"):
        CollocationSettings(T_min=2.0, T_max=1.0)
    with pytest.raises(ValueError, match="IPOPT option"):
        CollocationSettings(ipopt={"tol": [1e-3]})
    with pytest.raises(ValueError, match="warm_start"):
        collocate(A, B, warm_start=np.zeros((5, 2)))


def test_multistart_keeps_the_best_local_optimum(min_energy):
    best = collocate(A, B, "energy", multistart=(1.0, 2.0, 4.0, 8.0))
    assert best.success and best.starts == 4
    # the single cold start (T_guess = 2 s) is one of the four: the others must find a strictly lower
    # local optimum on this query (docs/baselines.md: 9.68 J against 10.09 J)
    assert best.objective < 0.99 * min_energy.objective
    assert best.figures.E_a == pytest.approx(best.node_energy, rel=0.02)
    with pytest.raises(ValueError, match="T_guess"):
        Collocation(ARM, "time").solve(inverse(ARM, A), inverse(ARM, B), T_guess=-1.0)
