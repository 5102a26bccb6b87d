"""The polishers (IPOPT and the compiled barrier method): the transcription equals the scorer, a polish never
ends worse, it reports its status, it is deterministic."""

from __future__ import annotations

import numpy as np
import pytest

from ga.polish import (
    SUCCESS_STATUS,
    BarrierPolisher,
    BarrierSettings,
    Polisher,
    PolishResult,
    PolishSettings,
    fitness_function,
    get_polisher,
    polish,
)
from r2opt import Arm, FitnessSpec, Weights, evaluate_strings, inverse

ARM = Arm()
QS = inverse(ARM, np.array([-1.0, -0.2]))  # the paper's query A -> B
QG = inverse(ARM, np.array([1.4, 1.4]))
SPECS = [FitnessSpec(criterion=c, torque_term=t) for c in ("time", "energy") for t in ("paper", "dense")]
IDS = [f"{s.criterion}-{s.torque_term}" for s in SPECS]
KINDS = {"ipopt": (Polisher, PolishSettings), "barrier": (BarrierPolisher, BarrierSettings)}


def random_strings(rng: np.random.Generator, k: int, m: int = 7, dt=(0.05, 1.6)) -> np.ndarray:
    return np.concatenate([rng.uniform(*dt, (k, 1)), rng.uniform(-np.pi, np.pi, (k, 2 * m))], axis=1)


def random_configurations(rng: np.random.Generator, k: int) -> np.ndarray:
    return rng.uniform(-np.pi, np.pi, (k, 2))


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_transcribed_fitness_equals_evaluate_strings(spec):
    rng = np.random.default_rng(11)
    X, QA, QB = random_strings(rng, 40), random_configurations(rng, 40), random_configurations(rng, 40)
    F = fitness_function(ARM, spec)
    got = np.array([float(F(x, a, b)) for x, a, b in zip(X, QA, QB)])
    ref = evaluate_strings(X, QA, QB, ARM, spec).f
    np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-12)


@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_nlp_objective_at_tight_slacks_is_the_fitness_and_feasible(spec):
    rng = np.random.default_rng(12)
    P = Polisher(ARM, spec)
    for x, a, b in zip(random_strings(rng, 15), random_configurations(rng, 15), random_configurations(rng, 15)):
        p = np.concatenate([a, b])
        z = P._start_point(x, p)
        obj, g = (np.asarray(v, dtype=float).ravel() for v in P._nlp_fg(z, p))
        f = float(evaluate_strings(x, a, b, ARM, spec).f)
        assert obj[0] == pytest.approx(f, rel=1e-12, abs=1e-12)
        scale = 1.0 + np.abs(g)
        assert np.all(g >= P._lbg - 1e-12 * scale) and np.all(g <= P._ubg + 1e-12 * scale)


def test_slacks_left_out_when_their_weight_is_zero():
    full = Polisher(ARM, FitnessSpec(criterion="energy"))
    bare = Polisher(ARM, FitnessSpec(criterion="energy", weights=Weights(1.0, 1e-3, 1e-5, 1e-2, 0.0, 0.0)))
    n_x = FitnessSpec().string_length
    assert full._layout.size == n_x + 2 * 8 + 2 * 33 + 8  # e (2 per interval), s (2 per dense point), delta
    assert bare._layout.size == n_x + 2 * 8


def _assert_local_minimum(x, spec, dt_bounds, directions=10):
    """First-order optimality seen from outside the solver: no step of 1e-4 or 1e-3 along random unit
    directions (kept inside the string's box) lowers f. At a KKT point of the slack problem f rises along
    every feasible direction (f is piecewise smooth: its kinks only add to the rise)."""
    f0 = float(evaluate_strings(x, QS, QG, ARM, spec).f)
    lo = np.r_[dt_bounds[0], np.full(len(x) - 1, -np.pi)]
    hi = np.r_[dt_bounds[1], np.full(len(x) - 1, np.pi)]
    d = np.random.default_rng(0).normal(size=(directions, len(x)))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    for h in (1e-4, 1e-3):
        y = np.clip(x + h * d, lo, hi)
        f = evaluate_strings(y, QS, QG, ARM, spec).f
        assert np.all(f >= f0 - 1e-12 * (1 + abs(f0))), (h, f.min() - f0)


