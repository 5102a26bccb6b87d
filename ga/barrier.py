"""The compiled barrier polish under its short name: :mod:`ga.polish.barrier` (``GASettings(polisher="barrier")``)."""

from .polish.barrier import BarrierPolisher, BarrierSettings

__all__ = ["BarrierPolisher", "BarrierSettings"]
