r"""The planner's answer between the requested points: a stored motion adapted to them and timed, compiled.

A store holds, for every pair of cells (s, g), the answer of its optimiser between the cells'
representative configurations q̄_s and q̄_g: a string [Δt, q^1 … q^m] whose clamped cubic spline
through q^0 = q̄_s, q^1 … q^m, q^{m+1} = q̄_g at t_j = j Δt is the motion (the stored answer, Δt
already multiplied by the pair's ``answer_scale``). A query between a start configuration q_A
and a goal configuration q_B (the requested points' inverse kinematics, or configurations given
as such) is answered in three steps, with no solver and no full dense check:

1. **Seed.** The candidates are the stored pairs (s', g') with s' in the (2r + 1) × (2r + 1) block of
   cells around the start's cell and g' in the block around the goal's (r = ``neighbours``, 1 by
   default: up to 81 pairs), leaving out a cell whose representative configuration's q1 lies more
   than π from its end's (a cell crossed by the ±π line of q1: its stored motion ends on the other
   side of the joint range's end, and adapting it would swing q1 through 2π). Each candidate is
   adapted (step 2) and screened by its uniform timing (step 3 at μ = ``margin`` but at only
   :data:`_SCREEN` + 1 instants per knot interval, an estimate): its duration under minimum time, the
   trapezoid estimate of its E_a under minimum energy. Under minimum time the ``shortlist`` best of
   that screen are screened again by the duration of their timing along the path on a coarse grid
   (:func:`store.path_timing.path_duration`, :data:`_SCREEN_SEGMENTS` segments per knot interval),
   which ranks them far closer to their full timing than the uniform screen does. The best ``timed``
   candidates of the last ranking are timed in full and the fastest is the answer (under minimum
   energy, the best screened one): a motion
   stored for a neighbouring pair often adapts to the requested points better than the points' own
   pair's (on the compare study's queries the own pair is the best candidate about one time in
   seven). With r = 0 the seed is the points' own pair; an end whose q1 lies more than π from its
   cell's takes instead the cell of the 3 × 3 block around its own whose configuration lies
   nearest, and the other end keeps its cell. That rule also answers when no candidate passes
   the screen or none of the timed ones can be timed.
2. **Adapt.** The offsets d_A = q_A − q̄_s and d_B = q_B − q̄_g are blended along the string::

       Q_j,i = q^j_i + (1 − λ_j,i) d_A,i + λ_j,i d_B,i,   j = 0 … m + 1,

   λ_j,i = Σ_{l ≤ j} |q^l_i − q^{l−1}_i| / Σ_{l ≤ m+1} |q^l_i − q^{l−1}_i|, joint i's share of its own
   travel along the stored knots (q^0 = q̄_s, q^{m+1} = q̄_g; j / (m + 1) for a joint that does not
   move), so Q_0 = q_A and Q_{m+1} = q_B exactly (the ends are assigned, not computed); interior knots are
   kept inside [−π, π]. The motion is the clamped cubic spline through Q_j at t_j = j Δt. A pair
   of a cell with itself holds Δt = 0 and q^j = q̄_s: its adaptation is the straight joint line
   from q_A to q_B, at a nominal Δt (1 s under minimum time, the GA's upper bound under minimum
   energy) that the timing then sets. q_A = q_B is the arm held for zero time.
3. **Time.** Running the spline k times slower scales τ − G by 1/k² exactly (τ_k = G + (τ − G)/k²,
   :mod:`store.reconstruct`), so with u = 1/k² every checked instant gives a linear bound
   |G_i + (τ_i − G_i) u| ≤ τ_i,max (1 − μ) (:func:`r2opt.dense_fast.piece_bounds`' rule). The
   instants are ``points`` per knot interval and the end (the spline is C², so τ is continuous), and the
   vertex of the parabola through an instant where |τ_i| peaks near its limit and its two neighbours;
   μ, the ``margin``, covers what the dense 1 ms check finds between them. The largest u gives
   k = u^(−1/2): under minimum time the motion is sped up or slowed down to it (the fastest
   uniform timing of the adapted shape); under minimum energy it is only slowed down (k ≥ 1:
   faster costs energy).

The joint range is certified exactly: the extrema of each cubic piece (the roots of its
derivative) must lie in [−π, π]. Where the spline overshoots it (interior knots near ±π, or q2
near the folded arm), the knots are joined instead by the shape-preserving cubic Hermite curve
(Fritsch–Carlson slopes, zero end slopes), whose every piece stays between its two knot values;
it is C¹, so the timing also checks each piece's end (where q̈ jumps).

Under minimum time the motion is then timed along its path (:mod:`store.path_timing`: the fastest
time law s(t) whose torques meet the limits at ``segments`` grid points per knot interval, TOPP-RA's
interpolation scheme, compiled; it aims twice the path margin μ_p inside the limits), and certified
between the grid points by the same sampled bound at μ_p (:data:`_CERT_POINTS` + 1 = 5 equally spaced instants
of each segment, its two ends included, and at least one every millisecond; and, where |τ_i| has an interior local
maximum above :data:`_PEAK_NEAR` of its limit, the vertex of the parabola through that instant and its two
neighbours: a torque peak narrower than the instants' spacing, where the time law runs fast along a sharply curved
stretch), slowed down uniformly where that bound asks for it. The
path is the one the uniform timing runs; only its time law changes, so the range certificate holds.
The timed motion is piecewise polynomial of degree 6 (a cubic path of a quadratic time law).

**Elbow-down ends.** The store holds elbow-up motions (q2 ≥ 0). The mirror x → −x maps a configuration
(q1, q2) to (π − q1, −q2) (mod 2π), elbow-up to elbow-down, and leaves the arm's dynamics as they are up to
sign: M(q) depends on cos q2 only, the Coriolis terms are odd in sin q2 and even in q̇, and gravity acts along
−y, so τ(π − q1, −q2, −q̇, −q̈) = −τ(q, q̇, q̈) exactly, and |τ_i| ≤ τ_i,max, T and E_a = ∫ Σ |τ_i q̇_i| dt
carry over. A query between two elbow-down ends is therefore answered, where it can be, as the image of the
elbow-up answer between the mirrored points (−x, y) (``mirror``, :class:`store.AnswerSettings`): where that
answer's path keeps q1 on one side of 0 (its image keeps q1 inside ]−π, π]; checked exactly on the cubic path,
as the range rule), q1 → π − q1 (− 2π for a path at q1 ≤ 0) and q2 → −q2 on its knots and coefficients, the
ends set to the requested configurations. Where the mirrored ends' q1 lie on both sides of 0 (the image would
cross ±π, which no elbow-up motion does) or the elbow-up answer's path crosses q1 = 0, the elbow-up motions are
adapted to the elbow-down ends directly. An elbow-down store (``store.BuildSettings.branch`` = −1, whose pairs
join the cells' elbow-down configurations) answers the same way with the branches exchanged: its own branch
directly, two elbow-up ends by the mirror (:class:`store.Planner` hands a query with both ends elbow-down to its
``elbow_down`` store). A mixed store (``branch`` = (1, −1)) joins each start cell's elbow-up configuration to each
goal cell's elbow-down one; a query from an elbow-down start to an elbow-up goal is its answer from the goal to the
start run backwards in time (:func:`reverse`: the inverse dynamics are even in q̇).

The answer is one flat array (:data:`HEADER`, then the K knot times, the K configurations, the
motion's ``pieces`` + 1 breakpoints and its coefficient table (``order``, ``pieces``, 2) of
:class:`scipy.interpolate.PPoly`), read by :class:`store.planner.Answer`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba as nb
import numpy as np

from r2opt import inverse, reachable
from r2opt.dense_fast import torque_at, torque_bound, torques
from r2opt.kernel_ops import eval_piece
from r2opt.kernel_params import ARM_PARAMS, PRM_G, PRM_L1, PRM_L2, PRM_M1, PRM_M2, PRM_TAU1_MAX, PRM_TAU2_MAX
from r2opt.kinematics import SEAM
from r2opt.spline import clamped_coefficients

from .grid import Grid
from .path_timing import DEGREE, END_REFINE, path_duration, time_path
from .walk import ERR_GOAL, ERR_PAIR, ERR_START, OK, _cell_of, _point_ok

__all__ = [
    "CURVE_SPLINE",
    "CURVE_HERMITE",
    "ERR_GRAVITY",
    "HEADER",
    "NEIGHBOURS",
    "answer_table",
    "adapt_cells",
    "adapt_points",
    "adapt_configurations",
    "knot_count",
    "time_string",
    "substore_goals",
    "candidate_goals",
    "neighbourhood",
    "crosses_pi",
    "reverse",
]

#: points per side of the lattice on which :func:`crosses_pi` tests a cell
_LATTICE = 17
#: the timed motion's certificate checks each segment of the timing at _CERT_POINTS + 1 equally spaced instants,
#: both its ends included (where the time law's s̈ jumps), and at least one instant every _CERT_DT seconds (the
#: dense check's own spacing), and the vertices of its torque peaks (_PEAK_NEAR); the path margin covers the rest
_CERT_DT = 0.001
_CERT_POINTS = 4
#: the certificate checks the vertex of the parabola through an instant and its neighbours where |τ_i| peaks above
#: this fraction of its limit there (:func:`_piece_bounds`)
_PEAK_NEAR = 0.9
#: a sampled bound of more instants than this is not computed: the motion counts as not certified (a time law
#: that crawls through one segment lasts for ever; the uniform timing is then the answer)
_MAX_INSTANTS = 200_000
#: rounds of the timed motion's certificate (each slows it down by what its instants ask for)
_CERT_ROUNDS = 4
#: r of the (2r + 1) × (2r + 1) blocks of cells whose pairs seed an answer's candidates (``AnswerSettings.neighbours``)
NEIGHBOURS = 1
#: a candidate seed is screened at _SCREEN + 1 equally spaced instants of each knot interval, its ends included
_SCREEN = 2
#: grid segments per knot interval of the path screen (:func:`store.path_timing.path_duration`)
_SCREEN_SEGMENTS = 2
#: gravity alone breaks a torque limit somewhere on the adapted path: no timing makes it feasible
ERR_GRAVITY = 7
#: the shortest moving answer [s]: a faster one is slowed down to it (uniformly, which keeps the limits). Below it
#: a move is a few µrad at most and the motion's coefficients lose their digits to rounding (a 1e-15 rad move timed
#: to 5e-8 s broke the limits on the dense check by 9 %)
MIN_DURATION = 1e-3

#: fields at the head of an answer array: the time scale k (T over the seed string's duration at its stored Δt),
#: the seed pair's start and goal cells, T, the nominal Δt, the curve, the motion's pieces and polynomial order,
#: whether it is timed along its path, the candidates screened, whether it is the mirror image of the answer to the
#: mirrored points (elbow-down ends, module docstring), whether it is the answer from the goal to the start run
#: backwards in time (:func:`reverse`)
HEADER = (
    "k", "seed_start", "seed_goal", "T", "nominal_dt", "curve", "pieces", "order", "path_timed", "candidates",
    "mirrored", "reversed",
)  # fmt: skip
#: the curve through the knots: the clamped cubic spline, or the shape-preserving Hermite curve
CURVE_SPLINE = 0
CURVE_HERMITE = 1
_OH = len(HEADER)
_CANDIDATES = HEADER.index("candidates")
_MIRRORED = HEADER.index("mirrored")
_REVERSED = HEADER.index("reversed")
# answer table header: arm params, L, Δt of a trivial seed, path step, path margin, the start's and the goal's branch
_AH = ARM_PARAMS + 6
_STEP = ARM_PARAMS + 2
_PATH_MARGIN = ARM_PARAMS + 3
_BRANCH_S = ARM_PARAMS + 4
_BRANCH_G = ARM_PARAMS + 5
_TWO_PI = 2.0 * np.pi


def answer_table(
    prm_arm: np.ndarray,
    strings: np.ndarray,
    trivial_dt: float,
    path_step: float,
    path_margin: float = 0.0,
    branches: tuple[int, int] = (1, 1),
) -> np.ndarray:
    """The flat answer table: [arm params (7), L, trivial Δt, path step, path margin, the start's and the goal's
    branch, strings (P × L)] (module docstring).

    ``strings`` (P, L) are the stored answers in table order (Δt already scaled by ``answer_scale``);
    ``path_margin`` is the μ of the timing along the path (0: the uniform timing's ``margin``); ``branches`` the
    elbow branches (±1) of the start cells' and the goal cells' representative configurations the strings join
    (the store's :attr:`store.Store.branches`).
    """
    if len(branches) != 2 or any(b not in (1, -1) for b in branches):
        raise ValueError(f"branches must be a pair of 1 or -1, got {branches!r}")
    strings = np.ascontiguousarray(strings, dtype=float)
    head = np.concatenate(
        [np.asarray(prm_arm, dtype=float)[:ARM_PARAMS],
         [strings.shape[1], trivial_dt, path_step, path_margin, branches[0], branches[1]]]
    )  # fmt: skip
    return np.concatenate([head, strings.reshape(-1)])


def knot_count(A: np.ndarray) -> int:
    """K = m + 2 knots of the answers of table ``A``."""
    return (int(A[ARM_PARAMS]) - 1) // 2 + 2


@nb.njit(cache=True, inline="always", error_model="numpy")
def _wrap(a):
    """:func:`r2opt.wrap_angle` of one angle: into ]−π, π], within :data:`r2opt.kinematics.SEAM` of −π put on π."""
    r = a - _TWO_PI * math.ceil((a - np.pi) / _TWO_PI)
    if r <= -np.pi + SEAM:
        return np.pi
    return min(r, np.pi)


@nb.njit(cache=True, error_model="numpy")
def _ik(l1, l2, x, y, branch):
    """r2opt.inverse for one point: (q1, q2) in ]−π, π] on elbow branch ±1."""
    c2 = (x * x + y * y - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    q2 = branch * math.acos(min(max(c2, -1.0), 1.0))
    q1 = math.atan2(y, x) - math.atan2(l2 * math.sin(q2), l1 + l2 * math.cos(q2))
    return _wrap(q1), _wrap(q2)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _row_of(I, s, g):
    n = I[0]
    if s < 0 or s >= n or g < 0 or g >= n:
        return -1
    return I[I[8] + s * n + g]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _cfg(F, A, cell, end):
    """The representative configuration of ``cell`` on the store's branch (``A``'s) of the start (``end`` 0) or the
    goal (1)."""
    o = int(F[6]) + 4 * cell + (2 if A[_BRANCH_S + end] < 0.0 else 0)
    return F[o], F[o + 1]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _cell_at(cell, side, dx, dy):
    """The cell ``dx``, ``dy`` cells away from ``cell`` on the grid's axes, −1 outside the grid."""
    x = cell // side + dx
    y = cell % side + dy
    if x < 0 or x >= side or y < 0 or y >= side:
        return -1
    return x * side + y


