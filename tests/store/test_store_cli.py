import argparse
import json

import numpy as np
import pytest

from store import Planner, Store
from store.bang_bang import STATUS
from studies.commands import store_cli


def parser():
    p = argparse.ArgumentParser(prog="r2opt")
    store_cli.register(p.add_subparsers(dest="command"))
    return p


def run(argv):
    args = parser().parse_args(argv)
    return args.func(args)


@pytest.fixture(scope="module")
def store_file(store16, tmp_path_factory):
    return str(store16.save(tmp_path_factory.mktemp("cli") / "s16.npz"))


def test_query_csv(store_file, capsys):
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0] == "t,q1,q2,x,y,tau1,tau2"
    assert lines[-1].startswith("# adapted answer, cells ") and "from stored pair" in lines[-1]
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:-1]])
    assert rows[0, 0] == 0.0 and np.all(np.diff(rows[:, 0]) > 0)
    assert np.allclose(rows[0, 3:5], [-1.0, -0.2], atol=1e-9)  # the adapted answer starts at A itself
    assert np.allclose(rows[-1, 3:5], [1.4, 1.4], atol=1e-9)  # and ends at B itself


def test_query_smoothed_ends_at_the_representative_point(store_file, capsys):
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--method", "smoothed"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[-1].startswith("# smoothed tree answer, cells ") and " via " in lines[-1]
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:-1]])
    assert np.allclose(rows[-1, 3:5], [2**0.5, 2**0.5], atol=1e-5)  # B's cell's representative point


def test_query_refine_json(store_file, capsys):
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--format", "json", "--refine"]) == 0
    s = json.loads(capsys.readouterr().out)["summary"]
    assert s["method"] == "refined" and s["offset"] == [0.0, 0.0] and s["feasible"]
    assert s["refinement"]["objective_after"] <= s["refinement"]["objective_before"]
    assert s["T"] == pytest.approx(s["refinement"]["objective_after"], rel=1e-12)
    with pytest.raises(ValueError, match="--refine"):
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--method", "paper", "--refine"])
    capsys.readouterr()
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--format", "json", "--refine",
                "--shooting"]) == 0  # fmt: skip
    shot = json.loads(capsys.readouterr().out)["summary"]
    assert shot["refinement"]["shooting"] in STATUS and shot["refinement"]["source"] in ("answer", "polish", "shooting")
    assert shot["feasible"] and shot["T"] <= s["T"] + 1e-12
    with pytest.raises(ValueError, match="needs --refine"):
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--shooting"])
    capsys.readouterr()
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--refine", "--shooting"]) == 0
    last = capsys.readouterr().out.strip().splitlines()[-1]
    assert "; refined: polish " in last and ", shooting " in last and "'s motion" in last


def test_query_json_and_paper_method(store_file, store16, capsys):
    assert (
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--format", "json", "--method", "paper"]) == 0
    )
    out = json.loads(capsys.readouterr().out)
    s = out["summary"]
    assert s["method"] == "paper" and s["cells"][0] == s["start_cell"] and s["cells"][-1] == s["goal_cell"]
    assert set(out["samples"]) == {"t", "q1", "q2", "x", "y", "tau1", "tau2"}
    assert s["stored"]["f"] == store16.stored(store16.row_of(s["start_cell"], s["goal_cell"]))["f"]


def test_info(store_file, store16, capsys):
    assert run(["info", store_file]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["n_cells"] == 16 and info["pairs"] == 256 and info["criterion"] == "time"
    # the GA's rate and mean T are those of the moving pairs' stored answers, checked here again from the stored
    # strings (Δt times answer_scale) on the build's dense grid
    from r2opt import dense_figures_fast, string_trajectory

    grid, t = store16.grid, store16.table
    dt = store16.meta["build"]["dense_dt"]
    moving = [(s, g) for s in grid.cells.tolist() for g in grid.cells.tolist() if s != g]
    assert info["moving_pairs"] == len(moving) == 256 - 16
    feasible, T = [], []
    for s, g in moving:
        r = store16.row_of(s, g)
        x = np.array(t["x"][r], dtype=float)
        x[0] *= t["answer_scale"][r]
        f = dense_figures_fast(string_trajectory(x, grid.config(s), grid.config(g)), grid.arm, dt)
        feasible.append(f.feasible)
        T.append(f.T)
    assert info["ga_feasible_rate"] == pytest.approx(np.mean(feasible), abs=1e-12)
    assert info["mean_T"] == pytest.approx(np.mean(T), rel=1e-12)
    assert 0.0 < info["ga_feasible_rate"] <= 1.0 and info["mean_T"] > 0.0
    assert 0.0 <= info["smooth_feasible_rate"] <= 1.0


def test_bad_inputs(store_file, tmp_path):
    with pytest.raises(ValueError, match="X,Y"):
        run(["query", store_file, "--from", "1", "--to", "1.4,1.4"])
    with pytest.raises(ValueError, match="out of reach"):
        run(["query", store_file, "--from", "3,0", "--to", "1.4,1.4"])
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"nope")
    with pytest.raises(ValueError, match="not an r2opt store"):
        run(["info", str(bad)])


