"""baselines: CasADi/IPOPT direct collocation and TOPP-RA retiming on r2opt's dynamics.

* :func:`collocate` / :class:`Collocation` — locally optimal continuous motions (minimum time or
  minimum energy) by direct collocation, built once per (arm, criterion, settings), warm-startable
  from any :class:`r2opt.Trajectory`;
* :func:`retime` — time-optimal retiming of any path under the torque limits (TOPP-RA);
* :func:`straight_line` — the joint line between two configurations, a path to retime.

Every result carries the producer's own interpolant as a Trajectory and its dense figures from
:func:`r2opt.dense_figures`. toppra is imported only inside :func:`retime`.
"""

from __future__ import annotations

import logging

from .collocation import Collocation, CollocationResult, CollocationSettings, SolveStage, cold_guess, collocate
from .paths import straight_line
from .retiming import RetimeResult, RetimeSettings, retime

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "Collocation",
    "CollocationResult",
    "CollocationSettings",
    "RetimeResult",
    "RetimeSettings",
    "SolveStage",
    "cold_guess",
    "collocate",
    "retime",
    "straight_line",
]