@nb.njit(cache=True, error_model="numpy")
def _nearest(I, F, A, cell, q1, q2, other, start_side):
    """The cell of the 3 × 3 block around ``cell`` whose configuration lies nearest to (q1, q2), q1 within π
    first, among those whose pair with ``other`` is stored (``cell`` itself when none is)."""
    side = I[9]
    best = np.inf
    out = cell
    for n in range(9):
        c = _cell_at(cell, side, n // 3 - 1, n % 3 - 1)
        if c < 0 or (_row_of(I, c, other) if start_side else _row_of(I, other, c)) < 0:
            continue
        e1, e2 = _cfg(F, A, c, 0 if start_side else 1)
        cost = (q1 - e1) ** 2 + (q2 - e2) ** 2 + (100.0 if abs(q1 - e1) > np.pi else 0.0)
        if cost < best:
            best = cost
            out = c
    return out


@nb.njit(cache=True, error_model="numpy")
def _seed(I, F, A, s, g, qa1, qa2, qb1, qb2):
    """The seed pair (s', g') and its row: each end keeps its own cell unless its q1 lies more than π from the
    cell's, then takes the nearest neighbour (:func:`_nearest`); the start is chosen first."""
    if _row_of(I, s, g) < 0:
        return s, g, -1
    if abs(qa1 - _cfg(F, A, s, 0)[0]) > np.pi:
        s = _nearest(I, F, A, s, qa1, qa2, g, True)
    if abs(qb1 - _cfg(F, A, g, 1)[0]) > np.pi:
        g = _nearest(I, F, A, g, qb1, qb2, s, False)
    return s, g, _row_of(I, s, g)


@nb.njit(cache=True, error_model="numpy")
def _extent(x, c, i):
    """(lo, hi) of joint i over the cubic pieces of (x, c): their ends and their extrema (roots of q')."""
    lo = np.inf
    hi = -np.inf
    for j in range(x.shape[0] - 1):
        h = x[j + 1] - x[j]
        a = c[0, j, i]
        b = c[1, j, i]
        s = c[2, j, i]
        y = c[3, j, i]
        e = ((a * h + b) * h + s) * h + y
        lo = min(lo, y, e)
        hi = max(hi, y, e)
        # q'(τ) = 3a τ² + 2b τ + s
        A3 = 3.0 * a
        if abs(A3) > 1e-300:
            disc = b * b - A3 * s
            if disc >= 0.0:
                r = math.sqrt(disc)
                for tau in ((-b - r) / A3, (-b + r) / A3):
                    if 0.0 < tau < h:
                        v = ((a * tau + b) * tau + s) * tau + y
                        lo = min(lo, v)
                        hi = max(hi, v)
        elif abs(b) > 1e-300:
            tau = -s / (2.0 * b)
            if 0.0 < tau < h:
                v = (b * tau + s) * tau + y
                lo = min(lo, v)
                hi = max(hi, v)
    return lo, hi


@nb.njit(cache=True, error_model="numpy")
def _range_ok(x, c):
    """Every cubic piece of (x, c) inside [−π, π], its extrema included (:func:`_extent`)."""
    for i in range(2):
        lo, hi = _extent(x, c, i)
        if lo < -np.pi or hi > np.pi:
            return False
    return True


@nb.njit(cache=True, error_model="numpy")
def _pchip_coefficients(t, y, c):
    """Fill ``c`` (4, n−1, 2) with the shape-preserving cubic Hermite through (t, y), zero end slopes.

    Interior slopes (Fritsch–Carlson, as :func:`store.reconstruct.pchip_curve`): 0 where the chords
    d_{i−1}, d_i differ in sign, else (w1 + w2)/(w1/d_{i−1} + w2/d_i), w1 = 2h_i + h_{i−1},
    w2 = h_i + 2h_{i−1}. Each piece stays between its two knot values.
    """
    n = t.shape[0]
    for i in range(2):
        mp = 0.0  # slope at the left knot of the piece
        for j in range(n - 1):
            h = t[j + 1] - t[j]
            d = (y[j + 1, i] - y[j, i]) / h
            mn = 0.0
            if j < n - 2:
                h2 = t[j + 2] - t[j + 1]
                d2 = (y[j + 2, i] - y[j + 1, i]) / h2
                if d * d2 > 0.0:
                    w1 = 2.0 * h2 + h
                    w2 = h2 + 2.0 * h
                    mn = (w1 + w2) / (w1 / d + w2 / d2)
            c[0, j, i] = (mp + mn - 2.0 * d) / (h * h)
            c[1, j, i] = (3.0 * d - 2.0 * mp - mn) / h
            c[2, j, i] = mp
            c[3, j, i] = y[j, i]
            mp = mn


@nb.njit(cache=True, error_model="numpy")
def _instants(x, c, prm, nj, N):
    """(V (6, N), τ (2, N), G (2, N)) at n_j + 1 equally spaced instants of each piece j of (x, c), both ends
    included (a piece's end is its left limit, where q̈ of the Hermite curve jumps); N = Σ (n_j + 1). The states
    are evaluated first, then their torques in one branch-free loop (:func:`r2opt.dense_fast.torques`)."""
    V = np.empty((6, N))
    v = np.empty(6)
    i = 0
    for j in range(x.shape[0] - 1):
        h = x[j + 1] - x[j]
        for r in range(nj[j] + 1):
            eval_piece(c, j, h * (r / nj[j]), v)
            for k in range(6):
                V[k, i] = v[k]
            i += 1
    tau, G = torques(prm, V, True)
    return V, tau, G


@nb.njit(cache=True, error_model="numpy")
def _piece_bounds(x, c, prm, points, margin, u, tstep):
    """Per piece j the largest u_j at n_j + 1 equally spaced instants of it, both ends included:
    n_j = max(points, ⌈chord_j / step⌉, ⌈h_j / tstep⌉), chord_j the joint-space distance of the piece's
    knots, h_j its duration (``tstep`` 0: no time rule); and the vertex of the parabola through each interior
    instant where |τ_i| is a local maximum above :data:`_PEAK_NEAR` of its limit and its two neighbours.

    The instants are :func:`_instants`'; more than :data:`_MAX_INSTANTS` of them with a time rule: all −1.
    """
    lim1 = prm[PRM_TAU1_MAX] * (1.0 - margin)
    lim2 = prm[PRM_TAU2_MAX] * (1.0 - margin)
    l1, l2, m1, m2, gg = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]
    step = prm[_STEP]
    n = x.shape[0] - 1
    nj = np.empty(n, dtype=np.int64)
    v = np.empty(6)
    N = 0
    for j in range(n):
        nj[j] = points
        if step > 0.0:
            eval_piece(c, j, 0.0, v)
            a1, a2 = v[0], v[1]
            eval_piece(c, j, x[j + 1] - x[j], v)
            nj[j] = max(points, int(math.ceil(math.sqrt((v[0] - a1) ** 2 + (v[1] - a2) ** 2) / step)))
        if tstep > 0.0:
            nj[j] = max(nj[j], int(math.ceil(min((x[j + 1] - x[j]) / tstep, _MAX_INSTANTS))))
        N += nj[j] + 1
    if tstep > 0.0 and N > _MAX_INSTANTS:  # a motion too long to check at this spacing: not certified
        for j in range(n):
            u[j] = -1.0
        return
    _, tau, G = _instants(x, c, prm, nj, N)
    i = 0
    for j in range(n):
        uj = np.inf
        for _ in range(nj[j] + 1):
            uj = torque_bound(G[0, i], G[1, i], tau[0, i], tau[1, i], lim1, lim2, uj)
            i += 1
        # the bound also checks the torque's peaks between its instants: at an interior instant where |τ_k| is a
        # local maximum near its limit, the vertex of the parabola through it and its two neighbours (a peak narrower
        # than the instants' spacing: where the time law runs fast along a curved path, or between the instants of a
        # long knot interval of the uniform timing)
        base = i - nj[j] - 1
        hr = (x[j + 1] - x[j]) / nj[j]
        for r in range(1, nj[j]):
            for k in range(2):
                lim = lim1 if k == 0 else lim2
                a = abs(tau[k, base + r - 1])
                b = abs(tau[k, base + r])
                e = abs(tau[k, base + r + 1])
                den = a - 2.0 * b + e
                if b >= a and b >= e and b >= _PEAK_NEAR * lim and den < 0.0:
                    eval_piece(c, j, hr * (r + 0.5 * (a - e) / den), v)
                    t1, t2, g1, g2 = torque_at(l1, l2, m1, m2, gg, v[0], v[1], v[2], v[3], v[4], v[5])
                    uj = torque_bound(g1, g2, t1, t2, lim1, lim2, uj)
        u[j] = uj


