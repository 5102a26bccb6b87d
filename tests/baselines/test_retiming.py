"""TOPP-RA retiming on r2opt's inverse dynamics."""

import subprocess
import sys

import numpy as np
import pytest

from baselines import RetimeSettings, retime, straight_line
from r2opt import Arm, Trajectory, inverse

ARM = Arm()
QA = inverse(ARM, np.array([-1.00, -0.20]))
QB = inverse(ARM, np.array([1.40, 1.40]))


def test_straight_line_meets_the_limits_on_the_dense_check():
    r = retime(straight_line(QA, QB))
    assert r.success and r.status == "Ok"
    f = r.figures
    assert f.feasible  # peak |τ_i|/τ_i,max ≤ 1 + 1e-3 on the 1 ms resampling and the breakpoints
    assert max(f.peak_ratio1, f.peak_ratio2) > 0.99  # time-optimal: some limit is reached
    tr = r.trajectory
    assert r.objective == tr.duration == f.T
    np.testing.assert_allclose(tr.start, QA, atol=1e-12)
    np.testing.assert_allclose(tr.end, QB, atol=1e-12)
    np.testing.assert_allclose(tr.qd([0.0, tr.duration]), 0.0, atol=1e-12)
    # stays on the line: q(t) − q_A is parallel to q_B − q_A
    t = np.linspace(0, tr.duration, 101)
    d = tr.q(t) - QA
    cross = d[:, 0] * (QB - QA)[1] - d[:, 1] * (QB - QA)[0]
    np.testing.assert_allclose(cross, 0.0, atol=1e-10)
    assert r.grid_points == 201 and r.iterations == 200


def test_finer_grid_is_not_slower_and_converges():
    coarse = retime(straight_line(QA, QB), settings=RetimeSettings(grid_intervals=50))
    fine = retime(straight_line(QA, QB), settings=RetimeSettings(grid_intervals=400))
    assert fine.objective <= coarse.objective * (1 + 1e-9)
    assert fine.objective == pytest.approx(coarse.objective, rel=0.03)


def test_margin_slows_the_motion():
    plain = retime(straight_line(QA, QB))
    safe = retime(straight_line(QA, QB), settings=RetimeSettings(torque_margin=0.05))
    assert safe.objective > plain.objective
    assert safe.figures.peak_ratio <= 0.95 + 1e-3


def test_uncontrollable_path_is_a_status():
    """With τ1,max = 10 Nm the arm cannot even hold itself horizontal (gravity needs 14.7 Nm)."""
    weak = Arm(tau1_max=10.0)
    r = retime(straight_line(np.array([0.0, 0.0]), np.array([0.5, 0.2])), arm=weak)
    assert not r.success
    assert r.status.startswith("Fail")
    assert r.trajectory is None and r.figures is None and np.isnan(r.objective)


def test_bad_input():
    with pytest.raises(ValueError, match="Trajectory"):
        retime(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="does not move"):
        retime(Trajectory.hold(QA, 1.0))
    with pytest.raises(ValueError, match="grid_intervals"):
        RetimeSettings(grid_intervals=1)
    with pytest.raises(ValueError, match="torque_margin"):
        RetimeSettings(torque_margin=1.0)


def test_rest_to_rest_path_gets_free_end_path_velocity():
    """A clamped spline path already rests at its ends (q' = 0): ṡ there is not pinned to zero."""
    t = np.linspace(0, 2.0, 5)
    q = np.linspace(QA, QB, 5)
    path = Trajectory.from_samples(t, q)
    r = retime(path)
    assert r.success and r.figures.peak_ratio <= 1.01
    np.testing.assert_allclose(r.trajectory.qd([0.0, r.trajectory.duration]), 0.0, atol=1e-9)
    assert r.trajectory.qdd(0.0)[0] != 0.0  # starts accelerating at once


def test_package_import_loads_neither_toppra_nor_matplotlib():
    code = "import sys, baselines; print('toppra' in sys.modules, 'matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_c1_path_is_flagged(caplog):
    """A TOPP-RA output is only C¹ (q'' jumps at its knots): retiming it again logs a warning."""
    first = retime(straight_line(QA, QB), settings=RetimeSettings(grid_intervals=50))
    with caplog.at_level("WARNING", logger="baselines.retiming"):
        again = retime(first.trajectory, settings=RetimeSettings(grid_intervals=50))
    assert any("one side" in rec.message for rec in caplog.records)
    assert again.figures is not None  # still scored, and the figures tell the truth
    caplog.clear()
    with caplog.at_level("WARNING", logger="baselines.retiming"):
        retime(Trajectory.from_samples(np.linspace(0, 1, 5), np.linspace(QA, QB, 5)))
    assert not any("one side" in rec.message for rec in caplog.records)
