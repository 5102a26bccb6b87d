"""``r2opt ga``: run the GA on one query and print the answer and its fitness breakdown as JSON."""

from __future__ import annotations

import argparse
import json

import r2opt
from ga import GASettings, solve

from .arm_info import parse_point


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("ga", help="solve one query with the GA (default: r2opt's settings; --paper: the plain GA)")
    p.add_argument("--start", type=str, default="-1.0,-0.2", help="X,Y in metres (default: Table 1's A)")
    p.add_argument("--goal", type=str, default="1.4,1.4", help="X,Y in metres (default: Table 1's B)")
    p.add_argument("--criterion", choices=("time", "energy"), default="time")
    p.add_argument("--paper", action="store_true", help="the paper's plain GA: its f_ot, no polish")
    p.add_argument("--no-polish", action="store_true", help="skip the IPOPT polish")
    p.add_argument("--generations", type=int, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--backend", choices=("fast", "reference"), default="fast")
    p.add_argument("--branch", type=int, choices=(1, -1), default=1, help="+1: q2 >= 0, -1: q2 <= 0")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    kw: dict = {"backend": args.backend}
    if args.generations is not None:
        kw["generations"] = args.generations
    if args.no_polish:
        kw["polish"] = False
    settings = GASettings.paper(**kw) if args.paper else GASettings.default(**kw)
    r = solve(parse_point(args.start), parse_point(args.goal), args.criterion, settings, seed=args.seed,
              arm=r2opt.Arm(), branch=args.branch)  # fmt: skip
    out = {
        "criterion": r.criterion,
        "settings": {"torque_term": settings.torque_term, "polish": settings.polish,
                     "generations": settings.generations, "backend": settings.backend},  # fmt: skip
        "seed": args.seed,
        "x": r.x.tolist(),
        "dt": r.dt,
        "breakdown": r.breakdown.as_dict(),
        "f_before_polish": float(r.breakdown_before_polish.f),
        "evaluations": r.evaluations,
        "wall_time": r.wall_time,
    }
    if r.polish is not None:
        out["polish"] = {"status": r.polish.status, "success": bool(r.polish.success),
                         "iterations": int(r.polish.iterations), "time": float(r.polish.time)}  # fmt: skip
    print(json.dumps(out, indent=2))
    return 0
