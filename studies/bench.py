"""``r2opt study bench``: every performance figure of the project in one CSV.

Runs the benchmark module of each component (``studies.bench_ga``, ``bench_polish``, ``bench_store``,
``bench_baselines``; each writes its own CSVs too) and joins their tables into ``bench.csv`` with a
``component`` column, beside ``machine.csv`` (the machine) and ``manifest.json``. Speeds are medians
and ratios measured in the same run, as the machines are shared and noisy.
"""

from __future__ import annotations

import importlib
import logging
import time
from collections.abc import Callable
from pathlib import Path

import pandas as pd

from .manifest import machine_description, write_manifest
from .settings import BenchSettings, settings_dict

__all__ = ["run_bench"]

log = logging.getLogger(__name__)


def run_bench(
    settings: BenchSettings, out_dir: Path, progress: Callable[[str], Callable[[int, int], None] | None] | None = None
) -> dict[str, pd.DataFrame]:
    started = time.time()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    prog = progress or (lambda label: None)
    frames = []
    status = {}
    for comp in settings.components:
        mod = importlib.import_module(f"studies.bench_{comp}")
        sub = out_dir / comp
        sub.mkdir(exist_ok=True)
        t0 = time.perf_counter()
        df = mod.run(sub, quick=settings.quick_components, progress=prog(f"bench {comp}"))
        status[comp] = {"rows": len(df), "wall_time_s": round(time.perf_counter() - t0, 2)}
        frames.append(df.assign(component=comp))
    bench = pd.concat(frames, ignore_index=True, sort=False)
    cols = ["component"] + [c for c in bench.columns if c != "component"]
    bench = bench[cols]
    machine = pd.DataFrame([machine_description()])
    bench.to_csv(out_dir / "bench.csv", index=False)
    machine.to_csv(out_dir / "machine.csv", index=False)
    write_manifest(out_dir, "bench", settings_dict(settings), started, {"components": status})
    return {"bench": bench, "machine": machine}
