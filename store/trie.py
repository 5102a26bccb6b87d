r"""Per-cell binary tries over the leaf-key bits, their pruning, and a flat array layout.

Every cell c on the loop-erased path of a stored pair (s, g) holds one leaf under the pair's key.
The leaf holds the paper's two items, the number of samples n that fell in c and the next cell
(nil, −1, at the goal), plus the elbow branch of those samples (what reconstruction needs).

**Keys.** The paper's key is [start code : goal code], 4k bits for n_C = 4^k. Any order of those
bits gives an equivalent trie; :data:`KEY_ORDERS` lists the ones measured: ``"concat"`` (the
paper's), ``"goal_first"`` ([goal : start]), ``"morton"`` (start and goal code bits interleaved,
start first) and ``"morton4"`` (the bits of x_s, y_s, x_g, y_g interleaved). Each order is a bit
permutation that moves start bits and goal bits independently, so key(s, g) = A[s] | B[g] for two
tables of n_C entries.

**Reductions** (bottom-up, one pass; each is lossless for every stored key):

1. *merge* — the paper's rule (Figure 2): a node whose two children are leaves with equal
   contents becomes one leaf.
2. *absorb* — a node with a single child that is a leaf becomes that leaf: the leaf absorbs the
   sibling that no stored key uses. The leaf keeps the key bits it skipped (``check`` bits) and the
   walk compares them with the query's key, so a key that was never stored still fails (it is
   never answered by a neighbour's leaf). Only leaves without check bits are merged by rule 1, so
   every leaf answers for exactly one prefix: its position plus its check bits.
3. *share* — identical subtrees (same structure, contents and check bits) are stored once, across
   all cells (hash consing: the tries become one DAG).

**Layout.** References are int32: r ≥ 0 an internal node (children at ``child[2r]``,
``child[2r+1]``), r = −1 nothing, r ≤ −2 the leaf j = −2 − r. A leaf is three int32:
``count·8 + (turn + 1)·2 + (branch < 0)``, ``next`` (−1 at the goal) and
``check_bits·32 + check_len``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import numpy as np

from .paths import CellPath

__all__ = ["KEY_ORDERS", "Reductions", "Tries", "key_tables", "build_tries"]

KEY_ORDERS: tuple[str, ...] = ("concat", "goal_first", "morton", "morton4")

NIL = -1


def key_tables(k: int, order: str) -> tuple[np.ndarray, np.ndarray]:
    """Tables A, B (n_C,) with key(s, g) = A[s] | B[g]: the bit order of :data:`KEY_ORDERS`.

    A cell code is x bits then y bits (2k bits); ``key`` has 4k bits, most significant first.
    """
    if order not in KEY_ORDERS:
        raise ValueError(f"key order must be one of {KEY_ORDERS}, got {order!r}")
    n = 4**k
    cells = np.arange(n, dtype=np.int64)
    bits = (cells[:, None] >> np.arange(2 * k)) & 1  # code bit i (LSB = 0)
    if order == "concat":
        return cells << (2 * k), cells.copy()
    if order == "goal_first":
        return cells.copy(), cells << (2 * k)
    if order == "morton":  # s_{2k-1} g_{2k-1} s_{2k-2} ... : code bit i -> 2i+1 (start), 2i (goal)
        pos_s = 2 * np.arange(2 * k) + 1
        pos_g = 2 * np.arange(2 * k)
    else:  # morton4: x_s x_g... interleave xs, ys, xg, yg: x bit j = code bit k+j, y bit j = code bit j
        j = np.arange(2 * k) % k
        is_x = np.arange(2 * k) >= k
        pos_s = 4 * j + np.where(is_x, 3, 2)
        pos_g = 4 * j + np.where(is_x, 1, 0)
    a = (bits << pos_s).sum(axis=1)
    b = (bits << pos_g).sum(axis=1)
    return a.astype(np.int64), b.astype(np.int64)


@dataclass(frozen=True)
class Reductions:
    """Which lossless reductions the tries get (module docstring) and the key bit order."""

    key_order: str = "morton4"
    merge: bool = True
    absorb: bool = True
    share: bool = True

    def __post_init__(self) -> None:
        if self.key_order not in KEY_ORDERS:
            raise ValueError(f"key order must be one of {KEY_ORDERS}, got {self.key_order!r}")

    @classmethod
    def none(cls, key_order: str = "concat") -> Reductions:
        """The unpruned tries."""
        return cls(key_order, False, False, False)

    @classmethod
    def paper(cls, key_order: str = "concat") -> Reductions:
        """The paper's rule alone."""
        return cls(key_order, True, False, False)