@pytest.mark.parametrize("kind", sorted(KINDS))
@pytest.mark.parametrize("spec", SPECS, ids=IDS)
def test_polish_improves_random_strings_to_a_kkt_point(spec, kind):
    rng = np.random.default_rng(13)
    P = get_polisher(ARM, spec, settings=KINDS[kind][1]())
    X = random_strings(rng, 6)
    results = P.polish_many(X, QS, QG)
    assert sum(r.success for r in results) >= 5  # the solver reaches its KKT tolerance from random starts
    for x, r in zip(X, results):
        assert isinstance(r, PolishResult)
        assert r.success == (r.status == SUCCESS_STATUS)
        assert r.iterations > 0 and r.time > 0
        assert r.improved and r.f_after < 0.5 * r.f_before  # random strings are far from any optimum
        assert r.f_before == float(evaluate_strings(x, QS, QG, ARM, spec).f)
        assert r.f_after == float(evaluate_strings(r.x, QS, QG, ARM, spec).f)
        # the slacks are tight at a solution up to the barrier gap: the solver's objective is the fitness
        if r.success:
            assert r.f_nlp == pytest.approx(r.f_after, rel=1e-6, abs=1e-9)
            _assert_local_minimum(r.x, spec, P.dt_bounds)
        assert P.dt_bounds[0] <= r.x[0] <= P.dt_bounds[1]
        assert np.all(np.abs(r.x[1:]) <= np.pi)


def test_polishing_a_polished_string_never_loses():
    # IPOPT starts from the interior (slacks pushed off their bounds), so a second polish may
    # reach another, better basin; it may never return something worse
    spec = FitnessSpec(criterion="time")
    rng = np.random.default_rng(14)
    for x in random_strings(rng, 3):
        first = polish(x, QS, QG, ARM, spec)
        again = polish(first.x, QS, QG, ARM, spec)
        assert again.success and again.f_before == first.f_after
        assert again.f_after <= first.f_after


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_a_failed_solve_is_a_status_and_never_ends_worse(kind):
    spec = FitnessSpec(criterion="time")
    cls, settings = KINDS[kind]
    P = cls(ARM, spec, settings=settings(max_iter=2))
    rng = np.random.default_rng(15)
    X = random_strings(rng, 5)
    for x, r in zip(X, P.polish_many(X, QS, QG)):
        assert r.status == "Maximum_Iterations_Exceeded" and not r.success
        assert r.iterations == 2
        assert r.f_after <= r.f_before
        if not r.improved:
            np.testing.assert_array_equal(r.x, x)
            assert r.f_after == r.f_before


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_polish_is_deterministic_and_batched_equals_one_by_one(kind):
    spec = FitnessSpec(criterion="energy")
    cls = KINDS[kind][0]
    P = cls(ARM, spec)
    rng = np.random.default_rng(16)
    X = random_strings(rng, 4)
    QA, QB = random_configurations(rng, 4), random_configurations(rng, 4)
    batch = P.polish_many(X, QA, QB)
    by_index = {i: P.polish(X[i], QA[i], QB[i]) for i in (3, 1, 0, 2)}  # another order, same solver
    single = [by_index[i] for i in range(4)]
    fresh = cls(ARM, spec).polish_many(X, QA, QB)
    for a, b, c in zip(batch, single, fresh):
        np.testing.assert_array_equal(a.x, b.x)
        np.testing.assert_array_equal(a.x, c.x)
        assert a.f_after == b.f_after == c.f_after and a.iterations == b.iterations == c.iterations


