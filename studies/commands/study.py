"""``r2opt study paper|compare|bench``: the comparative studies (CSV, PNG, summary, manifest)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from studies.progress import ProgressBar
from studies.settings import BenchSettings, CompareSettings, PaperSettings, load_settings


def _cells(text: str) -> tuple[int, ...]:
    try:
        return tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"cells are written 4,16,64 — got {text!r}") from None


def _names(text: str) -> tuple[str, ...]:
    return tuple(v.strip() for v in text.split(",") if v.strip())


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("study", help="run a study: paper (section 8), compare (vs baselines), bench (speed)")
    p.add_argument("name", choices=("paper", "compare", "bench"))
    p.add_argument("--out", type=Path, default=None, help="output folder (default results/<name>)")
    p.add_argument("--config", type=Path, default=None, help="TOML file with a [paper]/[compare]/[bench] table")
    p.add_argument("--quick", action="store_true", help="the quick setting (under a minute)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--cells", type=_cells, default=None, help="grids, e.g. 4,16,64,256")
    p.add_argument("--criteria", type=_names, default=None, help="time,energy")
    p.add_argument("--presets", type=_names, default=None, help="plain,default")
    p.add_argument("--generations", type=int, default=None, help="GA generations (default: each preset's)")
    p.add_argument("--pairs", type=int, default=None, help="compare: random point pairs (the same on every grid)")
    p.add_argument("--energy-pairs", type=int, default=None, help="compare: how many of them run under minimum energy")
    p.add_argument("--ga-seeds", type=int, default=None, help="compare: GA seeds per pair")
    p.add_argument("--workers", type=int, default=None, help="processes for store builds and the compare pairs")
    p.add_argument(
        "--components", type=_names, default=None, help="bench: ga,polish,store,build,baselines,reference,answers,warm"
    )
    p.add_argument(
        "--cache", type=Path, default=None, help="store cache folder (default $R2OPT_CACHE or ~/.cache/r2opt)"
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bars")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    out = args.out or Path("results") / args.name
    progress = (lambda label: None) if args.no_progress else (lambda label: ProgressBar(label))
    common = {"seed": args.seed}
    if args.name == "paper":
        from studies.paper import run_paper

        s = load_settings(
            PaperSettings,
            args.config,
            "paper",
            args.quick,
            {
                **common,
                "cells": args.cells,
                "criteria": args.criteria,
                "presets": args.presets,
                "generations": args.generations,
                "workers": args.workers,
            },
        )
        run_paper(s, out, cache=args.cache, progress=progress)
    elif args.name == "compare":
        from studies.compare import run_compare

        s = load_settings(
            CompareSettings,
            args.config,
            "compare",
            args.quick,
            {
                **common,
                "cells": args.cells,
                "criteria": args.criteria,
                "presets": args.presets,
                "generations": args.generations,
                "pairs": args.pairs,
                "energy_pairs": args.energy_pairs,
                "ga_seeds": args.ga_seeds,
                "workers": args.workers,
            },
        )
        run_compare(s, out, cache=args.cache, progress=progress)
    else:
        from studies.bench import run_bench

        s = load_settings(BenchSettings, args.config, "bench", args.quick, {**common, "components": args.components})
        run_bench(s, out, progress=progress)
    print(f"r2opt study {args.name}: results in {out}/ (summary.md, *.csv, *.png, manifest.json)", file=sys.stderr)
    return 0
