"""The benchmark helpers of studies/bench_baselines.py (the CLI is tested in tests/studies)."""

import numpy as np
import pytest

from r2opt import Arm, reachable
from studies.bench_baselines import cell_pairs, summarise, warm_starts


def test_cell_pairs_are_seeded_distinct_and_reachable():
    arm = Arm()
    a = cell_pairs(arm, 6, seed=3)
    b = cell_pairs(arm, 6, seed=3)
    assert len(a) == 6
    for (p, q), (r, s) in zip(a, b):
        np.testing.assert_array_equal(p, r)
        np.testing.assert_array_equal(q, s)
        assert not np.array_equal(p, q)
        assert reachable(arm, p) and reachable(arm, q)
    assert len({(tuple(p), tuple(q)) for p, q in a}) == 6


def test_warm_starts_are_rest_to_rest_between_the_ends():
    from baselines import collocate
    from r2opt import inverse

    arm = Arm()
    a, b = np.array([-1.0, -0.2]), np.array([1.4, 1.4])
    opt = collocate(a, b, "time").trajectory
    qa, qb = inverse(arm, a), inverse(arm, b)
    starts = warm_starts(opt, qa, qb, arm)
    assert set(starts) == {"toppra-line", "ga-like", "perturbed"}
    for traj in starts.values():
        np.testing.assert_allclose(traj.start, qa, atol=1e-8)
        np.testing.assert_allclose(traj.end, qb, atol=1e-8)
        np.testing.assert_allclose(traj.qd([0.0, traj.duration]), 0.0, atol=1e-8)
    assert starts["ga-like"].duration == pytest.approx(1.1 * opt.duration)


def test_nearby_goal_moves_both_joints_towards_the_middle():
    from studies.bench_baselines import nearby_goal

    q = np.array([2.0, -1.0])
    np.testing.assert_allclose(nearby_goal(Arm(), q, 0.05), [1.95, -0.95])


@pytest.mark.slow
def test_quick_bench_writes_its_csvs(tmp_path, monkeypatch):
    import pandas as pd

    from studies.bench_baselines import run

    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "stores"))  # the tree answers' store is built here
    seen = []
    df = run(tmp_path, quick=True, progress=lambda d, t: seen.append((d, t)))
    assert (tmp_path / "baselines.csv").exists() and (tmp_path / "baselines_summary.csv").exists()
    assert seen[-1][0] == seen[-1][1]
    cold = df[(df["row"] == "cold")]
    assert cold["success"].all()
    assert (cold["overhead_ratio"] >= 1.0).all()
    warm = df[df["row"] == "warm"]
    assert set(warm["warm_from"]) == {
        "toppra-line",
        "ga-like",
        "perturbed",
        "nearby-duals",
        "nearby-primal",
        "tree-smoothed",
        "tree-retimed",
    }
    # real tree answers: solved between the tree answer's own ends, against a cold solve of that problem
    tree = warm[warm["warm_from"].str.startswith("tree")]
    assert tree["query"].str.endswith("/cells").all() and (tree["iterations_cold"] > 0).all()
    assert set(tree.loc[tree["criterion"] == "energy", "warm_from"]) == {"tree-smoothed"}
    # SQP rows: solver recorded, stages with their own statuses, QPs counted
    sqp = warm[warm["solver"].str.startswith("sqp")]
    assert len(sqp) == 3 and (sqp["criterion"] == "time").all()
    assert sqp["stages"].str.startswith("sqp:").all() and (sqp["qp_solves"] >= 1).all()
    assert (warm["iteration_ratio"] == warm["iterations_cold"] / warm["iterations"]).all()
    tp = df[df["method"] == "toppra"]
    line = tp["warm_from"] == "straight-line"
    assert tp.loc[line, "feasible"].all() and (tp["grid_points"] > 100).all()
    assert (tp.loc[~line, "peak_ratio"] <= 1.01).all()
    summary = pd.read_csv(tmp_path / "baselines_summary.csv")
    assert len(summary) == len(summarise(df))


