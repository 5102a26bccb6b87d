"""Elbow-down answers as the mirror image of elbow-up ones (store.adapt, ``AnswerSettings.mirror``)."""

from __future__ import annotations

import logging

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from store_helpers import build_settings

import r2opt
from r2opt import dense_figures_fast, inverse, inverse_dynamics
from store import AnswerSettings, build_store, substore_goals

END_TOL = 1e-9
FLIP = np.array([-1.0, 1.0])


def _mirror_q(q):
    """(q1, q2) → (π − q1, −q2) wrapped into ]−π, π]."""
    q = np.asarray(q, dtype=float)
    return np.stack([np.angle(np.exp(1j * (np.pi - q[..., 0]))), -q[..., 1]], axis=-1)


def _random_points(arm, rng, n):
    r = arm.reach * np.sqrt(rng.uniform(0.01, 1.0, n))
    th = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([r * np.cos(th), r * np.sin(th)])


def _mirror_applies(arm, A, B):
    """The mirrored points' elbow-up q1 on one side of 0 (where the image can keep q1 inside ]−π, π])."""
    return (inverse(arm, A * FLIP)[0] < 0.0) == (inverse(arm, B * FLIP)[0] < 0.0)


@settings(max_examples=60, deadline=None)
@given(
    q=st.tuples(*[st.floats(-np.pi, np.pi)] * 2),
    qd=st.tuples(*[st.floats(-10.0, 10.0)] * 2),
    qdd=st.tuples(*[st.floats(-50.0, 50.0)] * 2),
)
def test_the_arms_dynamics_change_sign_under_the_mirror(q, qd, qdd):
    """τ(π − q1, −q2, −q̇, −q̈) = −τ(q, q̇, q̈): the premise of the mirrored answers, on r2opt's inverse dynamics
    (an unequal arm, so that no accident of equal links hides a term)."""
    arm = r2opt.Arm(l1=1.3, l2=0.7, m1=0.9, m2=0.4)
    q, qd, qdd = np.array(q), np.array(qd), np.array(qdd)
    tau = inverse_dynamics(arm, q, qd, qdd)
    tau_m = inverse_dynamics(arm, np.array([np.pi - q[0], -q[1]]), -qd, -qdd)
    assert np.allclose(tau_m, -tau, rtol=1e-12, atol=1e-9)


def test_elbow_down_answers_are_the_mirror_images_of_the_elbow_up_answers(store16):
    """Where the mirror applies the elbow-down answer is the image of the elbow-up answer between the mirrored
    points: the same duration, bit for bit, the same dense figures, q1 → π − q1 and q2 → −q2 at every instant,
    the requested ends exactly; where it does not, the answer is adapted directly and still exact and feasible."""
    pl = store16.planner()
    arm = store16.grid.arm
    rng = np.random.default_rng(21)
    pts = _random_points(arm, rng, 120).reshape(60, 2, 2)
    seen = {True: 0, False: 0}
    for A, B in pts:
        qa, qb = inverse(arm, A, -1), inverse(arm, B, -1)
        ans = pl.query(A, B, branch=-1)
        assert np.max(np.abs(ans.q[0] - qa)) <= END_TOL and np.max(np.abs(ans.q[-1] - qb)) <= END_TOL
        figs = dense_figures_fast(ans.trajectory, arm)
        assert figs.feasible
        applies = _mirror_applies(arm, A, B)
        mirrored = ans.how["mirrored"]
        seen[applies] += 1
        if not applies:
            assert not mirrored
            continue
        up = pl.query(A * FLIP, B * FLIP)
        q1 = up.trajectory.q(np.linspace(0.0, up.duration, 301))[:, 0]
        if q1.min() < 0.0 < q1.max():  # the elbow-up path crosses q1 = 0: its image would cross ±π
            assert not mirrored
            continue
        assert mirrored and ans.how["seed"] == up.how["seed"]
        assert ans.duration == up.duration
        ts = np.linspace(0.0, ans.duration, 97)
        assert np.allclose(ans.trajectory.q(ts), _mirror_q(up.trajectory.q(ts)), atol=1e-12)
        up_figs = dense_figures_fast(up.trajectory, arm)
        assert figs.E_a == pytest.approx(up_figs.E_a, rel=1e-9)
        assert figs.peak_ratio1 == pytest.approx(up_figs.peak_ratio1, rel=1e-9)
        assert figs.peak_ratio2 == pytest.approx(up_figs.peak_ratio2, rel=1e-9)
        # the feed-forward torque of the image is minus the elbow-up one
        for t in (0.1 * ans.duration, 0.5 * ans.duration):
            assert np.allclose(ans.sample(t)[7:], -np.array(up.sample(t)[7:]), atol=1e-9)
    assert seen[True] >= 10 and seen[False] >= 10


