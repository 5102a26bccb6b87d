r"""The numpy reference path of the GA: the readable specification of the algorithm.

All problems of a batch evolve together, their fitness evaluated over (problems × population) in
one call of :func:`r2opt.evaluate_strings`; each problem draws from its own stream
(:mod:`ga.streams`). The compiled path (:mod:`ga.fast`) implements exactly this algorithm on the
same draws.

One generation, for each problem (population X of N strings, fitness f; L = 1 + 2m values):

1. **Elitism.** The best string b = argmin f (the first one on ties) goes unchanged into slot 0;
   its fitness is carried over, not re-evaluated.
2. **Selection.** Slots 1 … N−1 each take the winner of a k-tournament: k indices drawn uniformly
   with replacement (``below(N)``, in slot order), the winner the drawn string of least f (the
   first drawn on ties).
3. **Crossover.** The selected strings are i.i.d. draws, so consecutive slots (1, 2), (3, 4), …
   are a random pairing. Per pair: u, c (``pair_draws``); if u < p_c the pair swaps all genes from
   gene c ∈ {1 … m} on (gene 0 is Δt, gene g ≥ 1 the pair (q1, q2)^g, never split). With N − 1
   odd, the last slot has no partner.
4. **Mutation.** Over the (N−1)·L values of slots 1 … N−1 in row order, each value mutates with
   probability p_m (positions by gap sampling): x ← clip(x + σ z, bounds), z ~ N(0, 1); Δt is
   clipped to ``dt_bounds``, angles to [−π, π].
5. Evaluate slots 1 … N−1.

Initial population: N·L uniforms u in row order; Δt = lo + (hi − lo) u, q = π − 2π u ∈ ]−π, π].
"""

from __future__ import annotations

import math

import numpy as np

import r2opt

from . import streams as S
from .settings import GASettings

__all__ = ["evolve_reference"]


def _fitness(X: np.ndarray, qs: np.ndarray, qg: np.ndarray, arm: r2opt.Arm, spec: r2opt.FitnessSpec) -> np.ndarray:
    return r2opt.evaluate_strings(X, qs[:, None, :], qg[:, None, :], arm, spec).f


def initial_population(states: np.ndarray, settings: GASettings) -> np.ndarray:
    """X (P, N, L) from each problem's stream."""
    N, L = settings.population, settings.string_length
    lo, hi = settings.dt_bounds
    u = np.stack([S.uniform_block(s, N * L) for s in states]).reshape(len(states), N, L)
    X = np.empty_like(u)
    X[..., 0] = lo + (hi - lo) * u[..., 0]
    X[..., 1:] = math.pi - 2.0 * math.pi * u[..., 1:]
    return X


def evolve_reference(
    states: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    arm: r2opt.Arm,
    spec: r2opt.FitnessSpec,
    settings: GASettings,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Evolve P problems; ``states`` (P, 4) advance in place.

    Returns
    -------
    x_best (P, L), f_best (P,), history_best (P, G+1), history_mean (P, G+1)
    """
    P = len(states)
    N, L, m, G, k = settings.population, settings.string_length, settings.m, settings.generations, settings.tournament
    lo, hi = settings.dt_bounds
    pc, pm, sigma = settings.p_crossover, settings.p_mutation, settings.sigma
    il = S.inv_log1mp(pm) if pm > 0 else 0.0
    rows = np.arange(P)
    npairs = (N - 1) // 2
    col = np.arange(L)
    if P == 0:
        return np.empty((0, L)), np.empty(0), np.empty((0, G + 1)), np.empty((0, G + 1))

    X = initial_population(states, settings)
    f = _fitness(X, q_start, q_goal, arm, spec)
    hb = np.empty((P, G + 1))
    hm = np.empty((P, G + 1))
    hb[:, 0], hm[:, 0] = f.min(axis=1), f.mean(axis=1)
    for g in range(1, G + 1):
        b = np.argmin(f, axis=1)
        elite, f_elite = X[rows, b], f[rows, b]
        # selection
        idx = np.stack([S.below_block(s, N, (N - 1) * k) for s in states]).reshape(P, N - 1, k)
        fi = np.take_along_axis(f, idx.reshape(P, -1), axis=1).reshape(P, N - 1, k)
        win = np.take_along_axis(idx, np.argmin(fi, axis=2)[..., None], axis=2)[..., 0]
        Y = X[rows[:, None], win]  # (P, N-1, L)
        # crossover
        draws = [S.pair_draws(s, npairs, m) for s in states]
        U = np.stack([d[0] for d in draws]).reshape(P, npairs)
        C = np.stack([d[1] for d in draws]).reshape(P, npairs)
        tail = (col[None, None, :] >= (2 * C - 1)[..., None]) & (U < pc)[..., None]
        A, B = Y[:, 0 : 2 * npairs : 2].copy(), Y[:, 1 : 2 * npairs : 2].copy()
        Y[:, 0 : 2 * npairs : 2] = np.where(tail, B, A)
        Y[:, 1 : 2 * npairs : 2] = np.where(tail, A, B)
        # mutation
        for p, s in enumerate(states):
            pos, z = S.mutation_draws(s, (N - 1) * L, pm, il)
            flat = Y[p].reshape(-1)
            v = flat[pos] + sigma * z
            is_dt = pos % L == 0
            flat[pos] = np.where(is_dt, np.clip(v, lo, hi), np.clip(v, -math.pi, math.pi))
        X = np.concatenate([elite[:, None, :], Y], axis=1)
        f = np.concatenate([f_elite[:, None], _fitness(Y, q_start, q_goal, arm, spec)], axis=1)
        hb[:, g], hm[:, g] = f.min(axis=1), f.mean(axis=1)
    b = np.argmin(f, axis=1)
    return X[rows, b], f[rows, b], hb, hm
