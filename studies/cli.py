"""The ``r2opt`` command line: the one place that sees every package.

Each verb lives in a small module of :mod:`studies.commands` with ``register(subparsers)``; the
list below is the whole command line.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from collections.abc import Sequence

import r2opt

#: modules of studies.commands, one verb (or a family of verbs) each
COMMAND_MODULES: tuple[str, ...] = (
    "studies.commands.arm_info",
    "studies.commands.study",
    "studies.commands.solve",
    "studies.commands.store_cli",
    "studies.commands.report",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="r2opt",
        description=(
            "Real-time trajectory planning for a 2R arm: the paper's GA and per-cell trees, "
            "with CasADi/IPOPT and TOPP-RA baselines, all scored by one scorer."
        ),
    )
    parser.add_argument("--version", action="version", version=f"r2opt {r2opt.__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more log output (-v, -vv)")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        return int(args.func(args) or 0)
    except (ValueError, OSError) as exc:  # bad input or a file that cannot be read or written: a message, no traceback
        print(f"r2opt: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
