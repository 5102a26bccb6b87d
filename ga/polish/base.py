"""What every polisher shares (:class:`PolisherBase`): input checks, the score, the "never worse" rule, batches."""

from __future__ import annotations

import logging
import time

import numpy as np

from r2opt import Arm, FitnessSpec, evaluate_strings

from .result import SUCCESS_STATUS, PolishResult

__all__ = ["PolisherBase"]

log = logging.getLogger(__name__)


class PolisherBase:
    """What every polisher shares: input checks, the score by :func:`r2opt.evaluate_strings`, the
    "never worse than the start" rule and the batch form. A subclass calls :meth:`_setup` and implements
    :meth:`_solve`.

    Every polisher minimises the GA's own f(x; q^0, q^n) over strings x = [Δt, q^1 … q^m] in the
    box Δt ∈ ``dt_bounds``, every angle in [−π, π] (:attr:`box`). The start string and the
    solver's answer are both scored by :func:`r2opt.evaluate_strings`, and the start is kept unless
    the answer is strictly better; a solver failure is a status, never an exception.
    """

    arm: Arm
    spec: FitnessSpec
    dt_bounds: tuple[float, float]
    _x_lo: np.ndarray
    _x_hi: np.ndarray
    #: whether lo == hi (a fixed Δt) is allowed; an interior-point box needs a width
    fixed_dt_ok: bool = True

    def _setup(self, arm: Arm, spec: FitnessSpec, dt_bounds: tuple[float, float], settings) -> None:
        """Check ``dt_bounds`` and set ``arm``, ``spec``, ``dt_bounds``, ``settings`` and the string's box."""
        lo, hi = (float(b) for b in dt_bounds)
        if not (np.isfinite(lo) and np.isfinite(hi) and 0.0 < lo and (lo <= hi if self.fixed_dt_ok else lo < hi)):
            rule = "0 < lo <= hi" if self.fixed_dt_ok else "0 < lo < hi"
            raise ValueError(f"dt_bounds must be finite with {rule}, got {dt_bounds!r}")
        self.arm, self.spec, self.dt_bounds, self.settings = arm, spec, (lo, hi), settings
        self._x_lo, self._x_hi = self._make_box()

    def _solve(self, x: np.ndarray, p: np.ndarray) -> tuple[str, int, np.ndarray | None, float]:
        """Run the solver from string ``x`` with ends ``p`` = [q_start, q_goal]:
        ``(status, iterations, answer or None, solver's objective or NaN)``; never raises for a solver failure."""
        raise NotImplementedError

    def _make_box(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.dt_bounds
        n_angles = self.spec.string_length - 1
        return np.array([lo] + [-np.pi] * n_angles), np.array([hi] + [np.pi] * n_angles)

    @property
    def box(self) -> tuple[np.ndarray, np.ndarray]:
        """(lower, upper) bounds (1 + 2m,) of a string: [lo, −π, …, −π] and [hi, π, …, π] (copies)."""
        return self._x_lo.copy(), self._x_hi.copy()

    # ------------------------------------------------------------------ helpers
    def _check(self, x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.spec.string_length,):
            raise ValueError(
                f"a string must have shape ({self.spec.string_length},) for m = {self.spec.m}, got {x.shape}"
            )
        if not np.isfinite(x).all():
            raise ValueError("the string to polish has NaN or inf entries")
        p = np.concatenate([np.asarray(q_start, dtype=float).reshape(-1), np.asarray(q_goal, dtype=float).reshape(-1)])
        if p.shape != (4,):
            raise ValueError("q_start and q_goal must be configurations of shape (2,)")
        if not np.isfinite(p).all():
            raise ValueError("q_start or q_goal has NaN or inf entries")
        tol = 1e-9
        bad = (x < self._x_lo - tol) | (x > self._x_hi + tol)
        if bad.any():
            i = int(bad.argmax())
            what = "Δt" if i == 0 else f"angle x[{i}]"
            raise ValueError(
                f"the string's {what} = {x[i]:.6g} lies outside its bounds [{self._x_lo[i]:.6g}, {self._x_hi[i]:.6g}]"
            )
        return np.clip(x, self._x_lo, self._x_hi), p

    # ------------------------------------------------------------------ API
    def polish(self, x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> PolishResult:
        """Polish one string ``x`` (1 + 2m,) of the problem q_start → q_goal (configurations).

        Returns a :class:`PolishResult`; the solver's failures are its status, never an exception.
        Bad input (wrong size, NaN, a string outside its bounds) is a ``ValueError``.
        """
        x = np.asarray(x, dtype=float)
        if x.shape != (self.spec.string_length,):
            raise ValueError(
                f"a string must have shape ({self.spec.string_length},) for m = {self.spec.m}, got {x.shape}"
            )
        return self.polish_many(x[None], q_start, q_goal)[0]

    def polish_many(self, X: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray) -> list[PolishResult]:
        """Polish P strings ``X`` (P, 1 + 2m) of P problems ``q_start``, ``q_goal`` (P, 2) or (2,).

        One solver for all: each call swaps the problem's ends, nothing is rebuilt. The starts and
        the answers are scored by one vectorised :func:`r2opt.evaluate_strings` call each; a
        result's ``time`` is its solve plus its share of the two scorings.
        """
        X = np.asarray(X, dtype=float)
        if X.ndim != 2:
            raise ValueError(f"X must have shape (P, {self.spec.string_length}), got {X.shape}")
        P = X.shape[0]
        try:
            qs = np.broadcast_to(np.asarray(q_start, dtype=float), (P, 2))
            qg = np.broadcast_to(np.asarray(q_goal, dtype=float), (P, 2))
        except ValueError as exc:
            raise ValueError(f"q_start and q_goal must have shape ({P}, 2) or (2,): {exc}") from None
        if P == 0:
            return []
        t0 = time.perf_counter()
        checked = [self._check(X[i], qs[i], qg[i]) for i in range(P)]
        Xc = np.stack([x for x, _ in checked])
        ends = np.stack([p for _, p in checked])
        f_before = np.asarray(evaluate_strings(Xc, ends[:, :2], ends[:, 2:], self.arm, self.spec).f, dtype=float)
        shared = (time.perf_counter() - t0) / P
        solved, solve_time = [], np.zeros(P)
        for i in range(P):
            t1 = time.perf_counter()
            status, iterations, x_new, f_nlp = "Invalid_Start", 0, None, float("nan")
            if np.isfinite(f_before[i]):
                status, iterations, x_new, f_nlp = self._solve(Xc[i], ends[i])
            if x_new is not None:
                x_new = np.clip(np.asarray(x_new, dtype=float), self._x_lo, self._x_hi)
                if not np.isfinite(x_new).all():
                    x_new = None
            solved.append((status, iterations, x_new, f_nlp))
            solve_time[i] = time.perf_counter() - t1
        t2 = time.perf_counter()
        has = [i for i in range(P) if solved[i][2] is not None]
        f_solver = np.full(P, np.nan)
        if has:
            Xn = np.stack([solved[i][2] for i in has])
            f_solver[has] = evaluate_strings(Xn, ends[has, :2], ends[has, 2:], self.arm, self.spec).f
        shared += (time.perf_counter() - t2) / P
        out = []
        for i in range(P):
            status, iterations, x_new, f_nlp = solved[i]
            improved = bool(np.isfinite(f_solver[i]) and f_solver[i] < f_before[i])
            if status != SUCCESS_STATUS:
                log.debug("polish ended with status %s after %d iterations", status, iterations)
            out.append(PolishResult(
                x=x_new if improved else Xc[i].copy(),
                f_before=float(f_before[i]),
                f_after=float(f_solver[i] if improved else f_before[i]),
                iterations=iterations,
                time=float(solve_time[i] + shared),
                status=status,
                success=status == SUCCESS_STATUS,
                f_solver=float(f_solver[i]),
                improved=improved,
                f_nlp=f_nlp,
            ))  # fmt: skip
        return out