@nb.njit(cache=True, inline="always", error_model="numpy")
def _knot_step(A, dt, speed):
    """The stored Δt, or for a cell's pair with itself (Δt = 0: the straight joint line) a nominal one: 1 s under
    minimum time, the GA's upper bound under minimum energy; the timing sets the motion's own."""
    if dt > 0.0:
        return dt
    return 1.0 if speed else A[ARM_PARAMS + 1]


@nb.njit(cache=True, error_model="numpy")
def _curve(t, Q, c):
    """The curve through the knots (t, Q) into ``c``: the clamped cubic spline, or where it overshoots the joint
    range the shape-preserving Hermite curve, which cannot (module docstring). Returns its CURVE_ code."""
    clamped_coefficients(t, Q, c)
    if _range_ok(t, c):
        return CURVE_SPLINE
    _pchip_coefficients(t, Q, c)
    return CURVE_HERMITE


@nb.njit(cache=True, inline="always", error_model="numpy")
def _answer_size(K, segments):
    """Length of an answer array for K knots and ``segments`` timing segments per knot interval."""
    n = K - 1 if segments <= 0 else segments * (K - 1 + 2 * (END_REFINE - 1))
    order = 4 if segments <= 0 else DEGREE + 1
    return _OH + 3 * K + (max(n, K - 1) + 1) + max(order * n, 4 * (K - 1)) * 2


