"""``r2opt baseline collocate|retime``: one collocation or TOPP-RA retiming, as JSON on stdout."""

from __future__ import annotations

import argparse
import json

import numpy as np

import r2opt

from .arm_info import parse_point


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("baseline", help="CasADi/IPOPT collocation or TOPP-RA retiming of one query")
    verbs = p.add_subparsers(dest="baseline_verb", metavar="VERB", required=True)

    c = verbs.add_parser("collocate", help="minimum-time or minimum-energy motion by direct collocation")
    _query_args(c)
    c.add_argument("--criterion", choices=("time", "energy"), default="time")
    c.add_argument("--intervals", type=int, default=40, help="collocation intervals N")
    c.set_defaults(func=run_collocate)

    r = verbs.add_parser("retime", help="TOPP-RA time-optimal retiming of the straight joint line")
    _query_args(r)
    r.add_argument("--grid", type=int, default=200, help="TOPP-RA grid intervals")
    r.set_defaults(func=run_retime)


def _query_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--start", type=str, default="-1.00,-0.20", help="X,Y in metres (default: the paper's A)")
    p.add_argument("--goal", type=str, default="1.40,1.40", help="X,Y in metres (default: the paper's B)")
    p.add_argument("--branch", type=int, choices=(1, -1), default=1, help="+1: q2 >= 0, -1: q2 <= 0")


def _report(result, extra: dict) -> dict:
    out = {
        "status": result.status,
        "success": result.success,
        "objective": result.objective,
        "iterations": result.iterations,
        "solve_time": result.solve_time,
        "solver_time": result.solver_time,
        **extra,
    }
    if result.figures is not None:
        out["figures"] = {k: (bool(v) if isinstance(v, (bool, np.bool_)) else float(v)) for k, v in result.figures.as_dict().items()}
    return out


def run_collocate(args: argparse.Namespace) -> int:
    from baselines import CollocationSettings, collocate

    res = collocate(
        parse_point(args.start), parse_point(args.goal), args.criterion,
        settings=CollocationSettings(intervals=args.intervals), branch=args.branch,
    )  # fmt: skip
    print(json.dumps(_report(res, {"criterion": args.criterion, "node_energy": res.node_energy}), indent=2))
    return 0 if res.success else 1


def run_retime(args: argparse.Namespace) -> int:
    from baselines import RetimeSettings, retime, straight_line

    arm = r2opt.Arm()
    qa = r2opt.inverse(arm, parse_point(args.start), branch=args.branch)
    qb = r2opt.inverse(arm, parse_point(args.goal), branch=args.branch)
    res = retime(straight_line(qa, qb), arm, RetimeSettings(grid_intervals=args.grid))
    print(json.dumps(_report(res, {"grid_points": res.grid_points}), indent=2))
    return 0 if res.success else 1
