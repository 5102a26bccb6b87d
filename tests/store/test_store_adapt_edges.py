"""Adapted answers at the edges of their numbers: moves of a few ulps, the seam of q1's range, the folded arm."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import r2opt
import store.adapt as AD
from r2opt import dense_figures_fast, forward, inverse

END_TOL = 1e-9
angle = st.floats(-np.pi, np.pi)


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(q1=angle, q2=angle, e=st.sampled_from([1e-15, 1e-13, 1e-12, 1e-10, 1e-8, 1e-6, 1e-5]),
       d=st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)))  # fmt: skip
def test_a_tiny_move_is_a_finite_feasible_motion_of_at_least_a_millisecond(planner16, q1, q2, e, d):
    """A move of 1e-15 … 1e-5 rad: its time law's segments would not register in floating point (the answer held
    NaNs) and its uniform timing's scale loses every digit (a 5e-8 s answer broke the limits by 9 %): the answer is
    finite, exact at both ends, dense-feasible and lasts at least ``MIN_DURATION``."""
    arm = planner16.store.grid.arm
    qa = np.array([q1, q2])
    qb = np.clip(qa + e * np.array(d), -np.pi, np.pi)
    if np.array_equal(qa, qb):
        return
    ans = planner16.query_configurations(qa, qb)
    assert np.isfinite(ans._out).all()
    assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL and np.max(np.abs(ans.q[-1] - qb)) <= END_TOL
    # held for zero time only where the move is below the seam's resolution: the mirror's images π − q1 of two ends
    # within SEAM of the seam both land on π
    assert ans.duration >= AD.MIN_DURATION * (1 - 1e-12) or np.max(np.abs(qb - qa)) <= r2opt.kinematics.SEAM
    traj = ans.trajectory
    assert np.max(np.abs(traj.q(ans.duration) - qb)) <= END_TOL
    assert dense_figures_fast(traj, arm).feasible


def test_angles_on_the_seam_have_one_representation():
    """Within r2opt.kinematics.SEAM of −π an angle is put on π, by numpy's wrap and the planner's compiled one alike,
    so the one-ulp differences of two atan2 implementations cannot put one configuration 2π apart."""
    for a in (-np.pi, -np.pi + 1e-15, -np.pi + 5e-13, np.pi, np.pi + 1e-15, 3 * np.pi):
        assert r2opt.wrap_angle(a) == np.pi == AD._wrap(a)
    for a in (-np.pi + 1e-9, 0.0, 1.0, np.pi - 1e-15):
        assert r2opt.wrap_angle(a) == AD._wrap(a) == pytest.approx(a, abs=1e-15)


def test_points_on_the_seam_start_where_their_inverse_kinematics_does(planner16):
    """A point whose configuration has q1 = π (made by forward kinematics, so that its inverse kinematics rounds to
    either side of the seam): the answer starts at r2opt.inverse's configuration, not 2π away."""
    arm = planner16.store.grid.arm
    rng = np.random.default_rng(3)
    for q2 in rng.uniform(-3.0, 3.0, 60):
        for q1 in (np.pi, np.nextafter(-np.pi, 0.0)):
            P = forward(arm, np.array([q1, q2]))
            branch = 1 if q2 >= 0 else -1
            qa = inverse(arm, P, branch)
            assert qa[0] > -np.pi + r2opt.kinematics.SEAM  # never on the seam's −π side
            # the compiled inverse kinematics (the C library's atan2) within rounding of numpy's, on the same side
            assert np.max(np.abs(np.array(AD._ik(arm.l1, arm.l2, *P, float(branch))) - qa)) <= 1e-12
            ans = planner16.query(P, (1.0, 1.0), branch=(branch, 1))
            assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL


def test_an_answer_at_minus_pi_can_be_replanned_from(planner16):
    """The joint range of a motion is [−π, π]: a configuration query accepts −π (an answer's own knot may sit there,
    the folded arm reached from the elbow-down side) and answers from it exactly."""
    arm = planner16.store.grid.arm
    for qa in ((-1.0585, -np.pi), (-np.pi, 0.5), (-np.pi, -np.pi)):
        ans = planner16.query_configurations(qa, (0.5, 1.0))
        assert np.array_equal(ans.q[0], qa) and dense_figures_fast(ans.trajectory, arm).feasible
    with pytest.raises(ValueError, match="joint range"):
        planner16.query_configurations((-np.pi - 1e-9, 0.0), (0.5, 1.0))
