"""The compiled time-optimal path timing (store.path_timing) against TOPP-RA and r2opt's own inverse dynamics."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import PPoly

import r2opt
from r2opt.kernel_params import arm_params
from r2opt.spline import clamped_coefficients
from store.adapt import answer_table
from store.path_timing import DEGREE, END_REFINE, path_duration, time_path

ARM = r2opt.Arm()
MARGIN = 0.004


def _path(rng: np.random.Generator, K: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """A random rest-to-rest clamped spline through K knots inside the joint range, 0.1 s a knot interval."""
    t = np.arange(K) * 0.1
    Q = np.cumsum(rng.uniform(-0.5, 0.5, (K, 2)), axis=0)
    Q = np.clip(Q - Q.mean(axis=0) + rng.uniform(-1.0, 1.0, 2), -2.8, 2.8)
    c = np.empty((4, K - 1, 2))
    clamped_coefficients(t, Q, c)
    return t, c


def _prm() -> np.ndarray:
    return answer_table(arm_params(ARM), np.zeros((0, 15)), 1.0, 0.05, 0.002)


def _grid(t: np.ndarray, sub: int) -> np.ndarray:
    """time_path's grid in σ (module docstring): ``sub`` steps a piece, END_REFINE times as many at the ends."""
    P = len(t) - 1
    pts = [
        t[j] + (t[j + 1] - t[j]) * r / m
        for j in range(P)
        for m in [sub * END_REFINE if j in (0, P - 1) else sub]
        for r in range(m)
    ]
    return np.array([*pts, t[-1]])


@pytest.mark.parametrize("seed", range(6))
def test_duration_equals_the_timed_motions_end_and_the_motion_follows_the_path(seed):
    """path_duration is time_path's last breakpoint, bit for bit; the timed motion starts and ends at rest, passes
    the path's points at the grid, and meets τ_max (1 − μ) there by r2opt's own inverse dynamics."""
    rng = np.random.default_rng(seed)
    t, c = _path(rng)
    prm = _prm()
    status, br, co = time_path(t, c, prm, 6, MARGIN)
    assert status == 0 and co.shape == (DEGREE + 1, len(br) - 1, 2)
    assert path_duration(t, c, prm, 6, MARGIN) == br[-1]
    path = PPoly(c, t)
    motion = PPoly(co, br)
    grid = _grid(t, 6)
    assert len(grid) == len(br)
    assert np.allclose(motion(br), path(grid), atol=1e-9)
    assert np.allclose(motion.derivative()(br[[0, -1]]), 0.0, atol=1e-12)
    tau = r2opt.InverseDynamics(ARM)(motion(br), motion.derivative()(br), motion.derivative(2)(br))
    assert np.all(np.abs(tau) <= np.asarray(ARM.tau_max) * (1.0 - MARGIN) * (1 + 1e-6))
    # it rides the limits: some grid point has a joint at its limit
    assert np.max(np.abs(tau) / np.asarray(ARM.tau_max)) > (1.0 - MARGIN) * (1 - 1e-3)


@pytest.mark.parametrize("seed", range(4))
def test_duration_equals_toppras_on_the_same_grid(seed):
    """TOPP-RA (interpolation scheme, rest at both ends, the same grid points and limits) times the same path as
    long to within 5e-4 relative (1e-5 to 1e-4 on these paths; the gap is where a gravity-bound path comes to rest
    at a grid point, which the compiled pass clamps to ṡ = 0 and TOPP-RA's LP leaves a hair above): the compiled
    passes are TOPP-RA's, not a twin of themselves."""
    import toppra.algorithm
    import toppra.constraint

    from baselines.paths import TrajectoryPath

    rng = np.random.default_rng(100 + seed)
    t, c = _path(rng)
    ours = path_duration(t, c, _prm(), 4, MARGIN)
    lim = (1.0 - MARGIN) * np.asarray(ARM.tau_max)
    constraint = toppra.constraint.JointTorqueConstraint(
        r2opt.InverseDynamics(ARM),
        np.stack([-lim, lim], axis=1),
        np.zeros(2),
        discretization_scheme=toppra.constraint.DiscretizationType.Interpolation,
    )
    geo = TrajectoryPath(r2opt.Trajectory.from_ppoly(PPoly(c, t)))
    grid = _grid(t, 4)
    algo = toppra.algorithm.TOPPRA(
        [constraint], geo, gridpoints=grid, solver_wrapper="seidel", parametrizer="ParametrizeConstAccel"
    )
    assert algo.compute_trajectory(0.0, 0.0) is not None, algo.problem_data.return_code
    s, sd = algo.problem_data.gridpoints, algo.problem_data.sd_vec
    assert np.allclose(s, grid)
    theirs = float(np.sum(2.0 * np.diff(s) / (sd[:-1] + sd[1:])))
    assert ours == pytest.approx(theirs, rel=5e-4)


def test_a_path_that_cannot_move_has_no_timing():
    """Gravity alone beyond the limits along the path: status −1 and an infinite duration."""
    t = np.arange(3) * 0.1
    Q = np.array([[0.0, 0.0], [0.2, 0.0], [0.4, 0.0]])  # the arm stretched out: gravity's torque is largest
    c = np.empty((4, 2, 2))
    clamped_coefficients(t, Q, c)
    prm = answer_table(arm_params(ARM), np.zeros((0, 15)), 1.0, 0.05, 0.002)
    status, _, _ = time_path(t, c, prm, 4, 0.9)  # a 90 % margin: the limits are a tenth of τ_max
    assert status == -1 and path_duration(t, c, prm, 4, 0.9) == np.inf


def test_segment_ends_hold_the_limits_on_hermite_paths_with_stationary_knots():
    """At an interior knot where both joints' slopes vanish (a Hermite curve through joint extrema) the path's
    tangent is zero and a row of the forward pass bounds ṡ² alone; rounding must not make it an empty range (the
    pass then took an arbitrary s̈ and broke the segment's end: 8,279 of 183,132 such random paths had an end above
    τ_max (1 − 0.002)). Every segment's ends, both limits, hold τ_max (1 − μ/2) on random such paths."""
    from store.adapt import _pchip_coefficients, _smallest_u

    prm = answer_table(arm_params(ARM), np.zeros((0, 15)), 1.0, 1e9, 0.002)  # path step 1e9: the ends only
    rng = np.random.default_rng(21)
    timed = 0
    for _ in range(600):
        K = int(rng.integers(3, 11))
        t = np.arange(K) * rng.uniform(0.05, 1.6)
        Q = rng.uniform(-np.pi, np.pi, (K, 2))
        for j in range(1, K - 1):  # about half the interior knots extrema of both joints
            if rng.random() < 0.5:
                for i in range(2):
                    lo, hi = sorted((Q[j - 1, i], Q[j + 1, i]))
                    Q[j, i] = rng.uniform(hi, np.pi) if rng.random() < 0.5 else rng.uniform(-np.pi, lo)
        c = np.empty((4, K - 1, 2))
        _pchip_coefficients(t, Q, c)
        status, br, co = time_path(t, c, prm, int(rng.choice([24, 48, 96])), 0.004)
        if status != 0:
            continue
        timed += 1
        assert _smallest_u(br, co, prm, 1, 0.002, 0.0) >= 1.0  # each piece's two ends at μ = 0.002
    assert timed > 300
