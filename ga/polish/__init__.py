"""ga.polish: local polish of GA strings on the very same string problem (the memetic GA's last stage).

Two solvers behind one interface (:class:`PolisherBase`), registered by name in :data:`POLISHERS`:

* ``"barrier"`` (default) — :class:`BarrierPolisher` (:mod:`ga.polish.barrier`), a compiled primal–dual
  barrier method (:mod:`ga.polish.barrier_method` on the residuals of :mod:`ga.polish.residuals`);
* ``"ipopt"`` — :class:`Polisher` (:mod:`ga.polish.ipopt`), IPOPT through CasADi ``nlpsol``.

The result type is :class:`PolishResult` (:mod:`ga.polish.result`); the multistart polish is
:mod:`ga.polish.starts`; the feasibility pass is :mod:`ga.polish.tighten`; the joint-line starts it shares
with the GA are :mod:`ga.lines`.

>>> from ga.polish import get_polisher, polisher_settings
>>> p = get_polisher(settings=polisher_settings("barrier"))
"""

from .barrier import BarrierPolisher, BarrierSettings
from .base import PolisherBase
from .ipopt import Polisher, PolishSettings, fitness_function
from .registry import DEFAULT_POLISHER, POLISHERS, PolisherEntry, get_polisher, polish, polisher_settings
from .result import SUCCESS_STATUS, PolishResult
from .starts import multistart, multistart_strings
from .tighten import TIGHTEN_MARGIN, TightenResult, tighten

__all__ = [
    "BarrierPolisher",
    "BarrierSettings",
    "DEFAULT_POLISHER",
    "POLISHERS",
    "PolishResult",
    "PolishSettings",
    "Polisher",
    "PolisherBase",
    "PolisherEntry",
    "SUCCESS_STATUS",
    "TIGHTEN_MARGIN",
    "TightenResult",
    "fitness_function",
    "get_polisher",
    "multistart",
    "multistart_strings",
    "polish",
    "polisher_settings",
    "tighten",
]
