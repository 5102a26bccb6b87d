"""The manifest of a study run: settings, seeds, package versions, the project's commit, the machine."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import time
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Any

from .settings import json_ready

__all__ = ["machine_description", "package_versions", "project_commit", "write_manifest"]

PACKAGES = ("r2opt", "numpy", "scipy", "casadi", "toppra", "numba", "pandas", "matplotlib", "dask", "distributed")


def package_versions() -> dict[str, str]:
    out = {}
    for name in PACKAGES:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            out[name] = "not installed"
    return out


def project_commit() -> str:
    """``git describe``-like commit of the source tree r2opt runs from ("unknown" outside git)."""
    root = Path(__file__).resolve().parent.parent
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True, text=True, timeout=5)
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=root,
            capture_output=True,
            text=True,
            timeout=5,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    if head.returncode != 0:
        return "unknown"
    return head.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")


def machine_description() -> dict[str, Any]:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    mem_gib = None
    try:
        mem_gib = round(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**30, 1)
    except (ValueError, OSError, AttributeError):
        pass
    affinity = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {
        "cpu": cpu,
        "cores_usable": affinity,
        "cores_total": os.cpu_count(),
        "memory_gib": mem_gib,
        "python": platform.python_version(),
        "platform": platform.platform(),
    }


def write_manifest(
    out_dir: Path, study: str, settings: Any, started: float, extra: dict[str, Any] | None = None
) -> Path:
    """Write ``manifest.json`` for a finished study into ``out_dir`` and return its path."""
    data = {
        "study": study,
        "settings": json_ready(settings),
        "started": time.strftime("%Y-%m-%dT%H:%M:%S%z", time.localtime(started)),
        "wall_time_s": round(time.time() - started, 3),
        "commit": project_commit(),
        "versions": package_versions(),
        "machine": machine_description(),
        **(extra or {}),
    }
    path = Path(out_dir) / "manifest.json"
    path.write_text(json.dumps(json_ready(data), indent=2) + "\n")
    return path
