"""The reference cache: keys that change with every input, atomic files, and refusal of bad files."""

import logging
from dataclasses import replace

import numpy as np
import pytest

import r2opt
from baselines import ReferenceSettings
from studies.methods import Problem, ReferenceRun
from studies.reference_cache import cached_solve, load_reference, reference_key, save_reference

QA, QB = np.array([0.3, 1.1]), np.array([-1.2, 0.7])


def _key(**kw):
    args = dict(
        arm=r2opt.Arm(), criterion="time", q_start=QA, q_goal=QB, settings=ReferenceSettings(), ga_settings=None
    )
    args.update(kw)
    return reference_key(**args)


def test_the_key_changes_with_every_input_and_only_with_them():
    base = _key()
    assert base == _key() and len(base) == 16
    others = [
        _key(arm=r2opt.Arm(m2=2.5)),
        _key(criterion="energy"),
        _key(q_start=np.array([0.3, np.nextafter(1.1, 2.0)])),  # one ulp
        _key(q_goal=QB[::-1].copy()),
        _key(settings=ReferenceSettings(detours=())),
        _key(ga_settings="a GA"),
    ]
    assert len({base, *others}) == 1 + len(others)


def _line(T=2.0):
    s = np.linspace(0.0, 1.0, 5)
    return r2opt.Trajectory.from_samples(T * s, QA + s[:, None] * (QB - QA), "line")


def test_a_file_reads_back_bit_for_bit_and_refuses_another_key(tmp_path):
    path = tmp_path / "r.npz"
    traj = _line()
    save_reference(path, "k1", traj, {"status": "Solve_Succeeded", "objective": 2.0})
    back, cols = load_reference(path, "k1")
    np.testing.assert_array_equal(back.poly.c, traj.poly.c)
    np.testing.assert_array_equal(back.poly.x, traj.poly.x)
    assert back.label == "line" and cols == {"status": "Solve_Succeeded", "objective": 2.0}
    with pytest.raises(ValueError, match="holds key"):
        load_reference(path, "k2")
    assert list(tmp_path.iterdir()) == [path]  # no temporary file left behind


def test_cached_solve_solves_once_caches_failures_and_resolves_a_corrupt_file(tmp_path, caplog):
    calls = []

    def solve(traj):
        def f():
            calls.append(1)
            return traj, {"status": "x", "n": len(calls)}

        return f

    t1, c1, hit1 = cached_solve(tmp_path, "aa", "time", solve(_line()))
    t2, c2, hit2 = cached_solve(tmp_path, "aa", "time", solve(_line(3.0)))
    assert (hit1, hit2, len(calls)) == (False, True, 1) and c2 == c1 and t2.duration == pytest.approx(2.0)
    # a failed reference (no trajectory) is cached as such
    t3, _, _ = cached_solve(tmp_path, "bb", "time", solve(None))
    t4, _, hit4 = cached_solve(tmp_path, "bb", "time", solve(_line()))
    assert t3 is None and t4 is None and hit4 and len(calls) == 2
    # a corrupt file is solved again, with a warning, and rewritten
    (tmp_path / "ref-time-aa.npz").write_bytes(b"not a zip file")
    with caplog.at_level(logging.WARNING, logger="studies.reference_cache"):
        t5, c5, hit5 = cached_solve(tmp_path, "aa", "time", solve(_line(4.0)))
    assert not hit5 and c5["n"] == 3 and t5.duration == pytest.approx(4.0) and "refused" in caplog.text
    assert cached_solve(tmp_path, "aa", "time", solve(_line()))[2]


@pytest.mark.slow
def test_a_cached_reference_row_equals_the_solved_one(tmp_path):
    run = ReferenceRun(
        settings=ReferenceSettings(
            coarse=replace(ReferenceSettings().coarse, intervals=12),
            fine=replace(ReferenceSettings().fine, intervals=16),
            detours=(),
        ),
        ga_preset=None,
    )
    fresh_problem = Problem("time", QA, QB)
    cached_problem = Problem("time", QA, QB, references=tmp_path)
    t0, s0 = run.solve(fresh_problem)
    t1, s1 = run.solve(cached_problem)
    t2, s2 = run.solve(cached_problem)
    assert s0.extra["success"] and not s1.extra["cached"] and s2.extra["cached"]
    assert s0.result is not None and s2.result is None
    assert t0.duration == t1.duration == t2.duration
    np.testing.assert_array_equal(t1.poly.c, t2.poly.c)
    assert (s1.status, s1.iterations, s1.time_s) == (s2.status, s2.iterations, s2.time_s)
    assert {k: v for k, v in s1.extra.items() if k != "cached"} == {k: v for k, v in s2.extra.items() if k != "cached"}
