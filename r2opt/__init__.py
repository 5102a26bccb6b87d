"""r2opt core: the 2R arm, its kinematics and dynamics, trajectories and the one scorer.

Everything the GA, the tree store and the baselines share lives here; nothing here imports them.
"""

from __future__ import annotations

import logging
from importlib.metadata import PackageNotFoundError, version

from .arm import Arm
from .dense import FEASIBILITY_TOL, DenseFigures, cumulative_energy, dense_figures, energy_error_criteria
from .dense_fast import dense_figures_fast, min_time_scale
from .dynamics import (
    InverseDynamics,
    coriolis,
    forward_dynamics,
    gravity,
    inverse_dynamics,
    kinetic_energy,
    mass_matrix,
    potential_energy,
    torque_from_trig,
)
from .fitness import (
    PART_NAMES,
    FitnessBreakdown,
    FitnessSpec,
    Weights,
    evaluate_strings,
    score_trajectory,
    spline_stencil,
    string_configurations,
    string_trajectory,
)
from .kinematics import as_pair, as_point, check_point, elbow, forward, inverse, jacobian, reachable, wrap_angle
from .trajectory import DEFAULT_DENSE_DT, Samples, Trajectory

try:
    __version__ = version("r2opt")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.0.0+unknown"

logging.getLogger(__name__).addHandler(logging.NullHandler())

__all__ = [
    "Arm",
    "DEFAULT_DENSE_DT",
    "DenseFigures",
    "FEASIBILITY_TOL",
    "FitnessBreakdown",
    "FitnessSpec",
    "InverseDynamics",
    "PART_NAMES",
    "Samples",
    "Trajectory",
    "Weights",
    "check_point",
    "as_pair",
    "as_point",
    "coriolis",
    "cumulative_energy",
    "dense_figures",
    "dense_figures_fast",
    "elbow",
    "energy_error_criteria",
    "evaluate_strings",
    "forward",
    "forward_dynamics",
    "gravity",
    "inverse",
    "inverse_dynamics",
    "min_time_scale",
    "jacobian",
    "kinetic_energy",
    "mass_matrix",
    "potential_energy",
    "reachable",
    "score_trajectory",
    "spline_stencil",
    "string_configurations",
    "string_trajectory",
    "torque_from_trig",
    "wrap_angle",
]
