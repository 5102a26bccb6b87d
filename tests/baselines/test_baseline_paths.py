"""Paths for retiming: the joint line, Trajectory as a TOPP-RA path, exact composition q(s(t))."""

import numpy as np
import pytest

from baselines import straight_line
from baselines.paths import TrajectoryPath, compose_time_law, path_grid
from r2opt import Trajectory


def test_straight_line():
    qs, qg = np.array([0.1, -0.4]), np.array([1.1, 0.6])
    line = straight_line(qs, qg, duration=2.0)
    assert line.duration == 2.0
    np.testing.assert_allclose(line.q([0.0, 1.0, 2.0]), [qs, 0.5 * (qs + qg), qg], atol=1e-15)
    np.testing.assert_allclose(line.qd(0.3), (qg - qs) / 2.0, atol=1e-15)
    with pytest.raises(ValueError, match="not finite"):
        straight_line(np.array([np.nan, 0.0]), qg)
    with pytest.raises(ValueError, match="shape"):
        straight_line(np.zeros(3), qg)
    with pytest.raises(ValueError, match="duration"):
        straight_line(qs, qg, duration=0.0)


def test_path_grid_contains_every_breakpoint():
    tr = Trajectory.from_samples(np.linspace(0, 1.3, 9), np.random.default_rng(1).normal(size=(9, 2)))
    grid = path_grid(tr, 50)
    assert np.isin(tr.knots, grid).all()
    assert np.all(np.diff(grid) > 1e-6 * 1.3 / 50)
    assert grid[0] == 0.0 and grid[-1] == tr.duration


def test_composition_matches_toppra_parametrizer():
    """q(s(t)) composed as a polynomial equals toppra's own ParametrizeConstAccel evaluation."""
    from toppra.parametrizer import ParametrizeConstAccel

    rng = np.random.default_rng(7)
    tr = Trajectory.from_samples(np.linspace(0, 1.0, 6), rng.normal(size=(6, 2)))
    grid = path_grid(tr, 40)
    sd = 0.5 + rng.random(len(grid))
    sd[0] = sd[-1] = 0.0
    ref = ParametrizeConstAccel(TrajectoryPath(tr), grid, sd)
    out = compose_time_law(tr, grid, sd)
    assert out.duration == pytest.approx(ref.duration, rel=1e-12)
    t = np.linspace(0, out.duration, 777)[1:-1]
    np.testing.assert_allclose(out.q(t), ref(t, 0), atol=1e-10)
    np.testing.assert_allclose(out.qd(t), ref(t, 1), atol=1e-9)
    np.testing.assert_allclose(out.qdd(t), ref(t, 2), atol=1e-7)


def test_composition_rejects_a_stalled_segment():
    tr = straight_line(np.zeros(2), np.ones(2))
    with pytest.raises(ValueError, match="zero path velocity"):
        compose_time_law(tr, np.array([0.0, 0.5, 1.0]), np.array([0.0, 0.0, 0.0]))
