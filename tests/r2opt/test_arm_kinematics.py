import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import r2opt
from r2opt import Arm

ARM = Arm()


@pytest.mark.parametrize(
    "field, value",
    [
        ("l1", 0.0), ("l2", -1.0), ("m1", 0.0), ("m2", -0.5), ("tau1_max", 0.0),
        ("tau2_max", -5.0), ("dt_min", 0.0), ("l1", math.nan), ("m2", math.inf), ("g", -1.0),
    ],
)  # fmt: skip
def test_arm_rejects_bad_fields_naming_them(field, value):
    with pytest.raises(ValueError, match=field):
        Arm(**{field: value})


def test_arm_rejects_dt_bounds_out_of_order():
    with pytest.raises(ValueError, match="dt_min"):
        Arm(dt_min=1.0, dt_max=0.5)


def test_arm_defaults_and_round_trip():
    assert ARM.tau_max == (16.0, 5.0)
    assert ARM.reach == 2.0
    assert Arm.from_dict(ARM.to_dict()) == ARM
    with pytest.raises(ValueError, match="unknown"):
        Arm.from_dict({"l3": 1.0})


@st.composite
def disc_points(draw):
    r = draw(st.floats(0.0, 2.0))
    a = draw(st.floats(-math.pi, math.pi))
    return np.array([r * math.cos(a), r * math.sin(a)])


@settings(max_examples=300, deadline=None)
@given(disc_points(), st.sampled_from([1, -1]))
def test_ik_fk_round_trip_both_branches(p, branch):
    if np.hypot(*p) > ARM.reach:  # cos/sin round-off can push r = 2 a hair outside
        p = p * (ARM.reach / np.hypot(*p))
    q = r2opt.inverse(ARM, p, branch=branch)
    np.testing.assert_allclose(r2opt.forward(ARM, q), p, atol=1e-7)
    assert branch * q[1] >= -1e-12 or q[1] == math.pi  # folded arm: both branches meet
    assert np.all(q > -math.pi) and np.all(q <= math.pi)


@pytest.mark.parametrize("p", [(-2.0, -1.13e-15), (-2.0, 1e-300), (-2.0, 0.0), (-1.0, -1e-17)])
def test_ik_angles_stay_in_range_at_the_minus_x_axis(p):
    """Regression: arctan2 near −π plus the wrap once rounded q1 one ulp above π."""
    q = r2opt.inverse(ARM, np.array(p), branch=1)
    assert np.all(q > -math.pi) and np.all(q <= math.pi), q


def test_wrap_angle_rounding_edges():
    a = np.array([-np.pi, np.pi, np.nextafter(-np.pi, -4.0), 3 * np.pi, -3 * np.pi, np.nextafter(np.pi, 4.0)])
    w = r2opt.wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    assert w[0] == np.pi and w[1] == np.pi


def test_ik_batch_equals_single():
    rng = np.random.default_rng(1)
    r = 2.0 * np.sqrt(rng.uniform(size=50))
    a = rng.uniform(-np.pi, np.pi, 50)
    p = np.stack([r * np.cos(a), r * np.sin(a)], -1).reshape(5, 10, 2)
    qb = r2opt.inverse(ARM, p)
    assert qb.shape == (5, 10, 2)
    for idx in np.ndindex(5, 10):
        np.testing.assert_array_equal(qb[idx], r2opt.inverse(ARM, p[idx]))


def test_boundary_points_work():
    np.testing.assert_allclose(r2opt.inverse(ARM, [2.0, 0.0]), [0.0, 0.0], atol=1e-7)
    np.testing.assert_allclose(r2opt.forward(ARM, r2opt.inverse(ARM, [0.0, -2.0])), [0.0, -2.0], atol=1e-7)
    np.testing.assert_allclose(r2opt.forward(ARM, r2opt.inverse(ARM, [0.0, 0.0])), [0.0, 0.0], atol=1e-12)


