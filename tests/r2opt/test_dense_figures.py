"""dense_figures on a motion with a closed form: E_a, peaks, their times, the excess and the feasibility edges.

Arm with q2 ≡ 0 and q1(t) = q0 + α t²/2 on [0, H] (q0 = −1, α = 1.5, H = 1.6): c = m2 l1 l2 sin q2 = 0, so

    τ1(t) = d1 α + G1 cos q1(t),   d1 = m1 l1² + m2 (l1 + l2)²,   G1 = g (m1 l1 + m2 (l1 + l2))
    τ2(t) = dc α + G2 cos q1(t),   dc = m2 (l2² + l1 l2),         G2 = g m2 l2

both peak where q1 = 0, at t* = √(2/α), and with τ1 > 0 and q̇1 = α t ≥ 0,
E_a = ∫ τ1 q̇1 dt = d1 α² H²/2 + G1 (sin q1(H) − sin q1(0)).
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.interpolate import PPoly

import r2opt
from r2opt import Arm, Trajectory

L1, L2, M1, M2, G = 1.2, 0.7, 0.6, 0.4, 9.81
Q0, ALPHA, H = -1.0, 1.5, 1.6
D1 = M1 * L1**2 + M2 * (L1 + L2) ** 2
DC = M2 * (L2**2 + L1 * L2)
G1 = G * (M1 * L1 + M2 * (L1 + L2))
G2 = G * M2 * L2
T_STAR = math.sqrt(2 / ALPHA)
TAU1_PEAK = D1 * ALPHA + G1
TAU2_PEAK = DC * ALPHA + G2


def motion(q0=Q0, alpha=ALPHA, h=H):
    c = np.zeros((3, 1, 2))
    c[0, 0, 0], c[2, 0, 0] = alpha / 2, q0
    return Trajectory.from_ppoly(PPoly(c, np.array([0.0, h])))


def arm(tau1_max=16.0, tau2_max=5.0):
    return Arm(l1=L1, l2=L2, m1=M1, m2=M2, g=G, tau1_max=tau1_max, tau2_max=tau2_max)


def tau(t):
    q1 = Q0 + ALPHA * t * t / 2
    return D1 * ALPHA + G1 * math.cos(q1), DC * ALPHA + G2 * math.cos(q1)


def test_energy_peaks_and_their_times():
    f = r2opt.dense_figures(motion(), arm(), dt=1e-3)
    assert f.T == H
    e_a = D1 * ALPHA**2 * H**2 / 2 + G1 * (math.sin(Q0 + ALPHA * H**2 / 2) - math.sin(Q0))
    assert f.E_a == pytest.approx(e_a, rel=1e-6)
    # the peak is found on the 1 ms grid: within half a step of t*, so within O(1e-7) of the value
    assert f.t_peak1 == pytest.approx(T_STAR, abs=6e-4) and f.t_peak2 == pytest.approx(T_STAR, abs=6e-4)
    assert f.tau1_peak == pytest.approx(TAU1_PEAK, rel=1e-6) and f.tau2_peak == pytest.approx(TAU2_PEAK, rel=1e-6)
    assert f.peak_ratio1 == pytest.approx(TAU1_PEAK / 16.0, rel=1e-6)
    assert f.peak_ratio2 == pytest.approx(TAU2_PEAK / 5.0, rel=1e-6)
    assert f.peak_ratio == max(f.peak_ratio1, f.peak_ratio2)
    assert f.joint_range_ok and f.feasible == (f.peak_ratio <= 1.001)


def test_negative_torques_peak_by_magnitude():
    # the same motion reversed in sign (q1 → −q1 with gravity still along −y is not a mirror image, so
    # use a gravity-free arm): τ = −(d1 α, dc α) constant, the peaks are the signed values at t = 0
    a = Arm(l1=L1, l2=L2, m1=M1, m2=M2, g=0.0)
    f = r2opt.dense_figures(motion(q0=0.5, alpha=-ALPHA), a, dt=1e-3)
    assert f.tau1_peak == pytest.approx(-D1 * ALPHA, rel=1e-12) and f.tau2_peak == pytest.approx(-DC * ALPHA, rel=1e-12)
    assert f.t_peak1 == 0.0 and f.t_peak2 == 0.0
    # |τ1 q̇1| = d1 α² t: E_a = d1 α² H²/2 whatever the sign of α
    assert f.E_a == pytest.approx(D1 * ALPHA**2 * H**2 / 2, rel=1e-9)


def test_excess_integral_and_maximum():
    lim1, lim2 = TAU1_PEAK - 1.0, TAU2_PEAK - 0.2
    f = r2opt.dense_figures(motion(), arm(lim1, lim2), dt=1e-3)
    want = quad(lambda t: max(0.0, tau(t)[0] - lim1) + max(0.0, tau(t)[1] - lim2), 0.0, H, limit=200, points=[T_STAR])[
        0
    ]
    assert f.excess_integral == pytest.approx(want, rel=1e-4)
    assert f.excess_max == pytest.approx(1.0 + 0.2, abs=1e-5)  # the grid's nearest point to t*
    assert not f.feasible and f.joint_range_ok


@pytest.mark.parametrize("over, feasible", [(0.9e-3, True), (1.1e-3, False)])
def test_feasible_up_to_the_tolerance(over, feasible):
    # the peak sits (1 + over) above the limit of joint 1; the other joint is far inside its limit
    f = r2opt.dense_figures(motion(), arm(TAU1_PEAK / (1 + over), 50.0), dt=1e-3)
    assert f.peak_ratio1 == pytest.approx(1 + over, abs=1e-6)
    assert f.feasible is feasible
    assert r2opt.FEASIBILITY_TOL == 1e-3


@pytest.mark.parametrize("beyond, ok", [(0.5e-9, True), (1.5e-9, False), (1e-3, False)])
def test_joint_range_edge(beyond, ok):
    # q1 ends at π + beyond: inside the range up to the round-off slack of 1e-9 rad
    end = math.pi + beyond
    tr = motion(q0=end - ALPHA * H**2 / 2)
    f = r2opt.dense_figures(tr, Arm(l1=L1, l2=L2, m1=M1, m2=M2, g=0.0, tau1_max=1e3, tau2_max=1e3))
    assert f.joint_range_ok is ok and f.feasible is ok
    # the same below −π
    tr = motion(q0=-end, alpha=0.0)
    assert r2opt.dense_figures(tr, Arm(g=0.0)).joint_range_ok is ok


def test_holding_still_costs_nothing_and_peaks_at_gravity():
    f = r2opt.dense_figures(Trajectory.hold(np.array([0.3, 0.2]), 0.0), arm())
    assert f.T < 1e-8 and f.E_a == 0.0 and f.excess_integral == 0.0
    np.testing.assert_allclose([f.tau1_peak, f.tau2_peak], r2opt.gravity(arm(), np.array([0.3, 0.2])), rtol=1e-14)


def test_each_joint_reports_its_own_peak_and_time():
    # q2 ≡ 0.8 (so c = m2 l1 l2 sin q2 ≠ 0): τ2 = dc α + c q̇1² + G2 cos(q1 + q2) grows with q̇1² and peaks
    # elsewhere than τ1 = d1 α + g (m1 + m2) l1 cos q1 + G2 cos(q1 + q2); both found on a 10 µs grid here
    q2 = 0.8
    c = np.zeros((3, 1, 2))
    c[0, 0, 0], c[2, 0, 0], c[2, 0, 1] = ALPHA / 2, Q0, q2
    tr = Trajectory.from_ppoly(PPoly(c, np.array([0.0, H])))
    t = np.linspace(0.0, H, 160_001)
    q1 = Q0 + ALPHA * t * t / 2
    c2, s2 = math.cos(q2), math.sin(q2)
    d1 = M1 * L1**2 + M2 * (L1**2 + L2**2 + 2 * L1 * L2 * c2)
    dc = M2 * (L2**2 + L1 * L2 * c2)
    g2 = G * M2 * L2 * np.cos(q1 + q2)
    tau1 = d1 * ALPHA + G * (M1 + M2) * L1 * np.cos(q1) + g2
    tau2 = dc * ALPHA + M2 * L1 * L2 * s2 * (ALPHA * t) ** 2 + g2
    k1, k2 = np.argmax(np.abs(tau1)), np.argmax(np.abs(tau2))
    assert abs(t[k1] - t[k2]) > 0.1
    f = r2opt.dense_figures(tr, arm(), dt=1e-3)
    assert f.t_peak1 == pytest.approx(t[k1], abs=1e-3) and f.t_peak2 == pytest.approx(t[k2], abs=1e-3)
    assert f.tau1_peak == pytest.approx(tau1[k1], rel=1e-5) and f.tau2_peak == pytest.approx(tau2[k2], rel=1e-5)
    assert f.peak_ratio1 == pytest.approx(abs(tau1[k1]) / 16.0, rel=1e-5)
    assert f.peak_ratio2 == pytest.approx(abs(tau2[k2]) / 5.0, rel=1e-5)
