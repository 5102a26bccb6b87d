"""The workspace grid of section 6: n_C = 4^k square cells over [−(l1+l2), l1+l2]².

Conventions (docs/design.md, "Workspace grid and cells"):

* 2^k cells per side of width w = 2R / 2^k, R = l1 + l2. Along each axis a coordinate u falls in
  the half-open interval ]lo, hi] of index i = ⌈(u + R) / w⌉ − 1, clipped to [0, 2^k − 1] (the
  outer edge −R belongs to the first cell): a point on a boundary belongs to the lower cell.
* A cell's code is its x index bits followed by its y index bits (k bits each); the cell's
  integer index *is* that code read as a binary number: ``cell = ix · 2^k + iy``.
* A cell is *reachable* when its closed square meets the annulus |l1 − l2| ≤ |p| ≤ l1 + l2 at a
  point that belongs to the cell; only those cells hold a tree.
* Representative point: the centre when it is reachable, otherwise the point of the cell's
  reachable part nearest to the centre (for the outer circle: the Euclidean projection of the
  centre onto square ∩ disc, a convex set). Its configuration is the inverse kinematics on the
  chosen elbow branch.
"""

from __future__ import annotations

import math

import numpy as np

from r2opt import Arm, inverse

__all__ = ["Grid"]

#: points of the representative computation are pulled this far (relative to w) inside their cell
_INSET = 1e-9


