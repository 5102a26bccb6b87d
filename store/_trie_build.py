"""The compiled core of :func:`store.trie.build_tries`: the same bottom-up pass, the same ids.

:func:`store.trie.build_tries` states the algorithm; this is its loop in numba over entries sorted
by (cell, key), with typed dicts for the hash consing. Leaves and internal nodes get their ids in
the same order as the reference loop (cell by cell, level by level, key order), so the layout
arrays are identical (tested against the pure-Python reference, :func:`store.trie.build_tries_py`).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types
from numba.typed import Dict

_I3 = types.UniTuple(types.int64, 3)
_I2 = types.UniTuple(types.int64, 2)


@nb.njit(cache=True)
def _grow(a, n):
    if n < a.shape[0]:
        return a
    b = np.empty((max(2 * a.shape[0], 16),) + a.shape[1:], dtype=a.dtype)
    b[: a.shape[0]] = a
    return b


@nb.njit(cache=True)
def _add_leaf(leaf_index, leaves, n_leaves, a, nxt, chk, share):
    """Id of the leaf (a, next, check): the stored one with the same contents if shared, else a new one."""
    t = (a, nxt, chk)
    if share:
        j = leaf_index.get(t, -1)
        if j >= 0:
            return j, leaves, n_leaves
    leaves = _grow(leaves, n_leaves)
    leaves[n_leaves, 0] = a
    leaves[n_leaves, 1] = nxt
    leaves[n_leaves, 2] = chk
    if share:
        leaf_index[t] = n_leaves
    return n_leaves, leaves, n_leaves + 1


@nb.njit(cache=True)
def _add_node(node_index, internal, n_int, r0, r1, share):
    """Id of the internal node (r0, r1): the stored one if shared, else a new one."""
    t = (r0, r1)
    if share:
        k = node_index.get(t, -1)
        if k >= 0:
            return k, internal, n_int
    internal = _grow(internal, n_int)
    internal[n_int, 0] = r0
    internal[n_int, 1] = r1
    if share:
        node_index[t] = n_int
    return n_int, internal, n_int + 1


@nb.njit(cache=True)
def build_core(cell, key, val_a, val_next, n_cells, nb_bits, merge, absorb, share):
    """Tries of entries sorted by (cell, key). Returns (roots, child (2I,), leaves (L, 3), unpruned)."""
    leaf_index = Dict.empty(key_type=_I3, value_type=types.int64)
    node_index = Dict.empty(key_type=_I2, value_type=types.int64)
    leaves = np.empty((1024, 3), dtype=np.int64)
    n_leaves = 0
    internal = np.empty((1024, 2), dtype=np.int64)
    n_int = 0
    roots = np.full(n_cells, -1, dtype=np.int64)
    unpruned = 0
    E = cell.shape[0]
    pos = np.empty(E, dtype=np.int64)
    ref = np.empty(E, dtype=np.int64)
    a0 = 0
    while a0 < E:
        c = cell[a0]
        a1 = a0
        while a1 < E and cell[a1] == c:
            a1 += 1
        m = a1 - a0
        for d in range(nb_bits + 1):  # unpruned nodes: distinct prefixes at every depth
            sh = nb_bits - d
            cnt = 1
            for i in range(a0 + 1, a1):
                if (key[i] >> sh) != (key[i - 1] >> sh):
                    cnt += 1
            unpruned += cnt
        for i in range(m):
            j, leaves, n_leaves = _add_leaf(leaf_index, leaves, n_leaves, val_a[a0 + i], val_next[a0 + i], 0, share)
            pos[i] = key[a0 + i]
            ref[i] = -2 - j
        for _ in range(nb_bits):
            i = 0
            w = 0
            while i < m:
                p = pos[i]
                r = ref[i]
                parent = p >> 1
                if i + 1 < m and (pos[i + 1] >> 1) == parent:
                    r0 = r
                    r1 = ref[i + 1]
                    i += 2
                    done = False
                    if merge and r0 <= -2 and r1 <= -2:
                        l0 = -2 - r0
                        l1 = -2 - r1
                        if (
                            leaves[l0, 2] == 0
                            and leaves[l0, 0] == leaves[l1, 0]
                            and leaves[l0, 1] == leaves[l1, 1]
                            and leaves[l0, 2] == leaves[l1, 2]
                        ):
                            if share:
                                nr = r0
                            else:  # a copy of the leaf, as the reference's leaf(*l0)
                                j, leaves, n_leaves = _add_leaf(
                                    leaf_index, leaves, n_leaves, leaves[l0, 0], leaves[l0, 1], leaves[l0, 2], share
                                )
                                nr = -2 - j
                            pos[w] = parent
                            ref[w] = nr
                            w += 1
                            done = True
                    if not done:
                        k, internal, n_int = _add_node(node_index, internal, n_int, r0, r1, share)
                        pos[w] = parent
                        ref[w] = k
                        w += 1
                    continue
                i += 1
                bit = p & 1
                if absorb and r <= -2:
                    lj = -2 - r
                    chk = leaves[lj, 2]
                    clen = chk & 31
                    cbits = chk >> 5
                    j, leaves, n_leaves = _add_leaf(
                        leaf_index,
                        leaves,
                        n_leaves,
                        leaves[lj, 0],
                        leaves[lj, 1],
                        (((bit << clen) | cbits) << 5) | (clen + 1),
                        share,
                    )
                    pos[w] = parent
                    ref[w] = -2 - j
                    w += 1
                else:
                    r0, r1 = (r, np.int64(-1)) if bit == 0 else (np.int64(-1), r)
                    k, internal, n_int = _add_node(node_index, internal, n_int, r0, r1, share)
                    pos[w] = parent
                    ref[w] = k
                    w += 1
            m = w
        roots[c] = ref[0]
        a0 = a1
    return roots, internal[:n_int].copy(), leaves[:n_leaves].copy(), unpruned


@nb.njit(cache=True)
def count_nodes(roots, child):
    """(nodes counted as trees, distinct nodes reachable, distinct leaves reachable): post-order on the DAG."""
    n_int = child.shape[0] // 2
    size = np.full(n_int, -1, dtype=np.int64)
    n_leaf_ids = 0
    for r in roots:
        n_leaf_ids = max(n_leaf_ids, -1 - r)
    for r in child:
        n_leaf_ids = max(n_leaf_ids, -1 - r)
    seen = np.zeros(n_leaf_ids, dtype=np.bool_)
    stack = np.empty(64, dtype=np.int64)
    state = np.empty(64, dtype=np.int64)
    total = 0
    for root in roots:
        if root == -1:
            continue
        if root <= -2:
            seen[-2 - root] = True
            total += 1
            continue
        sp = 1
        stack[0] = root
        state[0] = 0
        while sp > 0:
            sp -= 1
            r = stack[sp]
            if size[r] >= 0:
                continue
            if state[sp] == 1:  # children done
                s = 1
                for b in range(2):
                    ch = child[2 * r + b]
                    if ch <= -2:
                        s += 1
                    elif ch >= 0:
                        s += size[ch]
                size[r] = s
                continue
            if sp + 3 > stack.shape[0]:
                stack = _grow(stack, stack.shape[0])
                state = _grow(state, state.shape[0])
            stack[sp] = r
            state[sp] = 1
            sp += 1
            for b in range(2):
                ch = child[2 * r + b]
                if ch <= -2:
                    seen[-2 - ch] = True
                elif ch >= 0 and size[ch] < 0:
                    stack[sp] = ch
                    state[sp] = 0
                    sp += 1
        total += size[root]
    n_internal = 0
    for r in range(n_int):
        if size[r] >= 0:
            n_internal += 1
    n_leaves = 0
    for j in range(n_leaf_ids):
        if seen[j]:
            n_leaves += 1
    return total, n_internal + n_leaves, n_leaves
