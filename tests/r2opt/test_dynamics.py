"""The one dynamics formula against an independent Lagrangian derivation and an energy balance."""

import casadi as ca
import numpy as np
import pytest

import r2opt
from r2opt import Arm

ARM = Arm(l1=1.0, l2=0.8, m1=0.7, m2=0.4)  # unequal values catch swapped terms


def lagrangian_torque(arm: Arm):
    """τ = d/dt ∂L/∂q̇ − ∂L/∂q with L = K − V, differentiated by CasADi's AD."""
    q, qd, qdd = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("qdd", 2)
    # kinetic and potential energy written here from the tip positions, independently of r2opt
    e = ca.vertcat(arm.l1 * ca.cos(q[0]), arm.l1 * ca.sin(q[0]))
    p = e + ca.vertcat(arm.l2 * ca.cos(q[0] + q[1]), arm.l2 * ca.sin(q[0] + q[1]))
    ed, pd = ca.jtimes(e, q, qd), ca.jtimes(p, q, qd)
    K = 0.5 * arm.m1 * ca.dot(ed, ed) + 0.5 * arm.m2 * ca.dot(pd, pd)
    V = arm.g * (arm.m1 * e[1] + arm.m2 * p[1])
    L = K - V
    dL_dqd = ca.gradient(L, qd)
    ddt = ca.jtimes(dL_dqd, q, qd) + ca.jtimes(dL_dqd, qd, qdd)
    tau = ddt - ca.gradient(L, q)
    return ca.Function("tau", [q, qd, qdd], [tau])


