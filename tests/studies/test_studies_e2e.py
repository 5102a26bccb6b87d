"""Each study end to end on its quick setting: files, CSV columns, row counts, determinism."""

import json

import numpy as np
import pandas as pd
import pytest

from studies.cli import main
from studies.compare import run_compare
from studies.paper import run_paper
from studies.scoring import FIGURE_COLUMNS
from studies.settings import CompareSettings, PaperSettings
from studies.trends import fitness_trend

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def paper_quick(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    s = PaperSettings.quick()
    return s, out, run_paper(s, out, cache=out / "cache")


def test_paper_quick_files_and_rows(paper_quick):
    s, out, tables = paper_quick
    n_c, n_cr, n_p = len(s.cells), len(s.criteria), len(s.presets)
    fit = pd.read_csv(out / "fitness.csv")
    assert len(fit) == n_cr * n_p * (1 + 3 * n_c)
    assert set(FIGURE_COLUMNS) <= set(fit.columns)
    assert {"criterion", "preset", "case", "reconstruction", "n_cells", "paper_f", "time_s"} <= set(fit.columns)
    assert np.all(np.isfinite(fit["f"])) and np.all(fit["T"] > 0)
    err = pd.read_csv(out / "energy_errors.csv")
    assert len(err) == n_cr * n_p * 3 * n_c
    assert {"QEIC", "TQEIC", "AIEC", "TAIEC", "paper_QEIC"} <= set(err.columns)
    assert (err[["QEIC", "TQEIC", "AIEC", "TAIEC"]] >= 0).all().all()
    t1 = pd.read_csv(out / "table1.csv", dtype={"code_A": str, "code_B": str})
    assert len(t1) == n_c + 1
    assert t1["max_abs_diff"].iloc[:-1].max() <= 0.005 + 1e-9
    # the cells of A = (−1.00, −0.20) and B = (1.40, 1.40), by ⌈(u + 2)/w⌉ − 1 per axis (x = −1 on a boundary
    # of the 16-, 64- and 256-cell grids falls in the lower cell)
    codes = {4: ("00", "11"), 16: ("0001", "1111"), 64: ("001011", "110110"), 256: ("00110111", "11011101")}
    for row in t1.iloc[:-1].itertuples():
        assert (row.code_A, row.code_B) == codes[int(row.n_cells)]
    # the smoothed tree answers are re-checked densely: each one flagged feasible meets the limits at 1 ms
    smooth = fit[(fit["case"] == "tree") & (fit["reconstruction"] == "smoothed")]
    assert len(smooth) == n_cr * n_p * n_c
    ok = smooth[smooth["feasible"]]
    assert len(ok) > 0
    assert (ok[["peak_ratio1", "peak_ratio2"]].max(axis=1) <= 1.0 + 1e-3).all()
    # the adapted answers: every one dense-feasible, from A to B themselves
    adapted = fit[(fit["case"] == "tree") & (fit["reconstruction"] == "adapted")]
    assert len(adapted) == n_cr * n_p * n_c and adapted["feasible"].all()
    assert (adapted[["peak_ratio1", "peak_ratio2"]].max(axis=1) <= 1.0 + 1e-3).all()
    # the continuous GA answer's T is n Δt, Δt inside the string's bounds
    cont = fit[fit["case"] == "continuous"]
    assert ((cont["dt"] >= 0.05) & (cont["dt"] <= 1.6)).all()
    np.testing.assert_allclose(cont["T"], 8 * cont["dt"], rtol=1e-9)
    assert len(list(out.glob("*.png"))) == n_cr * n_p * 5
    man = json.loads((out / "manifest.json").read_text())
    assert man["study"] == "paper" and "numpy" in man["versions"] and man["settings"]["cells"] == list(s.cells)
    summary = (out / "summary.md").read_text()
    assert "Trend" in summary
    assert "barrier polish" in summary and "IPOPT" not in summary  # the default polisher is the barrier method


def test_paper_quick_is_deterministic(paper_quick, tmp_path):
    s, out, tables = paper_quick
    again = run_paper(s, tmp_path, cache=tmp_path / "cache")  # fresh cache: builds again
    cols = [c for c in tables["fitness"].columns if c != "time_s"]
    pd.testing.assert_frame_equal(tables["fitness"][cols], again["fitness"][cols])
    pd.testing.assert_frame_equal(tables["energy_errors"], again["energy_errors"])


def test_compare_quick(tmp_path):
    s = CompareSettings.quick()
    run_compare(s, tmp_path, cache=tmp_path / "cache")
    df = pd.read_csv(tmp_path / "compare.csv")
    per_pair = 3 * len(s.presets) + 1 + s.ga_seeds * (len(s.presets) + 1) + 1 + 2 + 2
    shot = s.pairs_for("time") if "time" in s.criteria else 0  # the refinement with shooting: minimum time only
    assert len(df) == len(s.cells) * (sum(s.pairs_for(c) for c in s.criteria) * per_pair + shot)
    # the same points on every grid; the grid-independent rows repeat, the tree rows answer per grid
    first, last = (df[df["n_cells"] == n] for n in (min(s.cells), max(s.cells)))
    cols = ["pair", "criterion", "start_x", "start_y", "goal_x", "goal_y"]
    pd.testing.assert_frame_equal(first[cols].reset_index(drop=True), last[cols].reset_index(drop=True))
    for m in ("reference", "ga/default", "collocation-cold", "retime-line"):
        a, b = (t[t["method"] == m][["T", "E_a_dense", "time_s"]].to_numpy() for t in (first, last))
        np.testing.assert_array_equal(a, b)
    assert {
        "pair",
        "criterion",
        "n_cells",
        "method",
        "seed",
        "status",
        "iterations",
        "time_s",
        "offset_start",
        "offset_goal",
        *FIGURE_COLUMNS,
    } <= set(df.columns)
    summ = pd.read_csv(tmp_path / "compare_summary.csv")
    assert {"gap_median", "feasible_rate", "time_ratio_to_tree"} <= set(summ.columns)
    # the spread of the gaps and the bootstrap interval of their median bracket it
    both = summ.dropna(subset=["gap_median_ci_low", "gap_median_ci_high"])
    assert len(both) > 0
    assert (both["gap_median_ci_low"] <= both["gap_median"] + 1e-12).all()
    assert (both["gap_median"] <= both["gap_median_ci_high"] + 1e-12).all()
    assert (both["gap_q25"] <= both["gap_median"] + 1e-12).all() and (
        both["gap_median"] <= both["gap_p90"] + 1e-12
    ).all()
    adapted_offsets = summ[summ["method"] == "tree-adapted/default"]["offset_goal_median"]
    assert np.allclose(adapted_offsets, 0.0, atol=1e-9)
    # a row per grid, criterion and method; the refinement with shooting under minimum time only
    assert len(summ) == len(s.cells) * (len(s.criteria) * df["method"].nunique() - ("energy" in s.criteria))
    # every method's answer is scored (a failed solver keeps its status row, with no figures)
    ok = df[df["status"].isin(["ok"]) | df["method"].str.startswith("tree")]
    assert ok[ok["status"] != "same-cell"]["f"].notna().all()
    same = df[df["status"] == "same-cell"]
    assert same["method"].str.match(r"tree-(paper|smoothed)/").all() and same["f"].isna().all()
    assert (same["start_cell"] == same["goal_cell"]).all()
    # minimum-time collocation and references that succeeded are verified: a limit is reached (bang-bang)
    # and met on the 1 ms grid to 1 + 1e-3; the default arm needs 0.3-4 s for pairs inside its 2 m disc
    coll = df[
        (df["criterion"] == "time")
        & (df["method"].str.startswith("collocation") | (df["method"] == "reference"))
        & (df["status"] == "Solve_Succeeded")
    ]
    assert len(coll) > 0 and (coll["method"] == "reference").any()
    peak = coll[["peak_ratio1", "peak_ratio2"]].max(axis=1)
    assert ((peak >= 0.99) & (peak <= 1.0 + 1e-3)).all()
    assert ((coll["T"] > 0.3) & (coll["T"] < 4.0)).all()
    # every gap is to a verified reference, which no converged answer beats by more than round-off
    refs = df[df["method"] == "reference"]
    assert refs["success"].astype(bool).all() and refs["feasible"].astype(bool).all()
    gap = summ[summ["method"] == "reference"]["gap_median"]
    assert np.allclose(gap, 0.0) and (summ["reference_failures"] == 0).all()
    # the planner's answers run between the requested points and meet the limits; refining never loses
    adapted = df[df["method"].isin(["tree-adapted/default", "tree-adapted/plain", "tree-refined/default"])]
    assert adapted["feasible"].astype(bool).all()
    np.testing.assert_allclose(adapted[["offset_start", "offset_goal"]], 0.0, atol=1e-9)
    value = np.where(df["criterion"] == "time", df["T"], df["E_a_dense"])
    key = ["criterion", "n_cells", "pair"]
    a = df.assign(v=value)[df["method"] == "tree-adapted/default"].set_index(key)["v"]
    r = df.assign(v=value)[df["method"] == "tree-refined/default"].set_index(key)["v"]
    assert (r <= a * (1 + 1e-9)).all()
    # the refinement with shooting: minimum time only, never slower than the refinement without
    shot = df.assign(v=value)[df["method"] == "tree-refined-shooting/default"]
    assert len(shot) and (shot["criterion"] == "time").all() and shot["feasible"].astype(bool).all()
    np.testing.assert_allclose(shot[["offset_start", "offset_goal"]], 0.0, atol=1e-9)
    s_v = shot.set_index(key)["v"]
    assert (s_v <= r.loc[s_v.index] * (1 + 1e-9)).all()
    assert (df[df["method"] == "tree-smoothed/default"]["offset_goal"] > 1e-3).any()
    # the figures: the gap against n_C, and the answers of one query drawn over each other
    assert (tmp_path / "compare_gap.png").stat().st_size > 10_000
    assert len(list(tmp_path.glob("compare_query_*.png"))) == 5


def test_cli_solve_ga_writes_csv(tmp_path, capsys):
    csv = tmp_path / "traj.csv"
    rc = main(["solve", "--from=-1,-0.2", "--to=1.4,1.4", "--method", "ga", "--generations", "20", "--csv", str(csv)])
    assert rc == 0
    info = json.loads(capsys.readouterr().out)
    assert info["figures"]["T"] > 0
    df = pd.read_csv(csv)
    assert list(df.columns) == ["t", "q1", "q2", "x", "y", "tau1", "tau2"]
    assert np.allclose(df[["x", "y"]].iloc[0], [-1.0, -0.2], atol=1e-9)


def test_cli_rejects_unreachable_point(capsys):
    assert main(["solve", "--from=3,0", "--to=1,1"]) == 2
    assert "reach" in capsys.readouterr().err


def test_paper_trend_on_default_setting(tmp_path):
    """The paper's trend, on the default setting (not the quick one): f falls as n_C grows, both criteria."""
    s = PaperSettings(figures=False)
    tables = run_paper(s, tmp_path, cache=tmp_path / "cache")
    trend = fitness_trend(tables["fitness"])
    # the paper's own reconstruction (held cells): f at the finest grid below f at the coarsest, for
    # both criteria and both GA presets; the smoothed series are reported in the summary, not asserted
    paper = trend[trend["reconstruction"] == "paper"]
    assert len(paper) == len(s.criteria) * len(s.presets)
    assert paper["falls_overall"].all(), trend
    assert "Trend" in (tmp_path / "summary.md").read_text()


def test_bench_quick(tmp_path, monkeypatch):
    from studies.bench import run_bench
    from studies.settings import BenchSettings

    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "stores"))  # the baselines bench builds its stores here

    s = BenchSettings.quick()
    tables = run_bench(s, tmp_path)
    bench = pd.read_csv(tmp_path / "bench.csv")
    assert set(bench["component"]) == set(s.components)
    assert len(bench) == len(tables["bench"])
    man = json.loads((tmp_path / "manifest.json").read_text())
    assert {c: man["components"][c]["rows"] for c in s.components} == bench["component"].value_counts().to_dict()
    machine = pd.read_csv(tmp_path / "machine.csv")
    assert {"cpu", "cores_usable", "memory_gib", "python"} <= set(machine.columns)
    for comp in s.components:  # each component also keeps its own CSVs
        assert list((tmp_path / comp).glob("*.csv"))
    tp = pd.read_csv(tmp_path / "ga" / "ga_throughput.csv")
    assert set(tp["evaluations"][tp["what"] == "fitness"]) == {10_000, 500 * 99}  # the quick setting's counts
    assert (tp.loc[tp["path"] == "reference", "ratio_to_reference_cpu"] == 1.0).all()


def test_cli_solve_ga_paper_preset(capsys):
    assert main(["solve", "--preset", "plain", "--generations", "20", "--criterion", "energy", "--seed", "3"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["polish"] is False and out["generations"] == 20 and len(out["x"]) == 15
    assert out["evaluations"] == 100 + 20 * 99
    assert out["own_breakdown"]["f"] == pytest.approx(out["f_before_polish"])
    assert "polish_result" not in out


def test_cli_solve_collocation(capsys):
    assert main(["solve", "--method", "collocation", "--intervals", "20"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["status"] == "Solve_Succeeded" and out["intervals"] == 20
    assert out["objective"] == pytest.approx(out["figures"]["T"])
    assert 1.0 < out["objective"] < 1.3


def test_cli_solve_retime(capsys):
    assert main(["solve", "--method", "retime", "--grid", "50"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["status"] == "Ok" and out["grid_points"] == 51
    assert out["figures"]["feasible"] is True
