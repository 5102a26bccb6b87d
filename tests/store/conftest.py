"""Shared fixtures of the store tests: a 16-cell build with small GA settings.

The build uses the real GA (``ga.solve_many``) when the package provides it and the stand-in of
:mod:`fake_ga` otherwise, so the store's tests run whichever branch they are on.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))


def real_ga_available() -> bool:
    try:
        mod = importlib.import_module("ga")
    except ImportError:
        return False
    return hasattr(mod, "solve_many") and hasattr(mod, "GASettings")


REAL_GA = real_ga_available()

#: dense-check step of the test builds: 5 ms instead of 1 ms keeps the 16-cell builds quick
TEST_DENSE_DT = 5e-3


def build_settings(**kw):
    """BuildSettings of every test build (equal settings give byte-equal stores)."""
    from store import BuildSettings

    return BuildSettings(dense_dt=TEST_DENSE_DT, **kw)


def small_settings():
    """Small GA settings for tests (few generations, no polish: seconds, not minutes)."""
    if REAL_GA:
        from ga import GASettings

        return GASettings.default(population=24, generations=20, polish=False)
    import fake_ga

    return fake_ga.FakeSettings()


@pytest.fixture(scope="session")
def ga_settings():
    if not REAL_GA:
        import fake_ga

        fake_ga.install()
    return small_settings()


@pytest.fixture(scope="session")
def store16(ga_settings):
    from store import build_store

    return build_store(16, "time", ga_settings, seed=3, workers=0, settings=build_settings())


@pytest.fixture(scope="session")
def planner16(store16):
    return store16.planner()
