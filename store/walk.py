r"""The compiled walk of section 7 over one flat int32 array and one flat float64 array.

Both arrays are built by :func:`pack` from the :class:`store.trie.Tries` layout and the per-pair
table; one array of each kind keeps the call overhead of the compiled function small (each numpy
argument costs a conversion).

Int array ``I`` (header, then sections)::

    I[0] n_C   I[1] key bits   I[2] max steps (n_C)   I[3..8] offsets of: roots, child, leaves,
    key table A, key table B, pair rows (n_C² entries, −1: pair not stored); I[9] side 2^k;
    I[10..13] offsets of the flat answers (−1: none, walk the trees): per-row start offsets (P + 1),
    visited cells, their counts, their branch bits (see :func:`with_flat_answers`)

Float array ``F``::

    F[0] sample period δ   F[1] R = l1 + l2   F[2] cell width w   F[3] inner radius
    F[4] outer radius with slack   F[5] inner radius with slack   F[6] offset of the
    configuration table (n_C·2·2: cell, branch index, joint)   F[7] offset of the per-row
    interval time-scaling factors (K − 1 per row)   F[8] knots K of the smoothed reconstruction

Steps 1–6 of section 7: (1) the key [s:g] from the tables A, B; (2) the current tree is the start
cell's; (3) follow the key bits to a leaf and compare its check bits; (4) the leaf gives the sample
count n_i, the branch and the next cell; (5) repeat until next is nil; (6) rebuild the trajectory
from the visited cells' configurations and counts. The walk ends with an error code when a key is
missing, a cell is visited twice (a cycle) or the steps exceed n_C.

Reconstructions (the first knot at 0, δ the sample period, c_i the visited cells, n_i their counts,
S_i = n_1 + … + n_{i−1} the index of the first sample of c_i, N = Σ n_i):

* hold (the paper's): N samples q_j = q(c_i) for S_i ≤ j < S_i + n_i at t_j = j δ;
* smooth: the cell curve — q(c_i) at t_i = (S_i + (n_i − 1)/2) δ, with t_1 = 0 and
  t_L = (N − 1) δ, joined by straight segments — resampled at K equally spaced instants s·j
  (K = m + 2 = 9 by default: a GA string's worth of configurations), the ends kept exactly; the
  knot times are then t_0 = 0, t_{j+1} = t_j + f_j s with the pair's stored interval factors f
  (:func:`store._retime.fill_knot_times`; all f_j = k for a uniform time scaling).

A leaf's branch field holds (turn + 1)·2 + branch bit: q1 of the cell's configuration is moved by
2π·turn and kept inside the joint range [−π, π] (:mod:`store.paths`).
"""

from __future__ import annotations

import numba
import numpy as np

from ._retime import fill_knot_times

__all__ = [
    "with_flat_answers",
    "OK",
    "ERR_MISSING",
    "ERR_CYCLE",
    "ERR_STEPS",
    "ERR_PAIR",
    "ERR_START",
    "ERR_GOAL",
    "query_cells",
    "query_points",
    "walk_cells",
    "pack",
]

OK = 0
ERR_MISSING = 1
ERR_CYCLE = 2
ERR_STEPS = 3
ERR_PAIR = 4
ERR_START = 5
ERR_GOAL = 6

_H = 14  # int header length
_FH = 9  # float header length
_TWO_PI = 2.0 * np.pi


def pack(
    tries,
    pair_row: np.ndarray,
    configs: np.ndarray,
    factors: np.ndarray,
    sample_period: float,
    reach: float,
    inner_reach: float,
    width: float,
    side: int,
    knots: int = 9,
) -> tuple[np.ndarray, np.ndarray]:
    """The two flat arrays of the walk (module docstring)."""
    n = len(tries.roots)
    parts = [tries.roots, tries.child, tries.leaves.reshape(-1), tries.key_a, tries.key_b, pair_row.reshape(-1)]
    offs = []
    pos = _H
    for p in parts:
        offs.append(pos)
        pos += len(p)
    I = np.empty(pos, dtype=np.int32)
    I[:_H] = [n, tries.key_bits, n, *offs, side, -1, -1, -1, -1]
    for o, p in zip(offs, parts):
        if len(p) and (np.max(p) > np.iinfo(np.int32).max or np.min(p) < np.iinfo(np.int32).min):
            raise ValueError("store layout does not fit int32")
        I[o : o + len(p)] = p
    cfg = np.nan_to_num(np.asarray(configs, dtype=float).reshape(-1), nan=0.0)
    factors = np.ascontiguousarray(factors, dtype=float).reshape(-1)
    F = np.empty(_FH + len(cfg) + len(factors))
    tol = 1e-12
    F[:_FH] = [
        sample_period,
        reach,
        width,
        inner_reach,
        reach * (1 + tol),
        inner_reach * (1 - tol) - tol,
        _FH,
        _FH + len(cfg),
        knots,
    ]
    F[_FH : _FH + len(cfg)] = cfg
    F[_FH + len(cfg) :] = factors
    return I, F