@dataclass(frozen=True, eq=False)
class Tries:
    """The tries of every cell in the flat layout (module docstring), with their statistics."""

    k: int
    reductions: Reductions
    roots: np.ndarray  # (n_C,) int32 references
    child: np.ndarray  # (2 n_internal,) int32 references
    leaves: np.ndarray  # (n_leaves, 3) int32: count*2 + neg branch, next, check
    key_a: np.ndarray  # (n_C,) int64
    key_b: np.ndarray  # (n_C,) int64
    stats: dict = field(default_factory=dict)

    @property
    def key_bits(self) -> int:
        return 4 * self.k

    @property
    def n_internal(self) -> int:
        return len(self.child) // 2

    @property
    def n_leaves(self) -> int:
        return len(self.leaves)

    @property
    def nbytes(self) -> int:
        """Bytes of the layout arrays in memory (roots, children, leaves)."""
        return int(self.roots.nbytes + self.child.nbytes + self.leaves.nbytes)

    def lookup(self, cell: int, s: int, g: int) -> tuple[int, int, int, int]:
        """(count, next, branch, turn) of key [s:g] in the trie of ``cell`` (pure Python, for tests).

        Raises ``KeyError`` naming the cell when the key is not stored there.
        """
        key = int(self.key_a[s] | self.key_b[g])
        nb = self.key_bits
        ref = int(self.roots[cell])
        depth = 0
        while ref >= 0:
            bit = (key >> (nb - 1 - depth)) & 1
            ref = int(self.child[2 * ref + bit])
            depth += 1
        if ref == -1:
            raise KeyError(f"key [{s}:{g}] is not stored in the tree of cell {cell}")
        a, nxt, chk = (int(v) for v in self.leaves[-2 - ref])
        clen, cbits = chk & 31, chk >> 5
        if clen and ((key >> (nb - depth - clen)) & ((1 << clen) - 1)) != cbits:
            raise KeyError(f"key [{s}:{g}] is not stored in the tree of cell {cell} (check bits differ)")
        return a >> 3, nxt, -1 if a & 1 else 1, ((a >> 1) & 3) - 1


