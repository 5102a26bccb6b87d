"""The compiled barrier polish: its split of f equals the scorer, it reaches IPOPT's f, its pieces do what they say."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from ga import GASettings, solve
from ga.polish import BarrierPolisher, BarrierSettings, Polisher, PolishSettings, get_polisher, polisher_settings
from ga.polish.barrier_method import slack_floor
from ga.polish.residuals import penalised_f, residual_columns, residual_data, residual_jacobian
from ga.settings import POLISHERS
from r2opt import Arm, FitnessSpec, evaluate_strings, inverse

ARM = Arm()
A, B = (-1.0, -0.2), (1.4, 1.4)  # the paper's query
QS, QG = inverse(ARM, np.array(A)), inverse(ARM, np.array(B))
SPECS = [FitnessSpec(criterion=c, torque_term=t) for c in ("time", "energy") for t in ("paper", "dense")]
IDS = [f"{s.criterion}-{s.torque_term}" for s in SPECS]

angle = st.floats(-np.pi, np.pi, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    dt=st.floats(0.05, 1.6),
    q=st.lists(angle, min_size=14, max_size=14),
    ends=st.lists(angle, min_size=4, max_size=4),
    k=st.integers(0, 3),
)
def test_smooth_part_plus_penalties_is_the_fitness(dt, q, ends, k):
    spec = SPECS[k]
    x = np.array([dt, *q])
    ref = float(evaluate_strings(x, ends[:2], ends[2:], ARM, spec).f)
    assert penalised_f(x, np.array(ends[:2]), np.array(ends[2:]), residual_data(ARM, spec)) == pytest.approx(
        ref, rel=1e-12, abs=1e-12
    )


def _phi_and_c(X, qs, qg, rd):
    """Φ and c of strings X (N, L) by the column kernel."""
    from r2opt.kernel import columns_from_strings

    Z = columns_from_strings(X, qs, qg)
    N, n = X.shape[0], rd.spec.n
    phi, C = np.empty(N), np.empty((rd.n_rows, N))
    scratch = np.empty((2 * (n + 1), N))
    residual_columns(Z, N, rd.prm, rd.amom, rd.coef, phi, C, scratch, scratch.copy(), np.empty((8, N)))
    return phi, C


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_exact_derivatives_match_central_differences(spec):
    rng = np.random.default_rng(21)
    rd = residual_data(ARM, spec)
    L, n = spec.string_length, spec.n
    for _ in range(10):
        x = np.r_[rng.uniform(0.1, 1.5), rng.uniform(-3, 3, L - 1)]
        qs, qg = rng.uniform(-3, 3, 2), rng.uniform(-3, 3, 2)
        c, g, J = np.empty(rd.n_rows), np.empty(L), np.empty((rd.n_rows, L))
        phi = residual_jacobian(
            x, qs, qg, rd.prm, rd.W0, rd.W1, rd.W2, c, g, J, np.empty((n + 1, 2)), np.empty((n + 1, 14))
        )
        phi0, C0 = _phi_and_c(x[None], qs, qg, rd)
        assert phi == pytest.approx(phi0[0], rel=1e-12)
        np.testing.assert_allclose(c, C0[:, 0], rtol=1e-12, atol=1e-10)
        h = 6e-6 * np.maximum(np.abs(x), 1.0)
        E = np.eye(L) * h
        pp, Cp = _phi_and_c(x + E, qs, qg, rd)
        pm, Cm = _phi_and_c(x - E, qs, qg, rd)
        np.testing.assert_allclose(g, (pp - pm) / (2 * h), rtol=1e-6, atol=1e-7 * max(1.0, np.abs(g).max()))
        Jfd = (Cp - Cm) / (2 * h)
        np.testing.assert_allclose(J, Jfd, rtol=1e-6, atol=1e-7 * max(1.0, np.abs(J).max()))


@settings(max_examples=200, deadline=None)
@given(c=st.floats(-50, 50), lim=st.sampled_from([0.0, 5.0, 16.0]), w=st.floats(0.1, 10), mu=st.floats(1e-9, 1.0))
@example(c=5.0, lim=5.0, w=1.0, mu=1e-9)
@example(c=-16.0, lim=16.0, w=0.1, mu=1e-9)
def test_slack_floor_is_the_barrier_minimiser(c, lim, w, mu):
    u = slack_floor(c, lim, w, mu)
    a1, a2 = c - lim, -c - lim
    assert u > max(a1, a2, 0.0)  # strictly feasible
    # the slacks as u − a_k: (u − c) + lim cancels when |c| = lim and u ~ μ (found by hypothesis: c = lim = 5,
    # μ = 1e-9 gave a relative error of 4e-8 in the test's own gradient, not in the floor)
    t1, t2 = u - a1, u - a2
    grad = w - mu * (1.0 / t1 + 1.0 / t2 + 1.0 / u)
    curv = mu * (1.0 / t1**2 + 1.0 / t2**2 + 1.0 / u**2)
    assert abs(grad) <= 1e-9 * max(w, curv * u)


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_barrier_reaches_ipopts_fitness_from_a_ga_string(spec):
    ga = GASettings(torque_term=spec.torque_term, polish=False, generations=40)
    r = solve(A, B, spec.criterion, ga, seed=3)
    np.testing.assert_allclose(r.q_start, QS)
    x0 = r.x
    b = BarrierPolisher(ARM, spec).polish(x0, QS, QG)
    i = Polisher(ARM, spec).polish(x0, QS, QG)
    assert b.success and i.success
    assert b.improved and b.f_after < b.f_before
    # the same local optimum from the same start (both converge to ~1e-7 in the KKT conditions)
    assert b.f_after == pytest.approx(i.f_after, rel=1e-5)
    np.testing.assert_allclose(b.x, i.x, atol=2e-3)
    assert b.f_nlp == pytest.approx(b.f_after, rel=1e-6)


def test_settings_are_checked_and_pick_the_solver():
    for bad in ({"max_iter": 0}, {"tol": 0.0}, {"mu_init": float("nan")}, {"bound_push": 0.7}, {"bound_push": -1.0}):
        with pytest.raises(ValueError, match="BarrierSettings"):
            BarrierSettings(**bad)
    with pytest.raises(ValueError, match="polisher"):
        GASettings(polisher="newton")
    with pytest.raises(ValueError, match="unknown polisher"):
        polisher_settings("newton")
    assert {type(polisher_settings(name)) for name in POLISHERS} == {BarrierSettings, PolishSettings}
    spec = FitnessSpec()
    assert isinstance(get_polisher(ARM, spec), BarrierPolisher)  # the default
    assert isinstance(get_polisher(ARM, spec, settings=PolishSettings()), Polisher)
    assert get_polisher(ARM, spec, settings=BarrierSettings()) is get_polisher(ARM, spec)
    with pytest.raises(ValueError, match="BarrierSettings"):
        get_polisher(ARM, spec, settings={"tol": 1e-3})
    with pytest.raises(ValueError, match="dt_bounds"):
        BarrierPolisher(ARM, spec, dt_bounds=(0.5, 0.5))


def test_ga_polishes_with_the_polisher_its_settings_name():
    base = GASettings(generations=10, population=20)
    x_ga = solve(A, B, "time", base.with_(polish=False), seed=1).x  # the same GA, bit for bit
    spec = base.spec("time")
    for name, cls in (("barrier", BarrierPolisher), ("ipopt", Polisher)):
        r = solve(A, B, "time", base.with_(polisher=name), seed=1)
        alone = cls(ARM, spec, base.dt_bounds).polish(x_ga, r.q_start, r.q_goal)
        np.testing.assert_array_equal(r.x, alone.x)
        assert r.polish.status == alone.status and r.polish.iterations == alone.iterations
        assert r.breakdown.f <= r.breakdown_before_polish.f