def test_configuration_queries_mirror_like_point_queries_and_the_mirror_can_be_turned_off(store16):
    """Elbow-down configurations are answered as their points on branch −1 are; ``mirror=False`` adapts the
    elbow-up answers directly, never mirrored, and is no faster in the median on the queries the mirror answers
    (equal where both are the straight joint line), and more than 1.5× slower on some."""
    pl = store16.planner()
    plain = store16.planner(answer=AnswerSettings(mirror=False))
    arm = store16.grid.arm
    rng = np.random.default_rng(4)
    T_mirror, T_direct = [], []
    for A, B in _random_points(arm, rng, 160).reshape(80, 2, 2):
        ans = pl.query(A, B, branch=-1)
        by_q = pl.query_configurations(inverse(arm, A, -1), inverse(arm, B, -1))
        assert by_q.how["mirrored"] == ans.how["mirrored"]
        assert by_q.duration == pytest.approx(ans.duration, rel=1e-9, abs=1e-12)
        direct = plain.query(A, B, branch=-1)
        assert not direct.how["mirrored"]
        assert np.max(np.abs(direct.q[-1] - inverse(arm, B, -1))) <= END_TOL
        if ans.how["mirrored"]:
            T_mirror.append(ans.duration)
            T_direct.append(direct.duration)
    assert len(T_mirror) >= 10
    ratio = np.array(T_direct) / np.array(T_mirror)
    # equal where both answers are the straight joint line (a same-cell pair's seed: the mirror is linear)
    assert np.median(ratio) >= 1.0 and np.sum(ratio > 1.5) >= 5
    # mixed branches and elbow-up ends are never mirrored
    A, B = (-1.0, -0.2), (1.4, 1.4)
    assert not pl.query(A, B).how["mirrored"] and not pl.query(A, B, branch=(-1, 1)).how["mirrored"]


def test_mirror_setting_is_checked():
    with pytest.raises(ValueError, match="mirror"):
        AnswerSettings(mirror=1)


def test_elbow_down_sub_stores_need_the_mirrored_goal_cells(store16, ga_settings, caplog):
    """``substore_goals(..., elbow_down=True)`` adds the mirrored goal cells: its sub-store answers elbow-down goals
    as the full store and does not warn; the plain sub-store lacks them, warns once naming ``elbow_down=True`` and
    still answers (directly, exact and feasible)."""
    grid = store16.grid
    arm = grid.arm
    rng = np.random.default_rng(2)
    G = np.array([0.9, 1.1])
    plain_goals = substore_goals(grid, [G], 0)
    goals = substore_goals(grid, [G], 0, elbow_down=True)
    assert set(plain_goals) < set(goals) and grid.cell_of(G * FLIP) in goals
    answer = AnswerSettings(neighbours=0)
    full = store16.planner(answer=answer)
    pts = _random_points(arm, rng, 300)
    by_mirror = {m: [A for A in pts if full.query(A, G, branch=-1).how["mirrored"] == m][:3] for m in (True, False)}
    starts = by_mirror[True] + by_mirror[False]
    assert len(starts) == 6
    sub = build_store(16, "time", ga_settings, seed=3, workers=0, goals=goals, settings=build_settings())
    thin = build_store(16, "time", ga_settings, seed=3, workers=0, goals=plain_goals, settings=build_settings())
    with caplog.at_level(logging.WARNING, logger="store.planner"):
        sub_pl = sub.planner(answer=answer)
        for A in starts:
            assert np.array_equal(full.query(A, G, branch=-1)._out, sub_pl.query(A, G, branch=-1)._out)
        assert not [r for r in caplog.records if r.name == "store.planner"]
        thin_pl = thin.planner(answer=answer)
        for A in by_mirror[True]:
            ans = thin_pl.query(A, G, branch=-1)
            assert not ans.how["mirrored"]
            assert np.max(np.abs(ans.q[-1] - inverse(arm, G, -1))) <= END_TOL
            assert dense_figures_fast(ans.trajectory, arm).feasible
    warned = [r for r in caplog.records if r.name == "store.planner"]
    assert len(warned) == 1 and "elbow_down=True" in warned[0].getMessage()


def test_a_mirrored_answer_refines_as_the_mirror_image_of_its_elbow_up_twin(store16):
    """refine of a mirrored answer: the image of the refined elbow-up answer to the mirrored points (the polisher's
    joint box is not mirror-symmetric, the dynamics are), never worse, feasible, at the elbow-down ends exactly."""
    pl = store16.planner()
    arm = store16.grid.arm
    rng = np.random.default_rng(12)
    checked = 0
    for A, B in _random_points(arm, rng, 80).reshape(40, 2, 2):
        ans = pl.query(A, B, branch=-1)
        if not ans.how["mirrored"] or ans.duration == 0.0:
            continue
        ref = pl.refine(ans)
        twin = pl.refine(pl.query(A * FLIP, B * FLIP))
        assert ref.duration <= ans.duration
        assert ref.duration == pytest.approx(twin.duration, rel=1e-6)
        assert ref.refinement.status == twin.refinement.status
        ts = np.linspace(0.0, ref.duration, 41)
        assert np.allclose(ref.trajectory.q(ts), _mirror_q(twin.trajectory.q(ts)), atol=1e-6)
        assert np.max(np.abs(ref.q[0] - inverse(arm, A, -1))) <= END_TOL
        assert np.max(np.abs(ref.q[-1] - inverse(arm, B, -1))) <= END_TOL
        assert dense_figures_fast(ref.trajectory, arm).feasible
        checked += 1
        if checked == 5:
            break
    assert checked == 5