@pytest.mark.parametrize("p", [[2.01, 0.0], [1.5, 1.5], [math.nan, 0.0], [0.0, math.inf], [-math.inf, 1.0]])
def test_bad_points_raise(p):
    with pytest.raises(ValueError, match="out of reach|not finite"):
        r2opt.inverse(ARM, p)


def test_bad_branch_and_shape():
    with pytest.raises(ValueError, match="branch"):
        r2opt.inverse(ARM, [1.0, 0.0], branch=0)
    with pytest.raises(ValueError, match="length 2"):
        r2opt.inverse(ARM, [1.0, 0.0, 0.0])


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(2)
    q = rng.uniform(-np.pi, np.pi, (20, 2))
    h = 1e-6
    num = np.stack(
        [(r2opt.forward(ARM, q + h * e) - r2opt.forward(ARM, q - h * e)) / (2 * h) for e in np.eye(2)], axis=-1
    )
    np.testing.assert_allclose(r2opt.jacobian(ARM, q), num, atol=1e-8)


def test_wrap_angle_half_open_interval():
    np.testing.assert_allclose(
        r2opt.wrap_angle([math.pi, -math.pi, 3 * math.pi, 0.5]), [math.pi, math.pi, math.pi, 0.5]
    )


def test_a_nan_point_is_reported_as_nan():
    with pytest.raises(ValueError, match=r"^point \(nan, 0\.5\) is not finite") as e:
        r2opt.inverse(ARM, [math.nan, 0.5])
    assert "np.float64" not in str(e.value)


@pytest.mark.parametrize(
    "p, match", [((1.0, 0.0, 0.0), "shape \\(3,\\)"), ("xy", "two numbers"), ((1.0, "x"), "two numbers")]
)
def test_as_point_refuses_anything_but_two_numbers(p, match):
    with pytest.raises(ValueError, match=match):
        r2opt.as_point(p, "start point")
    assert r2opt.as_point(np.array([1, 2])) == (1.0, 2.0)


@pytest.mark.parametrize("arm", [ARM, Arm(l1=1.3, l2=0.6)], ids=["equal", "unequal"])
def test_workspace_slack_is_one_part_in_1e12_and_its_edges_are_reachable(arm):
    """|p| ≤ R (1 + 1e-12) and |p| ≥ r (1 − 1e-12) − 1e-12, both edges included; IK stays finite there."""
    outer = arm.reach * (1.0 + 1e-12)
    inside = [outer, arm.reach * (1.0 + 0.9e-12)]
    outside = [arm.reach * (1.0 + 1.5e-12), arm.reach * (1.0 + 3e-12)]
    if arm.inner_reach > 0:
        inner = arm.inner_reach * (1.0 - 1e-12) - 1e-12
        inside += [inner, arm.inner_reach - 1.2e-12]
        outside += [arm.inner_reach - 2.5e-12, arm.inner_reach * (1.0 - 1e-9)]
    for r in inside:
        for p in ([r, 0.0], [0.0, -r]):
            assert r2opt.reachable(arm, p), r
            for branch in (1, -1):
                q = r2opt.inverse(arm, p, branch)
                assert np.all(np.isfinite(q)), (r, branch, q)
                np.testing.assert_allclose(r2opt.forward(arm, q), p, atol=1e-7)
    for r in outside:
        assert not r2opt.reachable(arm, [r, 0.0]), r
        with pytest.raises(ValueError, match="out of reach"):
            r2opt.inverse(arm, [r, 0.0])


def test_as_point_returns_two_python_floats_whatever_the_input():
    from r2opt import as_point

    for p in ((1.0, 2.0), (1, 2.0), (1.0, 2), [1.0, 2.0], np.array([1.0, 2.0]), (np.float32(1.0), 2.0)):
        x, y = as_point(p)
        assert (x, y) == (1.0, 2.0) and type(x) is float and type(y) is float
    with pytest.raises(ValueError, match="two numbers"):
        as_point((1.0,))