@nb.njit(cache=True, error_model="numpy")
def _smallest_u(x, c, prm, points, margin, tstep):
    u = np.empty(x.shape[0] - 1)
    _piece_bounds(x, c, prm, points, margin, u, tstep)
    umin = np.inf
    for j in range(u.shape[0]):
        umin = min(umin, u[j])
    return umin


@nb.njit(cache=True, error_model="numpy")
def _slow_down(breaks, coef, k):
    """The piecewise polynomial (breaks, coef) run k times slower, in place: q_k(t) = q(t/k), so the
    breakpoints scale by k and the coefficient of power p by k^−p."""
    for j in range(breaks.shape[0]):
        breaks[j] *= k
    order = coef.shape[0]
    for r in range(order):
        f = k ** -(order - 1 - r)
        for j in range(coef.shape[1]):
            coef[r, j, 0] *= f
            coef[r, j, 1] *= f


@nb.njit(cache=True, error_model="numpy")
def _write_motion(out, K, breaks, coef):
    """The motion's breakpoints and coefficients into ``out``."""
    n = coef.shape[1]
    order = coef.shape[0]
    out[6] = n
    out[7] = order
    o = _OH + 3 * K
    for j in range(n + 1):
        out[o + j] = breaks[j]
    o += n + 1
    for r in range(order):
        for j in range(n):
            for i in range(2):
                out[o + (r * n + j) * 2 + i] = coef[r, j, i]


@nb.njit(cache=True, inline="always", error_model="numpy")
def _path_margin(A, margin):
    """μ_p of the timing along the path: the table's path margin, or the uniform timing's ``margin`` where it is 0."""
    return A[_PATH_MARGIN] if A[_PATH_MARGIN] > 0.0 else margin