@numba.njit(cache=True, nogil=True)
def _walk(I, s, g, cells, counts, branches):
    """Visit the trees from s to g; fills cells/counts/branches; returns (status, length, info)."""
    n = I[0]
    nb = I[1]
    max_steps = I[2]
    o_roots, o_child, o_leaves, o_ka, o_kb = I[3], I[4], I[5], I[6], I[7]
    key = I[o_ka + s] | I[o_kb + g]
    cur = s
    L = 0
    while True:
        if L >= max_steps:
            return ERR_STEPS, L, cur
        for j in range(L):
            if cells[j] == cur:
                return ERR_CYCLE, L, cur
        ref = I[o_roots + cur]
        depth = 0
        while ref >= 0:
            bit = (key >> (nb - 1 - depth)) & 1
            ref = I[o_child + 2 * ref + bit]
            depth += 1
        if ref == -1:
            return ERR_MISSING, L, cur
        leaf = o_leaves + 3 * (-2 - ref)
        chk = I[leaf + 2]
        clen = chk & 31
        if clen > 0:
            if ((key >> (nb - depth - clen)) & ((1 << clen) - 1)) != (chk >> 5):
                return ERR_MISSING, L, cur
        a = I[leaf]
        cells[L] = cur
        counts[L] = a >> 3
        branches[L] = a & 7
        L += 1
        nxt = I[leaf + 1]
        if nxt < 0:
            if cur != g:
                return ERR_MISSING, L, g
            return OK, L, cur
        if nxt >= n:
            return ERR_MISSING, L, nxt
        cur = nxt


@numba.njit(cache=True, nogil=True)
def _answer(I, F, s, g, smooth):
    n = I[0]
    if s < 0 or s >= n or g < 0 or g >= n:
        return ERR_PAIR, s, np.empty((0, 3))
    row = I[I[8] + s * n + g]
    if row < 0:
        return ERR_PAIR, s, np.empty((0, 3))
    o_flat = I[10]
    if o_flat >= 0:  # per-pair flat answers derived from the trees (no walk at query time)
        a = I[o_flat + row]
        L = I[o_flat + row + 1] - a
        cells = I[I[11] + a : I[11] + a + L]
        counts = I[I[12] + a : I[12] + a + L]
        branches = I[I[13] + a : I[13] + a + L]
    else:
        buf = np.empty(3 * n, dtype=np.int32)
        cells = buf[:n]
        counts = buf[n : 2 * n]
        branches = buf[2 * n :]
        status, L, info = _walk(I, s, g, cells, counts, branches)
        if status != OK:
            return status, info, np.empty((0, 3))
    delta = F[0]
    o_cfg = int(F[6])
    if smooth:
        scale = delta
        out = np.empty((L, 3))
        start = 0
        for i in range(L):
            b = branches[i]
            c = o_cfg + 4 * cells[i] + 2 * (b & 1)
            out[i, 0] = (start + 0.5 * (counts[i] - 1)) * scale
            out[i, 1] = min(max(F[c] + ((b >> 1) - 1) * _TWO_PI, -np.pi), np.pi)
            out[i, 2] = F[c + 1]
            start += counts[i]
        out[0, 0] = 0.0
        out[L - 1, 0] = (start - 1) * scale
        K = int(F[8])
        res = _resample(out, K)
        if L >= 2:
            o = int(F[7]) + row * (K - 1)
            fill_knot_times(res[K - 1, 0] / (K - 1), F[o : o + K - 1], res[:, 0])
        return OK, row, res
    N = 0
    for i in range(L):
        N += counts[i]
    out = np.empty((N, 3))
    j = 0
    for i in range(L):
        b = branches[i]
        c = o_cfg + 4 * cells[i] + 2 * (b & 1)
        q1 = min(max(F[c] + ((b >> 1) - 1) * _TWO_PI, -np.pi), np.pi)
        q2 = F[c + 1]
        for _ in range(counts[i]):
            out[j, 0] = j * delta
            out[j, 1] = q1
            out[j, 2] = q2
            j += 1
    return OK, row, out


@numba.njit(cache=True, nogil=True)
def _resample(ck, K):
    """The piecewise-linear curve through the cell knots ck (L, 3: t, q1, q2) at K equal steps."""
    L = ck.shape[0]
    if L < 2:
        return ck
    T = ck[L - 1, 0]
    out = np.empty((K, 3))
    step = T / (K - 1)
    i = 0
    for j in range(K):
        tj = j * step if j < K - 1 else T
        while i < L - 2 and ck[i + 1, 0] < tj:
            i += 1
        w = (tj - ck[i, 0]) / (ck[i + 1, 0] - ck[i, 0])
        w = min(max(w, 0.0), 1.0)
        out[j, 0] = tj
        out[j, 1] = ck[i, 1] + w * (ck[i + 1, 1] - ck[i, 1])
        out[j, 2] = ck[i, 2] + w * (ck[i + 1, 2] - ck[i, 2])
    out[0, 1] = ck[0, 1]
    out[0, 2] = ck[0, 2]
    out[K - 1, 1] = ck[L - 1, 1]
    out[K - 1, 2] = ck[L - 1, 2]
    return out


