"""``r2opt arm`` and ``r2opt study`` through ``main``: answers, and exit code 2 with a message on bad input."""

import json
import math

import pytest

from studies.cli import main


def test_arm_prints_the_arm_and_the_ik_of_a_point(capsys):
    assert main(["arm", "--point", "1.0,1.0"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["arm"]["l1"] == 1.0 and out["arm"]["tau1_max"] == 16.0
    # (1, 1) with l1 = l2 = 1: q2 = π/2, q1 = π/4 − π/4 = 0 on the q2 >= 0 branch
    assert out["q"] == pytest.approx([0.0, math.pi / 2], abs=1e-12)
    # G = (g (m1 + m2) l1 cos q1 + g m2 l2 cos(q1 + q2), g m2 l2 cos(q1 + q2)) = (9.81, 0)
    assert out["gravity_torque"] == pytest.approx([9.81, 0.0], abs=1e-12)
    assert main(["arm", "--point", "1.0,1.0", "--branch", "-1"]) == 0
    assert json.loads(capsys.readouterr().out)["q"] == pytest.approx([math.pi / 2, -math.pi / 2], abs=1e-12)


@pytest.mark.parametrize("argv, match", [
    (["arm", "--point", "1,2,3"], "X,Y"),
    (["arm", "--point", "a,b"], "X,Y"),
    (["arm", "--point", "nan,0"], r"point \(nan, 0\.0\) is not finite"),
    (["arm", "--point", "3,0"], "out of reach"),
    (["study", "paper", "--cells", "5", "--quick"], "power of 4"),
    (["study", "compare", "--criteria", "speed", "--quick"], "speed"),
    (["study", "paper", "--config", "/nonexistent/r2opt.toml"], "does not exist"),
])  # fmt: skip
def test_bad_input_exits_2_with_a_message(argv, match, capsys, tmp_path):
    assert main([*argv, "--out", str(tmp_path)] if argv[0] == "study" else argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("r2opt: error: ")
    assert __import__("re").search(match, err), err
    assert "np.float64" not in err and "Traceback" not in err
    assert not list(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize("argv", [["arm", "--branch", "2"], ["study", "nosuch"], ["nosuch"]])
def test_argparse_errors_exit_2(argv, capsys):
    with pytest.raises(SystemExit) as e:
        main(argv)
    assert e.value.code == 2


def test_files_that_cannot_be_read_or_written_exit_2_with_a_message(tmp_path, capsys):
    """report: a missing --readme or --manifest, a directory for the summary; info: a directory; solve: a bad
    --dt is refused before the solve."""
    summary = "docs/results/compare_summary.csv"
    cases = [
        (["report", summary, "--readme", str(tmp_path / "none.md")], "--readme"),
        (["report", summary, "--manifest", str(tmp_path / "none.json")], "--manifest"),
        (["report", str(tmp_path)], "is a directory"),
        (["info", str(tmp_path)], "is a directory"),
        (["solve", "--from=-1,-0.2", "--to=1.4,1.4", "--method", "retime", "--csv", str(tmp_path / "x.csv"),
          "--dt", "0"], "--dt"),
    ]  # fmt: skip
    for argv, match in cases:
        assert main(argv) == 2
        captured = capsys.readouterr()
        assert captured.err.startswith("r2opt: error: ") and match in captured.err, captured.err
        assert "Traceback" not in captured.err and captured.out == ""
    assert not list(tmp_path.iterdir())
