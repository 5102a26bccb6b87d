"""The warm-start benchmark: every solve verified, timed, and set against the cold solve of its pair."""

import numpy as np
import pandas as pd
import pytest

from studies import bench_warm


@pytest.mark.slow
def test_quick_warm_bench_rows_and_summary(tmp_path, quick_store_cache):
    summary = bench_warm.run(tmp_path, quick=True, cache=quick_store_cache)
    solves = pd.read_csv(tmp_path / "warm_solves.csv")
    pairs = bench_warm.QUICK["pairs"]["time"]
    # per pair: the cold solve, and IPOPT and the SQP from the adapted and from the refined answer
    assert len(solves) == pairs * 5
    assert sorted(set(zip(solves["start"], solves["solver"]))) == [
        ("adapted", "ipopt"),
        ("adapted", "sqp"),
        ("cold", "ipopt"),
        ("refined", "ipopt"),
        ("refined", "sqp"),
    ]
    assert (solves["wall_s"] > 0).all() and (solves["total_s"] >= solves["wall_s"]).all()
    cold = solves[solves["start"] == "cold"]
    assert cold["success"].all() and np.allclose(cold["objective_ratio"], 1.0) and np.allclose(cold["speedup"], 1.0)
    # a refined start is never slower than the adapted one it comes from (minimum time: T)
    for i in range(pairs):
        p = solves[(solves["pair"] == i) & (solves["solver"] == "ipopt")].set_index("start")
        assert p.loc["refined", "start_objective"] <= p.loc["adapted", "start_objective"] * (1 + 1e-9)
        ok = p[p["success"].astype(bool)]
        assert ((ok["objective"] > 0.3) & (ok["objective"] < 4.0)).all()  # the default arm's minimum times
    assert len(summary) == 5 and set(summary["pairs"]) == {pairs}
    row = summary[(summary["start"] == "cold")].iloc[0]
    assert row["same_rate"] == 1.0 and row["verified_rate"] == 1.0
    assert ((summary["same_rate"] + summary["better_rate"] + summary["worse_rate"]) <= 1.0 + 1e-12).all()
