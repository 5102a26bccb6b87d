"""The reference benchmark: its rows agree with the calls they report."""

import numpy as np
import pandas as pd
import pytest

from baselines import reference
from r2opt import Arm
from studies import bench_reference as br

ARM = Arm()


def test_random_points_are_uniform_on_the_reachable_annulus():
    p = br.random_points(ARM, 4000, seed=1)
    r = np.hypot(p[:, 0], p[:, 1])
    assert p.shape == (4000, 2) and np.all(r <= ARM.reach) and np.all(r >= ARM.inner_reach)
    # uniform by area: the share inside radius 1 is (1 - 0)/(4 - 0) for the default arm's disc
    assert abs(np.mean(r <= 1.0) - 0.25) < 0.03
    assert np.array_equal(p, br.random_points(ARM, 4000, seed=1))


@pytest.mark.slow
def test_pair_rows_report_the_reference_a_user_gets(tmp_path):
    a, b = np.array([-1.0, -0.2]), np.array([1.4, 1.4])
    row, starts = br.pair_rows(ARM, "time", a, b, 0)
    ref = reference(a, b, "time")
    assert row["reference_objective"] == ref.objective
    assert row["default_coarse_best"] == ref.coarse_objective  # the same solves in both start sets
    assert row["reference_ok"] and row["reference_dense_feasible"]
    assert len(starts) == 25 and sum(s["in_default"] for s in starts) == 7
    assert row["wide_best"] <= row["default_coarse_best"]
    assert any(s["finds_best"] for s in starts)
    assert row["verified_ok"] and row["single_time"] > 0
    rows = pd.DataFrame([row])
    summ = br.summarise(rows, pd.DataFrame(starts))
    assert summ.loc[0, "pairs"] == 1 and summ.loc[0, "reference_dense_feasible_rate"] == 1.0
    assert summ.loc[0, "default_within_0p5pct_rate"] == float(row["default_miss"] <= 5e-3)
