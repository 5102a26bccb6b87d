"""The energy error criteria (QEIC, TQEIC, AIEC, TAIEC) and E(t) on cases with a closed form.

Arm without gravity, q2 ≡ 0, q1(t) = α t²/2 on [0, H]: τ1 = d1 α with d1 = m1 l1² + m2 (l1 + l2)²,
q̇2 = 0, so the power is d1 α² t and E(t) = k t², k = d1 α²/2. Against a still arm held for H2 ≥ H
(E ≡ 0) the error is e(t) = k t² on [0, H] and k H² after (the shorter trajectory held at its final
value), and

    QEIC  = ∫ e²   = k² H⁵/5 + k² H⁴ (H2 − H)
    TQEIC = ∫ t e² = k² H⁶/6 + k² H⁴ (H2² − H²)/2
    AIEC  = ∫ |e|  = k H³/3 + k H² (H2 − H)
    TAIEC = ∫ t|e| = k H⁴/4 + k H² (H2² − H²)/2
"""

import numpy as np
import pytest
from scipy.interpolate import PPoly

import r2opt
from r2opt import Arm, Trajectory

ARM = Arm(l1=1.2, l2=0.7, m1=0.6, m2=0.4, g=0.0)
D1 = 0.6 * 1.2**2 + 0.4 * (1.2 + 0.7) ** 2


def accelerating(alpha, H):
    c = np.zeros((3, 1, 2))
    c[0, 0, 0] = alpha / 2  # q1 = α t²/2, q2 = 0
    return Trajectory.from_ppoly(PPoly(c, np.array([0.0, H])))


def closed_form(k, H, H2):
    return {
        "QEIC": k * k * H**5 / 5 + k * k * H**4 * (H2 - H),
        "TQEIC": k * k * H**6 / 6 + k * k * H**4 * (H2**2 - H**2) / 2,
        "AIEC": k * H**3 / 3 + k * H**2 * (H2 - H),
        "TAIEC": k * H**4 / 4 + k * H**2 * (H2**2 - H**2) / 2,
    }


def test_cumulative_energy_is_k_t_squared_then_held():
    alpha, H = 1.5, 0.8
    k = D1 * alpha**2 / 2
    t = np.linspace(0.0, 1.2, 13)
    E = r2opt.cumulative_energy(accelerating(alpha, H), ARM, t)
    np.testing.assert_allclose(E, k * np.minimum(t, H) ** 2, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("H2", [0.8, 1.3])
@pytest.mark.parametrize("order", ["quantised_moves", "continuous_moves"])
def test_criteria_closed_form(H2, order):
    alpha, H = 1.5, 0.8
    k = D1 * alpha**2 / 2
    moving, still = accelerating(alpha, H), Trajectory.hold(np.array([0.0, 0.0]), H2)
    q, c = (moving, still) if order == "quantised_moves" else (still, moving)
    got = r2opt.energy_error_criteria(q, c, ARM, dt=1e-3)
    want = closed_form(k, H, H2)
    assert set(got) == set(want)
    for name in want:  # trapezoid rule on a 1 ms grid: relative error O(1e-6)
        assert got[name] == pytest.approx(want[name], rel=2e-5), name


def test_criteria_vanish_for_equal_trajectories_and_weight_late_errors():
    a = accelerating(1.5, 0.8)
    assert r2opt.energy_error_criteria(a, a, ARM) == {"QEIC": 0.0, "TQEIC": 0.0, "AIEC": 0.0, "TAIEC": 0.0}
    # the same error later in time weighs more in the t-weighted criteria only
    still = Trajectory.hold(np.zeros(2), 2.0)
    early = r2opt.energy_error_criteria(a, still, ARM)
    ratio_t = early["TAIEC"] / early["AIEC"]
    # TAIEC/AIEC is the e-weighted mean time: for e = k t² on [0, H] then k H² to H2 = 2
    want = closed_form(1.0, 0.8, 2.0)
    assert ratio_t == pytest.approx(want["TAIEC"] / want["AIEC"], rel=1e-5)
