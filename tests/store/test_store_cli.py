import argparse
import json

import numpy as np
import pytest

from store import Store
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
    assert lines[-1].startswith("# cells ")
    rows = np.array([[float(v) for v in ln.split(",")] for ln in lines[1:-1]])
    assert rows[0, 0] == 0.0 and np.all(np.diff(rows[:, 0]) > 0)
    assert np.allclose(rows[0, 3:5], [-1.0, -0.2], atol=1e-9)  # the adapted answer starts at A itself
    assert np.allclose(rows[-1, 3:5], [1.4, 1.4], atol=1e-9)  # and ends at B itself


def test_query_smoothed_ends_at_the_representative_point(store_file, capsys):
    assert run(["query", store_file, "--from=-1.0,-0.2", "--to", "1.4,1.4", "--method", "smoothed"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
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
    # the rates are the fractions of moving pairs whose stored answers pass the dense check
    t = store16.table
    moving = t["start"] != t["goal"]
    assert info["moving_pairs"] == int(moving.sum()) == 256 - 16
    assert info["smooth_feasible_rate"] == pytest.approx(t["smooth_feasible"][moving].mean(), abs=0)
    assert info["ga_feasible_rate"] == pytest.approx(t["feasible"][moving].mean(), abs=0)
    assert info["mean_T"] == pytest.approx(t["T"][moving].mean(), rel=1e-15)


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
