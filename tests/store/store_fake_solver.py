"""A tiny batch solver for the store's tests: the store builds with any store.BatchSolver, not only the GA.

Per problem it returns a string that moves from q_start to q_goal along a smooth step with a small
seed-dependent wiggle, so every pair's answer depends on its own SeedSequence only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import r2opt


@dataclass(frozen=True)
class FakeSolver:
    m: int = 7
    wiggle: float = 0.05

    @property
    def identity(self) -> dict:
        return {"__class__": "FakeSolver", "m": self.m, "wiggle": self.wiggle}

    def spec(self, criterion: str) -> r2opt.FitnessSpec:
        return r2opt.FitnessSpec(criterion, m=self.m)

    def __call__(self, q_start, q_goal, criterion, seeds, arm):
        qs, qg, m = np.asarray(q_start, float), np.asarray(q_goal, float), self.m
        xs = []
        for i, seed in enumerate(seeds):
            rng = np.random.default_rng(seed)
            u = np.arange(1, m + 1) / (m + 1)
            u = 3 * u**2 - 2 * u**3
            q = qs[i] + (qg[i] - qs[i]) * u[:, None] + self.wiggle * rng.standard_normal((m, 2))
            q = np.clip(q, -np.pi, np.pi)
            dt = 0.08 + 0.05 * float(np.abs(qg[i] - qs[i]).max()) + 0.01 * rng.random()
            xs.append(np.concatenate([[dt], q.ravel()]))
        x = np.array(xs).reshape(len(xs), 1 + 2 * m)
        f = r2opt.evaluate_strings(x, qs, qg, arm, self.spec(criterion)).f if len(xs) else np.zeros(0)
        return x, np.asarray(f, dtype=float)
