"""``r2opt build``, ``r2opt query`` and ``r2opt info``: make, ask and describe a tree store."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import numpy as np

import r2opt

from ..scoring import samples_table
from .arm_info import parse_point


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("build", help="build a tree store: every ordered pair of cells solved by the GA")
    p.add_argument("--cells", type=int, required=True, help="n_C, a power of 4 (4, 16, 64, 256, 1024)")
    p.add_argument("--criterion", choices=("time", "energy"), required=True)
    p.add_argument("--out", required=True, help="store file to write (.npz)")
    p.add_argument("--workers", type=int, default=None, help="local worker processes (default: CPU count; 0: inline)")
    p.add_argument("--scheduler", default=None, help="address of a Dask scheduler (tcp://host:port)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--journal", default=None, help="SQLite journal for resume (default: OUT.journal.sqlite)")
    p.add_argument("--no-journal", action="store_true", help="keep no journal (no resume)")
    p.add_argument(
        "--plain",
        action="store_true",
        help="the paper's plain method: its GA (paper torque term, no polish), answers stored with the GA's own timing, one uniform time-scaling factor per tree answer",
    )
    p.add_argument(
        "--branch",
        default="1",
        help="the elbow branches of the pairs' ends: 1 (q2 >= 0, default), -1 (an elbow-down store) or 1,-1 (a mixed "
        "store: elbow-up start, elbow-down goal); r2opt query --elbow-down / --mixed reads them beside an elbow-up one",
    )
    p.add_argument("--generations", type=int, default=None, help="override the GA's generation count")
    p.add_argument("--population", type=int, default=None, help="override the GA's population")
    p.add_argument("--goals", default=None, help="comma-separated goal cells: build only the pairs to them")
    p.add_argument("--sample-period", type=float, default=None, help="δ [s] of the discretisation (default 0.02)")
    p.add_argument("--batch-size", type=int, default=None, help="goal cells per batch (one journal transaction)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run_build)

    q = sub.add_parser("query", help="answer a query from a store file")
    q.add_argument("file", help="store file")
    q.add_argument(
        "--from", dest="start", required=True, help="start point X,Y [m] (write --from=-1,-0.2 when X is negative)"
    )
    q.add_argument("--to", dest="goal", required=True, help="goal point X,Y [m]")
    q.add_argument("--format", choices=("csv", "json"), default="csv")
    q.add_argument(
        "--method",
        choices=("adapted", "smoothed", "paper"),
        default="adapted",
        help="adapted (default): between the points themselves; smoothed / paper: the tree reconstructions "
        "between the cells' representative points",
    )
    q.add_argument("--refine", action="store_true", help="polish the adapted answer for its end points (ms)")
    q.add_argument("--shooting", action="store_true",
                   help="with --refine, minimum time: also shoot for a bang-bang motion (milliseconds)")  # fmt: skip
    q.add_argument("--dt", type=float, default=0.01, help="sampling step of the printed samples [s]")
    q.add_argument(
        "--branch",
        default=None,
        help="elbow branch of the ends: 1 (q2 >= 0), -1, or START,GOAL (--branch=1,-1) for the adapted answer; "
        "default: the store's (1 for an elbow-up store)",
    )
    q.add_argument(
        "--elbow-down",
        dest="down",
        default=None,
        metavar="FILE",
        help="an elbow-down store (r2opt build --branch -1) beside the elbow-up store: it answers the queries with "
        "both ends elbow-down",
    )
    q.add_argument(
        "--mixed",
        default=None,
        metavar="FILE",
        help="a mixed store (r2opt build --branch=1,-1) beside the elbow-up store: it answers the queries with one "
        "end on each branch",
    )
    q.set_defaults(func=run_query)

    i = sub.add_parser("info", help="describe a store file")
    i.add_argument("file", help="store file")
    i.set_defaults(func=run_info)


def _ga_settings(args: argparse.Namespace):
    from ga import GASettings

    kw = {}
    if args.generations is not None:
        kw["generations"] = args.generations
    if args.population is not None:
        kw["population"] = args.population
    return GASettings.paper(**kw) if args.plain else GASettings.default(**kw)


def _writable(path: str, what: str) -> None:
    """A file the command will write: not a directory, in a directory that exists (checked before a build's work)."""
    p = Path(path)
    if p.is_dir():
        raise ValueError(f"{what} {path} is a directory: give a file name")
    parent = p.resolve().parent
    if not parent.is_dir():
        raise ValueError(f"{what} {path}: directory {parent} does not exist")
    if not os.access(parent, os.W_OK) or (p.exists() and not os.access(p, os.W_OK)):
        raise ValueError(f"{what} {path}: not writable")


#: how a build and a query name a store's branches
_KIND = {(1, 1): "", (-1, -1): "an elbow-down store, ", (1, -1): "a mixed store, "}
_OF = {(1, 1): "", (-1, -1): " of the elbow-down store", (1, -1): " of the mixed store"}


def _branch(text: str):
    try:
        b = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"--branch takes 1, -1 or START,GOAL (e.g. 1,-1), got {text!r}") from None
    if len(b) not in (1, 2) or any(v not in (1, -1) for v in b):
        raise ValueError(f"--branch takes 1, -1 or START,GOAL (e.g. 1,-1), got {text!r}")
    return b[0] if len(set(b)) == 1 else b


