"""baselines: CasADi/IPOPT direct collocation and TOPP-RA retiming on r2opt's dynamics.

* :func:`collocate` / :class:`Collocation` — locally optimal continuous motions (minimum time or
  minimum energy) by direct collocation, built once per (arm, criterion, settings), warm-startable
  from any :class:`r2opt.Trajectory`, and verified on the dense grid by default (:mod:`baselines.verify`);
* :func:`reference` — the best verified collocation answer found by a documented multistart,
  polished on a finer transcription: the optimum every gap in r2opt is measured against;
* :func:`retime` — time-optimal retiming of any path under the torque limits (TOPP-RA);
* :func:`straight_line` — the joint line between two configurations, a path to retime.

Every result carries the producer's own interpolant as a Trajectory and its dense figures from
:func:`r2opt.dense_figures`. toppra is imported only inside :func:`retime`.
"""

from __future__ import annotations

import logging

from .collocation import Collocation, CollocationSettings, cold_guess, collocate, shared_collocation
from .layout import NLPLayout
from .paths import straight_line
from .reference import ReferenceResult, ReferenceSettings, StartOutcome, detour_start, reference
from .result import CollocationResult, DenseCheck, SolveResult, SolveStage
from .retiming import RetimeResult, RetimeSettings, retime
from .verify import VerifySettings, interval_peaks

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "Collocation",
    "CollocationResult",
    "CollocationSettings",
    "ReferenceResult",
    "ReferenceSettings",
    "RetimeResult",
    "RetimeSettings",
    "NLPLayout",
    "SolveResult",
    "SolveStage",
    "StartOutcome",
    "DenseCheck",
    "VerifySettings",
    "interval_peaks",
    "cold_guess",
    "collocate",
    "detour_start",
    "reference",
    "retime",
    "shared_collocation",
    "straight_line",
]