def random_states(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(-np.pi, np.pi, (n, 2)), rng.normal(0, 3, (n, 2)), rng.normal(0, 10, (n, 2))


def test_inverse_dynamics_matches_lagrangian():
    f = lagrangian_torque(ARM)
    q, qd, qdd = random_states(500)
    ref = np.array(f.map(500)(q.T, qd.T, qdd.T)).T
    np.testing.assert_allclose(r2opt.inverse_dynamics(ARM, q, qd, qdd), ref, rtol=1e-12, atol=1e-10)


def test_paper_eq_9e_as_printed_is_not_the_lagrangian():
    """docs/design.md: the printed d_c = m2 (l2² + 2 l1 l2 cos q2) is a misprint; the Lagrangian has l1 l2."""
    f = lagrangian_torque(ARM)
    q, qd = np.array([0.3, 0.4]), np.zeros(2)
    qdd = np.array([0.0, 1.0])  # τ1 = d_c q̈2 + g1: isolates d_c
    tau1 = float(f(q, qd, qdd)[0]) - float(r2opt.gravity(ARM, q)[0])
    assert tau1 == pytest.approx(ARM.m2 * (ARM.l2**2 + ARM.l1 * ARM.l2 * np.cos(0.4)), rel=1e-12)
    assert tau1 != pytest.approx(ARM.m2 * (ARM.l2**2 + 2 * ARM.l1 * ARM.l2 * np.cos(0.4)), rel=1e-3)


def test_numpy_and_casadi_agree_and_batch_equals_single():
    q, qd, qdd = random_states(30, seed=3)
    qs, qds, qdds = ca.SX.sym("q", 2), ca.SX.sym("qd", 2), ca.SX.sym("qdd", 2)
    for name, args, sym in [
        ("inverse_dynamics", (q, qd, qdd), (qs, qds, qdds)),
        ("gravity", (q,), (qs,)),
        ("coriolis", (q, qd), (qs, qds)),
        ("forward", (q,), (qs,)),
        ("kinetic_energy", (q, qd), (qs, qds)),
        ("potential_energy", (q,), (qs,)),
    ]:
        fn = getattr(r2opt, name)
        batch = np.asarray(fn(ARM, *args))
        cf = ca.Function(name, list(sym), [fn(ARM, *sym)])
        for k in range(len(q)):
            single = np.asarray(fn(ARM, *(a[k] for a in args)))
            np.testing.assert_allclose(batch[k], single, rtol=0, atol=0, err_msg=name)
            np.testing.assert_allclose(
                np.array(cf(*(a[k] for a in args))).ravel(), np.ravel(single), rtol=1e-13, atol=1e-12, err_msg=name
            )


def test_leading_batch_shapes():
    q, qd, qdd = (a.reshape(4, 5, 2) for a in random_states(20, seed=4))
    tau = r2opt.inverse_dynamics(ARM, q, qd, qdd)
    assert tau.shape == (4, 5, 2)
    assert r2opt.mass_matrix(ARM, q).shape == (4, 5, 2, 2)


def test_mass_matrix_symmetric_positive_definite_and_consistent():
    q, qd, qdd = random_states(50, seed=5)
    M = r2opt.mass_matrix(ARM, q)
    np.testing.assert_allclose(M, np.swapaxes(M, -1, -2), atol=1e-14)
    assert np.all(np.linalg.eigvalsh(M) > 0)
    recon = (M @ qdd[..., None])[..., 0] + r2opt.coriolis(ARM, q, qd) + r2opt.gravity(ARM, q)
    np.testing.assert_allclose(recon, r2opt.inverse_dynamics(ARM, q, qd, qdd), atol=1e-12)
    # forward dynamics inverts inverse dynamics
    tau = r2opt.inverse_dynamics(ARM, q, qd, qdd)
    np.testing.assert_allclose(r2opt.forward_dynamics(ARM, q, qd, tau), qdd, atol=1e-9)


def test_energy_balance_along_a_smooth_motion():
    """∫ τ·q̇ dt = ΔK + ΔV along q(t) = a + b sin(ωt) + c t²."""
    t = np.linspace(0.0, 2.0, 20001)
    a, b, c, w = np.array([0.3, -1.0]), np.array([1.2, 0.7]), np.array([-0.2, 0.4]), np.array([2.0, 3.5])
    q = a + b * np.sin(w * t[:, None]) + c * t[:, None] ** 2
    qd = b * w * np.cos(w * t[:, None]) + 2 * c * t[:, None]
    qdd = -b * w * w * np.sin(w * t[:, None]) + 2 * c
    power = (r2opt.inverse_dynamics(ARM, q, qd, qdd) * qd).sum(-1)
    work = np.trapezoid(power, t)
    energy = r2opt.kinetic_energy(ARM, q, qd) + r2opt.potential_energy(ARM, q)
    assert work == pytest.approx(energy[-1] - energy[0], rel=1e-6, abs=1e-6)


def test_inverse_dynamics_callable_for_toppra():
    inv = r2opt.InverseDynamics(ARM)
    q, qd, qdd = random_states(7, seed=6)
    assert inv(q, qd, qdd).shape == (7, 2)
    assert inv(q[0], qd[0], qdd[0]).shape == (2,)
    np.testing.assert_array_equal(inv(q, qd, qdd), r2opt.inverse_dynamics(ARM, q, qd, qdd))


@pytest.mark.parametrize("q, qd", [((0.0, 0.0), (0.0, 0.0)), ((0.0, 0.7), (0.0, -1.5)), ((-1.1, 0.0), (2.0, 0.0))])
def test_gravity_and_coriolis_of_casadi_numbers_equal_numpy_at_zero_entries(q, qd):
    """A CasADi DM (a number, not a symbol) takes the CasADi branch; zeros in q or q̇ stay finite."""
    q, qd = np.array(q), np.array(qd)
    g = np.array(r2opt.gravity(ARM, ca.DM(q))).reshape(-1)
    c = np.array(r2opt.coriolis(ARM, ca.DM(q), ca.DM(qd))).reshape(-1)
    np.testing.assert_allclose(g, r2opt.gravity(ARM, q), rtol=1e-15, atol=0)
    np.testing.assert_allclose(c, r2opt.coriolis(ARM, q, qd), rtol=1e-15, atol=0)
    assert np.abs(g).max() > 1.0
