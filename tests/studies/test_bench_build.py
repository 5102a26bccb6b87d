"""The build benchmark's measurement of one whole build (``studies.bench_build.measure_build``)."""

import numpy as np

from ga import GASettings
from store import BuildSettings
from studies.bench_build import measure_build

SMALL = dict(population=30, generations=10)


def test_a_measured_build_reports_its_feasibility_as_answered_and_as_stored():
    with_pass = measure_build(16, "time", GASettings.default(**SMALL), BuildSettings(), workers=0)
    without = measure_build(16, "time", GASettings.default(tighten_rounds=0, **SMALL), BuildSettings(), workers=0)
    for row in (with_pass, without):
        assert row["pairs"] == 240 and row["wall_s"] > 0 and row["cpu_s"] > 0 and row["nodes"] > 0
        assert 0.0 <= row["unscaled_feasible_rate"] <= row["ga_feasible_rate"] <= 1.0
        assert np.isfinite(row["median_T"]) and row["median_T"] > 0
    # the feasibility pass makes most stored answers pass as the GA answers them; without it few do
    assert with_pass["unscaled_feasible_rate"] >= 0.95
    assert without["unscaled_feasible_rate"] <= 0.5
    assert with_pass["median_T"] < without["median_T"]  # slowing a polished answer down costs more than the pass
