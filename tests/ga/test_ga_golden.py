"""Golden values at fixed seeds (tests/ga/golden.json; see ga_golden.py for how and when to regenerate)."""

import json

import numpy as np
import pytest
from ga_golden import ARM, PATH, POINTS, SEED, SETTINGS, cases, run

import r2opt
from r2opt.kernel import fitness_fast

GOLDEN = json.loads(PATH.read_text())
CASES = list(cases())
PARTS = ("f", "f_mc", "qd", "qdd", "pd", "pdd", "f_ot", "T", "E_a")


def _key(name, criterion, key):
    return f"{name}/{criterion}/{key}"


def test_golden_file_covers_every_case():
    assert sorted(GOLDEN) == sorted(_key(n, c, k) for n, _, _, c, k in CASES)


@pytest.mark.parametrize("name, a, b, criterion, key", CASES, ids=[_key(c[0], c[3], c[4]) for c in CASES])
def test_fast_path_reproduces_golden(name, a, b, criterion, key):
    g = GOLDEN[_key(name, criterion, key)]
    r = run(a, b, criterion, key)
    np.testing.assert_allclose(r.x, g["x"], rtol=1e-10, atol=1e-12)
    for part in PARTS:
        assert getattr(r.breakdown, part) == pytest.approx(g[part], rel=1e-10, abs=1e-12), part


@pytest.mark.parametrize("criterion", ["time", "energy"])
@pytest.mark.parametrize("key", list(SETTINGS))
def test_reference_path_reproduces_golden_table1(criterion, key):
    g = GOLDEN[_key("table1_A_B", criterion, key)]
    a, b = CASES[0][1], CASES[0][2]
    r = run(a, b, criterion, key, backend="reference")
    np.testing.assert_allclose(r.x, g["x"], rtol=1e-10, atol=1e-12)
    assert r.breakdown.f == pytest.approx(g["f"], rel=1e-10)


SEEDS = 16


def _random_search_best(qs, qg, s, spec, seed):
    """Best f of s.evaluations() strings drawn like the GA's initial population."""
    rng = np.random.default_rng(seed)
    n = s.evaluations()
    x = np.empty((n, s.string_length))
    x[:, 0] = rng.uniform(*s.dt_bounds, n)
    x[:, 1:] = rng.uniform(-np.pi, np.pi, (n, 2 * s.m))
    return fitness_fast(x, qs, qg, ARM, spec).min()


@pytest.mark.parametrize("criterion", ["time", "energy"])
@pytest.mark.parametrize("key", list(SETTINGS))
def test_ga_beats_random_search_with_the_same_evaluations(criterion, key):
    # On every golden problem, the median over 16 seeds of the GA's best f is below the median of
    # random search's best f with as many evaluations. (One seed is not enough: at the paper's
    # settings the minimum-time GA spreads from 1.0 to 6.7 over seeds, random search 4.5-5.3.)
    from ga import solve_many

    s = SETTINGS[key]
    spec = s.spec(criterion)
    for name, (a, b) in POINTS.items():
        qs, qg = r2opt.inverse(ARM, np.array(a)), r2opt.inverse(ARM, np.array(b))
        ga = solve_many(np.tile(qs, (SEEDS, 1)), np.tile(qg, (SEEDS, 1)), criterion, s, list(range(SEEDS))).f
        rs = [_random_search_best(qs, qg, s, spec, seed) for seed in range(SEEDS)]
        assert np.median(ga) < np.median(rs), name


@pytest.mark.slow
@pytest.mark.parametrize(
    "name, a, b, criterion, key",
    [c for c in CASES if c[4] == "dense"],
    ids=[_key(c[0], c[3], c[4]) for c in CASES if c[4] == "dense"],
)
def test_polish_improves_or_keeps_every_golden_result(name, a, b, criterion, key):
    pytest.importorskip("ga.polish")
    from ga import solve

    g = GOLDEN[_key(name, criterion, key)]
    r = solve(a, b, criterion, SETTINGS[key].with_(polish=True), seed=SEED, arm=ARM)
    assert r.polish is not None
    assert r.breakdown_before_polish.f == pytest.approx(g["f"], rel=1e-10)
    assert r.breakdown.f <= g["f"] * (1 + 1e-12)
    assert r.polish.f_after <= r.polish.f_before * (1 + 1e-12)
    assert 0.05 <= r.x[0] <= 1.6 and np.all(np.abs(r.x[1:]) <= np.pi + 1e-12)


@pytest.mark.parametrize("name, a, b, criterion, key", CASES, ids=[_key(c[0], c[3], c[4]) for c in CASES])
def test_golden_strings_reproduce_their_stored_breakdown(name, a, b, criterion, key):
    """The numpy reference scorer, given each golden string, gives back the breakdown stored beside it."""
    g = GOLDEN[_key(name, criterion, key)]
    qs, qg = r2opt.inverse(ARM, np.array(a)), r2opt.inverse(ARM, np.array(b))
    got = r2opt.evaluate_strings(np.array(g["x"]), qs, qg, ARM, SETTINGS[key].spec(criterion))
    for part in PARTS:
        assert float(getattr(got, part)) == pytest.approx(g[part], rel=1e-12, abs=1e-12), part
    assert g["f_mc"] == (g["T"] if criterion == "time" else g["E_a"])
    assert g["T"] == pytest.approx(8 * g["x"][0], rel=1e-15)


def test_paper_preset_weights_are_pinned():
    """The paper preset carries its own β: the golden paper values must not move with r2opt's defaults."""
    from ga import PAPER_WEIGHTS, GASettings

    s = SETTINGS["paper"]
    assert s.weights is PAPER_WEIGHTS
    assert PAPER_WEIGHTS.time == r2opt.Weights(1.0, 1e-5, 1e-7, 1e-3, 1e-3, 10.0)
    assert PAPER_WEIGHTS.energy == r2opt.Weights(1.0, 10.0, 1e-5, 10.0, 1e-2, 100.0)
    assert s.spec("energy").weights == PAPER_WEIGHTS.energy
    assert GASettings.paper(weights=None).spec("time").weights == r2opt.Weights.default("time")