@nb.njit(cache=True, error_model="numpy")
def _finish(out, A, dt, speed, points, margin, segments):
    """Step 3 and the range rule of the module docstring on the knots ``Q`` already in ``out``: the curve,
    its timing and the header. Returns OK or ERR_GRAVITY."""
    K = (int(A[ARM_PARAMS]) - 1) // 2 + 2
    t = out[_OH : _OH + K]
    Q = out[_OH + K : _OH + 3 * K].reshape((K, 2))
    c = np.empty((4, K - 1, 2))
    qa1, qa2, qb1, qb2 = Q[0, 0], Q[0, 1], Q[K - 1, 0], Q[K - 1, 1]
    out[5] = CURVE_SPLINE
    if qa1 == qb1 and qa2 == qb2:  # the arm held for zero time
        t[:] = 0.0
        c[:] = 0.0
        for j in range(K - 1):
            c[3, j, 0] = qa1
            c[3, j, 1] = qa2
        out[0] = 1.0
        out[3] = 0.0
        out[4] = 0.0
        _write_motion(out, K, t, c)
        return OK
    dt = _knot_step(A, dt, speed)
    out[4] = dt
    for j in range(K):
        t[j] = j * dt
    out[5] = _curve(t, Q, c)
    umin = _smallest_u(t, c, A, points, margin, 0.0)
    if umin <= 0.0:
        return ERR_GRAVITY
    k = 1.0
    if umin < np.inf:
        k = 1.0 / math.sqrt(umin)
        if not speed:
            k = max(k, 1.0)
    if speed and segments > 0 and umin < np.inf:
        # the time law aims twice the margin inside the limits: it rides them from grid point to grid point
        pm = _path_margin(A, margin)
        status, br, co = time_path(t, c, A, segments, 2.0 * pm)
        if status == 0 and br[br.shape[0] - 1] < t[K - 1] * k:
            # certify between the grid points: the sampled bound on the timed motion, slowed down where needed,
            # as long as it stays faster than the uniform timing
            u2 = _smallest_u(br, co, A, _CERT_POINTS, pm, _CERT_DT)
            for _ in range(_CERT_ROUNDS):  # the checked instants follow the timing: check the slowed motion again
                if u2 <= 0.0 or u2 >= 1.0:
                    break
                _slow_down(br, co, 1.0 / math.sqrt(u2))
                if br[br.shape[0] - 1] >= t[K - 1] * k:
                    u2 = -1.0
                    break
                u2 = _smallest_u(br, co, A, _CERT_POINTS, pm, _CERT_DT)
            if u2 >= 1.0:
                if br[br.shape[0] - 1] < MIN_DURATION:
                    _slow_down(br, co, MIN_DURATION / br[br.shape[0] - 1])
                # the knots' times: the grid points where the pieces of the path start
                g = 0
                for j in range(K - 1):
                    tj = br[g]
                    g += segments * END_REFINE if (j == 0 or j == K - 2) else segments
                    t[j] = tj
                t[K - 1] = br[br.shape[0] - 1]
                _write_motion(out, K, br, co)
                out[0] = t[K - 1] / ((K - 1) * dt)
                out[3] = t[K - 1]
                out[8] = 1.0
                return OK
    k = max(k, MIN_DURATION / t[K - 1])
    _slow_down(t, c, k)
    _write_motion(out, K, t, c)
    out[0] = k
    out[3] = t[K - 1]
    out[8] = 0.0
    return OK


@nb.njit(cache=True, nogil=True, error_model="numpy")
def time_string(A, x, qa1, qa2, qb1, qb2, speed, points, margin, segments):
    """(status, answer array) of the string ``x`` [Δt, q^1 … q^m] between q_A and q_B, timed as an answer
    (step 3 and the range rule; no seed, no blend): what :meth:`store.Planner.refine` does to a polished string."""
    L = int(A[ARM_PARAMS])
    K = (L - 1) // 2 + 2
    out = np.zeros(_answer_size(K, segments))
    Q = out[_OH + K : _OH + 3 * K].reshape((K, 2))
    Q[0, 0], Q[0, 1] = qa1, qa2
    Q[K - 1, 0], Q[K - 1, 1] = qb1, qb2
    for j in range(1, K - 1):
        Q[j, 0] = x[2 * j - 1]
        Q[j, 1] = x[2 * j]
    out[1] = -1.0
    out[2] = -1.0
    out[_CANDIDATES] = 1.0
    status = _finish(out, A, x[0], speed, points, margin, segments)
    if status != OK:
        return status, out[:0]
    return OK, out


@nb.njit(cache=True, error_model="numpy")
def _blend(A, o, ps1, ps2, pg1, pg2, qa1, qa2, qb1, qb2, Q, w):
    """Step 2 into ``Q`` (K, 2): the string at ``A[o:]`` (between q̄_s = (ps1, ps2) and q̄_g = (pg1, pg2))
    with its end offsets blended along it by each joint's share of its own travel (``w``: scratch (K, 2))."""
    K = Q.shape[0]
    da1, da2 = qa1 - ps1, qa2 - ps2
    db1, db2 = qb1 - pg1, qb2 - pg2
    for i in range(2):
        prev = ps1 if i == 0 else ps2
        w[0, i] = 0.0
        for j in range(1, K):
            cur = (pg1 if i == 0 else pg2) if j == K - 1 else A[o + 2 * j - 1 + i]
            w[j, i] = w[j - 1, i] + abs(cur - prev)
            prev = cur
        tot = w[K - 1, i]
        for j in range(K):
            w[j, i] = w[j, i] / tot if tot > 1e-9 else j / (K - 1)
    lim = np.pi
    for j in range(K):
        if j == 0:
            Q[j, 0], Q[j, 1] = qa1, qa2
        elif j == K - 1:
            Q[j, 0], Q[j, 1] = qb1, qb2
        else:
            Q[j, 0] = min(max(A[o + 2 * j - 1] + (1.0 - w[j, 0]) * da1 + w[j, 0] * db1, -lim), lim)
            Q[j, 1] = min(max(A[o + 2 * j] + (1.0 - w[j, 1]) * da2 + w[j, 1] * db2, -lim), lim)


@nb.njit(cache=True, error_model="numpy")
def _screen_value(t, c, prm, speed, margin):
    r"""A candidate's figure under its uniform timing, from :data:`_SCREEN` + 1 instants per piece (ends included).

    With u the largest value that meets |G_i + (τ_i − G_i) u| ≤ τ_i,max (1 − μ) at the instants, the
    curve run k = u^(−1/2) times slower: under minimum time its duration T k; under minimum energy
    (k ≥ 1) the trapezoid estimate of E_a = ∫ Σ_i |τ_{k,i} q̇_{k,i}| dt_k = ∫ Σ_i |(G_i + (τ_i − G_i) u) q̇_i| dt
    (q̇ and dt scale by 1/k and k, which cancel). +inf where gravity alone breaks a limit.
    """
    n = t.shape[0] - 1
    N = n * (_SCREEN + 1)
    V, tau, G = _instants(t, c, prm, np.full(n, _SCREEN, dtype=np.int64), N)
    lim1 = prm[PRM_TAU1_MAX] * (1.0 - margin)
    lim2 = prm[PRM_TAU2_MAX] * (1.0 - margin)
    u = np.inf
    for i in range(N):
        u = torque_bound(G[0, i], G[1, i], tau[0, i], tau[1, i], lim1, lim2, u)
    if u <= 0.0:
        return np.inf
    if speed:
        return t[n] if u == np.inf else t[n] / math.sqrt(u)
    u = min(u, 1.0)
    e = 0.0
    i = 0
    for j in range(n):
        d = (t[j + 1] - t[j]) / _SCREEN
        prev = 0.0
        for r in range(_SCREEN + 1):
            p1 = (G[0, i] + (tau[0, i] - G[0, i]) * u) * V[2, i]
            p = abs(p1) + abs((G[1, i] + (tau[1, i] - G[1, i]) * u) * V[3, i])
            if r > 0:
                e += 0.5 * d * (p + prev)
            prev = p
            i += 1
    return e


