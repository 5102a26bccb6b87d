r"""The default polish: a compiled primal–dual barrier method on the GA's own string problem.

Same problem as :class:`ga.polish.Polisher` (IPOPT, :mod:`ga.polish.ipopt`): minimise f(x; q^0, q^n) of
:func:`r2opt.evaluate_strings` over the string x = [Δt, q^1 … q^m] in its box, written as

    min  Φ(x) + Σ_i w_i u_i   s.t.  u_i ≥ c_i(x) − L_i,  u_i ≥ −c_i(x) − L_i,  u_i ≥ 0

(Φ the smooth part, c_i the torque samples of f_ot and, under minimum energy, the terms of E_a;
:mod:`ga.polish.residuals`). The solver (:mod:`ga.polish.barrier_method`) is IPOPT's method cut to this shape:
one slack per residual, each eliminated from the Newton system, which leaves a dense
(1 + 2m) × (1 + 2m) system per iteration; a damped-BFGS Hessian; exact first derivatives from
a compiled kernel. Why: IPOPT takes ~0.8 ms per iteration on the
89-variable NLP (most of it in MUMPS and its own bookkeeping, ~15 % in CasADi's function
evaluations), this takes 17–30 µs, so a polish costs 2–3 ms instead of 20–50 ms and the default
build fits its time budget. It takes more iterations than IPOPT with its exact Hessian (about
twice under minimum time), reaches the same f in the median (``studies/bench_build.py``,
``polish_cost.csv``), and, like IPOPT, may end in another local optimum on a few pairs.

The rules of :class:`ga.polish.PolisherBase` hold: the answer is scored by
:func:`r2opt.evaluate_strings` and kept only if strictly better than the start; the solver's
status is reported, never raised; the same start gives the same answer bit for bit.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np

from r2opt import Arm, FitnessSpec

from .barrier_method import OPTION_ROWS, STATUS, barrier_solve
from .base import PolisherBase
from .residuals import residual_data

__all__ = ["BarrierSettings", "BarrierPolisher"]

log = logging.getLogger(__name__)


def _positive(name: str, v: object) -> float:
    if not (isinstance(v, (int, float)) and not isinstance(v, bool) and np.isfinite(v) and v > 0):
        raise ValueError(f"BarrierSettings.{name} must be a positive finite number, got {v!r}")
    return float(v)


@dataclass(frozen=True)
class BarrierSettings:
    """Settings of the barrier polish (:mod:`ga.polish.barrier_method`).

    Parameters
    ----------
    max_iter : int
        Iteration limit (each iteration: one Newton step and its line search).
    tol : float
        Stop when the dual infeasibility and the complementarity (at μ = 0) are both ≤ tol.
    mu_init : float
        Initial barrier parameter μ (IPOPT's default 0.1).
    bound_push : float
        Start strings are pushed this far (relative, IPOPT's κ1) inside their box.
    max_step : float
        Largest step in x (∞-norm; rad, and s for Δt) per iteration: BFGS's first steps, on B = I,
        can otherwise jump far from the GA's string into another basin.
    """

    max_iter: int = 500
    tol: float = 1e-7
    mu_init: float = 0.1
    bound_push: float = 1e-2
    max_step: float = 0.5

    def __post_init__(self) -> None:
        if not (isinstance(self.max_iter, int) and not isinstance(self.max_iter, bool) and self.max_iter >= 1):
            raise ValueError(f"BarrierSettings.max_iter must be an integer >= 1, got {self.max_iter!r}")
        for name in ("tol", "mu_init", "bound_push", "max_step"):
            object.__setattr__(self, name, _positive(name, getattr(self, name)))
        if self.bound_push >= 0.5:
            raise ValueError(f"BarrierSettings.bound_push must be below 0.5, got {self.bound_push!r}")

    def array(self) -> np.ndarray:
        """The solver's option vector: the fields named by :data:`ga.polish.barrier_method.OPTION_ROWS`, in order."""
        return np.array([getattr(self, name) for name in OPTION_ROWS], dtype=float)


class BarrierPolisher(PolisherBase):
    """The barrier polish of one (arm, spec, Δt bounds, settings); compiled once per process.

    Parameters
    ----------
    arm : Arm
    spec : FitnessSpec
        Criterion, weights and torque term: the very f the GA minimises.
    dt_bounds : (float, float)
        Bounds of Δt [s] (the GA's, paper: 0.05 … 1.6).
    settings : BarrierSettings
    """

    fixed_dt_ok = False  # the barrier needs a box of some width in Δt

    def __init__(
        self,
        arm: Arm = Arm(),
        spec: FitnessSpec = FitnessSpec(),
        dt_bounds: tuple[float, float] = (0.05, 1.6),
        settings: BarrierSettings = BarrierSettings(),
    ) -> None:
        if not isinstance(settings, BarrierSettings):
            raise ValueError(f"settings must be a BarrierSettings, got {type(settings).__name__}")
        self._setup(arm, spec, dt_bounds, settings)
        self._data = residual_data(arm, spec)
        self._opt = settings.array()

    def _solve(self, x: np.ndarray, p: np.ndarray) -> tuple[str, int, np.ndarray | None, float]:
        d = self._data
        out = np.empty_like(x)
        code, iterations, objective = barrier_solve(
            x,
            p[:2].copy(),
            p[2:].copy(),
            self._x_lo,
            self._x_hi,
            d.prm,
            d.amom,
            d.coef,
            d.W0,
            d.W1,
            d.W2,
            d.w,
            d.lim,
            self._opt,
            out,
        )
        return STATUS[int(code)], int(iterations), out, float(objective)

    @property
    def torque_samples(self) -> int:
        """K, the torque samples of f_ot (rows of :meth:`solve_within`'s ``torque_limits``): n(S + 1) + 1
        for the dense term (interval j's points j(S + 1) … (j + 1)(S + 1)), m for the paper's."""
        return self._data.torque_samples

    def solve_within(
        self,
        x: np.ndarray,
        q_start: np.ndarray,
        q_goal: np.ndarray,
        torque_limits: np.ndarray,
        box: tuple[np.ndarray, np.ndarray],
        settings: BarrierSettings | None = None,
    ) -> tuple[str, int, np.ndarray | None]:
        r"""The solver on a tightened string problem: (status, iterations, answer or None).

        The same f with the limit L of every torque sample given, ``torque_limits`` (K, 2) in Nm
        (:attr:`torque_samples`; the untightened problem has τ_i,max in every row), and the string's
        box ``box`` = (lo, hi) (1 + 2m,) inside :attr:`box`; the start is clipped into it. ``settings``
        replaces the polisher's own for this solve. No scoring and no "never worse" rule:
        :func:`ga.polish.tighten` decides what to keep.
        """
        x, p = self._check(x, q_start, q_goal)
        d = self._data
        L = np.asarray(torque_limits, dtype=float)
        if L.shape != (self.torque_samples, 2):
            raise ValueError(f"torque_limits must have shape ({self.torque_samples}, 2), got {L.shape}")
        lim = d.lim.copy()
        lim[: 2 * self.torque_samples] = L.reshape(-1)
        lo = np.maximum(np.asarray(box[0], dtype=float), self._x_lo)
        hi = np.minimum(np.asarray(box[1], dtype=float), self._x_hi)
        x = np.clip(x, lo, hi)
        out = np.empty_like(x)
        opt = self._opt if settings is None else settings.array()
        code, iterations, _ = barrier_solve(
            x, p[:2].copy(), p[2:].copy(), lo, hi, d.prm, d.amom, d.coef, d.W0, d.W1, d.W2, d.w, lim, opt, out
        )
        ok = bool(np.isfinite(out).all()) and int(code) in (0, 1)
        return STATUS[int(code)], int(iterations), (np.clip(out, lo, hi) if ok else None)

    def __repr__(self) -> str:
        return f"BarrierPolisher({self.arm!r}, {self.spec!r}, dt_bounds={self.dt_bounds}, settings={self.settings!r})"