def test_build_verb(tmp_path, capsys):
    out = tmp_path / "b.npz"
    assert (
        run(
            [
                "build",
                "--cells",
                "4",
                "--criterion",
                "energy",
                "--out",
                str(out),
                "--workers",
                "0",
                "--generations",
                "5",
                "--population",
                "10",
                "--plain",
                "--quiet",
            ]
        )
        == 0
    )
    assert "wrote" in capsys.readouterr().out
    st = Store.load(out)
    assert st.n_pairs == 16 and st.criterion == "energy"
    assert st.meta["ga_settings"]["polish"] is False


def test_query_branch(store_file, capsys):
    """``--branch`` sets the adapted answer's elbow branches; the summary says whether it is a mirror image, as the
    Python API's answer to the same query does (and one of these is mirrored)."""
    from r2opt import Arm, inverse

    arm = Arm()
    planner = Store.load(store_file).planner()
    mirrored = []
    for A, branch, ends in (((-1.0, -0.2), "-1", (-1, -1)), ((-1.0, -0.2), "1,-1", (1, -1)),
                            ((0.5, 1.2), "-1", (-1, -1))):  # fmt: skip
        assert run(["query", store_file, f"--from={A[0]},{A[1]}", "--to", "1.4,1.4", "--format", "json",
                    f"--branch={branch}"]) == 0  # fmt: skip
        out = json.loads(capsys.readouterr().out)
        q_end = np.array([out["samples"]["q1"][-1], out["samples"]["q2"][-1]])
        q_start = np.array([out["samples"]["q1"][0], out["samples"]["q2"][0]])
        assert np.allclose(q_start, inverse(arm, np.array(A), ends[0]), atol=1e-9)
        assert np.allclose(q_end, inverse(arm, np.array([1.4, 1.4]), ends[1]), atol=1e-9)
        api = planner.query(A, (1.4, 1.4), branch=ends)
        assert out["summary"]["feasible"] and out["summary"]["how"]["mirrored"] == api.how["mirrored"]
        assert out["summary"]["T"] == api.duration
        assert out["summary"]["cells"] is None  # an adapted answer runs between the points, not through cells
        mirrored.append(api.how["mirrored"])
    assert any(mirrored) and not all(mirrored)
    for bad in ("2", "1,0", "a", "1,-1,1"):
        with pytest.raises(ValueError, match="--branch"):
            run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", f"--branch={bad}"])
    with pytest.raises(ValueError, match="--branch"):
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--branch=-1", "--method", "paper"])
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--branch=1,1", "--method", "paper"]) == 0