def build_tries(paths: Iterable[tuple[int, int, CellPath]], k: int, reductions: Reductions = Reductions()) -> Tries:
    """Insert every pair's cell path into the per-cell tries and reduce them bottom-up.

    The loop of :func:`_build_tries_reference` (the readable statement of the pass), compiled
    (:mod:`store._trie_build`): the same node and leaf ids, so the same arrays (tested).

    Parameters
    ----------
    paths : iterable of (start cell, goal cell, CellPath)
    k : int
        n_C = 4^k.
    reductions : Reductions
    """
    from ._trie_build import build_core, count_nodes

    n = 4**k
    key_a, key_b = key_tables(k, reductions.key_order)
    starts, goals, parts = [], [], []
    for s, g, path in paths:
        starts.append(int(s))
        goals.append(int(g))
        parts.append(path)
    lens = np.array([len(p.cells) for p in parts], dtype=np.int64)
    if len(parts):
        cells = np.concatenate([p.cells for p in parts]).astype(np.int64)
        counts = np.concatenate([p.counts for p in parts]).astype(np.int64)
        branches = np.concatenate([p.branches for p in parts]).astype(np.int64)
        turns = np.concatenate([p.turns for p in parts]).astype(np.int64)
    else:
        cells = counts = branches = turns = np.zeros(0, dtype=np.int64)
    pair = np.repeat(np.arange(len(parts)), lens)
    keys = (key_a[np.asarray(starts, dtype=np.int64)] | key_b[np.asarray(goals, dtype=np.int64)])[pair]
    nxt = np.full(len(cells), NIL, dtype=np.int64)
    last = np.cumsum(lens) - 1
    inner = np.ones(len(cells), dtype=bool)
    inner[last] = False
    nxt[inner] = cells[1:][inner[:-1]]
    val = counts * 8 + (turns + 1) * 2 + (branches < 0)
    order = np.lexsort((keys, cells))
    cs, ks = cells[order], keys[order]
    dup = np.flatnonzero((cs[1:] == cs[:-1]) & (ks[1:] == ks[:-1]))
    if len(dup):
        j = int(pair[order[dup[0] + 1]])
        raise ValueError(f"pair [{starts[j]}:{goals[j]}] is inserted twice into the tree of cell {int(cs[dup[0]])}")
    roots, internal, leaves, unpruned = build_core(
        cs, ks, val[order], nxt[order], n, 4 * k, reductions.merge, reductions.absorb, reductions.share
    )
    roots, child, leaves = _compact(
        roots.astype(np.int32), internal.astype(np.int32).reshape(-1), leaves.astype(np.int32).reshape(-1, 3)
    )
    tree_nodes, dag_nodes, dag_leaves = count_nodes(roots.astype(np.int64), child.astype(np.int64))
    stats = {
        "pairs": len(parts),
        "path_leaves": int(len(cells)),
        "unpruned_nodes": int(unpruned),
        "tree_nodes": int(tree_nodes),
        "nodes": int(dag_nodes),
        "leaves": int(dag_leaves),
        "internal": int(dag_nodes - dag_leaves),
    }
    return Tries(k, reductions, roots, child, leaves, key_a, key_b, stats)


