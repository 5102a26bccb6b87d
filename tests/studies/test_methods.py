"""The compare study's list of methods: a user's method is one entry; the settings' arm reaches every method."""

import dataclasses
import json

import numpy as np
import pandas as pd
import pytest

import r2opt
from studies.compare import compare_methods, method_rows, run_compare
from studies.methods import CollocationRun, GARun, Method, Problem, RetimeRun, Stats
from studies.settings import CompareSettings, load_settings

#: another arm than r2opt.Arm(): heavier tip of link 1, lighter of link 2, stronger joints
OTHER_ARM = "[arm]\nm1 = 0.7\nm2 = 0.3\ntau1_max = 20.0\ntau2_max = 6.5\n"
#: the tiniest compare: one pair on the 4-cell grid, minimum time, the default preset, one GA seed
TINY = (
    "[compare]\npairs = 1\ncells = [4]\ncriteria = ['time']\npresets = ['default']\nga_seeds = 1\n"
    "generations = 5\ncollocation_intervals = 12\nreference_intervals = 12\nreference_fine_intervals = 16\n"
    "reference_detours = false\n"
)


class SlowSmoothstep:
    """A user's method: the smoothstep joint line between the problem's ends, taking 3 s."""

    name = "user-smoothstep"

    def __init__(self):
        self.arms = []

    def solve(self, problem):
        self.arms.append(problem.arm)
        s = np.linspace(0.0, 1.0, 9)
        w = s * s * (3 - 2 * s)
        q = problem.q_start + w[:, None] * (problem.q_goal - problem.q_start)
        return r2opt.Trajectory.from_samples(3.0 * s, q, self.name), Stats(time_s=1e-3, extra={"user_note": "ok"})


def test_the_default_list_is_the_documented_methods_in_row_order():
    names = [m.name for m in compare_methods(CompareSettings())]
    assert names == [
        "tree-adapted/plain",
        "tree-paper/plain",
        "tree-smoothed/plain",
        "tree-adapted/default",
        "tree-refined/default",
        "tree-refined-shooting/default",
        "tree-paper/default",
        "tree-smoothed/default",
        "ga/plain",
        "ga/default",
        "ga-nopolish/default",
        "reference",
        "collocation-cold",
        "collocation-warm",
        "retime-tree",
        "retime-line",
    ]
    # the methods that need no store are solved once per pair (their rows repeat on every grid)
    shared = [m.name for m in compare_methods(CompareSettings()) if not getattr(m, "per_grid", True)]
    assert shared == ["ga/plain", "ga/default", "ga-nopolish/default", "reference", "collocation-cold", "retime-line"]
    ms = compare_methods(CompareSettings(presets=("default",), generations=9, collocation_intervals=12))
    assert all(isinstance(m, Method) for m in ms)
    ga_runs = [m for m in ms if isinstance(m, GARun)]
    assert [(m.name, m.settings().polish, m.settings().generations) for m in ga_runs] == [
        ("ga/default", True, 9),
        ("ga-nopolish/default", False, 9),
    ]
    colloc = [m for m in ms if isinstance(m, CollocationRun)]
    assert len({id(m.solvers) for m in colloc}) == 1 and colloc[0].solvers.settings.intervals == 12


def test_method_rows_one_per_seed_for_seeded_methods_and_no_figures_without_a_trajectory():
    class Failing:
        name = "failing"

        def solve(self, problem):
            return None, Stats(time_s=0.5, status="Infeasible", iterations=3)

    class Seeded(SlowSmoothstep):
        seeded = True

        def solve(self, problem):
            traj, stats = super().solve(problem)
            return traj, Stats(time_s=float(problem.seed))

    p = Problem("time", np.array([0.1, 0.2]), np.array([1.0, -0.5]))
    (row,) = method_rows(Failing(), p, seeds=3, base={"pair": 7})
    assert row == {
        "pair": 7,
        "method": "failing",
        "seed": None,
        "status": "Infeasible",
        "iterations": 3,
        "time_s": 0.5,
        "solver_time_s": None,
    }
    rows = method_rows(Seeded(), p, seeds=3)
    assert [(r["seed"], r["time_s"]) for r in rows] == [(0, 0.0), (1, 1.0), (2, 2.0)]
    assert all(r["T"] == pytest.approx(3.0) and np.isfinite(r["f"]) for r in rows)
    assert "offset_start" not in rows[0]  # a problem without points has no end offsets