def test_build_and_query_an_elbow_down_store(store_file, store16_down, tmp_path, capsys):
    """``r2opt build --branch=-1`` writes an elbow-down store; ``r2opt query --elbow-down FILE`` answers elbow-down
    ends from it (as the Python API's planner with both stores does) and the tree methods on its branch."""
    from r2opt import Arm, inverse

    out = str(tmp_path / "down4.npz")
    assert run(["build", "--cells", "4", "--criterion", "time", "--out", out, "--workers", "0", "--quiet",
                "--generations", "5", "--population", "12", "--branch=-1"]) == 0  # fmt: skip
    assert "an elbow-down store" in capsys.readouterr().out
    down = Store.load(out)
    assert down.branches == (-1, -1) and down.grid.n_cells == 4
    assert run(["info", out]) == 0 and json.loads(capsys.readouterr().out)["branch"] == -1
    # an elbow-up store is refused as --elbow-down; a 16-cell elbow-down store beside the 16-cell elbow-up one
    with pytest.raises(ValueError, match="elbow-down one"):
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", f"--elbow-down={store_file}"])
    d16 = store16_down
    down16 = str(d16.save(tmp_path / "down16.npz"))
    A, B = (-1.0, -0.2), (1.4, 1.4)
    assert run(["query", store_file, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--format", "json",
                "--branch=-1", f"--elbow-down={down16}"]) == 0  # fmt: skip
    s = json.loads(capsys.readouterr().out)
    api = Planner(Store.load(store_file), elbow_down=d16).query(A, B, branch=-1)
    assert s["summary"]["T"] == api.duration and s["summary"]["how"]["store_branches"] == [-1, -1]
    q_end = np.array([s["samples"]["q1"][-1], s["samples"]["q2"][-1]])
    assert np.allclose(q_end, inverse(Arm(), np.array(B), -1), atol=1e-9)
    assert run(["query", store_file, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--branch=-1",
                f"--elbow-down={down16}"]) == 0  # fmt: skip
    assert "of the elbow-down store" in capsys.readouterr().out.strip().splitlines()[-1]
    assert run(["query", store_file, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--branch=-1", "--method",
                "smoothed", f"--elbow-down={down16}"]) == 0  # fmt: skip
    assert "tree answer" in capsys.readouterr().out.strip().splitlines()[-1]
    assert run(["query", down16, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--method", "paper"]) == 0


def test_build_and_query_a_mixed_store(store_file, store16_mixed, tmp_path, capsys):
    """``r2opt build --branch=1,-1`` writes a mixed store; ``r2opt query --mixed FILE`` answers one end on each
    branch from it, an elbow-down start by the reversed answer, as the Python API does."""
    out = str(tmp_path / "mixed4.npz")
    assert run(["build", "--cells", "4", "--criterion", "time", "--out", out, "--workers", "0", "--quiet",
                "--generations", "5", "--population", "12", "--branch=1,-1"]) == 0  # fmt: skip
    assert "a mixed store" in capsys.readouterr().out
    assert Store.load(out).branches == (1, -1)
    with pytest.raises(ValueError, match="reversed in time"):
        run(["build", "--cells", "4", "--criterion", "time", "--out", out, "--branch=-1,1"])
    mixed = str(store16_mixed.save(tmp_path / "mixed16.npz"))
    A, B = (-1.0, -0.2), (1.4, 1.4)
    api = Planner(Store.load(store_file), mixed=store16_mixed)
    for branch in ("1,-1", "-1,1"):
        assert run(["query", store_file, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--format", "json",
                    f"--branch={branch}", f"--mixed={mixed}"]) == 0  # fmt: skip
        s = json.loads(capsys.readouterr().out)["summary"]
        ans = api.query(A, B, branch=tuple(int(v) for v in branch.split(",")))
        assert s["T"] == ans.duration and s["how"]["reversed"] == (branch == "-1,1") and s["feasible"]
    assert run(["query", store_file, f"--from={A[0]},{A[1]}", f"--to={B[0]},{B[1]}", "--branch=-1,1",
                f"--mixed={mixed}"]) == 0  # fmt: skip
    assert "of the mixed store (reversed)" in capsys.readouterr().out.strip().splitlines()[-1]
    with pytest.raises(ValueError, match="--branch"):
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--branch=-1,1", "--method", "paper",
             f"--mixed={mixed}"])  # fmt: skip


def test_query_refuses_a_sampling_step_that_would_print_millions_of_rows(store_file):
    with pytest.raises(ValueError, match="choose a longer dt"):  # the trajectory's cap, MAX_SAMPLES
        run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--dt", "1e-9"])


def test_build_checks_its_output_paths_before_building(tmp_path):
    """A build writes its store (and journal) at the end: a path it cannot write is refused before any pair is
    solved (nothing built, nothing left behind)."""
    base = ["build", "--cells", "4", "--criterion", "time", "--workers", "0", "--quiet"]
    with pytest.raises(ValueError, match="does not exist"):
        run([*base, "--out", str(tmp_path / "missing" / "s.npz")])
    (tmp_path / "adir.npz").mkdir()
    with pytest.raises(ValueError, match="is a directory"):
        run([*base, "--out", str(tmp_path / "adir.npz"), "--no-journal"])
    with pytest.raises(ValueError, match="--journal"):
        run([*base, "--out", str(tmp_path / "s.npz"), "--journal", str(tmp_path / "missing" / "j.sqlite")])
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir.npz"]


def test_query_of_one_point_to_itself_is_the_arm_held_for_zero_time(store_file, capsys):
    assert run(["query", store_file, "--from=1.2,0.4", "--to=1.2,0.4", "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["summary"]["T"] == 0.0 and out["summary"]["feasible"]
    assert len(set(out["samples"]["q1"])) == 1
