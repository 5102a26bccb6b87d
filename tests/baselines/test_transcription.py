"""The linear-acceleration transcription: defects, interpolant, quadrature."""

import numpy as np
import pytest

from baselines import cold_guess
from baselines import transcription as tr


def test_cold_guess_is_exactly_representable():
    """The smoothstep joint line has linear q̈, so its nodes satisfy the defects to round-off."""
    qs, qg, T, n = np.array([-0.5, 2.0]), np.array([1.2, -0.3]), 1.7, 12
    q, qd, qdd = cold_guess(qs, qg, T, n)
    dq, dv = tr.defects(q[:-1], qd[:-1], qdd[:-1], q[1:], qd[1:], qdd[1:], T / n)
    np.testing.assert_allclose(dq, 0.0, atol=1e-14)
    np.testing.assert_allclose(dv, 0.0, atol=1e-14)
    np.testing.assert_allclose(q[[0, -1]], [qs, qg], atol=1e-15)
    np.testing.assert_allclose(qd[[0, -1]], 0.0, atol=1e-15)


def test_ppoly_is_the_interval_cubic():
    rng = np.random.default_rng(3)
    n, T = 5, 2.0
    h = T / n
    qdd = rng.normal(size=(n + 1, 2))
    qd = np.zeros((n + 1, 2))
    q = np.zeros((n + 1, 2))
    q[0] = rng.normal(size=2)
    for k in range(n):  # integrate the linear acceleration exactly: defects vanish by construction
        qd[k + 1] = qd[k] + 0.5 * h * (qdd[k] + qdd[k + 1])
        q[k + 1] = q[k] + h * qd[k] + h * h * (2 * qdd[k] + qdd[k + 1]) / 6
    pp = tr.to_ppoly(T, q, qd, qdd)
    # continuity of q and q̇ at the breakpoints, q̈ linear inside
    np.testing.assert_allclose(pp(np.linspace(0, T, n + 1)), q, atol=1e-12)
    np.testing.assert_allclose(pp.derivative()(np.linspace(0, T, n + 1)), qd, atol=1e-12)
    for k in range(n):
        for sigma in (0.0, 0.3, 0.75):
            qq, qqd, qqdd = tr.interval_point(q[k], qd[k], qdd[k], qdd[k + 1], h, sigma)
            t = (k + sigma) * h
            np.testing.assert_allclose(pp(t), qq, atol=1e-12)
            np.testing.assert_allclose(pp.derivative()(t), qqd, atol=1e-12)
            np.testing.assert_allclose(pp.derivative(2)(t), qqdd, atol=1e-12)
            np.testing.assert_allclose(qqdd, (1 - sigma) * qdd[k] + sigma * qdd[k + 1], atol=1e-12)


@pytest.mark.parametrize("panels", [1, 2, 3])
def test_simpson_rule_integrates_cubics_exactly(panels):
    sigma, w = tr.simpson_rule(panels)
    assert len(sigma) == 2 * panels + 1
    assert w.sum() == pytest.approx(1.0, abs=1e-15)
    for p in range(4):
        assert (w * sigma**p).sum() == pytest.approx(1.0 / (p + 1), abs=1e-14)
    assert (w * sigma**4).sum() != pytest.approx(0.2, abs=1e-6)  # not exact beyond degree 3


def test_check_fractions_and_bad_counts():
    np.testing.assert_allclose(tr.check_fractions(4), [0, 0.25, 0.5, 0.75])
    with pytest.raises(ValueError, match="check points"):
        tr.check_fractions(0)
    with pytest.raises(ValueError, match="panels"):
        tr.simpson_rule(0)
