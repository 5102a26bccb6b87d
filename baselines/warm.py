"""The solver chain of one collocation solve: which solver runs, and what follows a failure.

* cold, or given multipliers: IPOPT (with the multiplier-start options when duals are given);
* warm with ``warm_solver = "ipopt"``: IPOPT with the warm options;
* warm with an SQP (``"sqp"`` | ``"blocksqp"``): the SQP, its solver built anew first when
  ``sqp_fresh``; a failed SQP drops its solver (qpOASES keeps a failed working set) and, with
  ``sqp_fallback``, IPOPT continues from the SQP's last iterate, or from the warm start when that
  iterate violates the constraints more.

Every run is a :class:`baselines.SolveStage` with its own status; the chain returns them all.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from .result import SolveStage

__all__ = ["Bounds", "RunOutput", "Runner", "run_chain"]

logger = logging.getLogger(__name__)


@dataclass
class Bounds:
    """The NLP's bounds for one solve (copies: a verified solve tightens its own)."""

    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray

    def copy(self) -> Bounds:
        return Bounds(self.lbx.copy(), self.ubx.copy(), self.lbg.copy(), self.ubg.copy())


@dataclass
class RunOutput:
    """One solver run: its last iterate x, objective f, multipliers and stage."""

    x: np.ndarray
    f: float
    lam_x: np.ndarray | None
    lam_g: np.ndarray | None
    stage: SolveStage


class Runner(Protocol):
    """What the chain needs of a collocation NLP (:class:`baselines.Collocation` provides it)."""

    def run(
        self, kind: str, warm: bool, x0: np.ndarray, p: np.ndarray, bounds: Bounds, duals: tuple | None = None
    ) -> RunOutput: ...

    def drop_solver(self, kind: str, warm: bool = False) -> None: ...

    def violation(self, x: np.ndarray, p: np.ndarray, bounds: Bounds) -> float: ...


def run_chain(
    runner: Runner,
    x0: np.ndarray,
    p: np.ndarray,
    bounds: Bounds,
    warm: bool,
    warm_solver: str,
    duals: tuple | None = None,
    sqp_fresh: bool = True,
    sqp_fallback: bool = True,
) -> tuple[RunOutput, list[SolveStage]]:
    """Run the chain of the module docstring; the last run's output and every stage."""
    if warm and duals is None and warm_solver != "ipopt":
        if sqp_fresh:
            runner.drop_solver(warm_solver, True)  # no qpOASES working set carried over from another solve
        out = runner.run(warm_solver, True, x0, p, bounds)
        stages = [out.stage]
        if not out.stage.success:
            runner.drop_solver(warm_solver, True)
            logger.info("SQP warm solve (%s): %s", warm_solver, out.stage.status)
            if sqp_fallback:
                start = out.x if runner.violation(out.x, p, bounds) <= runner.violation(x0, p, bounds) else x0
                out = runner.run("ipopt", True, start, p, bounds)
                stages.append(out.stage)
        return out, stages
    out = runner.run("ipopt", warm, x0, p, bounds, duals)
    return out, [out.stage]
