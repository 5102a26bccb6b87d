"""Per-interval time scaling of the smoothed answers (store._retime, store.reconstruct.retime_knots)."""

from __future__ import annotations

import numpy as np
import pytest
from store_helpers import TEST_DENSE_DT, build_settings

from r2opt import dense_figures
from store._retime import knot_times
from store.reconstruct import retime_knots, smooth_curve, smooth_knots


def _curves(st, row):
    p = st.paths()[row]
    g = st.grid
    t = st.table
    retimed = smooth_curve(*smooth_knots(p, g.configs, st.sample_period, knots=st.knots, factors=t["knot_scale"][row]))
    uniform = smooth_curve(*smooth_knots(p, g.configs, st.sample_period, t["scale"][row], st.knots))
    return retimed, uniform


def test_retimed_answers_are_never_slower_and_stay_feasible(store16):
    t = store16.table
    moving = np.flatnonzero(t["start"] != t["goal"])
    shorter = 0
    for row in moving.tolist():
        retimed, uniform = _curves(store16, row)
        assert retimed.duration <= uniform.duration * (1 + 1e-12)
        shorter += retimed.duration < uniform.duration * (1 - 1e-6)
        if t["smooth_feasible"][row]:
            assert dense_figures(retimed, store16.grid.arm, TEST_DENSE_DT).feasible
    assert shorter >= len(moving) // 4, (shorter, len(moving))  # the point of it: most answers get faster


def test_knot_times_of_equal_factors_are_the_uniform_scaling():
    t = knot_times(0.25, np.full(8, 3.0))
    np.testing.assert_allclose(t, 0.75 * np.arange(9), rtol=0, atol=1e-14)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0)


def test_no_retiming_stores_the_uniform_factor(store16, ga_settings):
    from store import build_store

    goals = [5, 10]
    st = build_store(
        16, "time", ga_settings, seed=3, workers=0, goals=goals, settings=build_settings(retime_iterations=0)
    )
    t = st.table
    assert np.array_equal(t["knot_scale"], np.repeat(t["scale"][:, None], st.knots - 1, axis=1))
    # the same strings, paths and uniform factors as the retimed store's pairs
    ref = store16.table
    for row in range(len(t["start"])):
        r = store16.row_of(int(t["start"][row]), int(t["goal"][row]))
        assert np.array_equal(t["x"][row], ref["x"][r]) and t["scale"][row] == ref["scale"][r]


def test_retime_knots_checks_its_arguments(store16):
    p = store16.paths()[1]
    g = store16.grid
    f, k, ok = retime_knots(p, g.configs, store16.sample_period, g.arm, TEST_DENSE_DT, iterations=0)
    assert np.array_equal(f, np.full(store16.knots - 1, k))
    with pytest.raises(ValueError, match="factors must have shape"):
        smooth_knots(p, g.configs, store16.sample_period, knots=9, factors=np.ones(3))


@pytest.mark.parametrize("K", [2, 5, 9])
def test_resampled_knots_are_the_linear_cell_curve(K):
    """The compiled resampling (shared by the walk and smooth_knots) equals np.interp of the cell curve."""
    from store.walk import resample_knots

    rng = np.random.default_rng(K)
    t = np.concatenate([[0.0], np.cumsum(rng.uniform(0.01, 0.3, 11))])
    ck = np.column_stack([t, rng.uniform(-3, 3, 12), rng.uniform(-3, 3, 12)])
    out = resample_knots(ck, K)
    tk = np.linspace(0.0, t[-1], K)
    np.testing.assert_allclose(out[:, 0], tk, rtol=0, atol=1e-12)
    for j in (1, 2):
        np.testing.assert_allclose(out[:, j], np.interp(tk, t, ck[:, j]), rtol=0, atol=1e-12)
    assert np.array_equal(out[[0, -1], 1:], ck[[0, -1], 1:])  # the ends exactly


def test_energy_stores_keep_the_uniform_factor(ga_settings):
    from store import build_store

    st = build_store(16, "energy", ga_settings, seed=3, workers=0, goals=[5], settings=build_settings())
    t = st.table
    assert st.meta["build"]["retime_iterations"] > 0
    assert np.array_equal(t["knot_scale"], np.repeat(t["scale"][:, None], st.knots - 1, axis=1))


def test_info_reports_the_retimed_duration_ratio(store16):
    t = store16.table
    moving = t["start"] != t["goal"]
    ratio = store16.info()["median_retimed_duration_ratio"]
    expect = np.median(t["knot_scale"][moving].mean(axis=1) / t["scale"][moving])
    assert ratio == pytest.approx(expect) and ratio < 1.0