def test_methods_refuse_unknown_starts_and_paths():
    with pytest.raises(ValueError, match="start must be one of"):
        CollocationRun("c", "lukewarm")
    with pytest.raises(ValueError, match="path must be one of"):
        RetimeRun("r", "spiral")
    with pytest.raises(ValueError, match="no warm start"):
        RetimeRun("r", "warm-start").solve(Problem("time", np.zeros(2), np.ones(2)))


@pytest.fixture(scope="module")
def tiny_other_arm(tmp_path_factory):
    """The tiny compare under OTHER_ARM with the user's method appended, spying on the arm every layer gets."""
    import ga
    import studies.compare as compare_mod
    import studies.methods as methods_mod

    out = tmp_path_factory.mktemp("compare_arm")
    (out / "study.toml").write_text(OTHER_ARM + TINY)
    settings = load_settings(CompareSettings, out / "study.toml", "compare")
    seen: dict[str, list] = {k: [] for k in ("ga", "collocation", "retime", "store", "score", "reference")}

    def spy(kind, fn, arm_of):
        def wrapped(*args, **kw):
            seen[kind].append(arm_of(args, kw))
            return fn(*args, **kw)

        return wrapped

    class SpyCollocation(methods_mod.Collocation):
        def __init__(self, arm, *args, **kw):
            seen["collocation"].append(arm)
            super().__init__(arm, *args, **kw)

    user = SlowSmoothstep()
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(ga, "solve", spy("ga", ga.solve, lambda a, kw: kw["arm"]))
        mp.setattr(methods_mod, "Collocation", SpyCollocation)
        mp.setattr(methods_mod, "retime", spy("retime", methods_mod.retime, lambda a, kw: a[1]))
        mp.setattr(methods_mod, "reference", spy("reference", methods_mod.reference, lambda a, kw: a[3]))
        mp.setattr(compare_mod, "cached_store", spy("store", compare_mod.cached_store, lambda a, kw: kw["arm"]))
        mp.setattr(compare_mod, "trajectory_row", spy("score", compare_mod.trajectory_row, lambda a, kw: a[1]))
        tables = run_compare(settings, out, cache=out / "cache", methods=[*compare_methods(settings), user])
    return settings, out, tables, seen, user


@pytest.mark.slow
def test_a_users_method_is_one_entry_in_the_list_and_shows_up_in_the_tables(tiny_other_arm):
    settings, out, tables, seen, user = tiny_other_arm
    df = pd.read_csv(out / "compare.csv")
    mine = df[df["method"] == "user-smoothstep"]
    assert len(mine) == settings.pairs and mine["seed"].isna().all() and (mine["status"] == "ok").all()
    assert mine["T"].to_numpy() == pytest.approx(3.0) and np.isfinite(mine["f"]).all()
    assert (mine["user_note"] == "ok").all() and mine["time_s"].eq(1e-3).all()
    # it goes between the requested points, as the adapted answer does; the smoothed one ends at the cells'
    # representative points, off by its end offsets
    tree = df[df["method"] == "tree-adapted/default"]
    np.testing.assert_allclose(mine[["offset_start", "offset_goal"]], 0.0, atol=1e-9)
    np.testing.assert_allclose(tree[["offset_start", "offset_goal"]], 0.0, atol=1e-9)
    smoothed = df[df["method"] == "tree-smoothed/default"]
    assert (smoothed["offset_goal"] > 1e-3).all()
    summary = pd.read_csv(out / "compare_summary.csv")
    row = summary[summary["method"] == "user-smoothstep"]
    assert len(row) == 1 and row["rows"].iloc[0] == settings.pairs and np.isfinite(row["gap_median"].iloc[0])
    assert "user-smoothstep" in (out / "summary.md").read_text()
    man = json.loads((out / "manifest.json").read_text())
    assert man["methods"][-1] == "user-smoothstep" and man["methods"][0] == "tree-adapted/default"


