"""The real-time planner: queries by points, configurations or cells, answered by compiled code.

Three methods answer a query (``method=``):

* ``"adapted"`` (the default) — the motion between the requested points themselves: the stored
  answers of the pairs of cells around the points' cells, each adapted to the exact end
  configurations and screened, the best timed to meet the limits (:mod:`store.adapt`, compiled, no
  solver). It starts and ends at rest exactly at the requested configurations.
* ``"smoothed"`` — the tree reconstruction of section 7 made smooth: the visited cells'
  configurations resampled at K knots and timed (:mod:`store.reconstruct`); it runs between the
  cells' representative points.
* ``"paper"`` — the paper's own reconstruction: each visited cell's configuration held for its
  sample count (impulsive where it jumps between cells); between representative points too.

The tree methods hand the two points to :func:`store.walk.query_points`, which checks them, snaps
them to their cells and walks the trees. Everything else an :class:`Answer` offers (the
continuous trajectory, the visited cells, what the store knows of the pair, the offsets) is
computed on first access. :meth:`Planner.refine` polishes an adapted answer for callers that can
wait milliseconds.

A planner reads its store through :class:`PlannerStore` (what :class:`store.Store` offers), so this
module does not import the store's: :mod:`store.store` imports this one (``Store.planner``).
"""

from __future__ import annotations

import logging
import math
import numbers
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from scipy.interpolate import PPoly

from ga import GASettings
from ga.polish import get_polisher
from r2opt import DEFAULT_DENSE_DT, Trajectory, as_pair, as_point, check_point, dense_figures_fast, forward
from r2opt.kernel_params import arm_params
from r2opt.sampling import SAMPLE_FIELDS, sample_into, sample_one
from r2opt.trajectory import MAX_SAMPLES

from . import adapt as AD
from . import bang_bang as BB
from . import walk as W
from .grid import Grid
from .reconstruct import smooth_curve

logger = logging.getLogger(__name__)

__all__ = [
    "Planner", "PlannerStore", "Answer", "AnswerSettings", "Refinement", "METHODS", "WalkError", "MissingKeyError",
    "CycleError", "StepLimitError", "PairNotStoredError",
]  # fmt: skip

#: the methods of :meth:`Planner.query`, the default first
METHODS = ("adapted", "smoothed", "paper")
#: ``Answer.method`` of a refined answer
REFINED = "refined"
_ADAPTATION = {"adapted": "end offsets blended by each joint's travel", REFINED: "polished"}
_CURVES = {AD.CURVE_SPLINE: "spline", AD.CURVE_HERMITE: "hermite", BB.CURVE_BANG_BANG: "bang-bang"}


@dataclass(frozen=True)
class AnswerSettings:
    """How an adapted answer is seeded and timed (:mod:`store.adapt`, steps 1 and 3).

    Parameters
    ----------
    points : int
        Instants checked per knot interval (both ends included), 16 by default.
    margin : float
        μ: the torque limits aimed at are τ_max (1 − μ). With ``points`` = 16 the default 0.004
        covers what the 1 ms dense check finds between the checked instants (``r2opt study bench
        --components answers`` measures it; every answer of that benchmark is checked densely).
    segments : int
        Under minimum time, the grid segments per knot interval of the time-optimal timing along the
        path (:mod:`store.path_timing`; four times as many in the first and last interval); 0 keeps
        the uniform timing. The finer the grid, the closer the timing to the path's optimum and the
        slower the query (``r2opt study bench --components answers``).
    path_margin : float
        μ_p of the timing along the path: it aims 2 μ_p inside the limits and its certificate, which
        checks the timed motion at least once a millisecond, asks τ_max (1 − μ_p) (0: ``margin``).
    path_step : float
        The checked instants of a knot interval are at most this far apart along the path [rad, joint
        space]: a long or slow interval gets more than ``points`` of them (0: ``points`` only).
    neighbours : int
        r: the stored pairs that seed candidates are those of the (2r + 1) × (2r + 1) blocks of cells
        around the start's and the goal's cells (:mod:`store.adapt`, step 1; 81 pairs at the default
        r = 1); each candidate is adapted and screened by its uniform timing, and the best are timed
        in full. 0 adapts the points' own pair only (the fastest query, further from the optimum).
    timed : int
        Under minimum time, the best screened candidates timed along their paths; the fastest is the
        answer (under minimum energy the best screened one is timed).
    shortlist : int
        Under minimum time (``segments`` > 0), the candidates of the best uniform screen that are screened
        again by their timing along the path on a coarse grid (2 segments per knot interval), which ranks
        them closer to their full timing; the best ``timed`` of that ranking are timed in full. At most
        ``timed``: the uniform screen alone chooses.
    mirror : bool
        Elbow-down ends (both on the branch q2 ≤ 0) are answered as the mirror image (x → −x) of the elbow-up
        answer between the mirrored points, where that image keeps q1 inside ]−π, π] (the mirrored ends' q1 on one
        side of 0 and that answer's path not crossing it): the arm's dynamics are symmetric under the mirror,
        τ → −τ, so T, E_a and feasibility carry over. Otherwise, and with ``mirror`` False, the elbow-up answers
        are adapted to the elbow-down ends directly (the elbow flips on the way: usually slower; a planner's
        ``elbow_down`` store answers such queries instead). On an elbow-down store the branches are exchanged.
    """

    points: int = 16
    margin: float = 0.004
    segments: int = 24
    path_margin: float = 0.002
    path_step: float = 0.05
    neighbours: int = AD.NEIGHBOURS
    timed: int = 1
    shortlist: int = 16
    mirror: bool = True

    def __post_init__(self) -> None:
        for name in ("points", "segments", "neighbours", "timed", "shortlist"):  # numpy's integers as Python's
            v = getattr(self, name)
            if isinstance(v, np.integer):
                object.__setattr__(self, name, int(v))
        if isinstance(self.points, bool) or not (isinstance(self.points, int) and 1 <= self.points <= 10_000):
            raise ValueError(f"AnswerSettings.points must be an integer in [1, 10000], got {self.points!r}")
        if not (isinstance(self.margin, (int, float)) and 0.0 <= self.margin < 0.5):
            raise ValueError(f"AnswerSettings.margin must be a number in [0, 0.5), got {self.margin!r}")
        if isinstance(self.segments, bool) or not (isinstance(self.segments, int) and 0 <= self.segments <= 1000):
            raise ValueError(f"AnswerSettings.segments must be an integer in [0, 1000], got {self.segments!r}")
        if not (isinstance(self.path_margin, (int, float)) and 0.0 <= self.path_margin < 0.5):
            raise ValueError(f"AnswerSettings.path_margin must be a number in [0, 0.5), got {self.path_margin!r}")
        if not (isinstance(self.path_step, (int, float)) and np.isfinite(self.path_step) and self.path_step >= 0):
            raise ValueError(f"AnswerSettings.path_step must be a number >= 0, got {self.path_step!r}")
        if isinstance(self.neighbours, bool) or not (isinstance(self.neighbours, int) and 0 <= self.neighbours <= 3):
            raise ValueError(f"AnswerSettings.neighbours must be an integer in [0, 3], got {self.neighbours!r}")
        if isinstance(self.timed, bool) or not (isinstance(self.timed, int) and 1 <= self.timed <= 16):
            raise ValueError(f"AnswerSettings.timed must be an integer in [1, 16], got {self.timed!r}")
        if isinstance(self.shortlist, bool) or not (isinstance(self.shortlist, int) and 0 <= self.shortlist <= 1000):
            raise ValueError(f"AnswerSettings.shortlist must be an integer in [0, 1000], got {self.shortlist!r}")
        if not isinstance(self.mirror, bool):
            raise ValueError(f"AnswerSettings.mirror must be True or False, got {self.mirror!r}")