def run_build(args: argparse.Namespace) -> int:
    from store import BuildSettings, build_store

    from ..progress import ProgressBar

    _writable(args.out, "--out")
    if not args.no_journal:
        _writable(args.journal or f"{args.out}.journal.sqlite", "--journal")

    kw = {}
    if args.sample_period is not None:
        kw["sample_period"] = args.sample_period
    if args.batch_size is not None:
        kw["batch_size"] = args.batch_size
    b = _branch(args.branch)
    if b != 1:
        kw["branch"] = b
    settings = BuildSettings.plain(**kw) if args.plain else BuildSettings(**kw)  # --plain: the paper's method
    goals = None
    if args.goals:
        try:
            goals = [int(v) for v in args.goals.split(",")]
        except ValueError:
            raise ValueError(f"--goals takes comma-separated cell indices, got {args.goals!r}") from None
    journal = None if args.no_journal else (args.journal or f"{args.out}.journal.sqlite")
    progress = None if args.quiet else ProgressBar(f"build {args.cells} cells")
    st = build_store(
        args.cells, args.criterion, _ga_settings(args), seed=args.seed, goals=goals, workers=args.workers,
        scheduler=args.scheduler, journal=journal, progress=progress, settings=settings,
    )  # fmt: skip
    path = st.save(args.out)
    info = st.info()
    print(
        f"wrote {path}: {_KIND[st.branches]}{info['pairs']} pairs, {info['nodes']['nodes']} nodes "
        f"({info['node_reduction']:.2f}x fewer than unpruned), GA feasible {info['ga_feasible_rate']:.1%}, "
        f"smoothed feasible {info['smooth_feasible_rate']:.1%}"
    )
    return 0


def _load(path: str):
    from store import Store

    return Store.load(path)


def run_query(args: argparse.Namespace) -> int:
    st = _load(args.file)
    if not (args.dt > 0 and np.isfinite(args.dt)):
        raise ValueError(f"--dt must be positive, got {args.dt}")
    if args.refine and args.method != "adapted":
        raise ValueError("--refine polishes an adapted answer: it needs --method adapted")
    if args.shooting and not args.refine:
        raise ValueError("--shooting is a part of the refinement: it needs --refine")
    branch = None if args.branch is None else _branch(args.branch)
    if args.method != "adapted" and branch is not None:
        pair = branch if isinstance(branch, tuple) else (branch, branch)
        allowed = {st.branches} | ({(-1, -1)} if args.down else set()) | ({(1, -1)} if args.mixed else set())
        if pair not in allowed:
            raise ValueError(
                f"--branch {args.branch}: the tree methods run between the cells' representative points on the "
                f"branches of a store: {', '.join(str(p) for p in sorted(allowed))} here (-1 with --elbow-down FILE, "
                "1,-1 with --mixed FILE)"
            )
    planner = st.planner(
        elbow_down=None if args.down is None else _load(args.down),
        mixed=None if args.mixed is None else _load(args.mixed),
    )
    ans = planner.query(parse_point(args.start), parse_point(args.goal), method=args.method, branch=branch)
    if args.refine:
        ans = planner.refine(ans, shooting=args.shooting)
    traj = ans.trajectory
    arm = st.grid.arm
    samples = samples_table(traj, arm, args.dt)
    if ans.duration == 0.0:  # the arm held for zero time (start = goal): one sample
        samples = samples.iloc[:1]
    figs = r2opt.dense_figures(traj, arm)
    stored = ans.stored
    summary = {
        "start_cell": int(ans.pair[0]),
        "goal_cell": int(ans.pair[1]),
        "codes": [st.grid.code(ans.pair[0]), st.grid.code(ans.pair[1])],
        "method": ans.method,
        "how": {k: v for k, v in ans.how.items() if k != "refinement"},
        "cells": ans.cells.tolist() if ans.method in ("smoothed", "paper") else None,
        "T": ans.duration,
        "E_a": figs.E_a,
        "peak_ratio_1": figs.peak_ratio1,
        "peak_ratio_2": figs.peak_ratio2,
        "feasible": figs.feasible,
        "offset": list(ans.offset),
        "refinement": vars(ans.refinement) if ans.refinement is not None else None,
        "stored": stored,
    }
    if args.format == "json":
        print(json.dumps({"samples": samples.to_dict(orient="list"), "summary": summary}, indent=1))
        return 0
    samples.to_csv(sys.stdout, index=False, float_format="%.6g", lineterminator="\n")
    figures = (
        f"T={ans.duration:.4g} s, E_a={figs.E_a:.4g} J, peak ratios {figs.peak_ratio1:.3f}/{figs.peak_ratio2:.3f}, "
        f"feasible={figs.feasible}"
    )
    if summary["cells"] is None:  # an adapted (or refined) answer: between the points themselves
        how = ans.how
        seed = "a polished string" if how["seed"] is None else f"stored pair {how['seed'][0]}->{how['seed'][1]}"
        print(
            f"# {ans.method} answer, cells {summary['start_cell']}->{summary['goal_cell']}, {figures}; from {seed}"
            f"{_OF[how['store_branches']]}{' (mirrored)' if how['mirrored'] else ''}"
            f"{' (reversed)' if how['reversed'] else ''}"
            f", {how['timing']} timing, {how['candidates']} candidates" + _refined(ans.refinement)
        )
    else:
        print(
            f"# {ans.method} tree answer, cells {summary['start_cell']}->{summary['goal_cell']} via "
            f"{len(summary['cells'])} cells, {figures}, scale={stored['scale']:.4g}, stored f={stored['f']:.6g}, "
            f"offset {summary['offset'][0]:.3g}/{summary['offset'][1]:.3g} m"
        )
    return 0


def _refined(r) -> str:
    """The summary line's account of a refinement: the polisher's status, the shooting's, which motion it is."""
    if r is None:
        return ""
    shot = "" if r.shooting is None else f", shooting {r.shooting}"
    return f"; refined: polish {r.status}{shot}, the {r.source}'s motion"


def run_info(args: argparse.Namespace) -> int:
    print(json.dumps(_load(args.file).info(), indent=1))
    return 0
