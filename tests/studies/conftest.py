"""Fixtures shared by the studies' tests."""

import pytest


@pytest.fixture(scope="session")
def quick_store_cache(tmp_path_factory):
    """One store cache for the quick benchmarks that read the same quick store (built by the first of them)."""
    return tmp_path_factory.mktemp("quick_store_cache")