@nb.njit(cache=True, error_model="numpy")
def _adapt_one(I, F, A, s2, g2, row, qa1, qa2, qb1, qb2, speed, points, margin, segments):
    """(status, out): steps 2 and 3 from the stored pair (s2, g2) at table row ``row``."""
    L = int(A[ARM_PARAMS])
    K = (L - 1) // 2 + 2
    out = np.zeros(_answer_size(K, segments))
    Q = out[_OH + K : _OH + 3 * K].reshape((K, 2))
    dt = _blend_pair(A, F, row, s2, g2, qa1, qa2, qb1, qb2, Q, np.empty((K, 2)))
    out[1] = s2
    out[2] = g2
    out[_CANDIDATES] = 1.0
    return _finish(out, A, dt, speed, points, margin, segments), out


@nb.njit(cache=True, inline="always", error_model="numpy")
def _blend_pair(A, F, row, s2, g2, qa1, qa2, qb1, qb2, Q, w):
    """Step 2's knots of the stored pair (s2, g2) at table row ``row`` into ``Q`` (``w`` scratch); returns its
    stored Δt."""
    o = _AH + row * int(A[ARM_PARAMS])
    ps1, ps2 = _cfg(F, A, s2, 0)
    pg1, pg2 = _cfg(F, A, g2, 1)
    _blend(A, o, ps1, ps2, pg1, pg2, qa1, qa2, qb1, qb2, Q, w)
    return A[o]


@nb.njit(cache=True, error_model="numpy")
def _candidate_curve(A, F, row, s2, g2, qa1, qa2, qb1, qb2, speed, t, c, Q, w):
    """Step 2 of the stored pair (s2, g2) at table row ``row``: its knots into ``Q``, knot times into ``t`` and
    curve into ``c`` (``w`` scratch)."""
    K = t.shape[0]
    dt = _knot_step(A, _blend_pair(A, F, row, s2, g2, qa1, qa2, qb1, qb2, Q, w), speed)
    for j in range(K):
        t[j] = j * dt
    _curve(t, Q, c)


@nb.njit(cache=True, inline="always", error_model="numpy")
def _insert(v, s2, g2, row, best_v, best_s, best_g, best_r):
    """Insert a candidate into the ranked arrays (ascending ``best_v``); of equal ones the first stays ahead."""
    n = best_v.shape[0]
    if not v < best_v[n - 1]:
        return
    r = n - 1
    while r > 0 and v < best_v[r - 1]:
        best_v[r] = best_v[r - 1]
        best_s[r] = best_s[r - 1]
        best_g[r] = best_g[r - 1]
        best_r[r] = best_r[r - 1]
        r -= 1
    best_v[r] = v
    best_s[r] = s2
    best_g[r] = g2
    best_r[r] = row


@nb.njit(cache=True, error_model="numpy")
def _adapt(I, F, A, s, g, qa1, qa2, qb1, qb2, speed, points, margin, segments, reach, timed, shortlist):
    """(status, row, out) of the query q_A → q_B whose points lie in the cells s, g (module docstring)."""
    L = int(A[ARM_PARAMS])
    K = (L - 1) // 2 + 2
    if _row_of(I, s, g) < 0:
        return ERR_PAIR, s, np.zeros(0)
    count = 0
    if reach > 0 and not (qa1 == qb1 and qa2 == qb2):
        side = I[9]
        t = np.empty(K)
        c = np.empty((4, K - 1, 2))
        Q = np.empty((K, 2))
        w = np.empty((K, 2))
        ranked = speed and segments > 0 and shortlist > timed  # the uniform screen's best go on to the path screen
        n = shortlist if ranked else timed
        best_v = np.full(n, np.inf)
        best_s = np.full(n, -1, dtype=np.int64)
        best_g = np.full(n, -1, dtype=np.int64)
        best_r = np.full(n, -1, dtype=np.int64)
        for dxs in range(-reach, reach + 1):
            for dys in range(-reach, reach + 1):
                s2 = _cell_at(s, side, dxs, dys)
                if s2 < 0 or abs(qa1 - _cfg(F, A, s2, 0)[0]) > np.pi:  # the stored motion starts across q1's ±π line
                    continue
                for dxg in range(-reach, reach + 1):
                    for dyg in range(-reach, reach + 1):
                        g2 = _cell_at(g, side, dxg, dyg)
                        row = _row_of(I, s2, g2)
                        if row < 0 or abs(qb1 - _cfg(F, A, g2, 1)[0]) > np.pi:
                            continue
                        _candidate_curve(A, F, row, s2, g2, qa1, qa2, qb1, qb2, speed, t, c, Q, w)
                        count += 1
                        _insert(_screen_value(t, c, A, speed, margin), s2, g2, row, best_v, best_s, best_g, best_r)
        if ranked:
            # the path screen: the shortlist ranked by the duration of its timing along the path on a coarse grid
            pm = _path_margin(A, margin)
            top_v = np.full(timed, np.inf)
            top_s = np.full(timed, -1, dtype=np.int64)
            top_g = np.full(timed, -1, dtype=np.int64)
            top_r = np.full(timed, -1, dtype=np.int64)
            for r in range(n):
                if best_r[r] < 0 or best_v[r] == np.inf:
                    break
                _candidate_curve(A, F, best_r[r], best_s[r], best_g[r], qa1, qa2, qb1, qb2, speed, t, c, Q, w)
                # a candidate without a coarse timing ranks by its uniform duration, which still answers (a move so
                # small that the time law's segments do not register)
                v = path_duration(t, c, A, _SCREEN_SEGMENTS, 2.0 * pm)
                if v == np.inf:
                    v = best_v[r]
                _insert(v, best_s[r], best_g[r], best_r[r], top_v, top_s, top_g, top_r)
            if top_r[0] >= 0:
                best_s, best_g, best_r = top_s, top_g, top_r
        best = np.zeros(0)
        brow = -1
        for r in range(timed if speed else 1):
            if best_r[r] < 0:
                break
            status, out = _adapt_one(I, F, A, best_s[r], best_g[r], best_r[r], qa1, qa2, qb1, qb2, speed, points,
                                     margin, segments)  # fmt: skip
            if status == OK and (brow < 0 or out[3] < best[3]):
                best = out
                brow = best_r[r]
        if brow >= 0:
            best[_CANDIDATES] = count
            return OK, brow, best
    # r = 0, the arm held, or none of the timed candidates could be timed: the own pair's seed rule
    s2, g2, row = _seed(I, F, A, s, g, qa1, qa2, qb1, qb2)
    status, out = _adapt_one(I, F, A, s2, g2, row, qa1, qa2, qb1, qb2, speed, points, margin, segments)
    if status != OK:
        return status, row, out[:0]
    out[_CANDIDATES] = max(count, 1)
    return OK, row, out