@pytest.mark.slow
def test_start_gap_study_measures_the_starts_against_the_cold_optimum(tmp_path, monkeypatch):
    import pandas as pd

    from r2opt import evaluate_strings
    from studies.bench_baselines import STRING_SCALES, ga_answer, start_gap_study

    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "stores"))
    seen = []
    df = start_gap_study(tmp_path, n_pairs=0, cells=(16,), progress=lambda d, t: seen.append((d, t)))
    assert seen == [(1, 1)]
    assert (tmp_path / "baselines_start_gap.csv").exists()
    assert len(pd.read_csv(tmp_path / "baselines_start_gap.csv")) == len(df)
    assert list(df["warm_from"]) == ["tree-smoothed", "tree-retimed", "ga-answer", "ga-retimed"]
    assert (df["solver"] == "ipopt").all() and df["success"].all()
    assert df["query"].eq("paper/cells").all() and df["n_cells"].eq(16).all()
    np.testing.assert_allclose(df["start_T_ratio"], df["start_T"] / df["objective_cold"])
    np.testing.assert_allclose(df["iteration_ratio"], df["iterations_cold"] / df["iterations"])
    np.testing.assert_allclose(df["objective_gap"], df["objective"] / df["objective_cold"] - 1.0)
    # TOPP-RA along a path is never slower than the motion that path came with (the path-optimal time)
    by = df.set_index("warm_from")["start_T"]
    assert by["tree-retimed"] <= by["tree-smoothed"] and by["ga-retimed"] <= by["ga-answer"]
    # the GA columns: the GA's own answer and the GA fitness of the optimum's string at its best scaling
    from baselines import Collocation
    from studies.bench_baselines import PAPER_QUERY, tree_answers
    from studies.settings import ga_settings_for

    arm = Arm()
    tree = tree_answers(arm, "time", [("paper", *PAPER_QUERY)], n_cells=16)["paper"]
    row = df.iloc[0]
    assert row["ga_f"] == ga_answer(tree.start, tree.end, "time", arm).f
    x, qs, qg = Collocation(arm, "time").solve(tree.start, tree.end).trajectory.string(7)
    assert row["optimum_string_scale"] in STRING_SCALES
    x[0] *= row["optimum_string_scale"]
    spec = ga_settings_for("default").spec("time")
    assert float(np.ravel(evaluate_strings(x[None], qs, qg, arm, spec).f)[0]) == pytest.approx(row["optimum_string_f"])
    scales = np.repeat(x[None] / np.array([[row["optimum_string_scale"]] + [1.0] * 14]), len(STRING_SCALES), 0)
    scales[:, 0] *= STRING_SCALES
    assert row["optimum_string_f"] == pytest.approx(np.ravel(evaluate_strings(scales, qs, qg, arm, spec).f).min())


@pytest.mark.slow
def test_the_sqp_warm_started_from_the_tree_answer_takes_3x_fewer_iterations_on_the_paper_query(tmp_path, monkeypatch):
    """The issue's warm-start target on the paper query (the 9-query medians are in docs/baselines.md): the tree
    answer of a 16-cell store of the default GA and build, retimed along its path and as it is, warm-starts the
    SQP to the cold IPOPT optimum in at least 3× fewer iterations (measured: 27 cold, 7 and 8 warm)."""
    from baselines import Collocation, CollocationSettings
    from studies.bench_baselines import PAPER_QUERY, tree_answers, tree_sources

    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "stores"))
    arm = Arm()
    tree = tree_answers(arm, "time", [("paper", *PAPER_QUERY)], n_cells=16)["paper"]
    cold = Collocation(arm, "time").solve(tree.start, tree.end)
    sqp = Collocation(arm, "time", CollocationSettings(warm_solver="sqp", sqp_fallback=False))
    for source, start in tree_sources(tree, "time", arm).items():
        warm = sqp.solve(tree.start, tree.end, warm_start=start)
        assert warm.success and warm.solver == "sqp", source
        assert warm.objective == pytest.approx(cold.objective, rel=1e-6), source
        assert cold.iterations >= 3 * warm.iterations, (source, cold.iterations, warm.iterations)


def test_start_gap_rows_join_the_bench_and_its_summary_counts_failures_as_no_speed_up():
    import pandas as pd

    from studies.bench_baselines import gap_rows

    gap = pd.DataFrame({
        "n_cells": [16, 16, 16, 256], "query": ["paper/cells", "cells-0/cells", "cells-1/cells", "paper/cells"],
        "warm_from": ["tree-retimed"] * 4, "solver": ["sqp"] * 4, "status": ["Solve_Succeeded"] * 4,
        "success": [True, False, True, True], "iterations": [5, 4, 9, 6], "iterations_cold": [20, 20, 27, 24],
        "iteration_ratio": [4.0, 5.0, 3.0, 4.0], "objective": [1.0] * 4, "objective_gap": [0.0] * 4,
        "start_T_ratio": [1.5, 2.0, 1.2, 1.3], "solve_time": [1.0, 2.0, 3.0, 4.0],
    })  # fmt: skip
    rows = gap_rows(gap)
    assert {r["warm_from"] for r in rows} == {"tree-retimed@16cells", "tree-retimed@256cells"}
    assert all(r["row"] == "start-gap" and r["method"] == "collocation" and "solve_time" not in r for r in rows)
    assert [r["solve_time_median"] for r in rows] == [1.0, 2.0, 3.0, 4.0]
    assert gap_rows(gap.iloc[:0]) == []
    summary = summarise(pd.DataFrame(rows)).set_index("warm_from")
    s16 = summary.loc["tree-retimed@16cells"]
    assert s16["queries"] == 3 and s16["iteration_ratio_median"] == 4.0
    assert s16["iteration_ratio_fail0_median"] == 3.0  # 4, 0 (failed), 3
    assert s16["start_T_ratio_median"] == 1.5
