r"""The collocation NLP's variable and constraint layout, named once.

Variables (``x``), with N intervals, nodes k = 0 … N and joints i = 0, 1::

    x = [T, q_{0,0}, q_{0,1}, q_{1,0}, …, q_{N,1},  q̇ (same order),  q̈ (same order),  p⁺, p⁻]

(the power slacks p± only for the energy criterion, one per power sample). Constraints (``g``)::

    g = [q-defects (2N), q̇-defects (2N), end configurations (4),
         torque ratios τ_i/τ_i,max at check point j of interval k (2KN), at the last node (2),
         power split p⁺ − p⁻ − τ_i q̇_i (energy only)]

with the torque row of (j, i, k) at ``torque + (2j + i) N + k``: the order in which
:class:`baselines.Collocation` builds them. Everything that reads or bounds a part of ``x`` or ``g``
goes through :class:`NLPLayout`, never through index arithmetic of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["NLPLayout"]


@dataclass(frozen=True)
class NLPLayout:
    """Index layout of the collocation NLP (module docstring).

    Parameters
    ----------
    intervals : int
        N.
    torque_points : int
        K, torque check points per interval.
    power_samples : int
        Power samples of the energy quadrature (the size of p⁺ and of p⁻); 0 without slacks.
    """

    intervals: int
    torque_points: int
    power_samples: int = 0

    # ------------------------------------------------------------------ variables
    @property
    def nodes(self) -> int:
        """N + 1."""
        return self.intervals + 1

    @property
    def state_size(self) -> int:
        """1 + 6 (N+1): T and the node values q, q̇, q̈."""
        return 1 + 6 * self.nodes

    @property
    def size(self) -> int:
        """Length of x."""
        return self.state_size + 2 * self.power_samples

    def _block(self, b: int) -> slice:
        start = 1 + 2 * self.nodes * b
        return slice(start, start + 2 * self.nodes)

    @property
    def q(self) -> slice:
        return self._block(0)

    @property
    def qd(self) -> slice:
        return self._block(1)

    @property
    def qdd(self) -> slice:
        return self._block(2)

    @property
    def slacks(self) -> slice:
        """p⁺ then p⁻."""
        return slice(self.state_size, self.size)

    def q_index(self, node: int | np.ndarray, joint: int | np.ndarray) -> np.ndarray:
        """Position of q_{node, joint} in x."""
        return self.q.start + 2 * np.asarray(node) + np.asarray(joint)

    def qd_index(self, node: int | np.ndarray, joint: int | np.ndarray) -> np.ndarray:
        """Position of q̇_{node, joint} in x."""
        return self.qd.start + 2 * np.asarray(node) + np.asarray(joint)

    def unpack(self, x: np.ndarray) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
        """(T, q, q̇, q̈) of x, the node arrays of shape (N+1, 2)."""
        x = np.asarray(x, dtype=float)
        shape = (self.nodes, 2)
        return float(x[0]), x[self.q].reshape(shape), x[self.qd].reshape(shape), x[self.qdd].reshape(shape)

    def pack_state(self, T: float, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """[T, q, q̇, q̈] (the state part of x)."""
        return np.concatenate([[float(T)], np.ravel(q), np.ravel(qd), np.ravel(qdd)])

    # ------------------------------------------------------------------ constraints
    @property
    def equalities(self) -> int:
        """Defects and end configurations: 4N + 4 rows."""
        return 4 * self.intervals + 4

    @property
    def torque(self) -> slice:
        """The torque-ratio rows (2KN + 2)."""
        start = self.equalities
        return slice(start, start + 2 * self.torque_points * self.intervals + 2)

    @property
    def power_split(self) -> slice:
        """The rows p⁺ − p⁻ − τ_i q̇_i (energy only)."""
        return slice(self.torque.stop, self.torque.stop + self.power_samples)

    @property
    def constraints(self) -> int:
        """Length of g."""
        return self.power_split.stop

    def torque_rows(self, interval: int, joint: int) -> np.ndarray:
        """The K torque rows of ``joint`` inside ``interval``; the last interval's include the last node's."""
        n, k = self.intervals, self.torque_points
        rows = self.torque.start + (2 * np.arange(k) + joint) * n + interval
        if interval == n - 1:
            rows = np.append(rows, self.torque.start + 2 * k * n + joint)
        return rows
