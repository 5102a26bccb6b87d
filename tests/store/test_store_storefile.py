import hashlib
import io
import json
import re
import zipfile

import numpy as np
import pytest

from store import FORMAT_VERSION, Store
from store.store import _FILE_TAG, _digest


def test_round_trip_is_exact(store16, tmp_path):
    path = store16.save(tmp_path / "s16.npz")
    back = Store.load(path)
    assert path.read_bytes() == back.to_bytes() == store16.to_bytes()
    assert back.info()["pairs"] == store16.n_pairs
    a, b = store16.planner(), back.planner()
    for s, e in zip(store16.table["start"].tolist()[::7], store16.table["goal"].tolist()[::7]):
        x, y = a.query_cells(s, e), b.query_cells(s, e)
        assert np.array_equal(x.t, y.t) and np.array_equal(x.q, y.q) and x.stored == y.stored
    # a plain npz reader reads it without pickle
    with np.load(path, allow_pickle=False) as z:
        assert np.array_equal(z["child"], store16.tries.child)


def test_truncated_files_are_refused(store16, tmp_path):
    data = store16.to_bytes()
    for cut in (0, 10, len(data) // 3, len(data) // 2, len(data) - 30, len(data) - 1):
        p = tmp_path / f"cut{cut}.npz"
        p.write_bytes(data[:cut])
        with pytest.raises(ValueError):
            Store.load(p)


def test_bit_flips_are_refused(store16, tmp_path):
    data = bytearray(store16.to_bytes())
    rng = np.random.default_rng(0)
    for pos in rng.choice(len(data), 60, replace=False).tolist():
        bad = bytearray(data)
        bad[pos] ^= 1 << int(rng.integers(8))
        with pytest.raises(ValueError):
            Store.from_bytes(bytes(bad))


def _rewrite(data: bytes, edit_header=None, edit_arrays=None, fix_checksum=True) -> bytes:
    zin = zipfile.ZipFile(io.BytesIO(data))
    arrays = {n[:-4]: np.load(io.BytesIO(zin.read(n)), allow_pickle=False) for n in zin.namelist()}
    header = json.loads(arrays.pop("header").tobytes())
    arrays.pop("checksum")
    if edit_header:
        edit_header(header)
    if edit_arrays:
        edit_arrays(arrays)
    hb = json.dumps(header).encode()
    digest = _digest(hb, arrays) if fix_checksum else "0" * 64
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for name, arr in [
            ("header", np.frombuffer(hb, np.uint8)),
            *arrays.items(),
            ("checksum", np.frombuffer(digest.encode(), np.uint8)),
        ]:
            b = io.BytesIO()
            np.save(b, arr, allow_pickle=False)
            z.writestr(name + ".npy", b.getvalue())
        z.comment = _FILE_TAG + b"0" * 64
    data = out.getvalue()[:-64]
    return data + (hashlib.sha256(data).hexdigest().encode() if fix_checksum else b"0" * 64)


def test_rewritten_file_with_valid_checksum_loads(store16):
    back = Store.from_bytes(_rewrite(store16.to_bytes()))
    assert back.n_pairs == store16.n_pairs


def test_newer_version_is_refused(store16):
    data = _rewrite(store16.to_bytes(), lambda h: h.update(version=FORMAT_VERSION + 1))
    with pytest.raises(ValueError, match="newer"):
        Store.from_bytes(data)


@pytest.mark.parametrize("version", [1, 3, FORMAT_VERSION - 1])
def test_older_version_is_refused_with_a_rebuild_hint(store16, version):
    data = _rewrite(store16.to_bytes(), lambda h: h.update(version=version))
    with pytest.raises(ValueError, match=f"version {version} is older.*rebuild it with r2opt build"):
        Store.from_bytes(data)


def test_altered_content_is_refused(store16):
    def edit(a):
        a["scale"] = a["scale"] * 1.01

    with pytest.raises(ValueError, match="checksum"):
        Store.from_bytes(_rewrite(store16.to_bytes(), edit_arrays=edit, fix_checksum=False))
    # a rewrite that fixes the file checksum but not the content checksum is refused too
    zin = zipfile.ZipFile(io.BytesIO(store16.to_bytes()))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as z:
        for n in zin.namelist():
            raw = zin.read(n)
            if n == "scale.npy":
                arr = np.load(io.BytesIO(raw)) * 1.01
                b = io.BytesIO()
                np.save(b, arr)
                raw = b.getvalue()
            z.writestr(n, raw)
        z.comment = _FILE_TAG + b"0" * 64
    data = out.getvalue()[:-64]
    with pytest.raises(ValueError, match="checksum mismatch, the store file was altered"):
        Store.from_bytes(data + hashlib.sha256(data).hexdigest().encode())

    def bad_refs(a):
        a["child"] = a["child"].copy()
        a["child"][0] = 10**6

    with pytest.raises(ValueError, match="references"):
        Store.from_bytes(_rewrite(store16.to_bytes(), edit_arrays=bad_refs))


def test_foreign_files_are_refused(tmp_path):
    p = tmp_path / "x.npz"
    p.write_bytes(b"hello, not a store")
    with pytest.raises(ValueError, match="not an r2opt store"):
        Store.load(p)
    np.savez(p, a=np.arange(3))
    with pytest.raises(ValueError, match="not an r2opt store"):
        Store.load(p)
    with pytest.raises(ValueError, match="does not exist"):
        Store.load(tmp_path / "missing.npz")


def test_other_format_name_is_refused(store16):
    data = _rewrite(store16.to_bytes(), lambda h: h.update(format="something-else"))
    with pytest.raises(ValueError, match="not an r2opt store"):
        Store.from_bytes(data)


def test_other_reductions_survive_a_save_load_round_trip(store16, tmp_path):
    """with_reductions records its own reductions in the header, so a reloaded store walks its tries right."""
    from store import Reductions

    other = store16.with_reductions(Reductions.none("concat"))
    back = Store.from_bytes(other.to_bytes())
    p0, p1 = store16.planner(layout="trie"), back.planner(layout="trie")
    for s, g in zip(store16.table["start"].tolist(), store16.table["goal"].tolist()):
        a, b = p0.query_cells(s, g), p1.query_cells(s, g)
        assert np.array_equal(a.t, b.t) and np.array_equal(a.q, b.q)


@pytest.mark.parametrize("edit", [lambda k: -k, lambda k: k[:, :-1].copy(), lambda k: k * np.nan])
def test_bad_interval_factors_are_refused(store16, edit):
    """A consistent checksum does not make bad knot_scale rows acceptable: the walk would read past them."""

    def change(a):
        a["knot_scale"] = np.ascontiguousarray(edit(a["knot_scale"]))

    with pytest.raises(ValueError, match="interval time-scaling factors"):
        Store.from_bytes(_rewrite(store16.to_bytes(), edit_arrays=change))


def _set(col, fn):
    def change(a):
        a[col] = np.ascontiguousarray(fn(a[col].copy()))

    return change


def _nan_first(v):
    v.flat[0] = np.nan
    return v


@pytest.mark.parametrize(
    "edit, what",
    [
        (_set("x", lambda x: x[:, :-2]), "string length 13 against the solver's 15"),
        (_set("x", _nan_first), "strings"),
        (_set("x", lambda x: np.concatenate([-x[:, :1] - 1.0, x[:, 1:]], axis=1)), "strings"),
        (_set("x", lambda x: np.concatenate([x[:, :1], x[:, 1:] * 2.0 + 4.0], axis=1)), "strings"),
        (_set("answer_scale", lambda a: a * 0.0), "answer time-scaling factors"),
        (_set("answer_scale", _nan_first), "answer time-scaling factors"),
        (_set("T", _nan_first), "stored T"),
        (_set("E_a", lambda e: -e - 1.0), "stored E_a"),
        (_set("f", _nan_first), "stored f"),
    ],
)
def test_answers_with_bad_numbers_are_refused(store16, edit, what):
    """A valid checksum does not make the stored answers' numbers acceptable: a string of another length than the
    solver's, NaN, a negative Δt or angles out of range, a slow-down below 1, non-finite or negative figures."""
    with pytest.raises(ValueError, match=re.escape(what)):
        Store.from_bytes(_rewrite(store16.to_bytes(), edit_arrays=edit))


@pytest.mark.parametrize(
    "key, value", [("criterion", "speed"), ("criterion", None), ("branch", 0), ("branch", [-1, 1])]
)
def test_a_header_of_another_criterion_or_branch_is_refused(store16, key, value):
    def change(h):
        (h["build"] if key == "branch" else h)[key] = value

    with pytest.raises(ValueError, match="criterion" if key == "criterion" else "elbow branch"):
        Store.from_bytes(_rewrite(store16.to_bytes(), edit_header=change))