def resample_knots(ck: np.ndarray, knots: int) -> np.ndarray:
    """Python entry to the compiled resampling (the same code the query runs)."""
    return _resample(np.ascontiguousarray(ck, dtype=float), int(knots))


@numba.njit(cache=True, nogil=True)
def _cell_of(F, side, x, y):
    R = F[1]
    w = F[2]
    ix = int(np.ceil((x + R) / w)) - 1
    iy = int(np.ceil((y + R) / w)) - 1
    ix = min(max(ix, 0), side - 1)
    iy = min(max(iy, 0), side - 1)
    return ix * side + iy


@numba.njit(cache=True, nogil=True)
def _point_ok(F, x, y):
    if not (np.isfinite(x) and np.isfinite(y)):
        return False
    r = np.sqrt(x * x + y * y)
    return r <= F[4] and r >= F[5]


@numba.njit(cache=True, nogil=True)
def query_cells(I, F, s, g, smooth):
    """(status, row or info, out (M, 3) of t, q1, q2) for cells s → g (module docstring)."""
    return _answer(I, F, s, g, smooth)


@numba.njit(cache=True, nogil=True)
def query_points(I, F, x0, y0, x1, y1, smooth):
    """As :func:`query_cells` for points; ERR_START / ERR_GOAL for a bad point."""
    if not _point_ok(F, x0, y0):
        return ERR_START, -1, np.empty((0, 3))
    if not _point_ok(F, x1, y1):
        return ERR_GOAL, -1, np.empty((0, 3))
    side = I[9]
    return _answer(I, F, _cell_of(F, side, x0, y0), _cell_of(F, side, x1, y1), smooth)


@numba.njit(cache=True, nogil=True)
def walk_cells(I, s, g):
    """(status, info, cells, counts, branch indices) of the walk s → g (no reconstruction)."""
    n = I[0]
    cells = np.empty(n, dtype=np.int32)
    counts = np.empty(n, dtype=np.int32)
    branches = np.empty(n, dtype=np.int32)
    if s < 0 or s >= n or g < 0 or g >= n or I[I[8] + s * n + g] < 0:
        return ERR_PAIR, s, cells[:0], counts[:0], branches[:0]
    status, L, info = _walk(I, s, g, cells, counts, branches)
    return status, info, cells[:L], counts[:L], branches[:L]


@numba.njit(cache=True, nogil=True)
def _derive_flat(I, starts, goals):
    n = I[0]
    P = len(starts)
    cells = np.empty(n, dtype=np.int32)
    counts = np.empty(n, dtype=np.int32)
    branches = np.empty(n, dtype=np.int32)
    off = np.zeros(P + 1, dtype=np.int32)
    total = 0
    for r in range(P):  # pass 1: lengths, and every walk checked
        status, L, info = _walk(I, starts[r], goals[r], cells, counts, branches)
        if status != OK:
            return status, r, info, off, cells[:0], counts[:0], branches[:0]
        total += L
        off[r + 1] = total
    fc = np.empty(total, dtype=np.int32)
    fn = np.empty(total, dtype=np.int32)
    fb = np.empty(total, dtype=np.int32)
    for r in range(P):
        a = off[r]
        _walk(I, starts[r], goals[r], fc[a:], fn[a:], fb[a:])
    return OK, -1, -1, off, fc, fn, fb


def with_flat_answers(I: np.ndarray, starts: np.ndarray, goals: np.ndarray) -> np.ndarray:
    """``I`` extended with per-pair flat answers: every stored pair walked once through the trees.

    The flat answers are the walks' own output (cells, counts, branch bits, concatenated in table
    order with row offsets), so they are exactly what walking gives; a walk that fails here is an
    error naming the pair. A planner with them answers without walking at query time.
    """
    status, r, info, off, fc, fn, fb = _derive_flat(I, starts.astype(np.int32), goals.astype(np.int32))
    if status != OK:
        raise ValueError(f"pair ({int(starts[r])}, {int(goals[r])}): walk failed with status {status} at cell {info}")
    out = np.concatenate([I, off, fc, fn, fb]).astype(np.int32)
    base = len(I)
    out[10] = base
    out[11] = base + len(off)
    out[12] = out[11] + len(fc)
    out[13] = out[12] + len(fn)
    return out
