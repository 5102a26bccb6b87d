r"""The packed parameter vector ``prm`` of the compiled kernels: which entry holds what.

The kernels (:mod:`r2opt.kernel`, :mod:`r2opt.dense_fast`, the generated :mod:`r2opt._kernel_n8`,
the polish's residuals and the store's retiming) take the arm and the fitness spec as one float64
vector, so that a compiled function needs no Python object. Its layout::

    prm = [l1, l2, m1, m2, g, τ1max, τ2max, β1, β2, β3, β4, β5, β6, energy?, dense?, S]
           └──────────── arm (ARM_PARAMS) ─────────┘ └──── fitness spec (KERNEL_PARAMS) ─────┘

The first :data:`ARM_PARAMS` entries are the arm's alone (:func:`arm_params`, what the dense checks
take); :func:`kernel_params` appends the weights β of eq. (2), the criterion (1.0 for minimum
energy, 0.0 for minimum time), the torque term (1.0 for the dense one) and S, the dense points per
interval. The kernels read the entries by these names, never by number; numba treats the module's
integer constants as compile-time constants, so the names cost nothing.
"""

from __future__ import annotations

import numpy as np

from .arm import Arm
from .fitness import FitnessSpec

__all__ = [
    "PRM_L1", "PRM_L2", "PRM_M1", "PRM_M2", "PRM_G", "PRM_TAU1_MAX", "PRM_TAU2_MAX",
    "PRM_BETA1", "PRM_BETA2", "PRM_BETA3", "PRM_BETA4", "PRM_BETA5", "PRM_BETA6",
    "PRM_ENERGY", "PRM_DENSE", "PRM_POINTS", "ARM_PARAMS", "KERNEL_PARAMS", "PRM_FIELDS",
    "arm_params", "kernel_params",
]  # fmt: skip

PRM_L1 = 0  #: link 1 length l1 [m]
PRM_L2 = 1  #: link 2 length l2 [m]
PRM_M1 = 2  #: link 1 mass m1 [kg]
PRM_M2 = 3  #: link 2 mass m2 [kg]
PRM_G = 4  #: gravity g [m/s²]
PRM_TAU1_MAX = 5  #: torque limit of joint 1 [Nm]
PRM_TAU2_MAX = 6  #: torque limit of joint 2 [Nm]
PRM_BETA1 = 7  #: β1, weight of f_MC (T or E_a)
PRM_BETA2 = 8  #: β2, weight of q̇
PRM_BETA3 = 9  #: β3, weight of q̈
PRM_BETA4 = 10  #: β4, weight of ṗ
PRM_BETA5 = 11  #: β5, weight of p̈
PRM_BETA6 = 12  #: β6, weight of f_ot
PRM_ENERGY = 13  #: 1.0 under minimum energy (f_MC = E_a), 0.0 under minimum time (f_MC = T)
PRM_DENSE = 14  #: 1.0 for the dense torque term, 0.0 for the paper's
PRM_POINTS = 15  #: S, the dense points per interval (a float holding an integer)

#: entries of the arm's part (:func:`arm_params`)
ARM_PARAMS = 7
#: entries of the whole vector (:func:`kernel_params`)
KERNEL_PARAMS = 16

#: the entries' names, in order (``PRM_FIELDS[PRM_G] == "g"``)
PRM_FIELDS: tuple[str, ...] = (
    "l1", "l2", "m1", "m2", "g", "tau1_max", "tau2_max",
    "beta1", "beta2", "beta3", "beta4", "beta5", "beta6", "energy", "dense", "points_per_interval",
)  # fmt: skip


def arm_params(arm: Arm) -> np.ndarray:
    """The arm's part of ``prm``: [l1, l2, m1, m2, g, τ1max, τ2max] (:data:`ARM_PARAMS` entries)."""
    return np.array([arm.l1, arm.l2, arm.m1, arm.m2, arm.g, arm.tau1_max, arm.tau2_max], dtype=float)


def kernel_params(arm: Arm, spec: FitnessSpec) -> np.ndarray:
    """The whole ``prm`` of an arm and a fitness spec (:data:`KERNEL_PARAMS` entries, module docstring)."""
    spec_part = [*spec.beta, 1.0 if spec.criterion == "energy" else 0.0, 1.0 if spec.torque_term == "dense" else 0.0,
                 float(spec.points_per_interval)]  # fmt: skip
    return np.concatenate([arm_params(arm), np.array(spec_part, dtype=float)])