@pytest.mark.slow
def test_the_toml_arm_reaches_every_method_store_and_score(tiny_other_arm):
    settings, out, tables, seen, user = tiny_other_arm
    other = r2opt.Arm(m1=0.7, m2=0.3, tau1_max=20.0, tau2_max=6.5)
    assert settings.arm == other
    for kind, arms in seen.items():
        assert arms, kind
        assert all(a == other for a in arms), (kind, arms)
    # the GA runs for ga/default, ga-nopolish/default and as the reference's start
    assert len(seen["ga"]) == 3 and len(seen["retime"]) == 2 and len(seen["collocation"]) == 1
    assert len(seen["reference"]) == 1
    assert user.arms == [other]
    assert json.loads((out / "manifest.json").read_text())["settings"]["arm"] == other.to_dict()
    # the collocation answers meet the other arm's limits (tau1_max 20 Nm, not Arm()'s 16)
    df = tables["compare"]
    coll = df[df["method"].str.startswith("collocation") & (df["status"] == "Solve_Succeeded")]
    assert len(coll) and (coll[["peak_ratio1", "peak_ratio2"]].max(axis=1) <= 1.01).all()


@pytest.mark.slow
def test_the_paper_study_takes_its_arm_from_the_settings(tmp_path, monkeypatch):
    import ga
    import studies.paper as paper_mod
    from studies.paper import run_paper
    from studies.settings import PaperSettings

    (tmp_path / "study.toml").write_text(
        OTHER_ARM + "[paper]\ncells = [4]\ncriteria = ['time']\n"
        "presets = ['default']\ngenerations = 5\nfigures = false\n"
    )
    settings = load_settings(PaperSettings, tmp_path / "study.toml", "paper")
    seen = []
    solve, store = ga.solve, paper_mod.cached_store
    monkeypatch.setattr(ga, "solve", lambda *a, **kw: seen.append(("ga", kw["arm"])) or solve(*a, **kw))
    monkeypatch.setattr(
        paper_mod, "cached_store", lambda *a, **kw: seen.append(("store", kw["arm"])) or store(*a, **kw)
    )
    run_paper(settings, tmp_path / "out", cache=tmp_path / "cache")
    other = r2opt.Arm(m1=0.7, m2=0.3, tau1_max=20.0, tau2_max=6.5)
    assert {k for k, _ in seen} == {"ga", "store"} and all(a == other for _, a in seen)
    man = json.loads((tmp_path / "out" / "manifest.json").read_text())
    assert man["arm"] == other.to_dict() == man["settings"]["arm"]


@pytest.mark.slow
def test_compare_rows_do_not_depend_on_the_worker_count_and_a_second_run_reads_its_references(tmp_path):
    s = CompareSettings(
        pairs=2,
        cells=(4,),
        criteria=("time",),
        presets=("default",),
        ga_seeds=1,
        generations=5,
        collocation_intervals=12,
        reference_intervals=12,
        reference_fine_intervals=16,
        reference_detours=False,
        figures=False,
    )
    two = run_compare(dataclasses.replace(s, workers=2), tmp_path / "a", cache=tmp_path / "cache")["compare"]
    one = run_compare(dataclasses.replace(s, workers=1), tmp_path / "b", cache=tmp_path / "cache")["compare"]
    assert len(list((tmp_path / "cache" / "references").glob("ref-time-*.npz"))) == 2
    refs = [t[t["method"] == "reference"]["cached"].tolist() for t in (two, one)]
    assert refs == [[False, False], [True, True]]
    cols = [c for c in two.columns if c not in ("time_s", "solver_time_s", "cached")]
    pd.testing.assert_frame_equal(two[cols], one[cols])