@nb.njit(cache=True, error_model="numpy")
def _mirror(out, K, qa1, qa2, qb1, qb2):
    """The answer ``out`` to the mirrored ends turned, in place, into the answer between (qa1, qa2) and (qb1, qb2):
    q1 → π − q1 (− 2π where the path lies at q1 ≤ 0), q2 → −q2 (module docstring, elbow-down ends). False, ``out``
    unchanged, where the path's q1 crosses 0 (its image would cross q1's ±π) or an end's image is not the requested
    configuration to 1e-9 rad (an angle at ±π)."""
    Q = out[_OH + K : _OH + 3 * K].reshape((K, 2))
    lo = Q[0, 0]
    hi = Q[0, 0]
    if out[4] > 0.0:  # the path: the curve through the knots at the nominal knot step (its timing keeps the path)
        tn = np.empty(K)
        for j in range(K):
            tn[j] = j * out[4]
        c = np.empty((4, K - 1, 2))
        _curve(tn, Q, c)
        lo, hi = _extent(tn, c, 0)
    if lo < 0.0 < hi:
        return False
    shift = np.pi if lo >= 0.0 else -np.pi
    if (
        abs(shift - Q[0, 0] - qa1) > 1e-9
        or abs(Q[0, 1] + qa2) > 1e-9
        or abs(shift - Q[K - 1, 0] - qb1) > 1e-9
        or abs(Q[K - 1, 1] + qb2) > 1e-9
    ):
        return False
    for j in range(K):
        Q[j, 0] = shift - Q[j, 0]
        Q[j, 1] = -Q[j, 1]
    Q[0, 0], Q[0, 1] = qa1, qa2
    Q[K - 1, 0], Q[K - 1, 1] = qb1, qb2
    n = int(out[6])
    order = int(out[7])
    o = _OH + 3 * K + n + 1
    for r in range(order):
        for j in range(n):
            for i in range(2):
                out[o + (r * n + j) * 2 + i] = -out[o + (r * n + j) * 2 + i]
    for j in range(n):  # the constant term of q1's pieces
        out[o + ((order - 1) * n + j) * 2] += shift
    out[_MIRRORED] = 1.0
    return True


@nb.njit(cache=True, error_model="numpy")
def reverse(out, K):
    r"""The answer ``out`` (K knots) run backwards in time, a new array: q_r(t) = q(T − t).

    The inverse dynamics are even in q̇ (the Coriolis terms are quadratic in it, with no friction), so τ_r(t) =
    τ(T − t): the reversed motion meets the same limits, with the same T and E_a = ∫ Σ |τ_i q̇_i| dt, from the goal
    to the start at rest. Piece j of duration h becomes piece n − 1 − j with coefficients of p(h − σ):
    b_m = (−1)^m Σ_{k ≥ m} C(k, m) h^(k − m) a_k, a_k the coefficient of τ^k."""
    r = out.copy()
    T = out[3]
    t = out[_OH : _OH + K]
    Q = out[_OH + K : _OH + 3 * K].reshape((K, 2))
    rt = r[_OH : _OH + K]
    rQ = r[_OH + K : _OH + 3 * K].reshape((K, 2))
    for j in range(K):
        rt[j] = T - t[K - 1 - j]
        rQ[j, 0] = Q[K - 1 - j, 0]
        rQ[j, 1] = Q[K - 1 - j, 1]
    rt[0] = 0.0
    rt[K - 1] = T
    n = int(out[6])
    order = int(out[7])
    ob = _OH + 3 * K
    oc = ob + n + 1
    for j in range(n + 1):
        r[ob + j] = T - out[ob + n - j]
    r[ob] = 0.0
    r[ob + n] = T
    a = np.empty(order)
    for j in range(n):
        h = out[ob + j + 1] - out[ob + j]
        jr = n - 1 - j
        for i in range(2):
            for k in range(order):  # a_k: the coefficient of τ^k (the table holds the highest power first)
                a[k] = out[oc + ((order - 1 - k) * n + j) * 2 + i]
            for m in range(order):
                b = 0.0
                binom = 1.0  # C(k, m), k = m, m + 1, …
                hp = 1.0
                for k in range(m, order):
                    b += binom * hp * a[k]
                    binom = binom * (k + 1) / (k + 1 - m)
                    hp *= h
                r[oc + ((order - 1 - m) * n + jr) * 2 + i] = -b if m % 2 else b
    r[_REVERSED] = 1.0 - out[_REVERSED]
    return r


