"""The paper's fitness (eq. 2–8) on r2opt's documented finite-difference rules."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import r2opt
from r2opt import Arm, FitnessSpec, Weights

ARM = Arm()
ONES = Weights(1, 1, 1, 1, 1, 1)


def hand_string():
    """m = 1, Δt = 0.5: q^0 = (0, 0), q^1 = (0.5, 0), q^2 = (1, 0) — the arm stretched, link 2 aligned."""
    return np.array([0.5, 0.5, 0.0]), np.array([0.0, 0.0]), np.array([1.0, 0.0])


# Hand calculation (default arm: l = 1 m, m = 0.5 kg, g = 9.81), q2 = 0 throughout so c2 = 1, s2 = 0:
#   d1 = 0.5·1 + 0.5·(1 + 1 + 2) = 2.5,  dc = 0.5·(1 + 1) = 1.0,  d2 = 0.5,  c = 0
#   v^1 = v^2 = (0.5/0.5, 0) = (1, 0);  padded v^0 = v^3 = 0
#   a^0 = (1 − 0)/0.5 = 2,  a^1 = 0,  a^2 = (0 − 1)/0.5 = −2   (joint 1; joint 2 all 0)
#   w^0 = 0, w^1 = (1 + 1)/2 = 1, w^2 = 0
#   g2(q1) = 9.81·0.5·cos q1 = 4.905 cos q1,  g1 = 9.81·1.0·cos q1 + g2 = 14.715 cos q1
#   τ^0 = (2.5·2 + 14.715, 1.0·2 + 4.905)                   = (19.715, 6.905)
#   τ^1 = (14.715 cos 0.5, 4.905 cos 0.5)                    = (12.913627, 4.304542)
#   τ^2 = (−5 + 14.715 cos 1, −2 + 4.905 cos 1)              = (2.950548, 0.650183)
#   T   = 2 · 0.5 = 1.0
#   E_a = |(19.715 + 12.913627)/2 · 0.5| + |(12.913627 + 2.950548)/2 · 0.5| = 8.157157 + 3.966044 = 12.123201
#   q̇   = 1² + 1² = 2;   q̈ = 2² + 0² + (−2)² = 8
#   p^j = 2 (cos q1, sin q1): chords d_1 = d_2 = 4 sin(0.25) = 0.989616 → ṗ = 2 · 0.9793395 = 1.958679, p̈ = 0
#   f_ot (paper, j = 1 … m = 1): τ^1 within (16, 5) → 0 (the paper's sum never sees τ^0 = 19.7 > 16)
#   f_ot (dense, S = 0: the three knots on the clamped spline): the spline through 0, 0.5, 1 with zero end
#     slopes has moments M = (6, 0, −6) (2M0 + M1 = 12, M0 + 4M1 + M2 = 0, M1 + 2M2 = −12), q̇(0.5) = 1.5;
#     τ(0) = (2.5·6 + 14.715, 1·6 + 4.905) = (29.715, 10.905) → excess 13.715 + 5.905 = 19.62;
#     τ(0.5) = (12.9138, 4.3045), τ(1) = (−15 + 7.950548, −6 + 2.650183): within → f_ot = 19.62 / (0 + 1)
HAND = dict(T=1.0, E_a=12.123201, qd=2.0, qdd=8.0, pd=1.958679, pdd=0.0)


def test_hand_calculated_string_time_paper():
    x, qs, qg = hand_string()
    b = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec("time", ONES, "paper", m=1))
    for k, v in HAND.items():
        assert getattr(b, k) == pytest.approx(v, abs=2e-6), k
    assert b.f_ot == 0.0
    assert b.f == pytest.approx(1.0 + 2.0 + 8.0 + 1.958679 + 0.0 + 0.0, abs=1e-5)


def test_hand_calculated_string_energy_dense():
    x, qs, qg = hand_string()
    b = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec("energy", ONES, "dense", points_per_interval=0, m=1))
    assert b.f_mc == pytest.approx(12.123201, abs=2e-6)
    assert b.f_ot == pytest.approx(19.62, abs=1e-9)
    assert b.f == pytest.approx(12.123201 + 2 + 8 + 1.958679 + 19.62, abs=1e-5)


def test_weights_enter_linearly():
    x, qs, qg = hand_string()
    w = Weights(2.0, 3.0, 5.0, 7.0, 11.0, 13.0)
    b = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec("energy", w, "dense", m=1))
    assert b.f == pytest.approx(float(np.dot(b.parts, w.as_array())), rel=1e-14)


def random_strings(shape, m=7, seed=0):
    rng = np.random.default_rng(seed)
    dt = rng.uniform(ARM.dt_min, ARM.dt_max, shape + (1,))
    return np.concatenate([dt, rng.uniform(-np.pi, np.pi, shape + (2 * m,))], -1)


@pytest.mark.parametrize("term", ["paper", "dense"])
@pytest.mark.parametrize("criterion", ["time", "energy"])
def test_batch_equals_single(term, criterion):
    x = random_strings((3, 4))
    qs = np.array([[0.1, 0.2], [0.3, -0.5], [2.0, 1.0]])[:, None, :]
    qg = np.array([[1.1, -0.2], [-2.3, 0.5], [0.0, 3.0]])[:, None, :]
    spec = FitnessSpec(criterion, torque_term=term)
    b = r2opt.evaluate_strings(x, qs, qg, ARM, spec)
    assert b.f.shape == (3, 4) and b.parts.shape == (3, 4, 6)
    for i, j in np.ndindex(3, 4):
        s = r2opt.evaluate_strings(x[i, j], qs[i, 0], qg[i, 0], ARM, spec)
        np.testing.assert_allclose(b[i, j].parts, s.parts, rtol=1e-13, atol=1e-12)


def test_spline_stencil_equals_trajectory_rule():
    x = random_strings((), seed=5)
    qs, qg = np.array([0.2, 1.0]), np.array([-1.0, 2.0])
    s, W0, W1, W2 = r2opt.spline_stencil(8, 3)
    Q = r2opt.string_configurations(x, qs, qg)
    traj = r2opt.string_trajectory(x, qs, qg)
    t = s * x[0]
    np.testing.assert_allclose(W0 @ Q, traj.q(t), atol=1e-12)
    np.testing.assert_allclose(W1 @ Q / x[0], traj.qd(t), atol=1e-9)
    np.testing.assert_allclose(W2 @ Q / x[0] ** 2, traj.qdd(t), atol=1e-8)


def test_score_trajectory_of_a_string_trajectory_is_its_fitness():
    x = random_strings((), seed=6)
    qs, qg = np.array([0.2, 1.0]), np.array([-1.0, 2.0])
    spec = FitnessSpec("energy")
    a = r2opt.evaluate_strings(x, qs, qg, ARM, spec)
    b = r2opt.score_trajectory(r2opt.string_trajectory(x, qs, qg), ARM, spec)
    np.testing.assert_allclose(a.parts, b.parts, rtol=1e-9, atol=1e-9)


angles = st.floats(-math.pi, math.pi, allow_nan=False)
configs = st.tuples(angles, angles).map(np.array)


@settings(max_examples=60, deadline=None)
@given(configs, st.floats(0.05, 1.6), st.sampled_from(["time", "energy"]))
def test_still_arm_has_zero_motion_indices(q, dt, criterion):
    x = np.concatenate([[dt], np.tile(q, 7)])
    b = r2opt.evaluate_strings(x, q, q, ARM, FitnessSpec(criterion))
    assert b.qd == 0 and b.qdd == 0 and b.pd == 0 and b.pdd == 0 and b.E_a == 0
    assert b.T == pytest.approx(8 * dt)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.1, 1.6))
def test_halving_dt_scales_rate_indices(seed, dt):
    x = random_strings((), seed=seed)
    x[0] = dt
    qs, qg = np.array([0.4, -0.3]), np.array([-2.0, 1.5])
    spec = FitnessSpec("time")
    b1 = r2opt.evaluate_strings(x, qs, qg, ARM, spec)
    x2 = x.copy()
    x2[0] = dt / 2
    b2 = r2opt.evaluate_strings(x2, qs, qg, ARM, spec)
    assert b2.qd == pytest.approx(4 * b1.qd, rel=1e-12)
    assert b2.qdd == pytest.approx(16 * b1.qdd, rel=1e-12)
    assert b2.pd == b1.pd and b2.pdd == b1.pdd
    assert b2.T == pytest.approx(b1.T / 2)


def fd_torques(x, qs, qg):
    """Configuration torques on the documented rules, written out longhand for the test."""
    Q = r2opt.string_configurations(x, qs, qg)
    dt, n = x[0], len(Q) - 1
    v = [np.zeros(2)] + [(Q[j] - Q[j - 1]) / dt for j in range(1, n + 1)] + [np.zeros(2)]
    taus = []
    for j in range(n + 1):
        w = np.zeros(2) if j in (0, n) else (v[j] + v[j + 1]) / 2
        a = (v[j + 1] - v[j]) / dt
        taus.append(r2opt.inverse_dynamics(ARM, Q[j], w, a))
    return np.array(taus)


@settings(max_examples=80, deadline=None)
@given(st.integers(0, 10_000), st.floats(0.3, 1.6), st.floats(0.0, 0.6))
def test_f_ot_zero_exactly_when_torques_within_limits(seed, dt, spread):
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-np.pi, np.pi, 2)
    qg = qs + rng.uniform(-spread, spread, 2)
    Q = np.linspace(qs, qg, 9)[1:-1] + rng.normal(0, spread / 4, (7, 2))
    x = np.concatenate([[dt], Q.ravel()])
    limit = np.array(ARM.tau_max)
    # paper variant: the string's own configurations j = 1 … m
    paper = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec(torque_term="paper")).f_ot
    inside = np.all(np.abs(fd_torques(x, qs, qg)[1:-1]) < limit)
    assert (paper == 0.0) == inside
    # dense variant: the clamped spline at the knots and S points inside every interval
    spec = FitnessSpec(torque_term="dense")
    dense = r2opt.evaluate_strings(x, qs, qg, ARM, spec).f_ot
    traj = r2opt.string_trajectory(x, qs, qg)
    s = r2opt.spline_stencil(spec.n, spec.points_per_interval)[0]
    tau = traj.torques(ARM, t=s * dt)
    assert (dense == 0.0) == bool(np.all(np.abs(tau) <= limit))


def test_dense_term_sees_what_the_paper_term_misses():
    x, qs, qg = hand_string()
    paper = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec(torque_term="paper", m=1))
    dense = r2opt.evaluate_strings(x, qs, qg, ARM, FitnessSpec(torque_term="dense", m=1))
    assert paper.f_ot == 0.0 and dense.f_ot > 0.0


@pytest.mark.parametrize(
    "kwargs, field",
    [({"criterion": "speed"}, "criterion"), ({"torque_term": "sampled"}, "torque_term"), ({"m": 0}, "m"),
     ({"points_per_interval": -1}, "points_per_interval")],
)  # fmt: skip
def test_spec_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        FitnessSpec(**kwargs)


def test_weights_validation_and_string_length():
    with pytest.raises(ValueError, match="ot"):
        Weights(1, 1, 1, 1, 1, -1)
    with pytest.raises(ValueError, match="qdd"):
        Weights(1, 1, math.nan, 1, 1, 1)
    with pytest.raises(ValueError, match="m = 7"):
        r2opt.evaluate_strings(np.zeros(13), np.zeros(2), np.zeros(2), ARM, FitnessSpec())


# A second hand case, with q2 ≠ 0 and both joints moving at every inner configuration, on an arm with
# unequal links and masses (l1 = 1.2, l2 = 0.7, m1 = 0.6, m2 = 0.4), so that every Coriolis and
# centripetal term of eq. (9), the rest padding and the zeroed end velocities w^0 = w^n = 0 count.
# m = 1, Δt = 0.5: q^0 = (0.2, 0.6), q^1 = (0.5, 0.9), q^2 = (0.6, 1.5).
#   v^1 = (0.6, 0.6), v^2 = (0.2, 1.2);  a^0 = (1.2, 1.2), a^1 = (−0.8, 1.2), a^2 = (−0.4, −2.4)
#   w^0 = 0, w^1 = (0.4, 0.9), w^2 = 0 (rest; the unzeroed mean would be (0.1, 0.6))
#   with M11 = m1 l1² + m2 (l1² + l2² + 2 l1 l2 c2), M12 = m2 (l2² + l1 l2 c2), M22 = m2 l2², h = m2 l1 l2 s2:
#   τ1 = M11 a1 + M12 a2 − h (2 w1 w2 + w2²) + G1,   τ2 = M12 a1 + M22 a2 + h w1² + G2
#   τ^0 = (16.647784, 2.716889), τ^1 = (9.237931, 0.420289), τ^2 = (7.128283, −1.945018)
#   E_a = Σ_j Σ_i |(τ_i^{j−1} + τ_i^j)/2 · Δq_i^j| = 5.629163
#   q̇ = 0.72 + 1.48 = 2.2, q̈ = 2.88 + 2.08 + 5.92 = 10.88
#   chords d_1 = 0.523051, d_2 = 0.706713: ṗ = 0.803518, p̈ = 0.033732
ARM2 = Arm(l1=1.2, l2=0.7, m1=0.6, m2=0.4)
HAND2 = dict(T=1.0, E_a=5.629163428, qd=2.2, qdd=10.88, pd=0.8035180909, pdd=0.0337318943)
TAU2_1 = (9.237930589, 0.4202886433)


def hand_string2():
    return np.array([0.5, 0.5, 0.9]), np.array([0.2, 0.6]), np.array([0.6, 1.5])


def _tau_longhand(arm, q, w, a):
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    m11 = arm.m1 * arm.l1**2 + arm.m2 * (arm.l1**2 + arm.l2**2 + 2 * arm.l1 * arm.l2 * c2)
    m12 = arm.m2 * (arm.l2**2 + arm.l1 * arm.l2 * c2)
    m22 = arm.m2 * arm.l2**2
    h = arm.m2 * arm.l1 * arm.l2 * s2
    g2 = arm.g * arm.m2 * arm.l2 * math.cos(q[0] + q[1])
    g1 = arm.g * (arm.m1 + arm.m2) * arm.l1 * math.cos(q[0]) + g2
    return (
        m11 * a[0] + m12 * a[1] - h * (2 * w[0] * w[1] + w[1] ** 2) + g1,
        m12 * a[0] + m22 * a[1] + h * w[0] ** 2 + g2,
    )


def test_second_hand_case_longhand_agrees_with_the_pinned_numbers():
    tau1 = _tau_longhand(ARM2, (0.5, 0.9), (0.4, 0.9), (-0.8, 1.2))
    assert tau1 == pytest.approx(TAU2_1, abs=1e-9)
    np.testing.assert_allclose(
        r2opt.inverse_dynamics(ARM2, np.array([0.5, 0.9]), np.array([0.4, 0.9]), np.array([-0.8, 1.2])),
        TAU2_1,
        atol=1e-9,
    )


@pytest.mark.parametrize("criterion", ["time", "energy"])
def test_second_hand_case_every_index(criterion):
    x, qs, qg = hand_string2()
    b = r2opt.evaluate_strings(x, qs, qg, ARM2, FitnessSpec(criterion, ONES, "paper", m=1))
    for k, v in HAND2.items():
        assert getattr(b, k) == pytest.approx(v, abs=1e-8), k
    f_mc = HAND2["T"] if criterion == "time" else HAND2["E_a"]
    assert b.f_mc == pytest.approx(f_mc, abs=1e-8)
    # τ^0 = 16.65 > 16 Nm is outside the paper's sum j = 1 … m; τ^1 is within: f_ot = 0
    assert b.f_ot == 0.0
    assert b.f == pytest.approx(f_mc + sum(HAND2[k] for k in ("qd", "qdd", "pd", "pdd")), abs=1e-7)


def test_second_hand_case_paper_torque_term_sees_the_inner_torque():
    # limits just below |τ^1|: the paper's f_ot is the excess of τ^1 alone (τ^0 and τ^2 are not in its sum)
    arm = Arm(l1=1.2, l2=0.7, m1=0.6, m2=0.4, tau1_max=9.0, tau2_max=0.3)
    x, qs, qg = hand_string2()
    b = r2opt.evaluate_strings(x, qs, qg, arm, FitnessSpec("time", ONES, "paper", m=1))
    assert b.f_ot == pytest.approx((TAU2_1[0] - 9.0) + (TAU2_1[1] - 0.3), abs=1e-9)


@pytest.mark.parametrize("length", [0, 1, 2, 4, 6, 8])
def test_string_configurations_refuses_lengths_that_are_not_one_plus_2m(length):
    with pytest.raises(ValueError, match=r"1 \+ 2m entries, got last axis"):
        r2opt.string_configurations(np.zeros((2, length)), np.zeros(2), np.zeros(2))


@pytest.mark.parametrize("n, per_interval", [(2, 0), (2, 1), (8, 3), (5, 4)])
def test_spline_stencil_points_are_every_interval_cut_in_s_plus_one(n, per_interval):
    s, W0, W1, W2 = r2opt.spline_stencil(n, per_interval)
    np.testing.assert_allclose(s, np.linspace(0.0, n, n * (per_interval + 1) + 1), rtol=0, atol=1e-15)
    assert W0.shape == W1.shape == W2.shape == (n * (per_interval + 1) + 1, n + 1)
    # W0 interpolates: the rows at the knots s = 0, 1, …, n are the identity
    np.testing.assert_allclose(W0[:: per_interval + 1], np.eye(n + 1), atol=1e-14)


@pytest.mark.parametrize("per_interval", [1, 3, 6])
def test_dense_torque_term_is_the_mean_excess_per_interval_on_the_spline(per_interval):
    """f_ot (dense) = Σ over the n(S + 1) + 1 spline points of the excess torque, divided by S + 1."""
    x, qs, qg = hand_string()  # its spline's torque at t = 0 exceeds both limits
    spec = FitnessSpec(torque_term="dense", points_per_interval=per_interval, m=1)
    f_ot = r2opt.evaluate_strings(x, qs, qg, ARM, spec).f_ot
    t = np.linspace(0.0, spec.n * x[0], spec.n * (per_interval + 1) + 1)
    tau = r2opt.string_trajectory(x, qs, qg).torques(ARM, t=t)
    excess = np.maximum(np.abs(tau) - np.array(ARM.tau_max), 0.0).sum()
    assert excess > 10.0
    assert f_ot == pytest.approx(excess / (per_interval + 1), rel=1e-12)
