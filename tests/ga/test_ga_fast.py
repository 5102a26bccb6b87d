"""The compiled GA: same streams and algorithm as the reference, batched == one by one, threads."""

import numpy as np
import pytest

import r2opt
from ga import GASettings, solve, solve_many
from ga import streams as S
from ga.fast import evolve_fast

ARM = r2opt.Arm()
A, B = (-1.0, -0.2), (1.4, 1.4)


def _problems(n, seed=3):
    rng = np.random.default_rng(seed)
    r = rng.uniform(0.3, 1.9, size=(2 * n, 1))
    a = rng.uniform(-np.pi, np.pi, size=(2 * n, 1))
    q = r2opt.inverse(ARM, np.hstack([r * np.cos(a), r * np.sin(a)]))
    return q[:n], q[n:]


@pytest.mark.parametrize("term", ["paper", "dense"])
@pytest.mark.parametrize("criterion", ["time", "energy"])
def test_fast_equals_reference_on_the_same_streams(term, criterion):
    s = GASettings(torque_term=term, polish=False, generations=40)
    qs, qg = _problems(3)
    seeds = [11, 12, 13]
    fast = solve_many(qs, qg, criterion, s, seeds)
    ref = solve_many(qs, qg, criterion, s.with_(backend="reference"), seeds)
    # the same draws and fitness equal to ~1e-15: on these problems every choice is the same
    assert np.array_equal(fast.x, ref.x)
    assert np.array_equal(fast.f, ref.f)
    np.testing.assert_allclose(fast.history_best, ref.history_best, rtol=1e-12)
    np.testing.assert_allclose(fast.history_mean, ref.history_mean, rtol=1e-12)


def test_streams_advance_identically():
    s = GASettings.paper(generations=15)
    qs, qg = _problems(2)
    a, b = S.stream_states([5, 6]), S.stream_states([5, 6])
    from ga.reference import evolve_reference

    evolve_fast(a, qs, qg, ARM, s.spec("time"), s)
    evolve_reference(b, qs, qg, ARM, s.spec("time"), s)
    assert np.array_equal(a, b)


def test_batch_equals_one_by_one_and_threads():
    s = GASettings(polish=False, generations=25)
    qs, qg = _problems(5)
    seeds = [np.random.SeedSequence(9, spawn_key=(i, i + 1)) for i in range(5)]
    batch = solve_many(qs, qg, "time", s, seeds)
    for i in range(5):
        one = solve(qs[i], qg[i], "time", s, seed=seeds[i], configurations=True)
        assert np.array_equal(one.x, batch.x[i]) and np.array_equal(one.history_best, batch.history_best[i])
    for threads in (1, 2):
        st = S.stream_states(seeds)
        x, f, hb, hm = evolve_fast(st, qs, qg, ARM, s.spec("time"), s, threads=threads)
        assert np.array_equal(x, batch.x)
        assert np.array_equal(hb, batch.history_best) and np.array_equal(hm, batch.history_mean)


def test_progress_reports_problems_done():
    calls = []
    s = GASettings.paper(generations=2)
    qs, qg = _problems(40)
    solve_many(qs, qg, "energy", s, list(range(40)), progress=lambda d, t: calls.append((d, t)))
    assert calls[-1] == (40, 40) and [d for d, _ in calls] == sorted(d for d, _ in calls)


def test_fast_and_reference_reach_the_same_quality():
    # over 8 problems x 2 seeds, the median best f of the two paths within 1 %
    s = GASettings.paper(generations=60)
    qs, qg = _problems(8, seed=21)
    qs, qg = np.repeat(qs, 2, axis=0), np.repeat(qg, 2, axis=0)
    seeds = list(range(16))
    f_fast = solve_many(qs, qg, "energy", s, seeds).f
    f_ref = solve_many(qs, qg, "energy", s.with_(backend="reference"), seeds).f
    assert abs(np.median(f_fast) / np.median(f_ref) - 1.0) < 0.01


def test_no_mutation_and_full_mutation():
    qs, qg = _problems(1)
    for pm in (0.0, 1.0):
        s = GASettings.paper(generations=5, p_mutation=pm)
        f = solve_many(qs, qg, "time", s, [3])
        r = solve_many(qs, qg, "time", s.with_(backend="reference"), [3])
        assert np.array_equal(f.x, r.x)
        assert 0.05 <= f.x[0, 0] <= 1.6 and np.all(np.abs(f.x[0, 1:]) <= np.pi)


@pytest.mark.parametrize(
    "kw",
    [
        dict(m=3, population=11, tournament=2),
        dict(m=7, population=10, tournament=1, p_crossover=1.0, p_mutation=0.2),
        dict(m=5, population=30, dt_bounds=(0.2, 0.9), weights=r2opt.Weights(1.0, 0.1, 0.0, 0.3, 0.2, 3.0)),
    ],
)
@pytest.mark.parametrize("term", ["paper", "dense"])
def test_fast_equals_reference_for_other_settings(kw, term):
    s = GASettings(torque_term=term, polish=False, generations=25, **kw)
    qs, qg = _problems(2, seed=8)
    fast = solve_many(qs, qg, "energy", s, [1, 2])
    ref = solve_many(qs, qg, "energy", s.with_(backend="reference"), [1, 2])
    assert np.array_equal(fast.x, ref.x)
    lo, hi = s.dt_bounds
    assert np.all((fast.x[:, 0] >= lo) & (fast.x[:, 0] <= hi))
