import os
import signal
import sqlite3
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pytest
from store_helpers import build_settings

from store import BuildSettings, Store, build_store

HERE = Path(__file__).parent


def test_same_store_whatever_the_executor_and_batching(store16, ga_settings):
    with ProcessPoolExecutor(2) as ex:
        other = build_store(16, "time", ga_settings, seed=3, executor=ex, settings=build_settings(batch_size=3))
    assert other.to_bytes() == store16.to_bytes()


def test_seed_changes_the_store(store16, ga_settings):
    other = build_store(16, "time", ga_settings, seed=4, workers=0, goals=[5], settings=build_settings())
    mine = store16.table
    rows = np.flatnonzero((mine["goal"] == 5) & (mine["start"] != 5))
    assert not np.array_equal(other.table["x"][other.table["start"] != 5], mine["x"][rows])


def test_journal_resume_and_identity(store16, ga_settings, tmp_path):
    j = tmp_path / "j.sqlite"
    seen = []
    first = build_store(16, "time", ga_settings, seed=3, workers=0, journal=j, goals=[2, 7], settings=build_settings(),
                        progress=lambda d, t: seen.append((d, t)))  # fmt: skip
    assert seen[0] == (0, 30) and seen[-1] == (30, 30)
    # the whole build reuses the journal's 30 pairs and equals a build without journal
    seen.clear()
    full = build_store(
        16,
        "time",
        ga_settings,
        seed=3,
        workers=0,
        journal=j,
        progress=lambda d, t: seen.append(d),
        settings=build_settings(),
    )
    assert seen[0] == 30
    assert full.to_bytes() == store16.to_bytes()
    sub = Store.from_bytes(first.to_bytes())
    assert sub.goals == frozenset({2, 7})
    with pytest.raises(ValueError, match="another build"):
        build_store(16, "time", ga_settings, seed=9, workers=0, journal=j, settings=build_settings())
    with pytest.raises(ValueError, match="another build"):
        build_store(16, "energy", ga_settings, seed=3, workers=0, journal=j, settings=build_settings())


@pytest.mark.slow
def test_killed_build_resumes_to_the_same_store(store16, ga_settings, tmp_path):
    j = tmp_path / "killed.sqlite"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(HERE.parents[1]), env.get("PYTHONPATH", "")])
    proc = subprocess.Popen([sys.executable, str(HERE / "store_build_child.py"), str(j)], env=env)
    done = 0
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and proc.poll() is None:
            time.sleep(0.05)
            if j.exists():
                try:
                    with sqlite3.connect(j, timeout=5) as c:
                        done = c.execute("SELECT COUNT(*) FROM pairs").fetchone()[0]
                except sqlite3.OperationalError:
                    continue
                if done >= 40:
                    break
        assert proc.poll() is None, "the child build ended before it could be killed"
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(30)
    finally:
        if proc.poll() is None:
            proc.kill()
    with sqlite3.connect(j) as c:
        left = c.execute("SELECT COUNT(*) FROM pairs").fetchone()[0]
        per_start = [n for (n,) in c.execute("SELECT COUNT(*) FROM pairs GROUP BY start")]
    assert 40 <= left < 240
    assert all(n % 2 == 0 or n == 15 for n in per_start), per_start  # whole batches (2 goals; 15 per start)
    seen = []
    resumed = build_store(16, "time", ga_settings, seed=3, workers=0, journal=j, progress=lambda d, t: seen.append(d),
                          settings=build_settings(batch_size=5))  # fmt: skip
    assert seen[0] == left
    assert resumed.to_bytes() == store16.to_bytes()


@pytest.mark.slow
def test_dask_local_cluster_gives_the_same_store(store16, ga_settings):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        st = build_store(16, "time", ga_settings, seed=3, scheduler=cluster.scheduler_address, goals=[2, 7],
                         settings=build_settings(batch_size=4))  # fmt: skip
    local = build_store(16, "time", ga_settings, seed=3, workers=0, goals=[2, 7], settings=build_settings())
    assert st.n_pairs == 32 and st.to_bytes() == local.to_bytes()


def test_bad_build_arguments(ga_settings):
    with pytest.raises(ValueError, match="criterion"):
        build_store(16, "speed", ga_settings, workers=0)
    with pytest.raises(ValueError, match="power of 4"):
        build_store(12, "time", ga_settings, workers=0)
    with pytest.raises(ValueError, match="seed"):
        build_store(16, "time", ga_settings, seed=-1, workers=0)
    with pytest.raises(ValueError, match="workers"):
        build_store(16, "time", ga_settings, workers=-2)
    with pytest.raises(ValueError):
        BuildSettings(sample_period=0.0)
    with pytest.raises(ValueError):
        BuildSettings(batch_size=0)


