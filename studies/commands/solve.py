"""``r2opt solve``: one problem by one method (GA, collocation, TOPP-RA retiming), its figures printed."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import r2opt
from studies.commands.arm_info import parse_point
from studies.scoring import samples_table, trajectory_row


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="solve one problem with the GA, collocation or TOPP-RA and print its figures")
    p.add_argument("--from", dest="start", type=str, required=True,
                   help="start point X,Y (write --from=-1,-0.2 when X is negative)")
    p.add_argument("--to", dest="goal", type=str, required=True, help="goal point X,Y")
    p.add_argument("--method", choices=("ga", "collocation", "retime"), default="ga")
    p.add_argument("--criterion", choices=("time", "energy"), default="time")
    p.add_argument("--preset", choices=("plain", "default"), default="default", help="GA preset")
    p.add_argument("--generations", type=int, default=None, help="GA generations")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--branch", type=int, choices=(1, -1), default=1, help="elbow branch of both ends")
    p.add_argument("--csv", type=Path, default=None, help="write the trajectory's samples (t, q, x, y, tau) here")
    p.add_argument("--dt", type=float, default=0.01, help="sample period of --csv (s)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    arm = r2opt.Arm()
    a, b = parse_point(args.start), parse_point(args.goal)
    qa = r2opt.inverse(arm, a, branch=args.branch)
    qb = r2opt.inverse(arm, b, branch=args.branch)
    spec = r2opt.FitnessSpec(criterion=args.criterion)
    info: dict = {"method": args.method, "criterion": args.criterion, "start": a.tolist(), "goal": b.tolist()}
    t0 = time.perf_counter()
    if args.method == "ga":
        import ga
        from studies.paper import ga_settings_for

        res = ga.solve(qa, qb, args.criterion, ga_settings_for(args.preset, args.generations), seed=args.seed,
                       arm=arm, configurations=True)
        traj = res.trajectory
        info.update(preset=args.preset, seed=args.seed, evaluations=int(res.evaluations),
                    own_fitness=float(res.breakdown.f))
        if res.polish is not None:
            info["polish"] = {"status": res.polish.status, "iterations": int(res.polish.iterations),
                              "f_before": float(res.polish.f_before), "f_after": float(res.polish.f_after)}
        status = "ok"
    else:
        import baselines

        if args.method == "collocation":
            res = baselines.collocate(qa, qb, args.criterion, arm=arm, configurations=True)
        else:
            res = baselines.retime(baselines.straight_line(qa, qb), arm)
        traj = res.trajectory
        status = res.status
        info.update(status=res.status, success=bool(res.success), iterations=res.iterations,
                    objective=res.objective)
    info["wall_time_s"] = time.perf_counter() - t0
    if traj is None:
        info["status"] = status
        print(json.dumps(info, indent=2, default=float))
        print(f"r2opt: {args.method} failed: {status}", file=sys.stderr)
        return 1
    info["figures"] = trajectory_row(traj, arm, spec)
    print(json.dumps(info, indent=2, default=float))
    if args.csv is not None:
        samples_table(traj, arm, args.dt).to_csv(args.csv, index=False)
        print(f"r2opt: samples written to {args.csv}", file=sys.stderr)
    return 0
