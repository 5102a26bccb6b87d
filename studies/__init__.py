"""studies: comparative studies, CSV tables, PNG figures and the ``r2opt`` command line.

The public names below are re-exported here and imported on first use (the command line starts
without loading every package).
"""

import importlib
import logging
from typing import Any

logging.getLogger(__name__).addHandler(logging.NullHandler())

#: public name → the module of studies that holds it
_EXPORTS: dict[str, str] = {
    **dict.fromkeys(
        [
            "PaperSettings",
            "CompareSettings",
            "BenchSettings",
            "PRESETS",
            "arm_from_table",
            "build_settings_for",
            "ga_settings_for",
            "load_settings",
            "settings_dict",
        ],
        "settings",
    ),
    **dict.fromkeys(
        [
            "Problem",
            "Stats",
            "Method",
            "TreeAnswer",
            "GARun",
            "CollocationRun",
            "CollocationSolvers",
            "RetimeRun",
            "ReferenceRun",
        ],
        "methods",
    ),
    **dict.fromkeys(["reference_key", "cached_solve", "REFERENCE_VERSION"], "reference_cache"),
    **dict.fromkeys(["run_compare", "compare_methods", "method_rows"], "compare"),
    **dict.fromkeys(["run_paper", "table1"], "paper"),
    "run_bench": "bench",
    "fitness_trend": "trends",
    "trajectory_row": "scoring",
    "ProgressBar": "progress",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name in _EXPORTS:
        return getattr(importlib.import_module(f"{__name__}.{_EXPORTS[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_EXPORTS))
