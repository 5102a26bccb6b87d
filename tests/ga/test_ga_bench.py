"""studies/bench_ga.py: the quick benchmark writes its CSVs with sane columns (no timing assertions)."""

import pandas as pd
import pytest

from studies import bench_ga


@pytest.mark.slow
def test_quick_benchmark_writes_csvs(tmp_path):
    df = bench_ga.run(tmp_path, quick=True)
    tp = pd.read_csv(tmp_path / "ga_throughput.csv")
    assert set(tp.path) == {"reference", "fast", "fast, 2 threads"}
    assert set(tp.term) == {"paper", "dense"} and set(tp.what) == {"fitness", "GA"}
    assert (tp.evals_per_s_cpu > 0).all() and len(df) == len(tp)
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
