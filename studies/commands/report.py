"""``r2opt report``: the headline comparison table from a compare study's summary CSV."""

from __future__ import annotations

import argparse
from pathlib import Path

#: the committed summary of the compare study that the README's table is made from
DEFAULT_SUMMARY = Path("docs/results/compare_summary.csv")


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("report", help="the headline table (markdown) from a compare_summary.csv")
    p.add_argument(
        "summary",
        type=Path,
        nargs="?",
        default=DEFAULT_SUMMARY,
        help=f"a compare_summary.csv (default {DEFAULT_SUMMARY})",
    )
    p.add_argument(
        "--manifest",
        type=Path,
        default=None,
        help="the run's manifest.json, for the line under the table (default: compare_manifest.json "
        "or manifest.json beside the summary, if present)",
    )
    p.add_argument(
        "--readme",
        type=Path,
        default=None,
        help="write the table between the marker comments of this file instead of printing it",
    )
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from studies.report import report, write_readme_table

    if args.summary.is_dir():
        raise ValueError(f"{args.summary} is a directory: give the summary CSV (compare_summary.csv)")
    if not args.summary.is_file():
        raise ValueError(f"{args.summary} does not exist (run `r2opt study compare` to make one)")
    for path, what in ((args.manifest, "--manifest"), (args.readme, "--readme")):
        if path is not None and not path.is_file():
            raise ValueError(f"{what} {path}: no such file")
    manifest = args.manifest or next(
        (
            m
            for m in (args.summary.parent / "compare_manifest.json", args.summary.parent / "manifest.json")
            if m.is_file()
        ),
        None,
    )
    if args.readme is not None:
        write_readme_table(args.summary, args.readme, manifest)
    else:
        print(report(args.summary, manifest), end="")
    return 0
