"""The compiled parts of the adapted answer (store.adapt) against independent references: scipy's PCHIP, exact
cubic extrema, PPoly evaluation, the blend formula of the docstring and r2opt's dense E_a."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.interpolate import PchipInterpolator, PPoly

import r2opt
from r2opt.kernel_params import arm_params
from r2opt.spline import clamped_coefficients
from store import adapt as AD

ARM = r2opt.Arm()


def _prm() -> np.ndarray:
    return AD.answer_table(arm_params(ARM), np.zeros((0, 15)), 1.0, 0.05, 0.002)


@pytest.mark.parametrize("seed", range(8))
def test_hermite_curve_is_scipys_pchip_inside_with_zero_end_slopes(seed):
    """The shape-preserving curve: scipy's PCHIP slopes (Fritsch–Carlson) at the interior knots, zero slopes at
    both ends, the knot values, and every piece between its two knot values."""
    rng = np.random.default_rng(seed)
    K = 9
    t = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.3, K - 1)])
    Q = np.cumsum(rng.normal(0.0, 0.6, (K, 2)), axis=0)
    Q[3] = Q[2]  # a flat stretch: zero slopes at both its knots
    c = np.empty((4, K - 1, 2))
    AD._pchip_coefficients(t, Q, c)
    ours = PPoly(c, t)
    theirs = PchipInterpolator(t, Q)
    np.testing.assert_allclose(ours(t), Q, atol=1e-12)
    np.testing.assert_allclose(ours.derivative()(t[1:-1]), theirs.derivative()(t[1:-1]), rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(ours.derivative()(t[[0, -1]]), 0.0, atol=1e-12)
    for j in range(K - 1):
        s = np.linspace(t[j], t[j + 1], 201)
        lo, hi = np.minimum(Q[j], Q[j + 1]), np.maximum(Q[j], Q[j + 1])
        assert np.all(ours(s) >= lo - 1e-12) and np.all(ours(s) <= hi + 1e-12)


@pytest.mark.parametrize("seed", range(40))
def test_range_certificate_is_the_exact_extrema_of_each_cubic(seed):
    """_range_ok says whether every piece stays in [−π, π]; compared with each piece's extrema from numpy's roots of
    its derivative (clamped splines through knots near ±π; 11 of these 40 overshoot)."""
    rng = np.random.default_rng(seed)
    K = 7
    t = np.arange(K) * 0.2
    Q = np.clip(rng.uniform(2.0, rng.uniform(2.9, 3.3), (K, 2)) * rng.choice([-1.0, 1.0], 2), -np.pi, np.pi)
    c = np.empty((4, K - 1, 2))
    clamped_coefficients(t, Q, c)
    worst = 0.0
    for j in range(K - 1):
        h = t[j + 1] - t[j]
        for i in range(2):
            p = np.poly1d(c[:, j, i])
            cands = [0.0, h] + [r.real for r in p.deriv().roots if abs(r.imag) < 1e-12 and 0.0 < r.real < h]
            worst = max(worst, max(abs(p(x)) for x in cands))
    assert AD._range_ok(t, c) == (worst <= np.pi)


@pytest.mark.parametrize("seed", range(20))
def test_extent_is_each_joints_range_over_the_cubic_pieces(seed):
    """_extent (q1's range for the mirror, and the range certificate) is the min and max over the pieces' ends and
    the real roots of their derivatives in (0, h), from numpy's roots; a dense sampling never leaves it."""
    rng = np.random.default_rng(100 + seed)
    K = int(rng.integers(3, 10))
    t = np.cumsum(np.r_[0.0, rng.uniform(0.05, 0.4, K - 1)])
    Q = rng.uniform(-3.0, 3.0, (K, 2))
    c = np.empty((4, K - 1, 2))
    clamped_coefficients(t, Q, c)
    for i in range(2):
        cands = []
        for j in range(K - 1):
            h = t[j + 1] - t[j]
            p = np.poly1d(c[:, j, i])
            cands += [p(0.0), p(h)] + [p(r.real) for r in p.deriv().roots if abs(r.imag) < 1e-12 and 0.0 < r.real < h]
        lo, hi = AD._extent(t, c, i)
        assert lo == pytest.approx(min(cands), abs=1e-12) and hi == pytest.approx(max(cands), abs=1e-12)
        dense = PPoly(c[:, :, i], t)(np.linspace(0.0, t[-1], 5001))
        assert lo <= dense.min() + 1e-12 and dense.max() <= hi + 1e-12


def test_slow_down_is_the_motion_run_k_times_slower():
    """_slow_down(x, c, k) in place gives q_k(t) = q(t / k), and its derivatives scale by 1/k and 1/k²."""
    rng = np.random.default_rng(1)
    x = np.cumsum(np.r_[0.0, rng.uniform(0.01, 0.1, 12)])
    c = rng.normal(size=(7, 12, 2))  # degree 6, as a timed answer's pieces
    k = 1.7
    xs, cs = x.copy(), c.copy()
    AD._slow_down(xs, cs, k)
    fast, slow = PPoly(c, x), PPoly(cs, xs)
    tt = np.linspace(0.0, x[-1], 333)
    np.testing.assert_allclose(slow(k * tt), fast(tt), rtol=1e-11, atol=1e-11)
    np.testing.assert_allclose(slow.derivative()(k * tt), fast.derivative()(tt) / k, rtol=1e-10, atol=1e-10)
    np.testing.assert_allclose(slow.derivative(2)(k * tt), fast.derivative(2)(tt) / k**2, rtol=1e-10, atol=1e-9)


def _blend_reference(x, qs, qg, qa, qb):
    """Q_j = q^j + (1 − λ_j) d_A + λ_j d_B with λ_j joint i's share of its own travel (module docstring)."""
    knots = np.vstack([qs, x[1:].reshape(-1, 2), qg])
    travel = np.vstack([np.zeros(2), np.cumsum(np.abs(np.diff(knots, axis=0)), axis=0)])
    lam = np.where(travel[-1] > 1e-9, travel / np.where(travel[-1] > 1e-9, travel[-1], 1.0), 0.0)
    flat = travel[-1] <= 1e-9
    lam[:, flat] = (np.arange(len(knots)) / (len(knots) - 1))[:, None]
    Q = np.clip(knots + (1 - lam) * (qa - qs) + lam * (qb - qg), -np.pi, np.pi)
    Q[0], Q[-1] = qa, qb
    return Q


@pytest.mark.parametrize("seed", range(6))
def test_blend_is_the_docstrings_formula_and_ends_exactly_at_the_points(seed):
    rng = np.random.default_rng(seed)
    m = 7
    qs, qg = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
    x = np.r_[0.1, (qs + (qg - qs) * np.linspace(0, 1, m + 2)[1:-1, None] + rng.normal(0, 0.2, (m, 2))).ravel()]
    if seed == 0:
        x[2::2] = qs[1]
        qg[1] = qs[1]  # joint 2 does not move: λ_j = j / (m + 1)
    qa, qb = qs + rng.normal(0, 0.1, 2), qg + rng.normal(0, 0.1, 2)
    A = AD.answer_table(arm_params(ARM), x[None, :], 1.0, 0.05, 0.002)
    Q = np.empty((m + 2, 2))
    AD._blend(A, AD._AH, *qs, *qg, *qa, *qb, Q, np.empty((m + 2, 2)))
    np.testing.assert_allclose(Q, _blend_reference(x, qs, qg, qa, qb), atol=1e-12)
    assert np.array_equal(Q[0], qa) and np.array_equal(Q[-1], qb)
    Q0 = np.empty((m + 2, 2))
    AD._blend(A, AD._AH, *qs, *qg, *qs, *qg, Q0, np.empty((m + 2, 2)))
    np.testing.assert_allclose(Q0[1:-1], x[1:].reshape(-1, 2), atol=1e-15)  # no offsets: the stored knots


def _screen_bound(t, c, margin):
    """The largest u with |G + (τ − G) u| ≤ τ_max (1 − μ) at _SCREEN + 1 equally spaced instants of each piece,
    from r2opt's inverse dynamics (G: the torque at rest)."""
    path = PPoly(c, t)
    s = np.concatenate([np.linspace(t[j], t[j + 1], AD._SCREEN + 1) for j in range(len(t) - 1)])
    inv = r2opt.InverseDynamics(ARM)
    q = path(s)
    tau = inv(q, path.derivative()(s), path.derivative(2)(s))
    G = inv(q, np.zeros_like(q), np.zeros_like(q))
    lim = np.asarray(ARM.tau_max) * (1 - margin)
    a = tau - G
    with np.errstate(divide="ignore", invalid="ignore"):
        up = np.where(a > 0, (lim - G) / a, np.where(a < 0, (-lim - G) / a, np.inf))
    return float(np.min(up))


@pytest.mark.parametrize("seed, step", [(0, 0.25), (1, 0.25), (2, 0.25), (3, 0.25), (4, 0.25), (5, 3.0), (6, 3.0)])
def test_screens_are_the_uniform_timings_duration_and_an_estimate_of_its_dense_energy(seed, step):
    """The minimum-time screen is T / √u, u the bound at the screen's instants (recomputed from r2opt's inverse
    dynamics); the minimum-energy screen's trapezoid E_a of the curve slowed by k = max(u^(−1/2), 1) is within
    10 % of r2opt's dense E_a of that slowed motion (within 5 % on these curves); a slow curve (u > 1) is not sped
    up (k = 1)."""
    rng = np.random.default_rng(seed)
    K = 9
    t = np.arange(K) * step
    Q = np.cumsum(rng.normal(0.0, 0.3, (K, 2)), axis=0) + rng.uniform(-1, 1, 2)
    c = np.empty((4, K - 1, 2))
    clamped_coefficients(t, Q, c)
    prm = _prm()
    margin = 0.004
    u = _screen_bound(t, c, margin)
    assert u > 0.0
    assert AD._screen_value(t, c, prm, True, margin) == pytest.approx(t[-1] / math.sqrt(u), rel=1e-9)
    assert (u > 1.0) == (step > 1.0)  # the slow curves exercise the energy screen's k = 1
    k = max(1.0 / math.sqrt(u), 1.0)
    dense = r2opt.dense_figures(r2opt.Trajectory.from_ppoly(PPoly(c.copy(), t.copy())).time_scaled(k), ARM)
    assert AD._screen_value(t, c, prm, False, margin) == pytest.approx(dense.E_a, rel=0.10)


def test_a_timed_answer_keeps_its_segment_ends_at_a_stationary_hermite_knot():
    """At an interior knot of a Hermite curve where both joints' slopes vanish the path's tangent is zero and a row
    of the path timing's forward pass bounds ṡ² alone (:func:`store.path_timing._u_range` must not take its
    rounding for an empty range of s̈). A path found by a random search at 96 segments, where one segment end reached
    0.99948 τ1,max when the forward pass did and the certificate skipped the ends: the answer keeps every end, both
    limits, inside τ_max (1 − μ_p) (by r2opt's inverse dynamics)."""
    Q = np.array([
        [-2.349202797852854, -2.1719763712125535], [-3.0743598573447595, -2.184959956447084],
        [-3.068174993132368, -0.4736802762514847], [1.6329705172974087, -1.8900700734986022],
        [-1.2653824783056424, 2.709119561035929], [1.9974429481414326, 3.020414279300941],
        [-2.3196766232540513, 3.0484764540225275], [2.8496442170312397, -1.3169426990888264],
        [3.1231080701462277, -1.7512030331304071], [2.9045849254881286, -1.585359364371374],
    ])  # fmt: skip
    K = len(Q)
    A = AD.answer_table(arm_params(ARM), np.zeros((0, 2 * (K - 2) + 1)), 1.0, 0.05, 0.002)
    x = np.r_[0.3500657028130682, Q[1:-1].ravel()]
    status, out = AD.time_string(A, x, *Q[0], *Q[-1], True, 16, 0.004, 96)
    assert status == 0 and out[AD.HEADER.index("curve")] == AD.CURVE_HERMITE
    assert out[AD.HEADER.index("path_timed")] == 1.0
    n, order = int(out[6]), int(out[7])
    o = AD._OH + 3 * K
    br = out[o : o + n + 1]
    co = out[o + n + 1 : o + n + 1 + order * n * 2].reshape(order, n, 2)
    motion = PPoly(co, br)
    inv = r2opt.InverseDynamics(ARM)
    worst = 0.0
    for side in (-1e-12, 1e-12):  # the left and the right limit at every breakpoint
        s = np.clip(br + side, 0.0, br[-1])
        tau = inv(motion(s), motion.derivative()(s), motion.derivative(2)(s))
        worst = max(worst, float(np.max(np.abs(tau) / np.asarray(ARM.tau_max))))
    assert worst <= 1.0 - 0.002 + 1e-6


def test_ranked_insertion_keeps_the_best_in_order_and_equal_values_in_arrival_order():
    """The candidates' ranking (``_insert``): the n smallest values, ascending, each with its cells and row; of equal
    values the first to arrive stays ahead; a value no better than the n-th is dropped."""
    rng = np.random.default_rng(4)
    values = rng.permutation(np.concatenate([rng.uniform(1.0, 2.0, 9), np.full(5, 3.0), np.full(3, 1.5)]))
    for n in (1, 3, 6, 14):
        v = np.full(n, np.inf)
        s, g, r = (np.full(n, -1, dtype=np.int64) for _ in range(3))
        for i, x in enumerate(values):
            AD._insert(x, 10 + i, 20 + i, i, v, s, g, r)
        order = sorted(range(len(values)), key=lambda i: (values[i], i))[:n]  # stable: arrival order among equals
        assert r.tolist() == order
        assert np.array_equal(v, values[order])
        assert s.tolist() == [10 + i for i in order] and g.tolist() == [20 + i for i in order]


@pytest.mark.parametrize(
    "Q, dt",
    [
        (
            [[-1.7089834332181677, -2.323715131058228], [-1.5499784708712192, -2.033069850444215],
             [-1.0931651570346865, -1.5907950816669263], [-0.26327033854712123, -1.3378882973008697],
             [0.7200109311751322, -1.3348271102648739], [1.2134938157011368, -1.3241992200710808],
             [1.336846315593784, -1.3137953870854213], [1.344805345143089, -1.307121532639902],
             [1.3780124636764952, -1.304621270593622]],
            "0x1.0898a7c2855b4p-3",
        ),
        (
            [[-1.6632236701181569, 1.0218853502117835], [-1.6597926010686033, 0.8724657133468156],
             [-1.645626210004949, 0.7363074038881368], [-1.6121339751627939, 0.36110584574606613],
             [-1.5660021636151114, -0.28848965940820803], [-1.517815494317165, -0.9073125619072708],
             [-1.4757652023736665, -1.3650428680555655], [-1.445397733121768, -1.654790482606956],
             [-1.4331542810223468, -1.7683164265077964]],
            "0x1.3a84aefa86f8bp-4",
        ),
    ],
)  # fmt: skip
def test_the_certificate_catches_a_torque_peak_narrower_than_its_instants(Q, dt):
    """Two adapted paths of the 256-cell default store (an elbow-down goal from elbow-up motions: the elbow flips on
    the way) where the time law runs fast along a sharply curved stretch: inside a 1.5–2 ms segment |τ1| or |τ2|
    peaked 2 % above τ_max between the certificate's instants (the 1 ms dense check found it). The certificate's
    4 instants per segment and its checks at the parabola vertex of each peak keep the motion inside τ_max,
    sampled every 10 µs (by r2opt's inverse dynamics)."""
    Q = np.array(Q)
    K = len(Q)
    A = AD.answer_table(arm_params(ARM), np.zeros((0, 2 * (K - 2) + 1)), 1.0, 0.05, 0.002)
    x = np.r_[float.fromhex(dt), Q[1:-1].ravel()]
    status, out = AD.time_string(A, x, *Q[0], *Q[-1], True, 16, 0.004, 24)
    assert status == 0 and out[AD.HEADER.index("path_timed")] == 1.0
    n, order = int(out[6]), int(out[7])
    o = AD._OH + 3 * K
    br = out[o : o + n + 1]
    motion = PPoly(out[o + n + 1 : o + n + 1 + order * n * 2].reshape(order, n, 2), br)
    t = np.linspace(0.0, br[-1], int(br[-1] / 1e-5) + 2)
    tau = r2opt.InverseDynamics(ARM)(motion(t), motion.derivative()(t), motion.derivative(2)(t))
    assert np.max(np.abs(tau) / np.asarray(ARM.tau_max)) <= 1.0
