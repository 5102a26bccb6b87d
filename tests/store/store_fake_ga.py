"""A tiny GA-shaped stand-in for the store's tests (never used by library code).

``solve_many`` returns, per problem, a string that moves from q_start to q_goal along a smooth step
with a small seed-dependent wiggle, so every pair's answer depends on its own SeedSequence only.
Install it with :func:`install` (replaces ``sys.modules["ga"]`` for this process and its forks).
"""

from __future__ import annotations

import sys
import types
from dataclasses import dataclass

import numpy as np

import r2opt


@dataclass(frozen=True)
class FakeSettings:
    m: int = 7
    wiggle: float = 0.05

    @property
    def string_length(self) -> int:
        return 1 + 2 * self.m


@dataclass(frozen=True)
class FakeBatch:
    x: np.ndarray
    f: np.ndarray


def solve_many(q_start, q_goal, criterion="time", settings=FakeSettings(), seeds=(), arm=r2opt.Arm(), progress=None):
    qs = np.asarray(q_start, float)
    qg = np.asarray(q_goal, float)
    m = settings.m
    xs = []
    for i, seed in enumerate(seeds):
        rng = np.random.default_rng(seed)
        u = np.arange(1, m + 1) / (m + 1)
        u = 3 * u**2 - 2 * u**3
        q = qs[i] + (qg[i] - qs[i]) * u[:, None] + settings.wiggle * rng.standard_normal((m, 2))
        q = np.clip(q, -np.pi, np.pi)
        dist = float(np.abs(qg[i] - qs[i]).max())
        dt = 0.08 + 0.05 * dist + 0.01 * rng.random()
        xs.append(np.concatenate([[dt], q.ravel()]))
    x = np.array(xs).reshape(len(xs), 1 + 2 * m)
    spec = r2opt.FitnessSpec(criterion)
    f = r2opt.evaluate_strings(x, qs, qg, arm, spec).f if len(xs) else np.zeros(0)
    return FakeBatch(x, np.asarray(f))


def install() -> types.ModuleType:
    mod = types.ModuleType("ga")
    mod.solve_many = solve_many
    mod.FakeSettings = FakeSettings
    sys.modules["ga"] = mod
    return mod
