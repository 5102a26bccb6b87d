"""The compiled dense check equals r2opt.dense_figures; the compiled clamped spline equals scipy's."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline, CubicSpline, PPoly

from r2opt import Arm, Trajectory, dense_figures, gravity, inverse_dynamics, string_trajectory
from r2opt.dense_fast import dense_figures_fast, min_time_scale
from r2opt.spline import clamped_spline

ARM = Arm()
FIELDS = (
    "T",
    "E_a",
    "peak_ratio1",
    "peak_ratio2",
    "tau1_peak",
    "tau2_peak",
    "t_peak1",
    "t_peak2",
    "excess_integral",
    "excess_max",
)


def _random_knots(rng, n):
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.05, 0.6, n - 1))])
    return t, rng.uniform(-3.0, 3.0, (n, 2))


def _trajectories(seed):
    """Splines, PCHIP (C¹: q̈ jumps at knots), constant acceleration (order 3), a GA string, time-scaled ones."""
    rng = np.random.default_rng(seed)
    out = []
    for n in (2, 3, 9, 14):
        t, q = _random_knots(rng, n)
        out.append(Trajectory.from_samples(t, q))
        m = rng.uniform(-2, 2, q.shape)
        m[0] = m[-1] = 0.0
        h = CubicHermiteSpline(t, q, m, axis=0)
        out.append(Trajectory(PPoly(h.c, h.x)))
        qd = np.zeros_like(q)  # velocities that make the constant-acceleration pieces meet at the knots
        for i in range(1, n):
            qd[i] = 2.0 * (q[i] - q[i - 1]) / (t[i] - t[i - 1]) - qd[i - 1]
        out.append(Trajectory.from_constant_acceleration(t, q, qd))
    x = np.concatenate([[0.3], rng.uniform(-3, 3, 14)])
    out.append(string_trajectory(x, np.array([0.1, 0.2]), np.array([1.0, -0.5])))
    out.append(out[2].time_scaled(3.7))
    return out


def _assert_same(a, b):
    for f in FIELDS:
        assert np.isclose(getattr(a, f), getattr(b, f), rtol=1e-11, atol=1e-9), (f, getattr(a, f), getattr(b, f))
    assert a.joint_range_ok == b.joint_range_ok and a.feasible == b.feasible


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_compiled_figures_equal_the_reference(seed):
    for traj in _trajectories(seed):
        for dt in (1e-3, 7e-3):
            _assert_same(dense_figures(traj, ARM, dt), dense_figures_fast(traj, ARM, dt))


@pytest.mark.parametrize("k", [1.0, 1.3, 8.0])
def test_scaled_figures_equal_the_reference_on_the_scaled_trajectory(k):
    for traj in _trajectories(5):
        _assert_same(dense_figures(traj.time_scaled(k), ARM, 1e-3 * k), dense_figures_fast(traj, ARM, 1e-3, scale=k))


def _reference_scale(traj, dt, margin):
    """The bound by numpy on the dense grid, the knots and the exact left limits at the knots."""
    t = np.union1d(traj.grid(dt), traj.knots)
    s = traj.sample(t=t)
    tau, grav = inverse_dynamics(ARM, s.q, s.qd, s.qdd), gravity(ARM, s.q)
    x, c = traj.poly.x, traj.poly.c
    left = [PPoly(c[:, i - 1 : i], x[i - 1 : i + 1]) for i in range(1, len(x) - 1)]
    qd = [p.derivative(1)(x[i]) for i, p in enumerate(left, 1)]
    qdd = [p.derivative(2)(x[i]) for i, p in enumerate(left, 1)]
    if left:
        ql = np.array([p(x[i]) for i, p in enumerate(left, 1)])
        tau = np.vstack([tau, inverse_dynamics(ARM, ql, np.array(qd), np.array(qdd))])
        grav = np.vstack([grav, gravity(ARM, ql)])
    d = tau - grav
    lim = np.array(ARM.tau_max) * (1 - margin)
    with np.errstate(divide="ignore", invalid="ignore"):
        u = np.where(d > 0, (lim - grav) / d, np.where(d < 0, (lim + grav) / -d, np.inf)).min()
    return 1.0 if u >= 1 else 1 / np.sqrt(u)


def test_min_time_scale_is_the_bound_and_makes_the_motion_feasible():
    for traj in _trajectories(3):
        if not dense_figures(traj, ARM).joint_range_ok:
            continue
        k, figs = min_time_scale(traj, ARM, 1e-3, 5e-4)
        assert np.isclose(k, _reference_scale(traj, 1e-3, 5e-4), rtol=1e-10)
        _assert_same(figs, dense_figures(traj, ARM))
        if k > 1.0:
            slow = dense_figures(traj.time_scaled(k), ARM, 1e-3 * k)
            assert slow.peak_ratio <= 1 - 5e-4 + 1e-9  # the margin, on the reference check
            # the smallest: 1 % less slow-down breaks the margin at some point of the bound (left limits included)
            assert _reference_scale(traj.time_scaled(k / 1.01), 1e-3 * k / 1.01, 5e-4) > 1.0


def test_gravity_beyond_the_limits_is_an_error():
    weak = Arm(tau1_max=1.0, tau2_max=1.0)
    traj = Trajectory.from_samples(np.array([0.0, 1.0]), np.array([[0.0, 0.0], [0.1, 0.0]]))
    with pytest.raises(ValueError, match="gravity alone"):
        min_time_scale(traj, weak)
    with pytest.raises(ValueError, match="dt"):
        dense_figures_fast(traj, ARM, dt=0.0)
    with pytest.raises(ValueError, match="scaling factor"):
        dense_figures_fast(traj, ARM, scale=float("nan"))


@pytest.mark.parametrize("n", [2, 3, 4, 9, 30])
def test_clamped_spline_equals_scipy(n):
    rng = np.random.default_rng(n)
    t, q = _random_knots(rng, n)
    ref = CubicSpline(t, q, axis=0, bc_type="clamped").c
    c = clamped_spline(t, q)
    assert c.shape == ref.shape
    np.testing.assert_allclose(c, ref, rtol=1e-10, atol=1e-9)
    traj = Trajectory.from_samples(t, q)
    np.testing.assert_allclose(traj.qd(np.array([0.0, t[-1]])), 0.0, atol=1e-10)  # clamped ends
    np.testing.assert_allclose(traj.q(t), q, atol=1e-12)
    with pytest.raises(ValueError):
        clamped_spline(t[:1], q[:1])


@settings(max_examples=40, deadline=None)
@given(
    n=st.integers(2, 10),
    seed=st.integers(0, 2**31 - 1),
    dt=st.sampled_from([1e-3, 2.5e-3, 1e-2]),
    k=st.floats(0.3, 20.0),
)
def test_compiled_check_equals_the_reference_on_random_splines(n, seed, dt, k):
    rng = np.random.default_rng(seed)
    t, q = _random_knots(rng, n)
    traj = Trajectory.from_samples(t, q)
    _assert_same(dense_figures(traj, ARM, dt), dense_figures_fast(traj, ARM, dt))
    _assert_same(dense_figures(traj.time_scaled(k), ARM, dt * k), dense_figures_fast(traj, ARM, dt, scale=k))
