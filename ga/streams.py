"""Per-problem random streams: xoshiro256** in numba, shared by the fast and the reference path.

Each problem owns one stream, a ``uint64[4]`` state derived from its seed alone through
:class:`numpy.random.SeedSequence` (``generate_state(4, uint64)``). Both GA paths draw the same
numbers in the same order from it, so a batch of problems and the same problems one by one see
identical streams, and the reference and the fast path implement the same random algorithm.
numpy's :class:`~numpy.random.Generator` cannot be called per value from compiled loops without
a large overhead (measured in docs/ga.md); xoshiro256** (Blackman & Vigna) is a few integer
operations per draw.

Draws (all from the 64-bit output ``r``):

* uniform  u = (r >> 11) · 2⁻⁵³ ∈ [0, 1)
* below(n) = ((r >> 32) · n) >> 32 ∈ {0 … n−1}   (Lemire's multiply-shift; bias < n / 2³²)
* normals  (z1, z2) = √(−2 ln(1 − u1)) · (cos 2π u2, sin 2π u2)   (Box–Muller, a pair per two
  uniforms; a mutation loop uses the second of a pair for its next mutation, and drops an
  unused one at its end)
* gap(p)   = ⌊ln(1 − u) / ln(1 − p)⌋              (failures before the next success of a
  Bernoulli(p) sequence: drawing the gap to the next mutated value replaces one draw per value)
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from r2opt.kernel_ops import sincos

__all__ = ["stream_state", "stream_states", "uniform_block", "below_block", "pair_draws", "mutation_draws"]

_U64 = nb.uint64
_M11 = np.uint64(11)
_M32 = np.uint64(32)
_TWO53 = 1.0 / 9007199254740992.0


def stream_state(seed) -> np.ndarray:
    """The ``uint64[4]`` xoshiro256** state of one problem from an int, a SeedSequence or a Generator."""
    if isinstance(seed, np.random.SeedSequence):
        ss = seed
    elif isinstance(seed, np.random.Generator):
        return _nonzero(seed.integers(0, 2**64, size=4, dtype=np.uint64, endpoint=False))
    elif isinstance(seed, (int, np.integer)) and not isinstance(seed, bool):
        if seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
        ss = np.random.SeedSequence(int(seed))
    else:
        raise ValueError(f"seed must be an int, a numpy SeedSequence or a Generator, got {type(seed).__name__}")
    return _nonzero(ss.generate_state(4, np.uint64))


def _nonzero(s: np.ndarray) -> np.ndarray:
    s = np.array(s, dtype=np.uint64)
    if not s.any():  # the one state xoshiro cannot leave
        s[0] = 1
    return s


def stream_states(seeds) -> np.ndarray:
    """States (P, 4) of a sequence of seeds."""
    return np.stack([stream_state(s) for s in seeds]) if len(seeds) else np.zeros((0, 4), np.uint64)


@nb.njit(inline="always")
def _rotl(x, k):
    return (x << _U64(k)) | (x >> _U64(64 - k))


@nb.njit(inline="always")
def next_u64(s):
    """One xoshiro256** output; advances ``s`` (uint64[4]) in place."""
    s0, s1, s2, s3 = s[0], s[1], s[2], s[3]
    result = _rotl(s1 * _U64(5), 7) * _U64(9)
    t = s1 << _U64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    s[0], s[1], s[2], s[3] = s0, s1, s2, s3
    return result


@nb.njit(inline="always")
def uniform(s):
    return float(next_u64(s) >> _M11) * _TWO53


@nb.njit(inline="always")
def below(s, n):
    return np.int64(((next_u64(s) >> _M32) * _U64(n)) >> _M32)


@nb.njit(inline="always")
def normal_pair(s):
    """Two independent N(0, 1) values from two uniforms (Box–Muller)."""
    r = math.sqrt(-2.0 * math.log(1.0 - uniform(s)))
    sn, cs = sincos(2.0 * math.pi * uniform(s))
    return r * cs, r * sn


@nb.njit(inline="always")
def gap(s, inv_log1mp, cap):
    """⌊ln(1−u)/ln(1−p)⌋ capped at ``cap`` (``inv_log1mp`` = 1/ln(1−p) < 0)."""
    g = math.floor(math.log(1.0 - uniform(s)) * inv_log1mp)
    return np.int64(g) if g < cap else np.int64(cap)


def inv_log1mp(p: float) -> float:
    """1/ln(1 − p) for 0 < p ≤ 1 (−0.0 at p = 1: every value mutates)."""
    return 1.0 / math.log1p(-p) if p < 1.0 else -0.0


@nb.njit(cache=True)
def uniform_block(s, k):
    """k uniforms in [0, 1)."""
    out = np.empty(k)
    for i in range(k):
        out[i] = uniform(s)
    return out


@nb.njit(cache=True)
def below_block(s, n, k):
    """k integers in {0 … n−1}."""
    out = np.empty(k, np.int64)
    for i in range(k):
        out[i] = below(s, n)
    return out


@nb.njit(cache=True)
def pair_draws(s, npairs, m):
    """Per pair of parents, in order: u (cross if u < p_c) then the cut gene c ∈ {1 … m}."""
    u = np.empty(npairs)
    c = np.empty(npairs, np.int64)
    for i in range(npairs):
        u[i] = uniform(s)
        c[i] = 1 + below(s, m)
    return u, c


@nb.njit(cache=True)
def mutation_draws(s, total, p, inv_log1mp):
    """Mutated positions among ``total`` values (Bernoulli(p) each, by gap sampling) and their N(0, 1)
    steps, in the order drawn: gap, normal pair, gap, (spare), gap, normal pair, …, until a gap
    runs past the end."""
    pos = np.empty(total, np.int64)
    z = np.empty(total)
    k = 0
    if p <= 0.0 or total <= 0:
        return pos[:0], z[:0]
    spare = 0.0
    have = False
    i = gap(s, inv_log1mp, total)
    while i < total:
        pos[k] = i
        if have:
            z[k] = spare
            have = False
        else:
            z[k], spare = normal_pair(s)
            have = True
        k += 1
        i += 1 + gap(s, inv_log1mp, total)
    return pos[:k], z[:k]