@dataclass(frozen=True)
class Refinement:
    """What :meth:`Planner.refine` did.

    Attributes
    ----------
    status : str
        The polisher's return status ("Solve_Succeeded", "Maximum_Iterations_Exceeded", ...).
    improved : bool
        The refined motion replaced the answer it started from (feasible, and shorter under minimum
        time or lower dense E_a under minimum energy); otherwise the refined answer is that answer.
    objective_before, objective_after : float
        T [s] or dense E_a [J] of the answer before and of the one returned.
    time : float
        Wall time of the refinement [s] (polish, timing, the shooting where asked, and the dense checks).
    shooting : str or None
        The bang-bang search's status (:data:`store.bang_bang.STATUS`, "Not_Moving" for an answer that holds
        the arm) where ``refine(..., shooting=True)`` asked for it, else None.
    source : str
        Which motion the refined answer is: "answer" (not improved), "polish" or "shooting".
    """

    status: str
    improved: bool
    objective_before: float
    objective_after: float
    time: float
    shooting: str | None = None
    source: str = "answer"


class PlannerStore(Protocol):
    """What a :class:`Planner` reads of its store (a :class:`store.Store` has all of it)."""

    grid: Grid
    table: dict
    criterion: str

    @property
    def goals(self) -> frozenset | None:
        """The goal cells of a sub-store, None for all."""
        ...

    @property
    def branches(self) -> tuple[int, int]:
        """The elbow branches (±1) of the start's and the goal's representative configurations its pairs join
        (optional: a store without it is elbow-up)."""
        ...

    def packed(self) -> tuple[np.ndarray, np.ndarray]:
        """The two flat arrays of :mod:`store.walk`."""
        ...

    def stored(self, row: int) -> dict:
        """The stored figures of the pair in table row ``row``."""
        ...


class WalkError(ValueError):
    """The trees do not lead from the start cell to the goal cell."""


class MissingKeyError(WalkError):
    """A tree on the way has no leaf for the query's key."""


class CycleError(WalkError):
    """The walk came back to a cell it had visited."""


class StepLimitError(WalkError):
    """The walk took more steps than there are cells."""


_OH = len(AD.HEADER)


class PairNotStoredError(ValueError):
    """The store holds no answer for this pair of cells (for example a goal outside a sub-store)."""


