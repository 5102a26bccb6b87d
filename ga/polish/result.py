"""The outcome of one polish (:class:`PolishResult`), whichever solver ran it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["PolishResult", "SUCCESS_STATUS"]

#: the status of a solve that met its tolerance (IPOPT's name; the barrier method reports the same)
SUCCESS_STATUS = "Solve_Succeeded"


@dataclass(frozen=True)
class PolishResult:
    """Outcome of one polish.

    Attributes
    ----------
    x : array (1 + 2m,)
        The string kept: the solver's answer if it scores strictly better than the start, else the start.
    f_before, f_after : float
        f of :func:`r2opt.evaluate_strings` at the start and at ``x`` (f_after ≤ f_before always).
    iterations : int
        The solver's iterations.
    time : float
        Wall time of the whole polish [s] (solver call and both evaluations).
    status : str
        The solver's return status ("Solve_Succeeded", "Maximum_Iterations_Exceeded", ...), or
        "Invalid_Start" / "Exception: ..." if the solver could not be run.
    success : bool
        True when the solver reached its tolerance (status :data:`SUCCESS_STATUS`).
    f_solver : float
        f of the solver's own answer (NaN if there is none); above f_before when the start was kept.
    improved : bool
        True when the solver's answer replaced the start.
    f_nlp : float
        The solver's own objective value at its answer (NaN if none); equal to f_solver when the
        slacks are tight, i.e. at any solution with positive weights.
    """

    x: np.ndarray
    f_before: float
    f_after: float
    iterations: int
    time: float
    status: str
    success: bool
    f_solver: float = float("nan")
    improved: bool = False
    f_nlp: float = float("nan")
