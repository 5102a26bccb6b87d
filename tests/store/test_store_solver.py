"""build_store takes its batch solver as an object: the GA's by default, any store.BatchSolver otherwise."""

import json
import pickle
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest
from store_fake_solver import FakeSolver
from store_helpers import build_settings

from store import BatchSolver, GASolver, Store, batch_solver, build_store, cached_store
from store.cache import store_key


def test_a_gasettings_is_the_ga_solver_and_its_identity_is_the_settings(ga_settings):
    s = batch_solver(ga_settings)
    assert isinstance(s, GASolver) and isinstance(s, BatchSolver) and s.settings is ga_settings
    ident = s.identity
    assert ident["__class__"] == "GASettings" and ident["generations"] == 20 and ident["polish"] is False
    json.dumps(ident)  # JSON-able
    assert pickle.loads(pickle.dumps(s)) == s
    assert s.spec("energy") == ga_settings.spec("energy")
    fake = FakeSolver()
    assert batch_solver(fake) is fake and isinstance(fake, BatchSolver)
    with pytest.raises(ValueError, match="BatchSolver"):
        batch_solver({"generations": 20})
    with pytest.raises(ValueError, match="GASettings"):
        GASolver("default")


def test_the_ga_solver_builds_the_same_store_as_its_settings(store16, ga_settings):
    st = build_store(16, "time", GASolver(ga_settings), seed=3, workers=0, settings=build_settings())
    assert st.to_bytes() == store16.to_bytes()


def test_a_fake_solver_builds_a_store_recorded_under_its_identity(tmp_path):
    fake = FakeSolver(m=5)
    inline = build_store(16, "time", fake, seed=1, workers=0, goals=[3, 9], settings=build_settings())
    with ProcessPoolExecutor(2) as ex:  # it pickles to the workers and gives the same bytes there
        pooled = build_store(16, "time", fake, seed=1, executor=ex, goals=[3, 9], settings=build_settings(batch_size=2))
    assert pooled.to_bytes() == inline.to_bytes()
    assert inline.meta["ga_settings"] == fake.identity
    assert inline.table["x"].shape == (inline.n_pairs, 11)  # the solver's string length, 1 + 2m
    back = Store.from_bytes(inline.to_bytes())
    assert back.meta["ga_settings"] == fake.identity
    # the store answers from the solver's strings: each moving pair's x is the fake's answer for its own seed
    t = inline.table
    r = int(np.flatnonzero(t["start"] != t["goal"])[0])
    s, g = int(t["start"][r]), int(t["goal"][r])
    qs, qg = inline.grid.configs[[s], 0], inline.grid.configs[[g], 0]
    x, _ = fake(qs, qg, "time", [np.random.SeedSequence(1, spawn_key=(s, g))], inline.grid.arm)
    np.testing.assert_array_equal(t["x"][r], x[0])
    # the identity keys the journal and the cache
    j = tmp_path / "j.sqlite"
    build_store(16, "time", fake, seed=1, workers=0, goals=[3], journal=j, settings=build_settings())
    with pytest.raises(ValueError, match="another build"):
        build_store(16, "time", FakeSolver(m=5, wiggle=0.1), seed=1, workers=0, goals=[3], journal=j,
                    settings=build_settings())  # fmt: skip
    args = (16, "time")
    assert store_key(*args, fake, 1, inline.grid.arm, None, build_settings()) != store_key(
        *args, FakeSolver(m=5, wiggle=0.1), 1, inline.grid.arm, None, build_settings())  # fmt: skip
    c = cached_store(
        16, "time", fake, seed=1, goals=[9], directory=tmp_path / "c", workers=0, settings=build_settings()
    )
    assert c.meta["ga_settings"] == fake.identity
