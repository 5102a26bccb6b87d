"""ga: the paper's genetic algorithm (section 4), batched over many problems, and its polish.

The polish of the GA's best string (and of the straight joint line) is a compiled barrier method by
default (:mod:`ga.polish.barrier`); ``GASettings(polisher="ipopt")`` uses IPOPT through CasADi
(:mod:`ga.polish.ipopt`); :mod:`ga.polish` holds the registry of both.

>>> from ga import GASettings, solve
>>> r = solve((-1.0, -0.2), (1.4, 1.4), "time", GASettings.paper(generations=50), seed=1)
"""

from .lines import LINE_DTS, joint_line, line_starts
from .result import GABatch, GAResult
from .settings import PAPER_WEIGHTS, TIGHTEN_ROUNDS, CriterionWeights, GASettings
from .solver import solve, solve_many

__all__ = [
    "GABatch",
    "GAResult",
    "GASettings",
    "CriterionWeights",
    "PAPER_WEIGHTS",
    "TIGHTEN_ROUNDS",
    "solve",
    "solve_many",
    "joint_line",
    "line_starts",
    "LINE_DTS",
]
