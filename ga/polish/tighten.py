r"""The feasibility pass: a polished string re-polished on tightened limits until its motion passes the 1 ms check.

The string problem samples the torque at K points of the motion (the dense term of
:class:`r2opt.FitnessSpec`: the knots and S points inside every interval); its optimum rides the
limits at those samples, and the motion between them (the clamped cubic spline,
:func:`r2opt.string_trajectory`) can break them, or leave the joint range ]−π, π] where knots lie
near ±π. The pass makes the answer itself dense-feasible instead of slowing it down uniformly
afterwards. Per string, rounds r = 1 … R:

1. check the motion on the dense points, interval by interval (:func:`r2opt.dense_fast.string_peaks`:
   the 1 ms grid and the knots): the peak ratio ρ_ij = max |τ_i| / τ_i,max in interval j and the
   largest |q_i| there;
2. if every ρ_ij ≤ 1 and every |q_i| ≤ π, stop: the string passes;
3. otherwise tighten the problem where it failed and re-polish from the current string
   (:meth:`ga.polish.BarrierPolisher.solve_within`): for ρ_ij > 1, the limit of joint i's samples in
   interval j (its S + 2 samples, both ends included) is lowered by (ρ_ij − 1 + μ) τ_i,max (μ =
   ``margin``), what lay between them above the limit and a little more; for |q_i| > π in interval j,
   the bound of joint i at the interval's free knots is set μ + (|q_i| − π) inside the knot's value, on
   the side of the overshoot. The limits elsewhere stay τ_i,max: the samples that were not the trouble
   keep riding them. Each tightening adds to the ones before it.

The answer is the first string that passes; a string that does not pass within R rounds (or whose
solve fails) keeps the polished string it started from, so the pass never makes an answer worse by
the dense check, and changes nothing that passes already. Deterministic: the same string gives the
same answer bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from r2opt.dense_fast import string_peaks
from r2opt.kernel_params import arm_params
from r2opt.trajectory import DEFAULT_DENSE_DT

from .barrier import BarrierPolisher, BarrierSettings

__all__ = ["TightenResult", "tighten", "TIGHTEN_MARGIN", "REPOLISH"]

#: the re-polishes' settings: each starts next to its optimum, so at a small barrier parameter and push, and
#: stops after 25 iterations: what it reaches by then mostly passes, where a solve to convergence rides the
#: tightened limits again and costs more (CHANGELOG.md)
REPOLISH = BarrierSettings(mu_init=1e-4, bound_push=1e-4, max_iter=25)
#: μ, what the pass tightens beyond the overshoot it found (a ratio of τ_max for the torque, rad for the range)
TIGHTEN_MARGIN = 2e-3


@dataclass(frozen=True)
class TightenResult:
    """What :func:`tighten` did to a batch of P strings.

    Attributes
    ----------
    x : array (P, 1 + 2m)
        The strings: each re-polished one that passes, else the string given.
    passed : array (P,) of bool
        Whether ``x[i]``'s motion passes the dense check (every peak ratio ≤ 1, every |q| ≤ π).
    changed : array (P,) of bool
        Whether ``x[i]`` is a re-polished string (it did not pass as given; the re-polished one passes).
    rounds : array (P,) of int
        Re-polishes run on string i (0 when it passed as given).
    """

    x: np.ndarray
    passed: np.ndarray
    changed: np.ndarray
    rounds: np.ndarray


def _passes(pk: np.ndarray) -> bool:
    return bool((pk[:, :2] <= 1.0).all() and (pk[:, 2:] <= np.pi).all())


def tighten(
    polisher: BarrierPolisher,
    X: np.ndarray,
    q_start: np.ndarray,
    q_goal: np.ndarray,
    rounds: int,
    *,
    dt: float = DEFAULT_DENSE_DT,
    margin: float = TIGHTEN_MARGIN,
    settings: BarrierSettings | None = None,
) -> TightenResult:
    """The feasibility pass (module docstring) on strings ``X`` (P, 1 + 2m) of the problems q_start → q_goal (P, 2).

    ``polisher`` solves the tightened problems (its arm, spec and Δt bounds are the string problem's;
    the dense torque term); ``rounds`` R ≥ 0 re-polishes at most per string; ``dt`` the dense check's step [s];
    ``settings`` those of the re-polishes (None: :data:`REPOLISH`).
    """
    if not isinstance(polisher, BarrierPolisher):
        raise ValueError(f"the feasibility pass needs the barrier polisher, got {type(polisher).__name__}")
    if polisher.spec.torque_term != "dense":
        raise ValueError("the feasibility pass tightens the dense torque term's samples: torque_term must be 'dense'")
    if not (isinstance(rounds, int) and not isinstance(rounds, bool) and rounds >= 0):
        raise ValueError(f"rounds must be an integer >= 0, got {rounds!r}")
    X = np.array(X, dtype=float, ndmin=2)
    P = X.shape[0]
    qs = np.ascontiguousarray(np.broadcast_to(np.asarray(q_start, dtype=float), (P, 2)))
    qg = np.ascontiguousarray(np.broadcast_to(np.asarray(q_goal, dtype=float), (P, 2)))
    settings = REPOLISH if settings is None else settings
    prm = arm_params(polisher.arm)
    tau_max = np.asarray(polisher.arm.tau_max, dtype=float)
    n, S, m = polisher.spec.n, polisher.spec.points_per_interval, polisher.spec.m
    K = polisher.torque_samples
    passed = np.zeros(P, dtype=bool)
    changed = np.zeros(P, dtype=bool)
    used = np.zeros(P, dtype=np.int64)
    for i in range(P):
        x = X[i].copy()
        pk = string_peaks(x, qs[i], qg[i], prm, dt)
        if _passes(pk):
            passed[i] = True
            continue
        L = np.tile(tau_max, (K, 1))
        lo, hi = polisher.box
        for r in range(rounds):
            for j in range(n):
                for jt in range(2):
                    over = pk[j, jt] - 1.0
                    if over > 0.0:
                        over += margin
                        rows = slice(j * (S + 1), min((j + 1) * (S + 1) + 1, K))
                        L[rows, jt] = np.maximum(L[rows, jt] - over * tau_max[jt], 0.0)
                    over_q = pk[j, 2 + jt] - np.pi
                    if over_q > 0.0:
                        over_q += margin
                        # the interval's knots j, j + 1 (0 and m + 1 are the fixed ends): the overshoot's side is
                        # that of the knot farther from 0
                        ends = [
                            qs[i, jt] if k == 0 else qg[i, jt] if k == m + 1 else x[2 * k - 1 + jt] for k in (j, j + 1)
                        ]
                        side = np.sign(ends[int(np.argmax(np.abs(ends)))])
                        for k in (j, j + 1):
                            if 1 <= k <= m:
                                e = 2 * k - 1 + jt
                                if side > 0:
                                    hi[e] = min(hi[e], x[e] - over_q)
                                else:
                                    lo[e] = max(lo[e], x[e] + over_q)
            _, _, x_new = polisher.solve_within(x, qs[i], qg[i], L, (lo, np.maximum(hi, lo)), settings)
            used[i] = r + 1
            if x_new is None:
                break
            x = x_new
            pk = string_peaks(x, qs[i], qg[i], prm, dt)
            if _passes(pk):
                X[i] = x
                passed[i] = changed[i] = True
                break
    return TightenResult(x=X, passed=passed, changed=changed, rounds=used)
