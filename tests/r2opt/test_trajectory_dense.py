import numpy as np
import pytest

import r2opt
from r2opt import Arm, Trajectory

ARM = Arm()


def test_from_samples_is_clamped_and_interpolates():
    t = np.array([0.0, 0.4, 1.0, 1.5])
    q = np.array([[0.0, 1.0], [0.3, 0.8], [0.9, 0.1], [1.0, 0.0]])
    tr = Trajectory.from_samples(t, q)
    np.testing.assert_allclose(tr.q(t), q, atol=1e-14)
    np.testing.assert_allclose(tr.qd([0.0, 1.5]), 0.0, atol=1e-13)
    assert tr.duration == 1.5


def test_constant_acceleration_interpolant():
    t = np.array([0.0, 1.0, 2.0])
    qd = np.array([[0.0, 0.0], [1.0, -2.0], [0.0, 0.0]])
    q = np.array([[0.0, 0.0], [0.5, -1.0], [1.0, -2.0]])
    tr = Trajectory.from_constant_acceleration(t, q, qd)
    np.testing.assert_allclose(tr.q(t), q, atol=1e-14)
    np.testing.assert_allclose(tr.qdd([0.5, 1.5]), [[1.0, -2.0], [-1.0, 2.0]], atol=1e-14)


def test_time_scaling_is_exact():
    tr = Trajectory.from_samples(np.linspace(0, 1, 5), np.random.default_rng(0).normal(size=(5, 2)))
    k = 2.5
    sl = tr.time_scaled(k)
    t = np.linspace(0, 1, 11)
    assert sl.duration == pytest.approx(k)
    np.testing.assert_allclose(sl.q(k * t), tr.q(t), atol=1e-12)
    np.testing.assert_allclose(sl.qd(k * t), tr.qd(t) / k, atol=1e-12)
    np.testing.assert_allclose(sl.qdd(k * t), tr.qdd(t) / k**2, atol=1e-12)
    with pytest.raises(ValueError):
        tr.time_scaled(0.0)


def test_bad_samples():
    with pytest.raises(ValueError, match="NaN"):
        Trajectory.from_samples([0.0, 1.0], [[0.0, np.nan], [1.0, 1.0]])
    with pytest.raises(ValueError, match="increasing"):
        Trajectory.from_samples([0.0, 0.0], [[0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="shape"):
        Trajectory.from_samples([0.0, 1.0], [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]])


def test_string_round_trip():
    x = np.concatenate([[0.2], np.linspace(0.1, 0.7, 14)])
    qs, qg = np.array([0.0, 0.0]), np.array([1.0, 1.0])
    tr = r2opt.string_trajectory(x, qs, qg)
    x2, qs2, qg2 = tr.string(7)
    np.testing.assert_allclose(x2, x, atol=1e-12)
    np.testing.assert_allclose(qs2, qs, atol=1e-14)
    np.testing.assert_allclose(qg2, qg, atol=1e-14)


def test_holding_still_costs_no_energy_and_feels_gravity():
    q = np.array([0.0, 0.0])  # stretched horizontally: the largest gravity torques
    fig = r2opt.dense_figures(Trajectory.hold(q, 2.0), ARM)
    g = r2opt.gravity(ARM, q)
    assert fig.E_a == 0.0
    assert fig.peak_ratio1 == pytest.approx(abs(g[0]) / 16.0)
    assert fig.peak_ratio2 == pytest.approx(abs(g[1]) / 5.0)
    assert fig.feasible  # 14.7 Nm ≤ 16, 4.9 ≤ 5: gravity alone stays within the limits
    assert fig.excess_integral == 0.0


def test_dense_energy_matches_work_for_a_rise_against_gravity():
    """Lifting the arm slowly from hanging down to straight up costs ≈ the potential rise."""
    q0, q1 = np.array([-np.pi / 2, 0.0]), np.array([np.pi / 2, 0.0])
    tr = Trajectory.from_samples(np.linspace(0, 20.0, 41), np.linspace(q0, q1, 41))
    fig = r2opt.dense_figures(tr, ARM, dt=1e-3)
    rise = r2opt.potential_energy(ARM, q1) - r2opt.potential_energy(ARM, q0)
    assert fig.E_a >= rise * (1 - 1e-6)
    assert fig.E_a == pytest.approx(rise, rel=0.02)


def test_dense_check_catches_violations_between_samples():
    x = np.concatenate(
        [[0.12], np.linspace(r2opt.inverse(ARM, [-1, -0.2]), r2opt.inverse(ARM, [1.4, 1.4]), 9)[1:-1].ravel()]
    )
    tr = r2opt.string_trajectory(x, r2opt.inverse(ARM, [-1, -0.2]), r2opt.inverse(ARM, [1.4, 1.4]))
    fig = r2opt.dense_figures(tr, ARM)
    assert not fig.feasible and fig.excess_max > 0 and fig.peak_ratio > 1
    assert fig.as_dict()["feasible"] is False


def test_energy_error_criteria():
    q0, q1 = np.array([-1.0, 0.5]), np.array([1.0, 0.2])
    a = Trajectory.from_samples(np.linspace(0, 2, 9), np.linspace(q0, q1, 9))
    zero = r2opt.energy_error_criteria(a, a, ARM)
    assert all(v == pytest.approx(0.0, abs=1e-12) for v in zero.values())
    b = a.time_scaled(1.5)
    e = r2opt.energy_error_criteria(b, a, ARM)
    assert set(e) == {"QEIC", "TQEIC", "AIEC", "TAIEC"}
    assert all(v > 0 for v in e.values())
    # e(t) is held at its final value past the shorter motion: AIEC ≥ |E_b(T) − E_a(T)|·0 and finite
    t = np.linspace(0, 3, 3001)
    eb, ea = r2opt.cumulative_energy(b, ARM, t), r2opt.cumulative_energy(a, ARM, t)
    assert ea[-1] == pytest.approx(r2opt.dense_figures(a, ARM).E_a, rel=1e-6)
    assert e["AIEC"] == pytest.approx(np.trapezoid(np.abs(eb - ea), t), rel=1e-3)
