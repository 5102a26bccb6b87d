"""Kinematics, grid, collocation and GA on an arm with unequal links and masses.

With l1 = l2 and m1 = m2 a formula that swaps l1 and l2 (or m1 and m2) gives the same numbers; every
case here uses l1 = 1.3 m, l2 = 0.6 m, m1 = 0.8 kg, m2 = 0.3 kg, whose workspace is the annulus
0.7 ≤ |p| ≤ 1.9 m.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import r2opt
from r2opt import Arm

ARM = Arm(l1=1.3, l2=0.6, m1=0.8, m2=0.3)


def fk_longhand(q1, q2, l1=1.3, l2=0.6):
    """The tip position written out with the math module (independent of r2opt)."""
    return (l1 * math.cos(q1) + l2 * math.cos(q1 + q2), l1 * math.sin(q1) + l2 * math.sin(q1 + q2))


@pytest.mark.parametrize("q", [(0.3, 0.9), (-2.0, 1.7), (2.9, -0.4), (0.0, math.pi)])
def test_forward_and_elbow_known_answers(q):
    np.testing.assert_allclose(r2opt.forward(ARM, np.array(q)), fk_longhand(*q), rtol=0, atol=1e-15)
    np.testing.assert_allclose(r2opt.elbow(ARM, np.array(q)), (1.3 * math.cos(q[0]), 1.3 * math.sin(q[0])), atol=1e-15)


def test_forward_known_values():
    # q = (0, π/2): elbow at (l1, 0), link 2 straight up: p = (1.3, 0.6)
    np.testing.assert_allclose(r2opt.forward(ARM, np.array([0.0, math.pi / 2])), [1.3, 0.6], atol=1e-15)
    # q = (π/2, −π/2): elbow at (0, l1), link 2 along +x: p = (0.6, 1.3)
    np.testing.assert_allclose(r2opt.forward(ARM, np.array([math.pi / 2, -math.pi / 2])), [0.6, 1.3], atol=1e-15)


@pytest.mark.parametrize("p, branch, q", [
    ((1.3, 0.6), 1, (0.0, math.pi / 2)),
    ((0.6, 1.3), -1, (math.pi / 2, -math.pi / 2)),
    ((1.9, 0.0), 1, (0.0, 0.0)),
    ((-0.7, 0.0), 1, (math.pi, math.pi)),   # folded arm on the inner circle: q2 = π
])  # fmt: skip
def test_inverse_known_answers(p, branch, q):
    np.testing.assert_allclose(r2opt.inverse(ARM, np.array(p), branch=branch), q, atol=1e-7)


@st.composite
def annulus_points(draw):
    r = draw(st.floats(0.7 + 1e-9, 1.9 - 1e-9))
    a = draw(st.floats(-math.pi, math.pi))
    return np.array([r * math.cos(a), r * math.sin(a)])


@settings(max_examples=200, deadline=None)
@given(annulus_points(), st.sampled_from([1, -1]))
def test_ik_fk_round_trip_on_unequal_links(p, branch):
    q = r2opt.inverse(ARM, p, branch=branch)
    np.testing.assert_allclose(fk_longhand(*q), p, atol=1e-7)
    assert branch * q[1] >= -1e-12 or q[1] == math.pi
    # the elbow sits at distance l1 from the base and l2 from the tip
    e = r2opt.elbow(ARM, q)
    assert math.hypot(*e) == pytest.approx(1.3, abs=1e-12)
    assert math.hypot(*(p - e)) == pytest.approx(0.6, abs=1e-7)


@pytest.mark.parametrize("r, ok", [(0.69, False), (0.7, True), (1.9, True), (1.91, False)])
def test_workspace_is_the_annulus(r, ok):
    p = np.array([r * math.cos(0.4), r * math.sin(0.4)])
    assert bool(r2opt.reachable(ARM, p)) is ok
    if not ok:
        with pytest.raises(ValueError, match="out of reach"):
            r2opt.inverse(ARM, p)


def test_jacobian_known_answer():
    q1, q2 = 0.3, 0.9
    s1, c1, s12, c12 = math.sin(q1), math.cos(q1), math.sin(q1 + q2), math.cos(q1 + q2)
    want = [[-1.3 * s1 - 0.6 * s12, -0.6 * s12], [1.3 * c1 + 0.6 * c12, 0.6 * c12]]
    np.testing.assert_allclose(r2opt.jacobian(ARM, np.array([q1, q2])), want, atol=1e-15)


def test_gravity_known_answer():
    # G = (g (m1 + m2) l1 c1 + g m2 l2 c12, g m2 l2 c12)
    q1, q2 = 0.3, 0.9
    g2 = 9.81 * 0.3 * 0.6 * math.cos(q1 + q2)
    np.testing.assert_allclose(
        r2opt.gravity(ARM, np.array([q1, q2])), [9.81 * 1.1 * 1.3 * math.cos(q1) + g2, g2], rtol=1e-14
    )


def test_grid_on_unequal_links():
    from store import Grid

    g = Grid(16, ARM)
    assert g.width == pytest.approx(2 * 1.9 / 4)
    # (0.5, 0.5): ⌈(0.5 + 1.9)/0.95⌉ − 1 = 2 on both axes → cell 2·4 + 2 = 10, code 1010
    assert g.cell_of(np.array([0.5, 0.5])) == 10 and g.code(10) == "1010"
    # the four central cells' centres (±0.475, ±0.475) lie in the inner hole |p| < 0.7: their
    # representatives move out to the inner circle, the nearest reachable points of the cell
    for c in (5, 6, 9, 10):
        p = g.representative(c)
        assert math.hypot(*p) == pytest.approx(0.7, abs=2e-3)
        x0, x1, y0, y1 = g.bounds(c)
        assert x0 <= p[0] <= x1 and y0 <= p[1] <= y1
    reps = g.representatives[g.cells]
    r = np.hypot(reps[:, 0], reps[:, 1])
    assert np.all(r >= 0.7 - 1e-12) and np.all(r <= 1.9 + 1e-12)
    for _branch, b in ((1, 0), (-1, 1)):
        np.testing.assert_allclose(r2opt.forward(ARM, g.configs[g.cells, b]), reps, atol=1e-9)


def test_ga_on_unequal_links_scores_with_this_arm():
    from ga import GASettings, solve

    a, b = (-1.0, -0.4), (0.9, 1.2)
    r = solve(a, b, "time", GASettings.paper(generations=10, population=20), seed=5, arm=ARM)
    qs, qg = r2opt.inverse(ARM, np.array(a)), r2opt.inverse(ARM, np.array(b))
    np.testing.assert_allclose(r2opt.forward(ARM, np.stack([qs, qg])), [a, b], atol=1e-9)
    want = r2opt.evaluate_strings(r.x, qs, qg, ARM, GASettings.paper().spec("time"))
    assert r.breakdown.f == pytest.approx(float(want.f), rel=1e-12)
    # scored with the default arm instead, the same string has another fitness
    other = r2opt.evaluate_strings(r.x, qs, qg, Arm(), GASettings.paper().spec("time"))
    assert float(other.f) != pytest.approx(float(want.f), rel=1e-6)


@pytest.mark.slow
def test_collocation_on_unequal_links_ends_on_this_arm_and_meets_its_limits():
    from baselines import CollocationSettings, collocate

    a, b = np.array([1.5, -0.6]), np.array([-0.4, 1.5])
    r = collocate(a, b, "time", arm=ARM, settings=CollocationSettings(intervals=20))
    assert r.success
    tr = r.trajectory
    np.testing.assert_allclose(r2opt.forward(ARM, np.stack([tr.start, tr.end])), [a, b], atol=1e-7)
    f = r2opt.dense_figures(tr, ARM)
    assert 0.99 <= f.peak_ratio <= 1.01  # minimum time: a limit is reached, and met up to the nodes' spacing
    # measured T = 1.397 s at 20 intervals (the default arm takes 1.711 s on the same points)
    assert 1.3 < f.T < 1.5
