"""Helpers shared by the store tests (a unique module name: the suite has no packages)."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

#: dense-check step of the test builds: 5 ms instead of 1 ms keeps the 16-cell builds quick
TEST_DENSE_DT = 5e-3


def build_settings(**kw):
    """BuildSettings of every test build (equal settings give byte-equal stores)."""
    from store import BuildSettings

    return BuildSettings(dense_dt=TEST_DENSE_DT, **kw)


def small_settings():
    """Small GA settings for tests (few generations, no polish: seconds, not minutes)."""
    from ga import GASettings

    return GASettings.default(population=24, generations=20, polish=False)