def test_cached_store_builds_once(store16, ga_settings, tmp_path):
    from store import cached_store

    calls = []
    a = cached_store(16, "time", ga_settings, seed=3, goals=[6], directory=tmp_path, workers=0, settings=build_settings(),
                     progress=lambda d, t: calls.append(d))  # fmt: skip
    assert calls and len(list(tmp_path.glob("*.npz"))) == 1
    assert not list(tmp_path.glob("*.sqlite*"))
    calls.clear()
    b = cached_store(16, "time", ga_settings, seed=3, goals=[6], directory=tmp_path, workers=0, settings=build_settings(),
                     progress=lambda d, t: calls.append(d))  # fmt: skip
    assert not calls and a.to_bytes() == b.to_bytes()
    pl, full = b.planner(), store16.planner()
    for s in store16.grid.cells.tolist():
        assert np.array_equal(pl.query_cells(s, 6).q, full.query_cells(s, 6).q)


def test_scaled_answers_meet_the_limits_and_keep_the_ga_path(tmp_path):
    """BuildSettings.scale_answers: a pair keeps the GA's string and cell path; its stored answer is
    that string run answer_scale times slower, with that answer's figures."""
    from store_helpers import TEST_DENSE_DT, build_settings

    import r2opt
    from ga import GASettings, solve_many
    from store import build_store

    gs = GASettings.default(population=24, generations=20, polish=False)
    goals = [5, 10]
    on = build_store(16, "time", gs, seed=4, workers=0, goals=goals, settings=build_settings())
    off = build_store(16, "time", gs, seed=4, workers=0, goals=goals, settings=build_settings(scale_answers=False))
    g = on.grid
    t_on, t_off = on.table, off.table
    rows = np.flatnonzero(t_on["start"] != t_on["goal"])
    for col in ("start", "goal", "x", "scale"):  # the same strings, so the same paths and tree answers
        assert np.array_equal(t_on[col], t_off[col]), col
    qs, qg = g.configs[t_off["start"][rows], 0], g.configs[t_off["goal"][rows], 0]
    seeds = [
        np.random.SeedSequence(4, spawn_key=(int(s), int(e))) for s, e in zip(t_off["start"][rows], t_off["goal"][rows])
    ]
    assert np.array_equal(solve_many(qs, qg, "time", gs, seeds).x, t_off["x"][rows])
    assert np.all(t_off["answer_scale"] == 1.0) and np.all(t_on["answer_scale"] >= 1.0)
    assert (~t_off["feasible"][rows]).any(), "the small GA should leave some answers infeasible"
    assert (t_on["answer_scale"][rows] > 1.0).any()
    for r in rows:
        x = t_on["x"][r].copy()
        x[0] *= t_on["answer_scale"][r]
        qa, qb = g.configs[t_on["start"][r], 0], g.configs[t_on["goal"][r], 0]
        figs = r2opt.dense_figures(r2opt.string_trajectory(x, qa, qb), g.arm, TEST_DENSE_DT)
        assert figs.feasible == bool(t_on["feasible"][r])
        assert np.isclose(figs.T, t_on["T"][r], rtol=0, atol=1e-12)
        assert np.isclose(t_on["f"][r], r2opt.evaluate_strings(x, qa, qb, g.arm, gs.spec("time")).f, rtol=1e-12)
        assert figs.peak_ratio <= 1.0 + r2opt.FEASIBILITY_TOL  # every stored answer meets the torque limits
        assert figs.feasible == figs.joint_range_ok


def test_a_polished_build_is_the_same_inline_and_on_processes():
    """The default build's polish (the compiled barrier method) keeps the store bit for bit equal
    whatever the executor, and every stored string is the polish of the GA's own."""
    from ga import GASettings

    gs = GASettings.default(population=24, generations=20)
    assert gs.polish and gs.polisher == "barrier"
    goals = [5, 10]
    inline = build_store(16, "energy", gs, seed=2, workers=0, goals=goals, settings=build_settings())
    with ProcessPoolExecutor(2) as ex:
        pooled = build_store(16, "energy", gs, seed=2, executor=ex, goals=goals, settings=build_settings(batch_size=1))
    assert pooled.to_bytes() == inline.to_bytes()
    plain = build_store(16, "energy", gs.with_(polish=False), seed=2, workers=0, goals=goals, settings=build_settings())
    moving = inline.table["start"] != inline.table["goal"]
    assert np.all(inline.table["f"][moving] <= plain.table["f"][moving] + 1e-12)  # the polish never loses
    assert np.mean(inline.table["f"][moving] < plain.table["f"][moving]) > 0.8