class Grid:
    """The n_C-cell grid of one arm.

    Parameters
    ----------
    n_cells : int
        A power of four (4, 16, 64, 256, 1024 …); anything else is a ``ValueError``.
    arm : Arm

    Attributes
    ----------
    k : int           bits per axis (n_C = 4^k)
    side : int        cells per side, 2^k
    width : float     cell width w [m]
    cells : ndarray   indices of the reachable cells, ascending
    """

    def __init__(self, n_cells: int, arm: Arm = Arm()) -> None:
        if isinstance(n_cells, bool) or not isinstance(n_cells, (int, np.integer)):
            raise ValueError(f"n_cells must be an integer power of 4, got {n_cells!r}")
        n_cells = int(n_cells)
        k = 0
        while 4**k < n_cells:
            k += 1
        if n_cells < 4 or 4**k != n_cells:
            raise ValueError(f"n_cells must be a power of 4 (4, 16, 64, 256, 1024 ...), got {n_cells}")
        self.arm = arm
        self.n_cells = n_cells
        self.k = k
        self.side = 2**k
        self.reach = arm.reach
        self.width = 2.0 * arm.reach / self.side
        reps = np.full((n_cells, 2), np.nan)
        ok = np.zeros(n_cells, dtype=bool)
        for c in range(n_cells):
            p = self._representative(c)
            if p is not None:
                reps[c] = p
                ok[c] = True
        self._reps = reps
        self._reachable = ok
        self.cells = np.flatnonzero(ok)
        self.cells.setflags(write=False)
        self._reps.setflags(write=False)
        cfg = np.full((n_cells, 2, 2), np.nan)  # [cell, branch index (0: +1, 1: −1), joint]
        cfg[ok, 0] = inverse(arm, reps[ok], branch=1)
        cfg[ok, 1] = inverse(arm, reps[ok], branch=-1)
        cfg.setflags(write=False)
        self._cfg = cfg

    # ------------------------------------------------------------------ indices and codes
    def __repr__(self) -> str:
        return f"Grid(n_cells={self.n_cells}, reachable={len(self.cells)})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Grid) and other.n_cells == self.n_cells and other.arm == self.arm

    def __hash__(self) -> int:
        return hash((self.n_cells, self.arm))

    def axis_index(self, u: np.ndarray) -> np.ndarray:
        """Index along one axis of coordinate(s) u: ⌈(u + R)/w⌉ − 1 clipped to [0, 2^k − 1]."""
        i = np.ceil((np.asarray(u, dtype=float) + self.reach) / self.width) - 1
        return np.clip(i, 0, self.side - 1).astype(np.int64)

    def cell_of(self, p: np.ndarray) -> np.ndarray | int:
        """Cell index (= code) of point(s) p (..., 2); a point must be finite and reachable."""
        from r2opt import check_point

        p = check_point(self.arm, p)
        ix = self.axis_index(p[..., 0])
        iy = self.axis_index(p[..., 1])
        c = ix * self.side + iy
        return int(c) if np.ndim(c) == 0 else c

    def cells_of_unchecked(self, p: np.ndarray) -> np.ndarray:
        """Cell indices of points p (..., 2) without the reachability check (build-time sampling)."""
        p = np.asarray(p, dtype=float)
        return self.axis_index(p[..., 0]) * self.side + self.axis_index(p[..., 1])

    def _check_cell(self, cell: int) -> int:
        if isinstance(cell, bool) or not isinstance(cell, (int, np.integer)):
            raise ValueError(f"a cell is an integer index, got {cell!r}")
        cell = int(cell)
        if not 0 <= cell < self.n_cells:
            raise ValueError(f"cell {cell} is outside the {self.n_cells}-cell grid")
        return cell

    def code(self, cell: int) -> str:
        """The paper's code of a cell: x index bits then y index bits, e.g. ``"0100"``."""
        cell = self._check_cell(cell)
        return format(cell, f"0{2 * self.k}b")

    def cell_from_code(self, code: str) -> int:
        """Inverse of :meth:`code`."""
        if not isinstance(code, str) or len(code) != 2 * self.k or set(code) - {"0", "1"}:
            raise ValueError(f"a cell code of the {self.n_cells}-cell grid is {2 * self.k} binary digits, got {code!r}")
        return int(code, 2)

    def is_reachable(self, cell: int) -> bool:
        return bool(self._reachable[self._check_cell(cell)])

    def bounds(self, cell: int) -> tuple[float, float, float, float]:
        """(x_lo, x_hi, y_lo, y_hi) of a cell."""
        cell = self._check_cell(cell)
        ix, iy = divmod(cell, self.side)
        w, r = self.width, self.reach
        return (-r + ix * w, -r + (ix + 1) * w, -r + iy * w, -r + (iy + 1) * w)

    def representative(self, cell: int) -> np.ndarray:
        """The representative point (2,) of a reachable cell (module docstring)."""
        cell = self._check_cell(cell)
        if not self._reachable[cell]:
            raise ValueError(f"cell {cell} ({self.code(cell)}) does not meet the reachable workspace")
        return self._reps[cell].copy()

    def config(self, cell: int, branch: int = 1) -> np.ndarray:
        """Joint configuration (2,) of the representative point on elbow branch ±1."""
        if branch not in (1, -1):
            raise ValueError(f"branch must be +1 or -1, got {branch!r}")
        self.representative(cell)  # validates
        return self._cfg[cell, 0 if branch == 1 else 1].copy()

    @property
    def representatives(self) -> np.ndarray:
        """(n_C, 2) representative points, NaN for unreachable cells."""
        return self._reps

    @property
    def configs(self) -> np.ndarray:
        """(n_C, 2, 2) configurations [cell, branch index (0: q2 ≥ 0, 1: q2 ≤ 0), joint], NaN off-reach."""
        return self._cfg

    def configs_on(self, branch: int) -> np.ndarray:
        """(n_C, 2) configurations of the representative points on elbow branch ±1 (a view), NaN off-reach."""
        if branch not in (1, -1):
            raise ValueError(f"branch must be +1 or -1, got {branch!r}")
        return self._cfg[:, 0 if branch == 1 else 1]

    # ------------------------------------------------------------------ geometry
    def _representative(self, cell: int) -> np.ndarray | None:
        x0, x1, y0, y1 = self.bounds(cell)
        r_out, r_in = self.arm.reach, self.arm.inner_reach
        c = np.array([(x0 + x1) / 2, (y0 + y1) / 2])
        inset = _INSET * self.width
        lo = np.array([x0, y0])
        hi = np.array([x1, y1])
        # the cell is ]lo, hi]; the outer edge −R is closed
        lo_in = np.where(lo <= -self.reach, lo, lo + inset)

        def in_annulus(p: np.ndarray) -> bool:
            r = math.hypot(p[0], p[1])
            return r_in <= r <= r_out

        if in_annulus(c):
            return c
        rc = math.hypot(c[0], c[1])
        cands: list[np.ndarray] = []
        if rc > r_out:
            # projection onto square ∩ disc: on the arc if the radial projection lies in the square,
            # otherwise on an edge (the nearest point of the edge's part inside the disc)
            p = c * (r_out / rc)
            if np.all(p >= lo_in) and np.all(p <= hi):
                cands.append(p)
            for axis in (0, 1):
                for val in (lo_in[axis], hi[axis]):
                    other = 1 - axis
                    half2 = r_out * r_out - val * val
                    if half2 < 0:
                        continue
                    h = math.sqrt(half2)
                    a, b = max(lo_in[other], -h), min(hi[other], h)
                    if a > b:
                        continue
                    p = np.empty(2)
                    p[axis] = val
                    p[other] = min(max(c[other], a), b)
                    cands.append(p)
        else:
            # centre inside the inner hole (l1 != l2): nearest reachable point by a fine search
            s = np.linspace(0.0, 1.0, 201)
            gx, gy = np.meshgrid(lo_in[0] + s * (hi[0] - lo_in[0]), lo_in[1] + s * (hi[1] - lo_in[1]))
            pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
            r = np.hypot(pts[:, 0], pts[:, 1])
            pts = pts[(r >= r_in) & (r <= r_out)]
            if len(pts):
                p = c + (pts - c)[np.argmin(np.hypot(*(pts - c).T))]
                rp = math.hypot(p[0], p[1])
                p = p * (max(rp, r_in) / rp) if rp > 0 else p
                cands.append(p)
        cands = [p for p in cands if in_annulus(p) or math.hypot(p[0], p[1]) <= r_out * (1 + 1e-12)]
        if not cands:
            return None
        best = min(cands, key=lambda p: math.hypot(p[0] - c[0], p[1] - c[1]))
        if math.hypot(best[0], best[1]) > r_out:
            best = best * (r_out / math.hypot(best[0], best[1]))
        return best
