"""The 2R arm of the paper: link lengths, tip masses, gravity, torque and timing limits."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

__all__ = ["Arm"]


@dataclass(frozen=True)
class Arm:
    """A planar two-link arm with point masses at the link tips, moving in a vertical plane.

    Angles: ``q1`` is measured from the +x axis, ``q2`` relative to link 1; gravity acts along −y.
    Both joints live in ]−π, π] ("free to rotate 2π"); angle differences are plain differences.

    Parameters
    ----------
    l1, l2 : float
        Link lengths [m] (paper: 1 m each).
    m1, m2 : float
        Point masses at the tips of link 1 and link 2 [kg]. The paper gives none; 0.5 kg each puts
        the torques in the range the paper reports (see the README, "Assumptions").
    g : float
        Gravitational acceleration [m/s²], along −y.
    tau1_max, tau2_max : float
        Actuator torque limits |τ_i| ≤ τ_i,max [Nm] (paper: 16 and 5 Nm).
    dt_min, dt_max : float
        Bounds of the time Δt between consecutive configurations of a GA string [s] (paper: 0.05, 1.6).
    """

    l1: float = 1.0
    l2: float = 1.0
    m1: float = 0.5
    m2: float = 0.5
    g: float = 9.81
    tau1_max: float = 16.0
    tau2_max: float = 5.0
    dt_min: float = 0.05
    dt_max: float = 1.6

    def __post_init__(self) -> None:
        for name, value in asdict(self).items():
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise ValueError(f"Arm.{name} must be a real number, got {value!r}")
            if not math.isfinite(value):
                raise ValueError(f"Arm.{name} must be finite, got {value!r}")
        for name in ("l1", "l2", "m1", "m2", "tau1_max", "tau2_max", "dt_min", "dt_max"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"Arm.{name} must be positive, got {getattr(self, name)!r}")
        if self.g < 0.0:
            raise ValueError(f"Arm.g must be non-negative, got {self.g!r}")
        if self.dt_min > self.dt_max:
            raise ValueError(f"Arm.dt_min ({self.dt_min}) must not exceed Arm.dt_max ({self.dt_max})")

    @property
    def reach(self) -> float:
        """Outer radius of the workspace, l1 + l2 [m]."""
        return self.l1 + self.l2

    @property
    def inner_reach(self) -> float:
        """Inner radius of the workspace, |l1 − l2| [m]."""
        return abs(self.l1 - self.l2)

    @property
    def tau_max(self) -> tuple[float, float]:
        """Torque limits (τ1,max, τ2,max) [Nm]."""
        return (self.tau1_max, self.tau2_max)

    def to_dict(self) -> dict[str, float]:
        """Plain dict of the parameters (for manifests and store files)."""
        return {k: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, data: dict[str, float]) -> Arm:
        """Inverse of :meth:`to_dict`; unknown keys are an error."""
        unknown = set(data) - set(cls.__dataclass_fields__)
        if unknown:
            raise ValueError(f"unknown Arm field(s): {sorted(unknown)}")
        return cls(**{k: float(v) for k, v in data.items()})
