"""The numpy reference path: operators, determinism, batched == one by one, bad inputs."""

import numpy as np
import pytest

import r2opt
from ga import GASettings, solve, solve_many

ARM = r2opt.Arm()
A, B = (-1.0, -0.2), (1.4, 1.4)
REF = GASettings.paper(generations=30, backend="reference")


def _problems(n, seed=3):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.3, 1.9, size=(2 * n, 1))
    a = rng.uniform(-np.pi, np.pi, size=(2 * n, 1))
    q = r2opt.inverse(ARM, np.hstack([r * np.cos(a), r * np.sin(a)]))
    return q[:n], q[n:]


def test_same_seed_same_result_bit_for_bit():
    r1 = solve(A, B, "time", REF, seed=7)
    r2 = solve(A, B, "time", REF, seed=7)
    assert np.array_equal(r1.x, r2.x) and np.array_equal(r1.history_best, r2.history_best)
    r3 = solve(A, B, "time", REF, seed=8)
    assert not np.array_equal(r1.x, r3.x)


def test_batch_equals_one_by_one():
    qs, qg = _problems(4)
    seeds = [np.random.SeedSequence(5, spawn_key=(i, 2 * i)) for i in range(4)]
    batch = solve_many(qs, qg, "energy", REF, seeds)
    for i in range(4):
        one = solve(qs[i], qg[i], "energy", REF, seed=seeds[i], configurations=True)
        assert np.array_equal(one.x, batch[i].x)
        assert np.array_equal(one.history_best, batch.history_best[i])
        assert np.array_equal(one.history_mean, batch.history_mean[i])
        assert one.breakdown.f == batch.breakdown.f[i]


def test_history_elitism_bounds_and_breakdown():
    r = solve(A, B, "time", REF, seed=1)
    assert r.history_best.shape == (31,) and r.history_mean.shape == (31,)
    assert np.all(np.diff(r.history_best) <= 0.0)  # elitism: the best never gets worse
    assert np.all(r.history_mean >= r.history_best)
    assert r.evaluations == 100 + 30 * 99
    assert 0.05 <= r.x[0] <= 1.6 and np.all(np.abs(r.x[1:]) <= np.pi)
    b = r2opt.evaluate_strings(r.x, r.q_start, r.q_goal, ARM, REF.spec("time"))
    assert r.breakdown.f == b.f == r.history_best[-1]
    assert r.trajectory.duration == pytest.approx(8 * r.x[0])
    assert np.allclose(r.trajectory.start, r2opt.inverse(ARM, np.array(A)))


def test_zero_generations_is_the_best_of_the_initial_population():
    s = REF.with_(generations=0)
    r = solve(A, B, "time", s, seed=2)
    assert r.evaluations == 100 and r.history_best.shape == (1,)


def test_no_variation_keeps_the_selected_strings():
    # p_c = p_m = 0: the population only loses diversity; every string is one of the initial ones
    s = REF.with_(p_crossover=0.0, p_mutation=0.0, generations=10)
    r0 = solve(A, B, "time", s.with_(generations=0), seed=4)
    r = solve(A, B, "time", s, seed=4)
    assert np.array_equal(r.x, r0.x)


@pytest.mark.parametrize(
    "call, word",
    [
        (lambda: solve((3.0, 0.0), B, "time", REF), "out of reach"),
        (lambda: solve((np.nan, 0.0), B, "time", REF), "not finite"),
        (lambda: solve(A, B, "speed", REF), "criterion"),
        (lambda: solve_many(np.zeros((2, 2)), np.zeros((3, 2)), "time", REF, [0, 1]), "rows"),
        (lambda: solve_many(np.zeros((2, 2)), np.zeros((2, 2)), "time", REF, [0]), "seeds"),
        (lambda: solve_many(np.full((1, 2), np.inf), np.zeros((1, 2)), "time", REF, [0]), "not finite"),
        (lambda: solve(A, B, "time", REF, seed=-1), "seed"),
        (lambda: solve(A, B, "time", REF, seed="x"), "seed"),
        (lambda: solve_many(np.zeros((1, 3)), np.zeros((1, 3)), "time", REF, [0]), "shape"),
    ],
)
def test_bad_inputs_raise(call, word):
    with pytest.raises(ValueError, match=word):
        call()


@pytest.mark.parametrize("backend", ["reference", "fast"])
def test_empty_batch(backend):
    b = solve_many(np.zeros((0, 2)), np.zeros((0, 2)), "time", REF.with_(backend=backend), [])
    assert len(b) == 0 and b.x.shape == (0, 15) and b.history_best.shape == (0, 31)