def test_get_polisher_builds_once_per_arguments():
    spec = FitnessSpec(criterion="time", torque_term="paper")
    a = get_polisher(ARM, spec)
    assert get_polisher(ARM, FitnessSpec(criterion="time", torque_term="paper")) is a
    assert get_polisher(ARM, spec, dt_bounds=[0.05, 1.6]) is a
    assert get_polisher(ARM, spec, settings=PolishSettings(tol=1e-8)) is not a
    opts = {"mu_strategy": "adaptive"}
    b = get_polisher(ARM, spec, settings=PolishSettings(ipopt_options=opts))
    opts["mu_strategy"] = "monotone"  # the settings hold their own copy
    assert get_polisher(ARM, spec, settings=PolishSettings(ipopt_options={"mu_strategy": "adaptive"})) is b
    assert b.settings.options()["mu_strategy"] == "adaptive"


def test_bounds_follow_dt_bounds():
    spec = FitnessSpec(criterion="time", torque_term="paper")
    r = polish(np.r_[0.5, np.zeros(14)], QS, QG, ARM, spec, dt_bounds=(0.3, 0.6))
    assert 0.3 <= r.x[0] <= 0.6
    assert r.f_after <= r.f_before


def test_bad_input_is_a_value_error():
    P = get_polisher(ARM, FitnessSpec())
    x = np.r_[0.5, np.zeros(14)]
    with pytest.raises(ValueError, match="shape"):
        P.polish(x[:-1], QS, QG)
    with pytest.raises(ValueError, match="NaN"):
        P.polish(np.r_[np.nan, x[1:]], QS, QG)
    with pytest.raises(ValueError, match="Δt"):
        P.polish(np.r_[2.0, x[1:]], QS, QG)
    with pytest.raises(ValueError, match=r"angle x\[3\]"):
        P.polish(np.r_[0.5, 0.0, 0.0, 4.0, np.zeros(11)], QS, QG)
    with pytest.raises(ValueError, match="q_start"):
        P.polish(x, [0.0, np.inf], QG)
    with pytest.raises(ValueError, match="X must"):
        P.polish_many(x, QS, QG)
    with pytest.raises(ValueError, match="dt_bounds"):
        Polisher(ARM, FitnessSpec(), dt_bounds=(0.0, 1.0))
    with pytest.raises(ValueError, match="max_iter"):
        PolishSettings(max_iter=0)
    with pytest.raises(ValueError, match="tol"):
        PolishSettings(tol=-1.0)
    with pytest.raises(ValueError, match="unknown"):
        polish(x, QS, QG, ARM, FitnessSpec(), foo=1)


def test_multistart_strings_are_seeded_lines_then_random():
    from ga.polish import multistart_strings

    X = multistart_strings(np.random.default_rng(3), 5, QS, QG, n_lines=2)
    Y = multistart_strings(np.random.default_rng(3), 5, QS, QG, n_lines=2)
    np.testing.assert_array_equal(X, Y)
    assert X.shape == (7, 15)
    np.testing.assert_allclose(X[:2, 0], [0.05, 1.6])
    np.testing.assert_allclose(X[0, 1:].reshape(7, 2)[3], QS + 0.5 * (QG - QS))  # q^4, the midpoint
    assert np.all((X[2:, 0] >= 0.05) & (X[2:, 0] <= 1.6)) and np.all(np.abs(X[:, 1:]) <= np.pi)
    with pytest.raises(ValueError, match="start string"):
        multistart_strings(np.random.default_rng(3), 0, QS, QG, n_lines=0)


def test_multistart_keeps_the_best_of_its_runs():
    from ga.polish import multistart

    P = get_polisher(ARM, FitnessSpec(criterion="time", torque_term="paper"))
    best, results = multistart(P, QS, QG, np.random.default_rng(4), n_random=4, n_lines=2)
    assert len(results) == 6
    assert any(best is r for r in results)
    assert best.f_after < min(r.f_before for r in results)  # the polish improved on the best start
