"""The one dynamics module: inverse dynamics of the 2R arm with point masses at the link tips.

The Lagrangian of the two tip masses gives (paper eq. 9, with the d_c misprint corrected)::

    τ1 = d1 q̈1 + dc q̈2 − c q̇2² − 2 c q̇1 q̇2 + g1                    (9a)
    τ2 = dc q̈1 + d2 q̈2 + c q̇1² + g2                                 (9b)
    d1 = m1 l1² + m2 (l1² + l2² + 2 l1 l2 cos q2)                     (9c)
    d2 = m2 l2²                                                       (9d)
    dc = m2 (l2² + l1 l2 cos q2)        # the paper prints 2 l1 l2    (9e)
    c  = m2 l1 l2 sin q2                                              (9f)
    g1 = g (m1 + m2) l1 cos q1 + g2                                   (9g)
    g2 = g m2 l2 cos(q1 + q2)                                         (9h)

:func:`torque_from_trig` is that formula as plain arithmetic on given sines and cosines. It is the
only copy: numpy evaluates it on arrays of any batch shape, CasADi on SX/MX symbols (IPOPT), numba
compiles the very same function for the GA's kernel, and :class:`InverseDynamics` hands it to
TOPP-RA as ``inv_dyn(q, qd, qdd)``. The mass matrix, Coriolis and gravity terms are read off it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _backend as B
from .arm import Arm

__all__ = [
    "torque_from_trig",
    "inverse_dynamics",
    "mass_matrix",
    "coriolis",
    "gravity",
    "forward_dynamics",
    "kinetic_energy",
    "potential_energy",
    "InverseDynamics",
]


def torque_from_trig(l1, l2, m1, m2, g, c1, c12, s2, c2, qd1, qd2, qdd1, qdd2):
    """Joint torques (τ1, τ2) of eq. (9) from cos q1, cos(q1+q2), sin q2, cos q2 and the joint rates.

    Plain arithmetic only, so numpy, CasADi and numba evaluate this one source.
    """
    d1 = m1 * l1 * l1 + m2 * (l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * c2)
    d2 = m2 * l2 * l2
    dc = m2 * (l2 * l2 + l1 * l2 * c2)
    c = m2 * l1 * l2 * s2
    g2 = g * m2 * l2 * c12
    g1 = g * (m1 + m2) * l1 * c1 + g2
    tau1 = d1 * qdd1 + dc * qdd2 - c * qd2 * qd2 - 2.0 * c * qd1 * qd2 + g1
    tau2 = dc * qdd1 + d2 * qdd2 + c * qd1 * qd1 + g2
    return tau1, tau2


def _torque(arm: Arm, q: Any, qd: Any, qdd: Any, g: float) -> Any:
    q1, q2 = B.split2(q)
    qd1, qd2 = B.split2(qd)
    qdd1, qdd2 = B.split2(qdd)
    t1, t2 = torque_from_trig(
        arm.l1, arm.l2, arm.m1, arm.m2, g,
        B.cos(q1), B.cos(q1 + q2), B.sin(q2), B.cos(q2),
        qd1, qd2, qdd1, qdd2,
    )  # fmt: skip
    like = q if B.is_casadi(q) else (qd if B.is_casadi(qd) else qdd)
    return B.stack2(t1, t2, like)


def inverse_dynamics(arm: Arm, q: Any, qd: Any, qdd: Any) -> Any:
    """τ(q, q̇, q̈) of eq. (9); arrays broadcast over leading axes (last axis = joints), or CasADi."""
    return _torque(arm, q, qd, qdd, arm.g)


def gravity(arm: Arm, q: Any) -> Any:
    """Gravity torques G(q) = τ(q, 0, 0)."""
    zero = 0.0 * q if B.is_casadi(q) else np.zeros_like(np.asarray(q, dtype=float))
    return _torque(arm, q, zero, zero, arm.g)


def coriolis(arm: Arm, q: Any, qd: Any) -> Any:
    """Coriolis and centrifugal torques C(q, q̇) q̇ = τ(q, q̇, 0) with g = 0."""
    zero = 0.0 * qd if B.is_casadi(qd) else np.zeros_like(np.asarray(qd, dtype=float))
    return _torque(arm, q, qd, zero, 0.0)


def mass_matrix(arm: Arm, q: np.ndarray) -> np.ndarray:
    """Mass matrix M(q), shape ``(..., 2, 2)``: column k is τ(q, 0, e_k) with g = 0."""
    q = np.asarray(q, dtype=float)
    zero = np.zeros_like(q)
    cols = [_torque(arm, q, zero, np.broadcast_to(e, q.shape), 0.0) for e in np.eye(2)]
    return np.stack(cols, axis=-1)


def forward_dynamics(arm: Arm, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q)), for simulation and tests."""
    rhs = np.asarray(tau, dtype=float) - _torque(arm, q, qd, np.zeros_like(np.asarray(qd, float)), arm.g)
    return np.linalg.solve(mass_matrix(arm, q), rhs[..., None])[..., 0]


def kinetic_energy(arm: Arm, q: Any, qd: Any) -> Any:
    """K = ½ m1 |ė|² + ½ m2 |ṗ|² of the two tip masses (independent of eq. 9: used to check it)."""
    q1, q2 = B.split2(q)
    qd1, qd2 = B.split2(qd)
    s1, c1 = B.sin(q1), B.cos(q1)
    s12, c12 = B.sin(q1 + q2), B.cos(q1 + q2)
    ex, ey = -arm.l1 * s1 * qd1, arm.l1 * c1 * qd1
    px = ex - arm.l2 * s12 * (qd1 + qd2)
    py = ey + arm.l2 * c12 * (qd1 + qd2)
    return 0.5 * arm.m1 * (ex * ex + ey * ey) + 0.5 * arm.m2 * (px * px + py * py)


def potential_energy(arm: Arm, q: Any) -> Any:
    """V = g (m1 y_elbow + m2 y_tip), zero at y = 0."""
    q1, q2 = B.split2(q)
    y_elbow = arm.l1 * B.sin(q1)
    y_tip = y_elbow + arm.l2 * B.sin(q1 + q2)
    return arm.g * (arm.m1 * y_elbow + arm.m2 * y_tip)


class InverseDynamics:
    """``inv_dyn(q, qd, qdd) -> tau`` for TOPP-RA and other callers that want a plain callable.

    Accepts single vectors of shape ``(2,)`` or batches ``(N, 2)`` and returns the same shape.
    """

    def __init__(self, arm: Arm) -> None:
        self.arm = arm

    def __call__(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        return inverse_dynamics(self.arm, q, qd, qdd)

    def __repr__(self) -> str:
        return f"InverseDynamics({self.arm!r})"
