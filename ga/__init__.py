"""ga: the paper's genetic algorithm (section 4), batched over many problems, and its polish.

The polish of the GA's best string (and of the straight joint line) is a compiled barrier method by
default (:mod:`ga.barrier`); ``GASettings(polisher="ipopt")`` uses IPOPT through CasADi (:mod:`ga.polish`).

>>> from ga import GASettings, solve
>>> r = solve((-1.0, -0.2), (1.4, 1.4), "time", GASettings.paper(generations=50), seed=1)
"""

from .result import GABatch, GAResult
from .settings import GASettings
from .solver import LINE_DTS, line_starts, solve, solve_many

__all__ = ["GABatch", "GAResult", "GASettings", "solve", "solve_many", "line_starts", "LINE_DTS"]