class Answer:
    """One query's answer.

    Attributes
    ----------
    method : str
        "adapted", "refined" (:meth:`Planner.refine`), "smoothed" or "paper" (:data:`METHODS`).
    t : ndarray (k,)
        Times [s]: the knots of the motion (adapted, refined, smoothed), or the N sample instants
        j δ of the paper's reconstruction.
    q : ndarray (k, 2)
        Configurations at ``t``; an adapted answer's first and last rows are the requested start
        and goal configurations exactly.
    """

    __slots__ = ("t", "q", "method", "_planner", "_row", "_points", "_cells", "_cache", "_out", "_ends", "_refinement")

    def __init__(self, method: str, planner: Planner, row: int, points, cells, out: np.ndarray, ends=None) -> None:
        self.method = method
        self._planner = planner
        self._row = row
        self._points = points
        self._cells = cells
        self._cache = None
        self._ends = ends
        self._refinement = None
        if method in ("adapted", REFINED):
            K = planner._K
            self._out = out
            self.t = out[_OH : _OH + K]
            self.q = out[_OH + K : _OH + 3 * K].reshape(K, 2)
        else:
            self._out = None
            self.t = out[:, 0]
            self.q = out[:, 1:]

    def __repr__(self) -> str:
        s, g = self.pair
        return f"Answer({self.method}, cells {s}->{g}, {len(self.t)} points, T={self.duration:.3f} s)"

    @property
    def duration(self) -> float:
        """T of the motion [s]."""
        return float(self.t[-1])

    @property
    def pair(self) -> tuple[int, int]:
        """(start cell, goal cell) of the query."""
        if self._cells is None:
            grid = self._planner.store.grid
            self._cells = tuple(int(grid.cell_of(p)) for p in self._tips())
        return self._cells

    def _tips(self) -> tuple[np.ndarray, np.ndarray]:
        if self._points is not None:
            return np.asarray(self._points[0], float), np.asarray(self._points[1], float)
        arm = self._planner.store.grid.arm
        return forward(arm, self.q[0]), forward(arm, self.q[-1])

    def _lazy(self) -> dict:
        if self._cache is None:
            self._cache = {}
        return self._cache

    @property
    def how(self) -> dict:
        """How the answer is made.

        Adapted and refined answers: ``seed`` (the stored pair of cells adapted), ``adaptation``,
        ``curve`` ("spline" or "hermite", :mod:`store.adapt`), ``time_scale`` (T over the seed
        string's own duration at its stored Δt), ``timing``, ``candidates`` (the stored pairs screened,
        :class:`AnswerSettings`; 1 for a refined answer), ``mirrored`` (the mirror image of the answer
        between the mirrored points, :attr:`AnswerSettings.mirror`), ``reversed`` (a mixed store's answer from the
        goal to the start run backwards), ``store_branches`` (:attr:`store.Store.branches` of the store whose
        motions made it: (−1, −1) for a planner's ``elbow_down`` store, (1, −1) for its ``mixed`` one) and, for a
        refined answer, its :class:`Refinement`. Tree answers: the pair walked, the reconstruction and
        ``store_branches``.
        """
        branches = self._planner._branches
        if self._out is None:
            return {"method": self.method, "seed": self.pair, "reconstruction": self.method, "store_branches": branches}
        h = dict(zip(AD.HEADER, self._out[: len(AD.HEADER)].tolist()))
        out = {
            "method": self.method,
            "seed": (int(h["seed_start"]), int(h["seed_goal"])) if h["seed_start"] >= 0 else None,
            "adaptation": _ADAPTATION[self.method] if int(h["curve"]) != BB.CURVE_BANG_BANG else "shooting",
            "curve": _CURVES[int(h["curve"])],
            "time_scale": float(h["k"]),
            "timing": (
                "bang-bang torques"
                if int(h["curve"]) == BB.CURVE_BANG_BANG
                else "time-optimal along the path"
                if h["path_timed"]
                else "uniform"
            ),
            "candidates": int(h["candidates"]),
            "mirrored": bool(h["mirrored"]),
            "reversed": bool(h["reversed"]),
            "store_branches": branches,
        }
        if self._refinement is not None:
            out["refinement"] = self._refinement
        return out

    @property
    def refinement(self) -> Refinement | None:
        """What :meth:`Planner.refine` did (None for an answer that was not refined)."""
        return self._refinement

    @property
    def trajectory(self) -> Trajectory:
        """The continuous motion.

        Adapted and refined: the answer's own piecewise polynomial (its coefficient table: cubic, or of
        degree 6 where timed along its path). Paper: the
        clamped cubic spline through the samples (r2opt's rule for samples). Smoothed:
        :func:`store.reconstruct.smooth_curve` (that spline, or a shape-preserving Hermite curve
        where the spline would leave the joint range).
        """
        c = self._lazy()
        if "trajectory" not in c:
            s, g = self.pair
            label = f"store {self.method} {s}->{g}"
            if self._out is not None:
                if self.duration <= 0.0:
                    c["trajectory"] = Trajectory.hold(self.q[0], 0.0, label)
                else:
                    c["trajectory"] = Trajectory(PPoly(self._coefficients().copy(), self._breaks().copy()), label)
            elif self.method == "smoothed":
                c["trajectory"] = smooth_curve(self.t, self.q, label=label)
            else:
                c["trajectory"] = Trajectory.from_samples(self.t, self.q, label=label)
        return c["trajectory"]

    def _breaks(self) -> np.ndarray:
        K = len(self.t)
        n = int(self._out[6])
        return self._out[_OH + 3 * K : _OH + 3 * K + n + 1]

    def _coefficients(self) -> np.ndarray:
        K = len(self.t)
        n, order = int(self._out[6]), int(self._out[7])
        o = _OH + 3 * K + n + 1
        return self._out[o : o + order * n * 2].reshape(order, n, 2)

    def _poly(self) -> tuple[np.ndarray, np.ndarray]:
        c = self._lazy()
        if "poly" not in c:
            if self._out is not None and self.duration > 0.0:
                c["poly"] = (self._breaks(), self._coefficients())
            else:
                poly = self.trajectory.poly
                c["poly"] = (np.ascontiguousarray(poly.x, float), np.ascontiguousarray(poly.c, float))
        return c["poly"]

    def sample(self, t):
        """The motion at control instants, compiled: rows of :data:`r2opt.sampling.SAMPLE_FIELDS`.

        ``t`` a number: one tuple (t, q1, q2, q̇1, q̇2, q̈1, q̈2, τ1, τ2), τ the feed-forward torque of
        eq. (9). ``t`` an array (N,): an array (N, 9). An instant outside [0, T] gets the state of the nearer end
        (the arm at rest there); its row's t is the instant asked.
        """
        x, c = self._poly()
        prm = self._planner._A
        if type(t) is float and math.isfinite(t):  # the control loop's call
            return sample_one(x, c, prm, t)
        if _real(t) or (isinstance(t, np.ndarray) and t.ndim == 0 and t.dtype.kind in "iuf"):
            tf = float(t)
            if not math.isfinite(tf):
                raise ValueError(f"sample takes a finite instant [s], got {t!r}")
            return sample_one(x, c, prm, tf)
        if isinstance(t, (str, bytes)) or _boolean(t):
            raise ValueError(f"sample takes an instant [s] or an array (N,) of them, got {t!r}")
        ts = np.ascontiguousarray(t, dtype=float)
        if ts.ndim != 1:
            raise ValueError(f"sample takes one instant or an array (N,) of them, got shape {ts.shape}")
        if not np.isfinite(ts).all():
            raise ValueError("sample takes finite instants [s]: the array holds NaN or inf")
        out = np.empty((ts.shape[0], len(SAMPLE_FIELDS)))
        sample_into(x, c, prm, ts, out)
        return out

    def export(self, period: float = DEFAULT_DENSE_DT) -> np.ndarray:
        """The motion sampled every ``period`` seconds from 0, the end T included: an array (N, 9) of
        :data:`r2opt.sampling.SAMPLE_FIELDS` (what a controller plays back)."""
        if not (_real(period) and math.isfinite(period) and period > 0):
            raise ValueError(f"the export period must be a positive number [s], got {period!r}")
        period = float(period)
        T = self.duration
        if T / period > MAX_SAMPLES:
            raise ValueError(
                f"a {T:.4g} s answer exported every {period:g} s would take {T / period:.3g} samples, more than "
                f"{MAX_SAMPLES:,}: choose a longer period"
            )
        n = int(np.floor(T / period + 1e-9))
        ts = np.arange(n + 1) * float(period)
        if ts[-1] < T:
            ts = np.append(ts, T)
        return self.sample(ts)

    def _walk(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        c = self._lazy()
        if "walk" not in c:
            c["walk"] = self._planner.walk(*self.pair)
        return c["walk"]

    @property
    def cells(self) -> np.ndarray:
        """The visited cells of the pair's tree walk, start to goal."""
        return self._walk()[0]

    @property
    def counts(self) -> np.ndarray:
        """The sample counts of the visited cells."""
        return self._walk()[1]

    @property
    def branches(self) -> np.ndarray:
        """The elbow branch (±1) of each visited cell's configuration."""
        return self._walk()[2]

    @property
    def turns(self) -> np.ndarray:
        """The 2π turns of q1 of each visited cell's configuration (:mod:`store.paths`)."""
        return self._walk()[3]

    @property
    def stored(self) -> dict:
        """What the store knows of the pair answered (an adapted answer's seed pair): its stored
        answer's figures and time-scaling factors."""
        return self._planner.store.stored(self._row)

    @property
    def offset(self) -> tuple[float, float]:
        """Distances [m] between the requested start/goal points and where the answer starts and ends:
        0 for adapted and refined answers, the cells' representative points for the tree answers."""
        if self._out is not None or (self._points is None and self._ends is None):
            return (0.0, 0.0)
        grid = self._planner.store.grid
        s, g = self.pair
        a, b = self._tips()
        return (
            float(np.hypot(*(a - grid.representative(s)))),
            float(np.hypot(*(b - grid.representative(g)))),
        )


def _method(method: str) -> str:
    if method not in METHODS:
        raise ValueError(f"method must be one of {', '.join(repr(m) for m in METHODS)}, got {method!r}")
    return method


def _branch_pair(branch) -> tuple[int, int]:
    """(b0, b1) of ``branch``: +1 or −1 (a number equal to one of them, numpy's included, not a bool), or a pair of
    them; nothing else (1.9 is not rounded)."""

    def one(v) -> bool:  # an integer or a float equal to ±1 (np.sign of a q2, say), not a bool
        return _real(v) and v in (1, -1)

    b = (branch, branch) if one(branch) else branch
    if isinstance(b, (tuple, list, np.ndarray)) and len(b) == 2 and one(b[0]) and one(b[1]):
        return int(b[0]), int(b[1])
    raise ValueError(f"branch must be +1 (q2 >= 0), -1 (q2 <= 0) or a pair of them, got {branch!r}")


def _cell_index(c, what: str) -> int:
    """A cell index given as an integer, or a number equal to one (numpy's and 0-d arrays included; 1.7 is not)."""
    if isinstance(c, np.ndarray) and c.ndim == 0:
        c = c.item()
    if _real(c) and math.isfinite(c) and float(c).is_integer():
        return int(c)
    raise ValueError(f"{what} cell must be an integer index, got {c!r}")


def _configuration(q, what: str) -> tuple[float, float]:
    q1, q2 = as_pair(q, what, "two angles (q1, q2)")
    if not (np.isfinite(q1) and np.isfinite(q2)):
        raise ValueError(f"{what} ({q1}, {q2}) is not finite (NaN or inf)")
    if not (-np.pi <= q1 <= np.pi and -np.pi <= q2 <= np.pi):  # −π too: an answer's own state may sit there
        raise ValueError(f"{what} ({q1:.6g}, {q2:.6g}) lies outside the joint range [-pi, pi]")
    return q1, q2


class Planner:
    """Answers queries from a :class:`store.Store` in microseconds (section 7).

    Build one with :meth:`store.Store.planner`.

    Parameters
    ----------
    store : Store (any :class:`PlannerStore`)
    layout : "flat" | "trie"
        How the tree methods walk: ``"trie"`` walks the trees at every query (the paper's six
        steps, :mod:`store.walk`); ``"flat"`` (default) walks every stored pair once when the
        planner is made and keeps the walks' output as per-pair flat answers, so a query reads one
        contiguous run of memory. Both give identical answers (tested).
    answer : AnswerSettings
        How adapted answers are seeded and timed.
    elbow_down : Store or None
        An elbow-down store (``BuildSettings.branch`` = −1) of the same grid, arm and criterion beside the
        elbow-up ``store``: queries with both ends elbow-down go to it (a planner over it, with the same layout
        and settings). Without it such queries are answered from ``store`` (by the mirror where it applies,
        :attr:`AnswerSettings.mirror`; otherwise the elbow flips on the way).
    mixed : Store or None
        A mixed store (``BuildSettings.branch`` = (1, −1)) likewise: it answers the queries from an elbow-up start
        to an elbow-down goal, and those from an elbow-down start to an elbow-up goal as its answer from the goal
        to the start run backwards in time (:func:`store.adapt.reverse`; ``how["reversed"]``). Without it they
        are answered from ``store``.

    A planner over an elbow-down or a mixed store alone answers on that store's branches by default (the
    mixed one's (−1, 1) queries reversed as above).
    """

    def __init__(
        self,
        store: PlannerStore,
        layout: str = "flat",
        answer: AnswerSettings = AnswerSettings(),
        elbow_down: PlannerStore | None = None,
        mixed: PlannerStore | None = None,
    ) -> None:
        if layout not in ("flat", "trie"):
            raise ValueError(f"layout must be 'flat' or 'trie', got {layout!r}")
        if not isinstance(answer, AnswerSettings):
            raise ValueError(f"answer must be a store.AnswerSettings, got {type(answer).__name__}")
        for other, want, name in ((elbow_down, (-1, -1), "elbow_down"), (mixed, (1, -1), "mixed")):
            if other is not None:
                _check_pair_of_stores(store, other, want, name)
        self._down = None if elbow_down is None else Planner(elbow_down, layout, answer)
        self._mixed = None if mixed is None else Planner(mixed, layout, answer)
        self.store = store
        self._branches = _store_branches(store)
        self.layout = layout
        self.answer = answer
        I, self._F = store.packed()
        if layout == "flat":
            I = W.with_flat_answers(I, store.table["start"], store.table["goal"])
        self._I = I
        strings = np.array(store.table["x"], dtype=float)
        strings[:, 0] *= store.table["answer_scale"]
        self._speed = store.criterion == "time"
        self._A = AD.answer_table(
            # Δt of a cell's pair with itself under minimum energy: the GA's upper bound, the arm's dt_max
            arm_params(store.grid.arm),
            strings,
            store.grid.arm.dt_max,
            float(answer.path_step),
            float(answer.path_margin),
            self._branches,
        )
        self._timing = (self._speed, answer.points, float(answer.margin), answer.segments)
        self._args = (*self._timing, answer.neighbours, answer.timed, answer.shortlist)
        self._K = AD.knot_count(self._A)
        # a goal-restricted store is watched until it warns once of a goal cell whose candidates it lacks
        self._watch_goals = store.goals is not None
        self._thin_goals: frozenset[int] | None = None  # computed on the first adapted query
        # and until it warns once of an elbow-down goal whose mirrored goal cell's candidates it lacks
        self._watch_mirror = store.goals is not None and answer.mirror

    def __repr__(self) -> str:
        return f"Planner({self.store!r}, layout={self.layout!r})"

    # ------------------------------------------------------------------ queries
    def query(self, start, goal, method: str = "adapted", branch=None) -> Answer:
        """Answer a query between two points (x, y) [m].

        ``method`` (:data:`METHODS`): "adapted" (default) runs between the points themselves, at rest
        at both, on elbow branch ``branch`` (+1: q2 ≥ 0, −1, or a pair for start and goal; None: the
        store's, +1 for an elbow-up store); "smoothed" and "paper" are the tree reconstructions between the
        points' cells' representative points, on the store's branches (also (−1, −1) and (1, −1) where the
        planner has an ``elbow_down`` and a ``mixed`` store). A point that is NaN, inf or out of reach is a
        ``ValueError``; a pair the store does not hold is a :class:`PairNotStoredError`; broken trees raise a
        :class:`WalkError`.
        """
        x0, y0 = as_point(start, "start point")
        x1, y1 = as_point(goal, "goal point")
        if branch is None:  # the store's own branches: no other store, nothing to check (the real-time call)
            b0, b1 = self._branches
        else:
            b0, b1 = (branch, branch) if type(branch) is int and (branch == 1 or branch == -1) else _branch_pair(branch)
            other = self._other(b0, b1)
            if other is not None:
                return other.query(start, goal, method, (b0, b1))
        if method == "adapted":
            if b0 == -1 and b1 == 1 and self._branches == (1, -1):
                return self._reversed(lambda: self.query(goal, start, method, (1, -1)), (start, goal), None)
            status, row, out = AD.adapt_points(
                self._I, self._F, self._A, x0, y0, x1, y1, b0, b1, *self._args, self.answer.mirror
            )
            if status:
                self._raise(status, row, points=(start, goal))
            if self._watch_goals:
                self._check_goal(int(W._cell_of(self._F, self.store.grid.side, x1, y1)))
            if self._watch_mirror and (-b0, -b1) == self._branches:
                self._check_mirrored_goal(x1, y1)
            return Answer("adapted", self, row, (start, goal), None, out)
        smooth = _method(method) == "smoothed"
        if branch is not None and (b0, b1) != self._branches:
            raise ValueError(
                f"the tree methods answer on the store's elbow branches {self._branches}, not {(b0, b1)}"
                + (
                    "; give the planner an elbow_down store for (-1, -1) or a mixed one for (1, -1)"
                    if self._branches == (1, 1)
                    else ""
                )
            )
        status, row, out = W.query_points(self._I, self._F, x0, y0, x1, y1, smooth)
        if status:
            self._raise(status, row, points=(start, goal))
        return Answer(method, self, row, (start, goal), None, out)

    def query_configurations(self, q_start, q_goal, method: str = "adapted") -> Answer:
        """Answer a query between two joint configurations (q1, q2) [rad], each in [−π, π] (−π too: an answer's
        knot may reach that end of the joint's travel), on either elbow branch: the answer starts and ends at
        them exactly, so answers chain. Their cells are those of their tips; their branches are the signs of
        their q2, a straight end (q2 = 0, on both branches) taking the other end's (both straight: the store's),
        which decides the store of a planner holding elbow-down and mixed ones; the tree methods answer between
        those cells' representative points on those branches (``ValueError`` where no store holds them)."""
        qa = _configuration(q_start, "start configuration")
        qb = _configuration(q_goal, "goal configuration")
        branches = _branches_of(qa[1], qb[1], self._branches)
        other = self._other(*branches)
        if other is not None:
            return other.query_configurations(q_start, q_goal, method)
        if _method(method) == "adapted" and self._branches == (1, -1) and qa[1] < 0.0 < qb[1]:
            return self._reversed(lambda: self.query_configurations(qb, qa), None, (qa, qb))
        if _method(method) != "adapted":  # on the ends' branches, refused as query refuses them where no store has them
            arm = self.store.grid.arm
            return self.query(forward(arm, np.array(qa)), forward(arm, np.array(qb)), method, branches)
        status, row, out = AD.adapt_configurations(self._I, self._F, self._A, *qa, *qb, *self._args, self.answer.mirror)
        if status:
            self._raise(status, row, ends=(qa, qb))
        if self._watch_goals or self._watch_mirror:
            x1, y1 = forward(self.store.grid.arm, np.asarray(qb))
            if self._watch_goals:
                self._check_goal(int(W._cell_of(self._F, self.store.grid.side, x1, y1)))
            if self._watch_mirror and (-branches[0], -branches[1]) == self._branches:
                self._check_mirrored_goal(x1, y1)
        return Answer("adapted", self, row, None, None, out, ends=(qa, qb))

    def query_cells(self, c_start: int, c_goal: int, method: str = "smoothed") -> Answer:
        """Answer a query between two cells (indices, i.e. codes read in binary) by a tree method
        ("smoothed" by default, or "paper"); "adapted" answers between the cells' representative
        configurations."""
        s, g = _cell_index(c_start, "start"), _cell_index(c_goal, "goal")
        if method == "adapted":
            grid = self.store.grid
            for c, name in ((s, "start"), (g, "goal")):
                if not (0 <= c < grid.n_cells and grid.is_reachable(c)):
                    raise PairNotStoredError(f"{name} cell {c} is not a reachable cell of the {grid.n_cells}-cell grid")
            qa, qb = grid.config(s, self._branches[0]), grid.config(g, self._branches[1])
            status, row, out = AD.adapt_cells(self._I, self._F, self._A, s, g, *qa, *qb, *self._args)
            if status:
                self._raise(status, row, cells=(s, g))
            if self._watch_goals:
                self._check_goal(g)
            return Answer("adapted", self, row, None, (s, g), out)
        status, row, out = W.query_cells(self._I, self._F, s, g, _method(method) == "smoothed")
        if status:
            self._raise(status, row, cells=(s, g))
        return Answer(method, self, row, None, (s, g), out)

    def query_many(self, starts, goals, method: str = "adapted", branch=None) -> list[Answer]:
        """Answer K queries between points, ``starts`` and ``goals`` of shape (K, 2)."""
        starts = np.asarray(starts, dtype=float)
        goals = np.asarray(goals, dtype=float)
        if starts.ndim != 2 or starts.shape[1] != 2 or goals.shape != starts.shape:
            raise ValueError(
                f"query_many needs starts and goals of the same shape (K, 2), got {starts.shape}, {goals.shape}"
            )
        check_point(self.store.grid.arm, starts, "start point")
        check_point(self.store.grid.arm, goals, "goal point")
        _method(method)
        return [self.query(s, g, method, branch) for s, g in zip(starts.tolist(), goals.tolist())]

    def refine(self, answer: Answer, spec=None, polisher=None, shooting: bool = False) -> Answer:
        """A refined answer: the adapted string polished for its exact end configurations, then timed.

        The adapted answer's knot configurations with the knot step of their uniform timing (the fastest
        uniform time scale that meets the limits; a start about half as many polish iterations from the
        optimum as the timed answer's mean step) form a GA string between its own end configurations; the
        compiled barrier polisher (``polisher``: a :class:`ga.polish.PolisherBase`, by default
        :func:`ga.polish.get_polisher` for ``spec``; ``spec`` by default the default GA's fitness for the
        store's criterion, ``GASettings.default().spec(criterion)``, on a plain store too) polishes it, and the
        polished string is timed like an adapted answer (:func:`store.adapt.time_string`). Both motions are checked
        densely (1 ms); the refined one is kept when it is feasible and better (shorter under minimum
        time, lower dense E_a under minimum energy), or feasible where the answer was not. Never
        worse than ``answer``; the result's :attr:`Answer.refinement` holds the polisher's status. A mirrored
        answer (``how["mirrored"]``) is refined as the mirror image of its elbow-up twin refined.
        Milliseconds, not microseconds.

        ``shooting=True`` (minimum time only) adds a third candidate: the fastest motion whose torques switch
        between their limits (:mod:`store.bang_bang`), found by shooting from the torques of the better of the
        answer and its polished motion, its status in :attr:`Refinement.shooting`; about 2.6 polishes.
        """
        for other in (self._down, self._mixed):
            if other is not None and isinstance(answer, Answer) and answer._planner is other:
                return other.refine(answer, spec, polisher, shooting)
        if not isinstance(answer, Answer) or answer._out is None or answer._planner is not self:
            raise ValueError("refine takes an adapted answer of this planner (method 'adapted' or 'refined')")
        if not isinstance(shooting, (bool, np.bool_)):
            raise ValueError(f"shooting is True or False, got {shooting!r}")
        shooting = bool(shooting)
        if shooting and self.store.criterion != "time":
            raise ValueError("shooting refines minimum-time answers (bang-bang torques); this store's criterion is "
                             f"{self.store.criterion!r}")  # fmt: skip
        t0 = time.perf_counter()
        if answer._out[AD._MIRRORED]:
            mirrored = self._refine_mirrored(answer, spec, polisher, t0, shooting)
            if mirrored is not None:
                return mirrored
        arm = self.store.grid.arm
        crit = self.store.criterion
        if polisher is None:
            polisher = get_polisher(arm, spec if spec is not None else GASettings.default().spec(crit))
        K = len(answer.t)
        qa, qb = answer.q[0].copy(), answer.q[-1].copy()
        lo, hi = polisher.box
        x0 = np.concatenate([[answer.duration / (K - 1)], answer.q[1:-1].reshape(-1)])
        if answer._out[AD.HEADER.index("path_timed")] and answer.duration > 0.0:
            # start the polish from the knots' uniform timing, which meets the limits (the timed answer's mean step
            # does not): about half the iterations
            status, uniform = AD.time_string(self._A, x0, *qa, *qb, *self._timing[:3], 0)
            if status == W.OK and uniform[3] > 0.0:
                x0[0] = uniform[3] / (K - 1)
        x0 = np.clip(x0, lo, hi)
        res = polisher.polish(x0, qa, qb)
        status, out = AD.time_string(self._A, np.ascontiguousarray(res.x), *qa, *qb, *self._timing)
        before = self._objective(answer, crit)
        best, after, source = answer, before, "answer"

        def consider(name: str, out: np.ndarray) -> None:  # a candidate kept when feasible and better
            nonlocal best, after, source
            cand = Answer(REFINED, self, answer._row, answer._points, answer._cells, out, ends=answer._ends)
            obj = self._objective(cand, crit)
            if obj[0] and (not after[0] or obj[1] < after[1]):
                best, after, source = cand, obj, name

        if status == W.OK:
            consider("polish", out)
        shot = None
        if shooting:  # shot from the better motion so far: its torques start the search
            shot, bb = self._shoot(best)
            if bb is not None:
                consider("shooting", bb)
        improved = source != "answer"
        if not improved:
            out = answer._out.copy()
            out[AD.HEADER.index("candidates")] = 1.0  # a refined answer is made from one string
            best = Answer(REFINED, self, answer._row, answer._points, answer._cells, out, answer._ends)
        best._refinement = Refinement(res.status, improved, before[1], after[1], time.perf_counter() - t0, shot, source)
        return best

    def _shoot(self, answer: Answer) -> tuple[str, np.ndarray | None]:
        """(status, answer array) of the fastest bang-bang motion between the answer's ends (:func:`store.bang_bang.
        search` started from the answer's torques at :data:`store.bang_bang.SAMPLES` instants), or (status, None)."""
        T = answer.duration
        if T <= 0.0:
            return BB.STATUS[BB.NOT_MOVING], None
        S = answer.sample(np.linspace(0.0, T, BB.SAMPLES))
        qa, qb = answer.q[0].copy(), answer.q[-1].copy()
        margin = float(AD._path_margin(self._A, self._timing[2]))
        status, z, n1, s1, s2, _ = BB.search(self._A, qa, qb, S[:, 0], np.ascontiguousarray(S[:, 7:9]), margin,
                                             BB.STEP, BB.TOL)  # fmt: skip
        if z is None:
            return BB.STATUS[status], None
        return BB.STATUS[status], BB.answer_array(self._A, answer._out, self._K, qa, qb, z, n1, s1, s2, margin)

    def _reversed(self, ask, points, ends) -> Answer:
        """The answer from an elbow-down start to an elbow-up goal of a mixed store: ``ask()``, its answer from the goal
        to the start, run backwards in time (:func:`store.adapt.reverse`)."""
        try:
            back = ask()
        except PairNotStoredError as exc:
            raise PairNotStoredError(
                f"an elbow-down start and an elbow-up goal are answered by the mixed store's answer from the goal to "
                f"the start, run backwards: {exc}"
            ) from None
        return Answer("adapted", self, back._row, points, None, AD.reverse(back._out, self._K), ends=ends)

    def _other(self, b0: int, b1: int) -> Planner | None:
        """The planner of the elbow-down or the mixed store that answers branches (b0, b1), if this one holds it."""
        if b0 == b1:
            return self._down if b0 == -1 else None
        return self._mixed

    def _refine_mirrored(self, answer: Answer, spec, polisher, t0: float, shooting: bool = False) -> Answer | None:
        """A mirrored answer refined as the mirror image of its elbow-up twin refined (the polisher's joint box is not
        mirror-symmetric, the dynamics are), or None where the refined twin's path crosses q1 = 0."""
        K = len(answer.t)
        qa, qb = answer.q[0], answer.q[-1]
        ma, mb = ((AD._wrap(np.pi - q[0]), -float(q[1])) for q in (qa, qb))
        twin_out = answer._out.copy()
        if not AD._mirror(twin_out, K, *ma, *mb):
            return None
        twin_out[AD._MIRRORED] = 0.0
        twin = Answer(answer.method, self, answer._row, None, answer._cells, twin_out, ends=(ma, mb))
        refined = self.refine(twin, spec, polisher, shooting)
        out = refined._out.copy()
        if not AD._mirror(out, K, *qa, *qb):
            return None
        best = Answer(REFINED, self, answer._row, answer._points, answer._cells, out, ends=answer._ends)
        if int(out[AD.HEADER.index("curve")]) == BB.CURVE_BANG_BANG and not self._objective(best, "time")[0]:
            return None  # the knots' curve, which the mirror's range test reads, only samples a bang-bang motion
        r = refined.refinement
        best._refinement = Refinement(r.status, r.improved, r.objective_before, r.objective_after,
                                      time.perf_counter() - t0, r.shooting, r.source)  # fmt: skip
        return best

    def _check_goal(self, g: int) -> None:
        """Warn once when an adapted answer's goal cell ``g`` lacks stored candidates a full store holds."""
        if g in self._thin():
            self._watch_goals = False
            logger.warning(
                "goal cell %d: this store holds only some of the goal cells around it, so adapted answers to it "
                "screen fewer candidates than a full store's and can differ from them; build the sub-store for "
                "store.substore_goals(grid, goals, neighbours=%d)", g, self.answer.neighbours,
            )  # fmt: skip

    def _thin(self) -> frozenset[int]:
        """The goal cells of this goal-restricted store whose candidates it lacks (computed once; with none, the
        goal cells of its adapted answers go unwatched)."""
        if self._thin_goals is None:
            self._thin_goals = _thin_goals(self.store, self.answer.neighbours)
            self._watch_goals = bool(self._thin_goals)
        return self._thin_goals

    def _check_mirrored_goal(self, x1: float, y1: float) -> None:
        """Warn once when an elbow-down answer to the goal (x1, y1) may read a mirrored goal cell (that of (−x1, y1))
        whose candidates this goal-restricted store lacks."""
        gm = int(W._cell_of(self._F, self.store.grid.side, -x1, y1))
        if gm in self.store.goals and gm not in self._thin():
            return
        self._watch_mirror = False
        logger.warning(
            "goal (%g, %g): an answer on the other branch than the store's is the mirror image of the answer to "
            "(%g, %g), whose goal cell %d "
            "this store lacks or holds only some of the goal cells around; it can differ from a full store's "
            "answer: build the sub-store for store.substore_goals(grid, goals, neighbours=%d, elbow_down=True)",
            x1, y1, -x1, y1, gm, self.answer.neighbours,
        )  # fmt: skip

    def _objective(self, answer: Answer, criterion: str) -> tuple[bool, float]:
        """(dense-feasible, T or dense E_a) of an adapted answer: T its own duration (its trajectory lasts 1e-9 s
        where the answer is the arm held for zero time)."""
        f = dense_figures_fast(answer.trajectory, self.store.grid.arm)
        return f.feasible, (answer.duration if criterion == "time" else f.E_a)

    def walk(self, s: int, g: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(cells, counts, branches ±1, turns) visited from cell s to cell g, walking the trees."""
        status, info, cells, counts, bits = W.walk_cells(self._I, int(s), int(g))
        if status:
            self._raise(status, info, cells=(int(s), int(g)))
        return (
            cells.astype(np.int64),
            counts.astype(np.int64),
            np.where(bits & 1, -1, 1),
            ((bits >> 1) - 1).astype(np.int64),
        )

    # ------------------------------------------------------------------ errors
    def _raise(self, status: int, info: int, points=None, cells=None, ends=None) -> None:
        grid = self.store.grid
        if status == AD.ERR_GRAVITY:
            raise ValueError("gravity alone breaks a torque limit on the adapted path: no timing makes it feasible")
        if ends is not None:
            points = tuple(forward(grid.arm, np.array(q)) for q in ends)
        if status == W.ERR_START:
            check_point(grid.arm, np.asarray(points[0], dtype=float), "start point")
            raise ValueError(f"start point {points[0]!r} is not a valid point")
        if status == W.ERR_GOAL:
            check_point(grid.arm, np.asarray(points[1], dtype=float), "goal point")
            raise ValueError(f"goal point {points[1]!r} is not a valid point")
        if cells is None:
            cells = (grid.cell_of(np.asarray(points[0], float)), grid.cell_of(np.asarray(points[1], float)))
        s, g = cells
        what = f"pair [{s}:{g}]"
        if 0 <= s < grid.n_cells and 0 <= g < grid.n_cells:
            what = f"pair [{grid.code(s)}:{grid.code(g)}] (cells {s} -> {g})"
        if status == W.ERR_PAIR:
            for c, name in ((s, "start"), (g, "goal")):
                if not 0 <= c < grid.n_cells:
                    raise PairNotStoredError(f"{name} cell {c} is outside the {grid.n_cells}-cell grid")
                if not grid.is_reachable(c):
                    raise PairNotStoredError(f"{name} cell {c} ({grid.code(c)}) does not meet the reachable workspace")
            goals = self.store.goals
            if goals is not None and g not in goals:
                raise PairNotStoredError(
                    f"{what} is not in this store: it was built for goal cells {sorted(goals)} only"
                )
            raise PairNotStoredError(f"{what} is not in this store")
        if status == W.ERR_MISSING:
            raise MissingKeyError(f"walk of {what}: the tree of cell {info} has no leaf for its key")
        if status == W.ERR_CYCLE:
            raise CycleError(f"walk of {what}: cycle, cell {info} is visited twice")
        if status == W.ERR_STEPS:
            raise StepLimitError(f"walk of {what}: more steps than the {grid.n_cells} cells")
        raise WalkError(f"walk of {what}: unknown status {status}")  # pragma: no cover


def _real(v) -> bool:
    """A real number (numpy's included), not a bool."""
    return isinstance(v, numbers.Real) and not _boolean(v)


def _boolean(v) -> bool:
    return isinstance(v, (bool, np.bool_)) or (isinstance(v, np.ndarray) and v.dtype == bool)


def _store_branches(store: PlannerStore) -> tuple[int, int]:
    """A store's :attr:`PlannerStore.branches`; a store without the attribute is elbow-up."""
    return tuple(getattr(store, "branches", (1, 1)))


def _branches_of(q2a: float, q2b: float, default: tuple[int, int]) -> tuple[int, int]:
    """The branches (±1) of two configurations' q2: q2 > 0 is +1, q2 < 0 is −1; a straight end (q2 = 0) is on both
    and takes the other end's branch where that one is bent, ``default`` where both are straight."""
    a = 1 if q2a > 0.0 else (-1 if q2a < 0.0 else 0)
    b = 1 if q2b > 0.0 else (-1 if q2b < 0.0 else 0)
    if a == 0 and b == 0:
        return default
    return (a or b), (b or a)


def _check_pair_of_stores(up: PlannerStore, other: PlannerStore, want: tuple[int, int], name: str) -> None:
    """An elbow-up store and an elbow-down (``want`` (−1, −1)) or mixed ((1, −1)) one of the same grid, arm and
    criterion (``ValueError`` otherwise)."""
    kind = "an elbow-down one (BuildSettings.branch = -1)" if want == (-1, -1) else "a mixed one (branch = (1, -1))"
    if not all(hasattr(st, a) for st in (up, other) for a in ("grid", "table", "packed", "criterion")):
        raise ValueError(f"{name} must be a store (store.Store or a PlannerStore), got {type(other).__name__}")
    if _store_branches(up) != (1, 1) or _store_branches(other) != want:
        raise ValueError(
            f"{name} needs an elbow-up store and {kind}, got branches {_store_branches(up)} and {_store_branches(other)}"
        )
    if up.grid.n_cells != other.grid.n_cells or up.grid.arm != other.grid.arm:
        raise ValueError(
            f"the {name} store's grid or arm differ from the store's ({other.grid.n_cells} against "
            f"{up.grid.n_cells} cells; {other.grid.arm!r} against {up.grid.arm!r})"
        )
    if up.criterion != other.criterion:
        raise ValueError(f"the {name} store's criterion {other.criterion!r} differs from the store's {up.criterion!r}")


def _thin_goals(store: PlannerStore, r: int) -> frozenset[int]:
    """The goal cells of a goal-restricted ``store`` whose candidates' goal cells
    (:func:`store.adapt.candidate_goals`) are not all among its goals."""
    goals = {int(g) for g in store.goals}
    return frozenset(g for g in goals if not set(AD.candidate_goals(store.grid, g, r)) <= goals)
