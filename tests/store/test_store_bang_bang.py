"""The bang-bang refinement (store.bang_bang, Planner.refine(..., shooting=True)): its dynamics, its motion, its
search and what refine does with it."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from test_store_adapt import check_answer

from r2opt.dynamics import forward_dynamics, inverse_dynamics
from r2opt.kernel_params import arm_params
from store import bang_bang as BB

#: queries of the 16-cell test store (points in the reachable disc, elbow-up)
QUERIES = (
    ((-1.0, -0.2), (1.4, 1.4)),
    ((0.45, 0.35), (-0.35, 0.5)),
    ((1.2, 0.4), (0.3, -1.1)),
    ((-0.6, 1.2), (0.9, -0.4)),
    ((1.6, -0.3), (-0.2, 1.5)),
    ((0.2, -1.4), (-1.1, 0.6)),
)


def test_accel_inverts_the_arms_dynamics(store16):
    """q̈ of the compiled forward dynamics against r2opt.dynamics (numpy's solve of the mass matrix), and τ back."""
    arm = store16.grid.arm
    prm = arm_params(arm)
    rng = np.random.default_rng(0)
    for _ in range(50):
        q, qd = rng.uniform(-np.pi, np.pi, 2), rng.uniform(-5.0, 5.0, 2)
        tau = rng.uniform(-1.0, 1.0, 2) * np.array(arm.tau_max)
        a = np.array(BB._accel(prm, *q, *qd, *tau))
        np.testing.assert_allclose(a, forward_dynamics(arm, q, qd, tau), rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(inverse_dynamics(arm, q, qd, a), tau, rtol=1e-10, atol=1e-10)


def test_lobes_merge_the_lightest_first():
    t = np.linspace(0.0, 1.0, 1001)
    # + lobe on [0, 0.4), a small − wiggle on [0.4, 0.45), + on [0.45, 0.6), − on [0.6, 1]
    tau = np.where(t < 0.4, 1.0, np.where(t < 0.45, -0.1, np.where(t < 0.6, 1.0, -1.0)))
    s, sw = BB.lobes(t, tau, 1)
    assert s == 1.0 and sw == pytest.approx([0.6], abs=1e-3)
    s, sw = BB.lobes(t, tau, 3)
    assert s == 1.0 and sw == pytest.approx([0.4, 0.45, 0.6], abs=1e-3)
    s, sw = BB.lobes(t, tau, 5)  # fewer lobes than asked: all of them
    assert len(sw) == 3
    s, sw = BB._start(t, tau, 5)  # short arcs added at the end, then at the start
    assert len(sw) == 5 and np.all(np.diff(sw) > 0) and s == -1.0


@pytest.fixture(scope="module")
def shot(planner16):
    """Refinements of QUERIES with and without shooting."""
    out = []
    for A, B in QUERIES:
        ans = planner16.query(A, B)
        out.append((ans, planner16.refine(ans), planner16.refine(ans, shooting=True)))
    return out


def test_shooting_is_never_worse_than_the_polish_and_keeps_the_ends(planner16, shot):
    arm = planner16.store.grid.arm
    sources = set()
    for ans, polished, r in shot:
        f = r.refinement
        assert f.shooting in BB.STATUS and f.source in ("answer", "polish", "shooting")
        assert r.duration <= polished.duration + 1e-12 and r.duration <= ans.duration + 1e-12
        figs = check_answer(r, arm, ans.q[0], ans.q[-1])
        assert figs.T == pytest.approx(f.objective_after, rel=1e-12)
        assert (f.source == "shooting") == (r.how["curve"] == "bang-bang")
        assert polished.refinement.shooting is None
        sources.add(f.source)
    assert "shooting" in sources


def test_a_shot_motion_holds_every_torque_at_its_limit(planner16, shot):
    """Between the switches |τ_i| = τ_i,max (1 − μ): the motion is bang-bang (its quintic pieces, to 1e-4 nearly
    everywhere, and never more than half the margin above the level)."""
    arm = planner16.store.grid.arm
    mu = float(planner16.answer.path_margin or planner16.answer.margin)
    for _, _, r in shot:
        if r.refinement.source != "shooting":
            continue
        S = r.sample(np.linspace(0.0, r.duration, 997))
        ratio = np.abs(S[:, 7:9]) / np.array(arm.tau_max)
        # away from the switches (where τ jumps) every sample sits at the level
        at = np.abs(ratio - (1.0 - mu)) < 1e-4
        assert at.mean() > 0.95
        assert ratio.max() <= 1.0 - mu / 2


def test_a_shot_motion_reaches_rest_at_the_goal_under_an_independent_integrator(planner16, shot):
    """The bang-bang torque law of a shot motion (its torques' signs on each piece; the pieces break at the
    switches), integrated by scipy's DOP853 through r2opt.dynamics, ends at rest at the goal (to the classical
    Runge-Kutta method's error at the motion's steps)."""
    arm = planner16.store.grid.arm
    done = 0
    for ans, _, r in shot:
        if r.refinement.source != "shooting":
            continue
        breaks = r.trajectory.poly.x
        mids = 0.5 * (breaks[:-1] + breaks[1:])
        level = np.abs(r.sample(mids)[:, 7:9]).max(axis=0)
        sign = np.sign(r.sample(mids)[:, 7:9])
        change = np.nonzero(np.any(np.diff(sign, axis=0) != 0, axis=1))[0] + 1
        edges = np.concatenate([[0.0], breaks[change], [breaks[-1]]])
        arcs = np.concatenate([[0], change])
        assert 3 <= len(arcs) <= 7  # one to three switches a joint
        x = np.array([*ans.q[0], 0.0, 0.0])
        for a, b, k in zip(edges[:-1], edges[1:], arcs):
            tau = sign[k] * level

            def rhs(_, y, tau=tau):
                return np.concatenate([y[2:], forward_dynamics(arm, y[:2], y[2:], tau)])

            x = solve_ivp(rhs, (a, b), x, method="DOP853", rtol=1e-12, atol=1e-13).y[:, -1]
        # the classical Runge-Kutta steps of 4 ms (BB.STEP) against DOP853 at 1e-12: 2e-5 rad over a 2 s motion
        assert np.abs(x[:2] - ans.q[-1]).max() < 1e-4 and np.abs(x[2:]).max() < 1e-3
        done += 1
    assert done


def test_shooting_is_deterministic(planner16, shot):
    ans, _, r = shot[0]
    again = planner16.refine(ans, shooting=True)
    assert np.array_equal(again._out, r._out)


def test_the_motion_is_c1_and_rests_exactly_at_its_ends(shot):
    """Each quintic piece ends where the next starts, in q and q̇ (q̈ jumps only at a switch), and the motion starts
    and ends at rest exactly at the requested configurations."""
    done = 0
    for ans, _, r in shot:
        if r.refinement.source != "shooting":
            continue
        p = r.trajectory.poly
        c, x = p.c, p.x
        assert c.shape[0] == 6 and np.all(np.diff(x) > 0)
        h = np.diff(x)[:-1]
        powers = h[None, :] ** np.arange(5, -1, -1)[:, None]  # (6, pieces − 1)
        for i in range(2):
            end_q = (c[:, :-1, i] * powers).sum(axis=0)
            end_v = (c[:-1, :-1, i] * np.arange(5, 0, -1)[:, None] * powers[1:]).sum(axis=0)
            np.testing.assert_allclose(end_q, c[5, 1:, i], rtol=0, atol=1e-12)
            np.testing.assert_allclose(end_v, c[4, 1:, i], rtol=0, atol=1e-9)
        assert np.array_equal(p(0.0), ans.q[0]) and np.abs(p(x[-1]) - ans.q[-1]).max() <= 1e-12
        assert np.abs(p.derivative()(np.array([0.0, x[-1]]))).max() <= 1e-12
        done += 1
    assert done


def test_shooting_is_refused_for_minimum_energy_and_takes_a_bool(planner16):
    from store_helpers import build_settings, small_settings

    from store import build_store

    ans = planner16.query((-1.0, -0.2), (1.4, 1.4))
    with pytest.raises(ValueError, match="True or False"):
        planner16.refine(ans, shooting="yes")
    energy = build_store(4, "energy", small_settings(), seed=2, workers=0, settings=build_settings())
    pe = energy.planner()
    a = pe.query((-1.0, -0.2), (1.4, 1.4))
    with pytest.raises(ValueError, match="minimum-time"):
        pe.refine(a, shooting=True)


def test_a_mirrored_answer_is_shot_as_its_twin(planner16):
    arm = planner16.store.grid.arm
    A, B = (-0.45, 0.35), (0.35, 0.5)
    ans = planner16.query(A, B, branch=-1)
    r = planner16.refine(ans, shooting=True)
    check_answer(r, arm, ans.q[0], ans.q[-1])
    assert r.duration <= planner16.refine(ans).duration + 1e-12


def test_an_answer_that_holds_the_arm_is_not_shot(planner16):
    ans = planner16.query((0.5, 0.5), (0.5, 0.5))
    r = planner16.refine(ans, shooting=True)
    assert r.refinement.shooting == "Not_Moving" and r.duration == 0.0 and not r.refinement.improved


def test_lobes_keep_n_plus_one_when_an_inner_merge_would_leave_n():
    """Four lobes + − + − of weights 5, 1, 5, 4 and n = 2: merging the light inner lobe would leave two lobes (one
    switch); the lighter end lobe goes instead, leaving three (two switches)."""
    t = np.linspace(0.0, 4.0, 4001)
    tau = np.select([t < 1, t < 2, t < 3], [5.0, -1.0, 5.0], -4.0)
    s, sw = BB.lobes(t, tau, 2)
    assert len(sw) == 2 and s == 1.0 and sw == pytest.approx([1.0, 2.0], abs=2e-3)


def test_a_nan_or_an_endless_start_is_refused_not_integrated(store16):
    prm = arm_params(store16.grid.arm)
    for T in (np.nan, np.inf, 1e9, -1.0):
        status, _ = BB.solve(prm, 0.1, 1.0, 0.5, 0.8, np.array([0.3, 0.4, 0.6, T]), 1, 1.0, -1.0, 0.002, 0.04, 1e-9)
        assert status == BB.ERR_START
    F = np.array([1e-3, np.nan, 0.0, 0.0])
    assert BB._norm(F) == np.inf and BB._norm(np.array([1e-3, -2e-3, 0.0, 0.0])) == 2e-3


def test_a_start_that_once_raised_in_a_linear_solve_returns_a_status(store16):
    """A start whose switches coincide (a review's fuzzing found numpy's LinAlgError raised out of the solver)."""
    prm = arm_params(store16.grid.arm)
    z0 = np.array([0.0, 0.9178075, 1.95971064, 1.95971064])
    status, z = BB.solve(prm, 2.09393321, -0.38735813, 2.09393206, -0.38735262, z0, 1, -1.0, -1.0, 0.02, BB.SEARCH_STEP,
                         1e-9)  # fmt: skip
    assert status in range(len(BB.STATUS))


def test_the_descent_ends_where_T_is_stationary_on_the_solutions(planner16, shot):
    """Where the switches outnumber the equations, the solution lowers T on the manifold F = 0 until T no longer
    falls along it: moving a little along the null space of F's Jacobian either way and back onto F = 0 does not
    shorten the motion by more than second order (solutions whose switches lie inside their arcs)."""
    prm = planner16._A
    checked = 0
    for ans, _, r in shot:
        if r.refinement.source != "shooting":
            continue
        start = ans if ans.duration <= 0 else r
        S = start.sample(np.linspace(0.0, start.duration, BB.SAMPLES))
        qa, qb = ans.q[0], ans.q[-1]
        for n1, n2 in ((2, 2), (3, 1), (3, 2)):
            s1, w1 = BB._start(S[:, 0], np.ascontiguousarray(S[:, 7]), n1)
            s2, w2 = BB._start(S[:, 0], np.ascontiguousarray(S[:, 8]), n2)
            status, z = BB.solve(prm, *qa, *qb, np.concatenate([w1, w2, [S[-1, 0]]]), n1, s1, s2, 0.002, 0.04, 1e-11)
            gaps = (
                np.diff(np.concatenate([[0.0], z[:n1], [z[-1]]])),
                np.diff(np.concatenate([[0.0], z[n1:-1], [z[-1]]])),
            )
            if status != BB.OK or min(g.min() for g in gaps) < 1e-2 * z[-1]:
                continue  # a switch at an end or at another: the descent stops at that bound, T falls across it
            lim1, lim2, ev, u1, u2 = BB._arrays(prm, 0.002, len(z))
            goal = np.array([*qb, 0.0, 0.0])
            F, J = np.empty(4), np.empty((4, len(z)))
            assert BB._residual(prm, *qa, z, n1, s1, s2, lim1, lim2, 0.04, goal, F, ev, u1, u2)
            assert BB._jacobian(prm, *qa, z, n1, s1, s2, lim1, lim2, 0.04, goal, F, J, ev, u1, u2)
            null = np.linalg.svd(J)[2][-1]  # a unit vector of J's null space
            T = z[-1]
            for sign in (1.0, -1.0):
                zp = z + sign * 1e-3 * T * null
                if BB.settle(prm, *qa, *qb, zp, n1, s1, s2, 0.002, 0.04, 1e-11):
                    # first order: |dT/dε| 1e-3 T would lower T by ~1e-3 T; second order leaves ~1e-6 T
                    assert zp[-1] >= T - 2e-4 * T, (n1, n2, zp[-1], T)
                    checked += 1
    assert checked


def test_the_descent_direction_keeps_F_and_lowers_T():
    """J d = 0 (F stays 0 to first order) and d · e_T = −|P e_T|² < 0 (T falls), for random 4 × nz Jacobians."""
    rng = np.random.default_rng(1)
    for nz in (5, 6, 7):
        J = rng.normal(size=(4, nz))
        d = BB._descent(J)
        np.testing.assert_allclose(J @ d, 0.0, atol=1e-12)
        e = np.zeros(nz)
        e[-1] = 1.0
        P = np.eye(nz) - J.T @ np.linalg.solve(J @ J.T, J)
        np.testing.assert_allclose(d, -P @ e, atol=1e-12)
        assert d[-1] < 0.0
    assert BB._descent(np.zeros((4, 5))).shape == (0,)
