"""Known answers and distributions of the GA's random streams (ga/streams.py).

Known answers: the raw xoshiro256** outputs are compared with randomgen's ``Xoshiro256`` (randomgen
2.3.0, an independent C implementation of Blackman & Vigna's xoshiro256**, the generator of
https://prng.di.unimi.it/xoshiro256starstar.c), started from the same four state words; the uniform,
bounded-integer, Box–Muller and gap draws are then recomputed from those raw outputs with the
formulas of the module docstring.

Distributions: seeded, so every test is deterministic; goodness of fit at the 10⁻³ level (a correct
generator fails one such test in a thousand seeds, and the seeds below were not chosen to pass).
"""

import math

import numba
import numpy as np
import pytest
from scipy import stats

from ga import streams as S

randomgen = pytest.importorskip("randomgen", reason="randomgen (the reference xoshiro256**) is in the test extra")

LEVEL = 1e-3


@numba.njit
def raw_outputs(s, k):
    out = np.empty(k, np.uint64)
    for i in range(k):
        out[i] = S.next_u64(s)
    return out


def reference_raw(state, k):
    bg = randomgen.Xoshiro256(0)
    st = bg.state
    st["s"] = np.array(state, dtype=np.uint64)
    st["has_uint32"], st["uinteger"] = 0, 0
    bg.state = st
    return bg.random_raw(k)


def ref_uniforms(state, k):
    return [(int(r) >> 11) * 2.0**-53 for r in reference_raw(state, k)]


@pytest.mark.parametrize("seed", [0, 1, 2024, 2**40 + 7])
def test_raw_outputs_equal_the_reference_implementation(seed):
    state = S.stream_state(seed)
    s = state.copy()
    np.testing.assert_array_equal(raw_outputs(s, 1000), reference_raw(state, 1000))
    # the state advanced like the reference's: the next outputs still agree
    np.testing.assert_array_equal(raw_outputs(s, 5), reference_raw(state, 1005)[1000:])


def test_published_first_outputs_of_state_1_2_3_4():
    # xoshiro256** from s = (1, 2, 3, 4): the first output is rotl(s1·5, 7)·9 = rotl(10, 7)·9 = 11520 (by
    # hand); the reference C gives 0 and 1509978240 next
    got = raw_outputs(np.array([1, 2, 3, 4], np.uint64), 3)
    assert got.tolist() == [11520, 0, 1509978240]
    assert reference_raw([1, 2, 3, 4], 3).tolist() == got.tolist()


def test_uniform_and_below_from_the_raw_outputs():
    state = S.stream_state(11)
    raw = [int(r) for r in reference_raw(state, 200)]
    np.testing.assert_array_equal(S.uniform_block(state.copy(), 200), [(r >> 11) * 2.0**-53 for r in raw])
    for n in (1, 7, 100, 2**31 - 1):
        np.testing.assert_array_equal(S.below_block(state.copy(), n, 200), [((r >> 32) * n) >> 32 for r in raw])


def test_pair_draws_order():
    state = S.stream_state(12)
    u = ref_uniforms(state, 20)
    raw = [int(r) for r in reference_raw(state, 20)]
    uu, cc = S.pair_draws(state.copy(), 10, 7)
    np.testing.assert_array_equal(uu, u[0::2])
    np.testing.assert_array_equal(cc, [1 + (((r >> 32) * 7) >> 32) for r in raw[1::2]])


def _mutation_longhand(u, total, p):
    """The draw order of ``mutation_draws`` written out: gap, pair, gap, (spare), gap, pair, …"""
    inv = 1.0 / math.log1p(-p) if p < 1.0 else -0.0
    it = iter(u)

    def gap():
        return min(math.floor(math.log(1.0 - next(it)) * inv), total)

    pos, z, spare = [], [], None
    i = gap()
    while i < total:
        pos.append(i)
        if spare is not None:
            z.append(spare)
            spare = None
        else:
            u1, u2 = next(it), next(it)
            r = math.sqrt(-2.0 * math.log(1.0 - u1))
            z.append(r * math.cos(2.0 * math.pi * u2))
            spare = r * math.sin(2.0 * math.pi * u2)
        i += 1 + gap()
    return pos, z


@pytest.mark.parametrize("p", [0.05, 0.3, 1.0])
def test_mutation_draws_from_the_raw_outputs(p):
    state = S.stream_state(13)
    u = ref_uniforms(state, 4000)
    pos, z = S.mutation_draws(state.copy(), 300, p, S.inv_log1mp(p))
    want_pos, want_z = _mutation_longhand(u, 300, p)
    assert pos.tolist() == want_pos
    np.testing.assert_allclose(z, want_z, rtol=1e-14, atol=1e-14)
    if p == 1.0:
        assert pos.tolist() == list(range(300))


