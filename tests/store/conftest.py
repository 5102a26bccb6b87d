"""Fixtures of the store tests: a 16-cell build with small GA settings (see store_helpers)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from store_helpers import build_settings, small_settings  # noqa: E402


@pytest.fixture(scope="session")
def ga_settings():
    return small_settings()


@pytest.fixture(scope="session")
def store16(ga_settings):
    from store import build_store

    return build_store(16, "time", ga_settings, seed=3, workers=0, settings=build_settings())


@pytest.fixture(scope="session")
def planner16(store16):
    return store16.planner()


@pytest.fixture(scope="session")
def store16_down(ga_settings):
    """The elbow-down twin of ``store16``: the same build with ``BuildSettings.branch`` = −1."""
    from store import build_store

    return build_store(16, "time", ga_settings, seed=3, workers=0, settings=build_settings(branch=-1))


@pytest.fixture(scope="session")
def store16_mixed(ga_settings):
    """The mixed twin of ``store16``: elbow-up starts, elbow-down goals (``BuildSettings.branch`` = (1, −1))."""
    from store import build_store

    return build_store(16, "time", ga_settings, seed=3, workers=0, settings=build_settings(branch=(1, -1)))
