"""The answers benchmark: its quick run and its statistics."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from studies import bench_answers as B
from studies.stats import bootstrap_median


def test_bootstrap_interval_brackets_the_median_and_is_seeded():
    x = np.random.default_rng(0).lognormal(size=200)
    lo, hi = bootstrap_median(x, seed=1)
    assert lo < np.median(x) < hi and hi - lo < 0.5
    assert bootstrap_median(x, seed=1) == (lo, hi)
    assert np.isnan(bootstrap_median(np.array([np.nan]))[0])


def test_quick_run_writes_feasible_exact_answers_and_their_latency(tmp_path, quick_store_cache):
    summary = B.run(tmp_path, quick=True, workers=1, cache=quick_store_cache)
    for name in ("answers_queries", "answers_latency", "answers_gaps", "answers_summary"):
        assert (tmp_path / f"{name}.csv").exists()
    fig = summary.set_index("figure")["value"]
    assert fig["dense-feasible share"] == 1.0
    assert fig["max end error [rad]"] <= 1e-9
    queries = pd.read_csv(tmp_path / "answers_queries.csv")
    assert len(queries) == B.QUICK["queries"] and queries["feasible"].all()
    assert (queries[["peak_ratio1", "peak_ratio2"]].max(axis=1) <= 1 + 1e-3).all()
    lat = pd.read_csv(tmp_path / "answers_latency.csv").set_index("what")
    assert {
        "adapted (tuples)",
        "adapted (numpy points)",
        "adapted, own pair only (tuples)",
        "adapted, own pair, uniform timing (tuples)",
        "smoothed (tuples)",
        "paper (tuples)",
    } <= set(lat.index)
    assert (lat["median_us"] > 0).all() and (lat["p99_us"] >= lat["median_us"]).all()
    for name, label in B._BRANCH_LABELS.items():  # every branch setting, with and without the branch stores
        assert fig[f"{label}: dense-feasible share"] == 1.0 and fig[f"{label}: max end error [rad]"] <= 1e-9
        assert queries[f"{name}_feasible"].all()
    assert 0.0 < fig["both ends elbow-down: mirrored share"] < 1.0  # mirrored where q1's range allows, not always
    assert fig["start elbow-up, goal elbow-down: mirrored share"] == 0.0  # only two elbow-down ends are mirrored
    # the branch stores' answers: never mirror images (their ends lie on their stores' branches), timed like the others
    for name in ("down_store", "mixed_store", "mixed_store_rev"):
        assert not queries[f"{name}_mirrored"].any()
        assert lat.loc[f"adapted, {B._BRANCH_LABELS[name]} (tuples)", "median_us"] > 0
    gaps = pd.read_csv(tmp_path / "answers_gaps.csv")
    for ref_branch, names in B._BRANCH_REFERENCES.items():
        sub = gaps[gaps["branch"] == ref_branch]
        assert len(sub) == B.QUICK["elbow_down_pairs"]["time"]
        assert (sub[sub["ref_success"]][[f"gap_{v}" for v in names]] >= -1e-3).all().all()
        label = B._BRANCH_LABELS[names[1]]
        assert f"{label} / reference (all): median" in set(summary["figure"]) or not sub["ref_success"].any()
    gaps = gaps[gaps["branch"] == "up"]
    assert len(gaps) == B.QUICK["reference_pairs"]["time"]
    ok = gaps[gaps["ref_success"]]
    # no answer beats the verified reference, and refining never loses
    assert (ok["gap_adapted"] >= -1e-3).all() and (ok["gap_refined"] <= ok["gap_adapted"] + 1e-12).all()
    assert (ok["gap_own_pair"] >= -1e-3).all()
    # shooting adds a candidate to the refinement: never slower; a bang-bang motion can beat the reference by its
    # transcription's error (a few 1e-3 at most)
    assert (ok["gap_shot"] <= ok["gap_refined"] + 1e-12).all() and (ok["gap_shot"] >= -1e-2).all()
    assert ok["shot_feasible"].all() and set(ok["shot_source"]) <= {"answer", "polish", "shooting"}
    assert fig["refine with shooting time [ms]: median"] > 0
    # the own pair timed along its path is never slower than the same pair timed uniformly
    assert (ok["gap_own_uniform"] >= ok["gap_own_pair"] - 1e-12).all()
    med = summary[summary["figure"] == "adapted / reference: median"].iloc[0]
    assert med["ci_low"] <= med["value"] <= med["ci_high"]
    assert fig["latency median ratio to smoothed: adapted (tuples)"] == pytest.approx(
        lat.loc["adapted (tuples)", "median_us"] / lat.loc["smoothed (tuples)", "median_us"]
    )
