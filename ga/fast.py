"""The compiled path of the GA: the algorithm of :mod:`ga.reference`, on the same streams, in numba.

One call evolves a whole problem (all generations) inside compiled code; the population is held
as columns of ``Z`` with the fixed ends inside (the layout of :mod:`r2opt.kernel`), so the fitness
kernel reads it in place and vectorises across strings. The operators draw exactly the numbers
the reference draws, in the same order (:mod:`ga.streams`):

* initial population: N·L uniforms, string by string;
* per generation: (N−1)·k tournament indices, then (u, c) per pair, then the mutation gaps and
  normal pairs, interleaved (:func:`ga.streams.mutation_draws`).

Fitness values agree with the reference's to round-off (~1e-15 relative), so the two paths make
the same choices unless two strings' fitness values differ by less than that.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor

import numba as nb
import numpy as np

import r2opt
from r2opt.kernel import Scratch, fitness_f, kernel_data

from . import streams as S
from .settings import GASettings

__all__ = ["evolve_fast"]

#: problems per compiled call between two progress reports
CHUNK = 32


@nb.njit(inline="always")
def _row(v):
    """Z row of string value v (0: Δt; v ≥ 1: configurations 1 … m, after the start's two rows)."""
    return 0 if v == 0 else v + 2


@nb.njit(cache=True)
def _argmin(f):
    b = 0
    fb = f[0]
    for i in range(1, f.size):
        if f[i] < fb:
            b = i
            fb = f[i]
    return b


@nb.njit(cache=True)
def _evolve_one(state, qs1, qs2, qg1, qg2, N, G, k, m, pc, pm, il, sigma, lo, hi, prm, amom, coef,
                Z, Z2, f, f2, M, E, parts, work, hb, hm, xbest):  # fmt: skip
    """Evolve one problem; results into hb, hm (G+1,) and xbest (L,). ``state`` advances in place."""
    L = 1 + 2 * m
    n = m + 1
    R = Z.shape[0]
    for A in (Z, Z2):
        for i in range(N):
            A[1, i] = qs1
            A[2, i] = qs2
            A[2 * n + 1, i] = qg1
            A[2 * n + 2, i] = qg2
    two_pi = 2.0 * math.pi
    for i in range(N):
        Z[0, i] = lo + (hi - lo) * S.uniform(state)
        for v in range(1, L):
            Z[v + 2, i] = math.pi - two_pi * S.uniform(state)
    fitness_f(Z, 0, N, prm, amom, coef, f, M, E, parts, work)
    b = _argmin(f)
    hb[0] = f[b]
    hm[0] = f.sum() / N
    npairs = (N - 1) // 2
    total = (N - 1) * L
    for g in range(1, G + 1):
        # elitism
        for r in range(R):
            Z2[r, 0] = Z[r, b]
        f2[0] = f[b]
        # k-tournament selection into slots 1 … N-1
        for s in range(1, N):
            w = S.below(state, N)
            fw = f[w]
            for _ in range(1, k):
                c = S.below(state, N)
                fc = f[c]
                better = fc < fw  # branch-free: the comparison is unpredictable
                w = c if better else w
                fw = fc if better else fw
            Z2[0, s] = Z[0, w]
            for r in range(3, L + 2):
                Z2[r, s] = Z[r, w]
        # single-point crossover between genes, pairs (1, 2), (3, 4), …
        for p in range(npairs):
            u = S.uniform(state)
            cut = 1 + S.below(state, m)
            if u < pc:
                a, bb = 1 + 2 * p, 2 + 2 * p
                for r in range(2 * cut + 1, L + 2):
                    t = Z2[r, a]
                    Z2[r, a] = Z2[r, bb]
                    Z2[r, bb] = t
        # mutation by gap sampling over the (N-1)·L values of slots 1 … N-1
        if pm > 0.0 and total > 0:
            have = False
            spare = 0.0
            pos = S.gap(state, il, total)
            while pos < total:
                s = 1 + pos // L
                v = pos - (s - 1) * L
                if have:
                    z = spare
                    have = False
                else:
                    z, spare = S.normal_pair(state)
                    have = True
                r = _row(v)
                x = Z2[r, s] + sigma * z
                if v == 0:
                    x = min(max(x, lo), hi)
                else:
                    x = min(max(x, -math.pi), math.pi)
                Z2[r, s] = x
                pos += 1 + S.gap(state, il, total)
        fitness_f(Z2, 1, N, prm, amom, coef, f2, M, E, parts, work)
        Z, Z2 = Z2, Z
        f, f2 = f2, f
        b = _argmin(f)
        hb[g] = f[b]
        hm[g] = f.sum() / N
    for v in range(L):
        xbest[v] = Z[_row(v), b]
    return f[b]


@nb.njit(cache=True, nogil=True)
def _evolve_batch(
    states, qs, qg, N, G, k, m, pc, pm, il, sigma, lo, hi, prm, amom, coef, M, E, parts, work, X, F, HB, HM
):
    """Evolve the problems of ``states`` one after the other; M, E, parts, work: the kernel's scratch
    (:class:`r2opt.kernel.Scratch`, sized by the kernel module)."""
    n = m + 1
    R = 3 + 2 * n
    Z = np.empty((R, N))
    Z2 = np.empty((R, N))
    f = np.empty(N)
    f2 = np.empty(N)
    for p in range(states.shape[0]):
        F[p] = _evolve_one(states[p], qs[p, 0], qs[p, 1], qg[p, 0], qg[p, 1], N, G, k, m, pc, pm, il, sigma,
                           lo, hi, prm, amom, coef, Z, Z2, f, f2, M, E, parts, work, HB[p], HM[p], X[p])  # fmt: skip


def evolve_fast(
    states: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    arm: r2opt.Arm,
    spec: r2opt.FitnessSpec,
    settings: GASettings,
    progress: Callable[[int, int], None] | None = None,
    threads: int = 1,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Evolve P problems; ``states`` (P, 4) advance in place. Same returns as
    :func:`ga.reference.evolve_reference`.

    ``threads`` > 1 runs contiguous slices of the problems in that many Python threads (the
    compiled batch releases the GIL); each problem runs on one thread with its own stream, so the
    results do not depend on the thread count.
    """
    P = len(states)
    N, L, m, G, k = settings.population, settings.string_length, settings.m, settings.generations, settings.tournament
    lo, hi = settings.dt_bounds
    pm = settings.p_mutation
    il = S.inv_log1mp(pm) if pm > 0 else 0.0
    kd = kernel_data(arm, spec)
    X = np.empty((P, L))
    F = np.empty(P)
    HB = np.empty((P, G + 1))
    HM = np.empty((P, G + 1))
    qs = np.ascontiguousarray(q_start, dtype=float)
    qg = np.ascontiguousarray(q_goal, dtype=float)

    def batch(sl: slice) -> None:
        st = np.ascontiguousarray(states[sl])
        sc = Scratch(spec.n, N, spec.points_per_interval)  # per call: threads do not share scratch
        _evolve_batch(st, qs[sl], qg[sl], N, G, k, m, settings.p_crossover, pm, il, settings.sigma, lo, hi,
                      kd.prm, kd.amom, kd.coef, sc.M, sc.E, sc.parts, sc.work, X[sl], F[sl], HB[sl], HM[sl])  # fmt: skip
        states[sl] = st

    chunk = P if progress is None else CHUNK
    for a in range(0, P, max(chunk, 1)):
        sl = slice(a, min(a + chunk, P))
        if threads > 1 and sl.stop - sl.start > 1:
            cuts = np.linspace(sl.start, sl.stop, min(threads, sl.stop - sl.start) + 1).astype(int)
            with ThreadPoolExecutor(len(cuts) - 1) as pool:
                list(pool.map(batch, [slice(int(c0), int(c1)) for c0, c1 in zip(cuts[:-1], cuts[1:])]))
        else:
            batch(sl)
        if progress is not None:
            progress(sl.stop, P)
    return X, F, HB, HM
