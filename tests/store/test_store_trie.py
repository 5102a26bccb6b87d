import numpy as np
import pytest

from store import KEY_ORDERS, Grid, Reductions, build_tries
from store.paths import cell_path_of_samples
from store.trie import key_tables


def synthetic_paths(n, delta=0.02):
    """Smooth-step joint-space motions between every pair of reachable cells."""
    g = Grid(n)
    out = []
    for s in g.cells.tolist():
        for e in g.cells.tolist():
            qs, qe = g.config(s), g.config(e)
            T = 0.5 + 0.5 * np.linalg.norm(qe - qs)
            N = max(2, int(round(T / delta)) + 1) if s != e else 1
            u = np.linspace(0, 1, N)[:, None]
            q = qs + (qe - qs) * (3 * u**2 - 2 * u**3)
            out.append((s, e, cell_path_of_samples(q, g)))
    return g, out


@pytest.fixture(scope="module")
def paths64():
    return synthetic_paths(64)


def test_key_tables():
    a, b = key_tables(2, "concat")
    assert format(int(a[0b0100] | b[0b1110]), "08b") == "01001110"  # the paper's leaf coordinate
    for order in KEY_ORDERS:
        a, b = key_tables(3, order)
        keys = (a[:, None] | b[None, :]).ravel()
        assert len(np.unique(keys)) == 64 * 64 and keys.max() < 2**12
    with pytest.raises(ValueError):
        key_tables(2, "zigzag")


@pytest.mark.parametrize("order", KEY_ORDERS)
@pytest.mark.parametrize("red", ["none", "paper", "absorb", "all"])
def test_every_stored_key_answers_and_others_fail(paths64, order, red):
    g, paths = paths64
    r = {
        "none": Reductions.none(order),
        "paper": Reductions.paper(order),
        "absorb": Reductions(order, True, True, False),
        "all": Reductions(order, True, True, True),
    }[red]
    tries = build_tries(paths, g.k, r)
    visits = {}
    for s, e, p in paths:
        for i, c in enumerate(p.cells.tolist()):
            nxt = int(p.cells[i + 1]) if i + 1 < len(p.cells) else -1
            assert tries.lookup(c, s, e) == (int(p.counts[i]), nxt, int(p.branches[i]), int(p.turns[i]))
            visits.setdefault(c, set()).add((s, e))
    rng = np.random.default_rng(0)
    cells = g.cells.tolist()
    misses = 0
    for _ in range(300):
        c, s, e = (int(v) for v in rng.choice(cells, 3))
        if (s, e) in visits.get(c, ()):
            continue
        misses += 1
        with pytest.raises(KeyError):
            tries.lookup(c, s, e)
    assert misses > 100


def test_figure2_merge_of_equal_siblings():
    from store.paths import CellPath

    # two pairs whose keys differ in the last bit, with equal leaves in cell 5: one leaf after pruning
    one = lambda: CellPath(np.array([5]), np.array([3]), np.array([1]))  # noqa: E731
    paths = [(5, 4, one()), (5, 5, one())]  # keys ...0100 and ...0101: siblings
    un = build_tries(paths, 2, Reductions.none())
    pr = build_tries(paths, 2, Reductions.paper())
    assert un.stats["leaves"] == 2 and pr.stats["leaves"] == 1
    assert pr.stats["nodes"] == un.stats["nodes"] - 2
    for t in (un, pr):
        assert t.lookup(5, 5, 4) == (3, -1, 1, 0) and t.lookup(5, 5, 5) == (3, -1, 1, 0)
        with pytest.raises(KeyError):
            t.lookup(5, 5, 6)


def test_reductions_halve_the_nodes(paths64):
    g, paths = paths64
    un = build_tries(paths, g.k, Reductions.none("concat")).stats
    paper = build_tries(paths, g.k, Reductions.paper("concat")).stats
    best = build_tries(paths, g.k, Reductions()).stats
    assert un["unpruned_nodes"] == un["nodes"]
    assert paper["nodes"] < un["nodes"]
    assert un["nodes"] / best["nodes"] >= 2.0


@pytest.mark.parametrize(
    "red",
    [
        Reductions(),
        Reductions.none("concat"),
        Reductions.paper("morton"),
        Reductions("goal_first", True, True, False),
        Reductions("morton4", False, True, True),
    ],
)
def test_compiled_build_equals_the_reference_loop(paths64, red):
    """build_tries (compiled) gives the very arrays and statistics of the pure-Python statement."""
    from store.trie import _build_tries_reference

    g, paths = paths64
    a, b = build_tries(paths, g.k, red), _build_tries_reference(paths, g.k, red)
    for f in ("roots", "child", "leaves", "key_a", "key_b"):
        assert np.array_equal(getattr(a, f), getattr(b, f)), f
        assert getattr(a, f).dtype == getattr(b, f).dtype, f
    assert a.stats == b.stats


def test_a_pair_inserted_twice_is_refused(paths64):
    g, paths = paths64
    with pytest.raises(ValueError, match="inserted twice"):
        build_tries(paths[:3] + paths[2:3], g.k)


@pytest.mark.parametrize("red", [Reductions(), Reductions.paper("concat"), Reductions("morton4", True, True, False)])
def test_every_stored_leaf_is_referenced(paths64, red):
    """Merges and absorbs leave their children's leaves behind; the layout keeps only referenced ones."""
    g, paths = paths64
    t = build_tries(paths, g.k, red)
    refs = np.concatenate([t.roots, t.child])
    used = np.unique(-2 - refs[refs <= -2])
    assert np.array_equal(used, np.arange(t.n_leaves))
    assert t.stats["leaves"] == t.n_leaves
