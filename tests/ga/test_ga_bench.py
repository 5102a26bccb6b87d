"""studies/bench_ga.py: the quick benchmark writes its CSVs with sane columns (no timing assertions)."""

import numpy as np
import pandas as pd
import pytest

from studies import bench_ga


@pytest.mark.slow
def test_quick_benchmark_writes_csvs(tmp_path):
    df = bench_ga.run(tmp_path, quick=True)
    tp = pd.read_csv(tmp_path / "ga_throughput.csv")
    assert set(tp.path) == {"reference", "fast", "fast, 2 threads"}
    assert set(tp.term) == {"paper", "dense"} and set(tp.what) == {"fitness", "GA"}
    assert len(df) == len(tp)
    # the evaluation counts the rates are computed from (quick setting: 10,000 scorer strings, 500 kernel
    # calls of 99 strings; the GA on 4 (reference, 20 generations) and 16 problems (fast, 300 generations))
    n = tp.set_index(["what", "term", "path"]).evaluations
    for term in ("paper", "dense"):
        assert n["fitness", term, "reference"] == 10_000 and n["fitness", term, "fast"] == 500 * 99
        assert n["GA", term, "reference"] == 4 * (100 + 20 * 99)
        assert n["GA", term, "fast"] == n["GA", term, "fast, 2 threads"] == 16 * (100 + 300 * 99)
    ref = tp[tp.path == "reference"].set_index(["what", "term"]).evals_per_s_cpu
    for r in tp.itertuples():
        assert r.ratio_to_reference_cpu == pytest.approx(r.evals_per_s_cpu / ref[r.what, r.term], rel=1e-12)
    assert (tp[tp.path == "reference"].ratio_to_reference_cpu == 1.0).all()
    assert np.isfinite(tp.evals_per_s_cpu).all() and (tp.evals_per_s_cpu > 0).all()
    conv = pd.read_csv(tmp_path / "ga_convergence.csv")
    assert set(conv.criterion) == {"time", "energy"}
    # the GA improves over the run: the median gap of the first generation to the last is positive
    first = conv.groupby(["term", "criterion"]).median_gap_to_last.first()
    assert (first > 0.0).all()
    # elitism: the median best f never rises
    for _, g in conv.groupby(["term", "criterion"]):
        assert (g.median_best_f.diff().dropna() <= 1e-12).all()


def test_cells16_are_reachable_and_table1_like():
    pts = bench_ga.cells16()
    assert pts.shape == (16, 2)
    assert abs(pts[-1][0] - 2**0.5) < 1e-12 and abs(pts[-1][1] - 2**0.5) < 1e-12  # (1.41, 1.41) of Table 1