def test_stream_state_comes_from_the_seed_sequence():
    np.testing.assert_array_equal(S.stream_state(5), np.random.SeedSequence(5).generate_state(4, np.uint64))
    ss = np.random.SeedSequence(9, spawn_key=(3, 4))
    np.testing.assert_array_equal(S.stream_state(ss), ss.generate_state(4, np.uint64))
    assert S.stream_states([5, ss]).shape == (2, 4)
    with pytest.raises(ValueError, match="non-negative"):
        S.stream_state(-1)
    for bad in (True, "5", 2.0, None):  # a bool is not a seed, though it is an int
        with pytest.raises(ValueError, match="seed must be"):
            S.stream_state(bad)
    np.testing.assert_array_equal(S.stream_state(np.int64(5)), S.stream_state(5))
    # a Generator hands over four full-range 64-bit words
    want = np.random.default_rng(3).integers(0, 2**64, size=4, dtype=np.uint64)
    np.testing.assert_array_equal(S.stream_state(np.random.default_rng(3)), want)
    assert S.stream_state(np.random.default_rng(3)).dtype == np.uint64
    empty = S.stream_states([])
    assert empty.shape == (0, 4) and empty.dtype == np.uint64


# ---------------------------------------------------------------------------------- distributions
def test_uniforms_are_uniform():
    u = S.uniform_block(S.stream_state(101), 50_000)
    assert u.min() >= 0.0 and u.max() < 1.0
    assert abs(u.mean() - 0.5) < 4 * math.sqrt(1 / 12 / len(u))
    assert u.var() == pytest.approx(1 / 12, rel=0.01)
    assert stats.kstest(u, "uniform").pvalue > LEVEL


def test_below_is_uniform_on_its_range():
    n = 7
    c = S.below_block(S.stream_state(102), n, 21_000)
    assert c.min() == 0 and c.max() == n - 1
    counts = np.bincount(c, minlength=n)
    assert stats.chisquare(counts).pvalue > LEVEL


def test_normal_steps_are_standard_normal():
    # p = 1: every value mutates, so the steps are the Box–Muller stream itself (pairs, both used)
    _, z = S.mutation_draws(S.stream_state(103), 40_000, 1.0, S.inv_log1mp(1.0))
    n = len(z)
    assert n == 40_000
    assert abs(z.mean()) < 4 / math.sqrt(n)
    assert z.var() == pytest.approx(1.0, abs=4 * math.sqrt(2 / n))  # sd of the sample variance: √(2/n)
    assert stats.kstest(z, "norm").pvalue > LEVEL
    # the two halves of a pair are uncorrelated
    assert abs(np.corrcoef(z[0::2], z[1::2])[0, 1]) < 4 / math.sqrt(n / 2)


@pytest.mark.parametrize("p", [0.05, 0.2])
def test_mutation_gaps_are_geometric(p):
    total = int(20_000 / p)  # 20,000 mutations expected
    pos, _ = S.mutation_draws(S.stream_state(104), total, p, S.inv_log1mp(p))
    # each value is mutated with probability p: the count is Binomial(total, p)
    assert abs(len(pos) - p * total) < 4 * math.sqrt(total * p * (1 - p))
    gaps = np.diff(pos) - 1  # failures between successes: Geometric(p) on {0, 1, …}
    mean, var = (1 - p) / p, (1 - p) / p**2
    assert abs(gaps.mean() - mean) < 4 * math.sqrt(var / len(gaps))
    # the sample variance has relative sd √((κ − 1)/n), κ = 9 + p²/(1 − p) the geometric law's kurtosis
    assert gaps.var() == pytest.approx(var, rel=4 * math.sqrt((8 + p * p / (1 - p)) / len(gaps)))
    # goodness of fit on the classes 0 … K−1 and ≥ K (expected counts ≥ 5 in every class)
    K = int(np.log(5 / len(gaps)) / np.log(1 - p))
    observed = np.bincount(np.minimum(gaps, K), minlength=K + 1)
    pk = p * (1 - p) ** np.arange(K)
    expected = len(gaps) * np.append(pk, (1 - p) ** K)
    assert stats.chisquare(observed, expected).pvalue > LEVEL


def test_no_mutation_at_p_zero():
    pos, z = S.mutation_draws(S.stream_state(1), 100, 0.0, -1.0)
    assert len(pos) == 0 and len(z) == 0