@nb.njit(cache=True, error_model="numpy")
def _adapt_mirrored(I, F, A, mx0, y0, mx1, y1, ma1, ma2, mb1, mb2, qa1, qa2, qb1, qb2, speed, points, margin, segments,
                    reach, timed, shortlist):  # fmt: skip
    """(status, row, out) of the elbow-down query (qa1, qa2) → (qb1, qb2) as the mirror image of the elbow-up answer
    between their mirrored configurations (ma1, ma2) → (mb1, mb2), whose tips are (mx0, y0) → (mx1, y1) (module
    docstring); ERR_PAIR where the mirror does not apply (the caller then answers directly)."""
    if (ma1 < 0.0) != (mb1 < 0.0):  # the mirrored ends on both sides of q1 = 0: their image must cross ±π
        return ERR_PAIR, -1, np.zeros(0)
    side = I[9]
    s = _cell_of(F, side, mx0, y0)
    g = _cell_of(F, side, mx1, y1)
    status, row, out = _adapt(I, F, A, s, g, ma1, ma2, mb1, mb2, speed, points, margin, segments, reach, timed,
                              shortlist)  # fmt: skip
    if status != OK or not _mirror(out, (int(A[ARM_PARAMS]) - 1) // 2 + 2, qa1, qa2, qb1, qb2):
        return ERR_PAIR, row, np.zeros(0)
    return OK, row, out


@nb.njit(cache=True, nogil=True, error_model="numpy")
def adapt_cells(I, F, A, s, g, qa1, qa2, qb1, qb2, speed, points, margin, segments=0, reach=0, timed=1, shortlist=0):
    """(status, row or info, answer array) for configurations q_A → q_B whose tips lie in cells s → g.

    ``speed`` … ``segments`` as :class:`store.AnswerSettings` (``speed``: minimum time); ``reach`` r, ``timed``
    and ``shortlist`` its ``neighbours``, ``timed`` and ``shortlist`` (the defaults 0, 1, 0: the own pair's seed
    rule).
    """
    return _adapt(I, F, A, s, g, qa1, qa2, qb1, qb2, speed, points, margin, segments, reach, timed, shortlist)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def adapt_points(
    I, F, A, x0, y0, x1, y1, b0, b1, speed, points, margin, segments=0, reach=0, timed=1, shortlist=0, mirror=0
):
    """(status, row or info, answer array) between points (x0, y0) → (x1, y1) on elbow branches b0, b1
    (the other arguments as :func:`adapt_cells`).

    ERR_START / ERR_GOAL for a point that is not finite or out of reach (as :func:`store.walk.query_points`). With
    ``mirror`` (:attr:`store.AnswerSettings.mirror`), both ends on the other branch than the store's (b0 = b1 = −1
    for an elbow-up store) are answered as the mirror image of the answer between the mirrored points where it
    applies (module docstring).
    """
    if not _point_ok(F, x0, y0):
        return ERR_START, -1, np.empty(0)
    if not _point_ok(F, x1, y1):
        return ERR_GOAL, -1, np.empty(0)
    side = I[9]
    l1 = A[PRM_L1]
    l2 = A[PRM_L2]
    qa1, qa2 = _ik(l1, l2, x0, y0, b0)
    qb1, qb2 = _ik(l1, l2, x1, y1, b1)
    if mirror and b0 == -A[_BRANCH_S] and b1 == -A[_BRANCH_G]:  # both ends on the other branch than the store's
        ma1, ma2 = _ik(l1, l2, -x0, y0, A[_BRANCH_S])
        mb1, mb2 = _ik(l1, l2, -x1, y1, A[_BRANCH_G])
        status, row, out = _adapt_mirrored(I, F, A, -x0, y0, -x1, y1, ma1, ma2, mb1, mb2, qa1, qa2, qb1, qb2, speed,
                                           points, margin, segments, reach, timed, shortlist)  # fmt: skip
        if status == OK:
            return status, row, out
    s = _cell_of(F, side, x0, y0)
    g = _cell_of(F, side, x1, y1)
    return _adapt(I, F, A, s, g, qa1, qa2, qb1, qb2, speed, points, margin, segments, reach, timed, shortlist)


@nb.njit(cache=True, nogil=True, error_model="numpy")
def adapt_configurations(
    I, F, A, qa1, qa2, qb1, qb2, speed, points, margin, segments=0, reach=0, timed=1, shortlist=0, mirror=0
):
    """(status, row or info, answer array) between two configurations (checked by the caller: finite, in
    [−π, π]); their cells are those of their tips. With ``mirror``, two ends on the other branch than the store's
    (for an elbow-up store q2 ≤ 0, one below 0) are answered as the mirror image of the answer between the mirrored
    configurations where it applies (module docstring)."""
    side = I[9]
    l1 = A[PRM_L1]
    l2 = A[PRM_L2]
    x0 = l1 * math.cos(qa1) + l2 * math.cos(qa1 + qa2)
    y0 = l1 * math.sin(qa1) + l2 * math.sin(qa1 + qa2)
    x1 = l1 * math.cos(qb1) + l2 * math.cos(qb1 + qb2)
    y1 = l1 * math.sin(qb1) + l2 * math.sin(qb1 + qb2)
    ua = A[_BRANCH_S] * qa2  # ≤ 0: on the other branch than the store's (or straight)
    ub = A[_BRANCH_G] * qb2
    if mirror and ua <= 0.0 and ub <= 0.0 and (ua < 0.0 or ub < 0.0):
        status, row, out = _adapt_mirrored(I, F, A, -x0, y0, -x1, y1, _wrap(np.pi - qa1), -qa2, _wrap(np.pi - qb1), -qb2,
                                           qa1, qa2, qb1, qb2, speed, points, margin, segments, reach, timed,
                                           shortlist)  # fmt: skip
        if status == OK:
            return status, row, out
    s = _cell_of(F, side, x0, y0)
    g = _cell_of(F, side, x1, y1)
    return _adapt(I, F, A, s, g, qa1, qa2, qb1, qb2, speed, points, margin, segments, reach, timed, shortlist)


def substore_goals(
    grid: Grid, goals: Sequence[np.ndarray], neighbours: int = NEIGHBOURS, elbow_down: bool = False
) -> list[int]:
    """The goal cells a sub-store needs so that its adapted answers to ``goals`` equal a full store's.

    The cells of the goal points and the (2r + 1) × (2r + 1) block of cells around each, r =
    ``neighbours`` (the planner's ``AnswerSettings.neighbours``: its candidates seed from the pairs
    of those goal cells, :mod:`store.adapt`, step 1), and, for a cell some of whose points have q1 (on either
    elbow branch) more than π from its representative configuration's (a cell crossed by q1's ±π line,
    :func:`crosses_pi`), at least its 3 × 3 block: the seed may move to a neighbour there.
    With ``elbow_down``, also those that answers on the other branch than the store's read: the same for the
    mirrored goal points (−x, y) (such an answer is the mirror image of the answer to the mirrored points,
    :attr:`store.AnswerSettings.mirror`; for an elbow-up store, the elbow-down answers). A mixed store's answer from
    an elbow-down start to an elbow-up goal is its answer from the goal to the start reversed: a sub-store answers
    those for starts among ``goals``.
    A planner answers like the full store when its ``AnswerSettings.neighbours`` is the ``neighbours``
    given here; the tree methods read the goal cells themselves only.
    """
    out = set()
    for b in goals:
        b = np.asarray(b, dtype=float)
        out.update(candidate_goals(grid, int(grid.cell_of(b)), neighbours))
        if elbow_down:
            out.update(candidate_goals(grid, int(grid.cell_of(b * np.array([-1.0, 1.0]))), neighbours))
    return sorted(out)


def candidate_goals(grid: Grid, c: int, neighbours: int = NEIGHBOURS) -> list[int]:
    """The goal cells whose stored pairs an adapted answer to a goal in cell ``c`` may read: the reachable cells of
    the (2r + 1) × (2r + 1) block around ``c`` (r = ``neighbours``), and at least its 3 × 3 block when ``c`` is
    crossed by q1's ±π line (:func:`crosses_pi`; the seed may move to a neighbour there)."""
    out = set(neighbourhood(grid, c, neighbours))
    if crosses_pi(grid, c):
        out.update(neighbourhood(grid, c))
    return sorted(out)


def neighbourhood(grid: Grid, c: int, r: int = 1) -> list[int]:
    """The reachable cells of the (2r + 1) × (2r + 1) block around cell ``c``, ``c`` included."""
    ix, iy = divmod(int(c), grid.side)
    cells = []
    for dx in range(-r, r + 1):
        for dy in range(-r, r + 1):
            x, y = ix + dx, iy + dy
            if 0 <= x < grid.side and 0 <= y < grid.side and grid.is_reachable(x * grid.side + y):
                cells.append(x * grid.side + y)
    return cells


def crosses_pi(grid: Grid, c: int) -> bool:
    """Whether a reachable point of cell ``c`` has q1, on either elbow branch, more than π from the representative
    configuration's, tested on a :data:`_LATTICE` × :data:`_LATTICE` grid of the cell's points, edges included
    (the seed rule moves such an end to a neighbouring cell, :mod:`store.adapt` step 1)."""
    x0, x1, y0, y1 = grid.bounds(c)
    u = np.linspace(0.0, 1.0, _LATTICE)
    p = np.stack(np.meshgrid(x0 + (x1 - x0) * u, y0 + (y1 - y0) * u), axis=-1).reshape(-1, 2)
    p = p[reachable(grid.arm, p)]
    if not len(p):
        return False
    q1 = grid.config(c)[0]
    return any(bool(np.any(np.abs(inverse(grid.arm, p, b)[:, 0] - q1) > np.pi)) for b in (1, -1))