def _build_tries_reference(
    paths: Iterable[tuple[int, int, CellPath]], k: int, reductions: Reductions = Reductions()
) -> Tries:
    """The pass of :func:`build_tries` in pure Python: the statement of the algorithm (tests compare).

    Parameters
    ----------
    paths : iterable of (start cell, goal cell, CellPath)
    k : int
        n_C = 4^k.
    reductions : Reductions
    """
    n = 4**k
    nb = 4 * k
    key_a, key_b = key_tables(k, reductions.key_order)
    per_cell: list[dict[int, int]] = [dict() for _ in range(n)]
    leaf_index: dict[tuple[int, int, int], int] = {}
    leaves: list[tuple[int, int, int]] = []  # (a, next, check)
    internal: list[tuple[int, int]] = []
    node_index: dict[tuple[int, int], int] = {}
    n_pairs = 0
    n_raw_leaves = 0

    def leaf(a: int, nxt: int, chk: int) -> int:
        t = (a, nxt, chk)
        if reductions.share:
            j = leaf_index.get(t)
            if j is None:
                j = leaf_index[t] = len(leaves)
                leaves.append(t)
        else:
            j = len(leaves)
            leaves.append(t)
        return -2 - j

    def node(r0: int, r1: int) -> int:
        t = (r0, r1)
        if reductions.share:
            i = node_index.get(t)
            if i is None:
                i = node_index[t] = len(internal)
                internal.append(t)
            return i
        internal.append(t)
        return len(internal) - 1

    for s, g, path in paths:
        n_pairs += 1
        key = int(key_a[s] | key_b[g])
        cells = path.cells.tolist()
        counts = path.counts.tolist()
        branches = path.branches.tolist()
        turns = path.turns.tolist()
        for i, c in enumerate(cells):
            nxt = cells[i + 1] if i + 1 < len(cells) else NIL
            if key in per_cell[c]:
                raise ValueError(f"pair [{s}:{g}] is inserted twice into the tree of cell {c}")
            per_cell[c][key] = (counts[i] * 8 + (turns[i] + 1) * 2 + (branches[i] < 0), nxt)
            n_raw_leaves += 1

    unpruned_nodes = 0
    roots = np.full(n, -1, dtype=np.int32)
    for c in range(n):
        entries = per_cell[c]
        if not entries:
            continue
        keys = np.fromiter(entries.keys(), dtype=np.int64, count=len(entries))
        for d in range(nb + 1):
            unpruned_nodes += len(np.unique(keys >> (nb - d)))
        items = sorted(entries.items())
        level = [(kk, leaf(a, nxt, 0)) for kk, (a, nxt) in items]
        for _ in range(nb):
            up: list[tuple[int, int]] = []
            i = 0
            m = len(level)
            while i < m:
                pos, ref = level[i]
                parent = pos >> 1
                if i + 1 < m and level[i + 1][0] >> 1 == parent:
                    r0, r1 = ref, level[i + 1][1]
                    i += 2
                    if reductions.merge and r0 <= -2 and r1 <= -2:
                        l0, l1 = leaves[-2 - r0], leaves[-2 - r1]
                        if l0[2] == 0 and l0 == l1:
                            up.append((parent, r0 if reductions.share else leaf(*l0)))
                            continue
                    up.append((parent, node(r0, r1)))
                    continue
                i += 1
                bit = pos & 1
                if reductions.absorb and ref <= -2:
                    a, nxt, chk = leaves[-2 - ref]
                    clen, cbits = chk & 31, chk >> 5
                    up.append((parent, leaf(a, nxt, ((bit << clen | cbits) << 5) | (clen + 1))))
                else:
                    up.append((parent, node(ref, -1) if bit == 0 else node(-1, ref)))
            level = up
        roots[c] = level[0][1]

    roots, child, leaf_arr = _compact(
        roots, np.array(internal, dtype=np.int32).reshape(-1), np.array(leaves, dtype=np.int32).reshape(-1, 3)
    )
    tree_nodes, dag_nodes, dag_leaves = _count_nodes(roots, child)
    stats = {
        "pairs": n_pairs,
        "path_leaves": n_raw_leaves,
        "unpruned_nodes": int(unpruned_nodes),
        "tree_nodes": int(tree_nodes),
        "nodes": int(dag_nodes),
        "leaves": int(dag_leaves),
        "internal": int(dag_nodes - dag_leaves),
    }
    return Tries(k, reductions, roots, child, leaf_arr, key_a, key_b, stats)


def _compact(roots: np.ndarray, child: np.ndarray, leaves: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Drop the leaves no reference uses (a merge or an absorb leaves its children's leaves behind),
    keeping the order of the others, and renumber the references to them."""
    refs = np.concatenate([roots, child])
    used = np.zeros(len(leaves), dtype=bool)
    used[-2 - refs[refs <= -2]] = True
    if used.all():
        return roots, child, leaves
    new = (np.cumsum(used) - 1).astype(np.int32)

    def remap(a: np.ndarray) -> np.ndarray:
        a = a.copy()
        m = a <= -2
        a[m] = -2 - new[-2 - a[m]]
        return a

    return remap(roots), remap(child), leaves[used].copy()


def _count_nodes(roots: np.ndarray, child: np.ndarray) -> tuple[int, int, int]:
    """(nodes counted as trees, distinct nodes reachable, distinct leaves reachable)."""
    size: dict[int, int] = {}
    seen_leaves: set[int] = set()

    def tree_size(ref: int) -> int:
        stack = [ref]
        order = []
        while stack:
            r = stack.pop()
            if r == -1 or r in size:
                continue
            if r <= -2:
                size[r] = 1
                seen_leaves.add(r)
                continue
            order.append(r)
            stack.extend((int(child[2 * r]), int(child[2 * r + 1])))
        for r in reversed(order):
            size[r] = 1 + size.get(int(child[2 * r]), 0) + size.get(int(child[2 * r + 1]), 0)
        return size.get(ref, 0)

    total = 0
    for r in roots.tolist():
        if r != -1:
            total += tree_size(r)
    internal = sum(1 for r in size if r >= 0)
    return total, internal + len(seen_leaves), len(seen_leaves)
