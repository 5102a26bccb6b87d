"""Golden GA results: the problems, how they are computed, and how to regenerate the file.

Regenerate ``tests/ga/golden.json`` with ``PYTHONPATH=. python tests/ga/ga_golden.py`` — only when
the algorithm, its random streams or the fitness rules change on purpose, when r2opt's default
weights change (that moves the ``dense`` cases only: the ``paper`` cases run on the preset's own
``ga.PAPER_WEIGHTS``), or when a pinned package upgrade (numpy, numba, scipy) moves the last bits.
Say which cases moved and why in the commit message, and diff the file: a value that moved and is not
explained is a bug. Never regenerate to make a failing test pass without knowing why it failed
(docs/testing.md).
"""

from __future__ import annotations

import json
from pathlib import Path

import r2opt
from ga import GASettings, solve

PATH = Path(__file__).with_name("golden.json")
ARM = r2opt.Arm()
#: the paper's continuous query (Table 1) and four pairs of 16-cell representatives (cell centres;
#: the corner cells' centres lie outside the disc and move to its edge, as in Table 1)
POINTS = {
    "table1_A_B": ((-1.00, -0.20), (1.40, 1.40)),
    "c16_0001_1111": ((-1.50, -0.50), (2**0.5, 2**0.5)),
    "c16_1010_0001": ((0.50, 0.50), (-1.50, -0.50)),
    "c16_0010_1101": ((-1.50, 0.50), (1.50, -0.50)),
    "c16_1001_0111": ((0.50, -0.50), (-0.50, 1.50)),
}
SETTINGS = {"paper": GASettings.paper(), "dense": GASettings.default(polish=False)}
SEED = 2024


def cases():
    """(name, start, goal, criterion, settings key) of every golden run."""
    for name, (a, b) in POINTS.items():
        for criterion in ("time", "energy"):
            for key in SETTINGS:
                yield name, a, b, criterion, key


def run(a, b, criterion, key, backend="fast"):
    return solve(a, b, criterion, SETTINGS[key].with_(backend=backend), seed=SEED, arm=ARM)


def compute() -> dict:
    out = {}
    for name, a, b, criterion, key in cases():
        r = run(a, b, criterion, key)
        out[f"{name}/{criterion}/{key}"] = {"x": r.x.tolist(), **r.breakdown.as_dict()}
    return out


if __name__ == "__main__":
    PATH.write_text(json.dumps(compute(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {PATH}")
