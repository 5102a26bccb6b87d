"""One record schema drives the journal, the per-pair table and the file; other layouts are refused."""

import json
import sqlite3

import numpy as np
import pytest
from store_helpers import build_settings

from r2opt import Arm
from store import FORMAT_VERSION, PAIR_COLUMNS, RECORD_COLUMNS, JournalMismatchError, build_store, record_dtype
from store.build import build_identity
from store.journal import Journal
from store.records import KEY_COLUMNS, record_layout, table_from_records
from store.solver import batch_solver


def test_the_dtype_the_table_and_the_file_follow_the_one_schema(store16):
    dt = record_dtype(15, store16.knots)
    assert dt.names == tuple(c.name for c in RECORD_COLUMNS)
    assert list(PAIR_COLUMNS) == [c.name for c in KEY_COLUMNS + RECORD_COLUMNS]
    assert dt["x"].shape == (15,) and dt["knot_scale"].shape == (store16.knots - 1,)
    assert dt.itemsize == 8 * (15 + 7 + store16.knots - 1) + 2  # packed: 7 floats and 2 bools after the string
    for name, code in PAIR_COLUMNS.items():
        assert store16.table[name].dtype == np.dtype(code), name
        assert store16.table[name].flags.c_contiguous, name
    assert store16.header()["members"][3:] == list(PAIR_COLUMNS)
    with pytest.raises(ValueError):
        record_dtype(15, 1)


def test_records_round_trip_through_the_table(store16):
    t = store16.table
    dt = record_dtype(t["x"].shape[1], store16.knots)
    recs = np.zeros(store16.n_pairs, dt)
    for c in RECORD_COLUMNS:
        recs[c.name] = t[c.name]
    back = table_from_records(t["start"], t["goal"], recs)
    for name in PAIR_COLUMNS:
        assert back[name].dtype == t[name].dtype and back[name].tobytes() == t[name].tobytes(), name


def test_the_journal_keeps_records_bit_for_bit(tmp_path):
    dt = record_dtype(5, 3)
    recs = np.zeros(2, dt)
    recs["x"] = [[0.1, 1.0, -2.0, 3.0, np.pi], [0.2, 0, 0, 0, -np.pi]]
    recs["f"] = [1.0 / 3.0, np.nextafter(1.0, 2.0)]
    recs["feasible"] = [True, False]
    recs["knot_scale"] = [[1.0, 1.5], [2.0, 2.5]]
    paths = [np.arange(8).reshape(4, 2), np.arange(4).reshape(4, 1)]
    with Journal(tmp_path / "j.sqlite", {"id": 1}, dt) as j:
        j.add_batch([(0, 1, recs[0], paths[0]), (0, 2, recs[1], paths[1])])
        with pytest.raises(ValueError, match="dtype"):
            j.add_batch([(0, 3, np.zeros(1, record_dtype(7, 3))[0], paths[1])])
    with Journal(tmp_path / "j.sqlite", {"id": 1}, dt) as j:
        got = j.read()
    assert set(got) == {(0, 1), (0, 2)}
    for i, key in enumerate([(0, 1), (0, 2)]):
        rec, path = got[key]
        assert rec.dtype == dt and rec.tobytes() == recs[i].tobytes()
        np.testing.assert_array_equal(path, paths[i])


def test_a_journal_of_the_positional_layout_is_refused_with_a_delete_hint(ga_settings, tmp_path):
    settings = build_settings()
    ident = build_identity(16, "time", batch_solver(ga_settings), 3, Arm(), settings)
    assert ident["record"] == {"format_version": FORMAT_VERSION, "columns": record_layout()}
    old = dict(ident, record={"format_version": 3, "tail": 9})  # the float-array records of store format 3
    j = tmp_path / "old.sqlite"
    con = sqlite3.connect(j)
    con.executescript("CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);")
    con.execute("INSERT INTO meta VALUES ('identity', ?)", (json.dumps(old, sort_keys=True),))
    con.commit()
    con.close()
    with pytest.raises(JournalMismatchError, match=r"another layout \(store format 3.*delete it and build again"):
        build_store(16, "time", ga_settings, seed=3, workers=0, goals=[2], journal=j, settings=settings)


def test_the_build_version_is_part_of_the_journal_identity_and_the_cache_key(ga_settings, tmp_path, monkeypatch):
    import store.build as B
    from store.cache import store_key

    settings = build_settings()
    ident = build_identity(16, "time", batch_solver(ga_settings), 3, Arm(), settings)
    assert ident["build_version"] == B.BUILD_VERSION
    key = store_key(16, "time", ga_settings, 3, Arm(), [2], settings)
    j = tmp_path / "j.sqlite"
    build_store(16, "time", ga_settings, seed=3, workers=0, goals=[2], journal=j, settings=settings)
    monkeypatch.setattr(B, "BUILD_VERSION", B.BUILD_VERSION + 1)
    assert store_key(16, "time", ga_settings, 3, Arm(), [2], settings) != key
    with pytest.raises(JournalMismatchError):  # the journal of another build version is not reused
        build_store(16, "time", ga_settings, seed=3, workers=0, goals=[2], journal=j, settings=settings)
