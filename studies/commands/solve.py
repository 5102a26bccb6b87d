"""``r2opt solve``: one problem by one method (GA, collocation, TOPP-RA retiming), its figures printed as JSON."""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

import r2opt
from studies.commands.arm_info import parse_point
from studies.scoring import samples_table, trajectory_row


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("solve", help="solve one problem with the GA, collocation or TOPP-RA and print its figures")
    p.add_argument(
        "--from",
        dest="start",
        type=str,
        default="-1.0,-0.2",
        help="start point X,Y (default: Table 1's A; write --from=-1,-0.2 when X is negative)",
    )
    p.add_argument("--to", dest="goal", type=str, default="1.4,1.4", help="goal point X,Y (default: Table 1's B)")
    p.add_argument(
        "--method",
        choices=("ga", "collocation", "retime"),
        default="ga",
        help="ga: the GA; collocation: CasADi/IPOPT; retime: TOPP-RA along the straight joint line",
    )
    p.add_argument("--criterion", choices=("time", "energy"), default="time")
    p.add_argument("--branch", type=int, choices=(1, -1), default=1, help="elbow branch of both ends")
    g = p.add_argument_group("ga")
    g.add_argument("--preset", choices=("plain", "default"), default="default", help="plain: the paper's GA")
    g.add_argument("--generations", type=int, default=None)
    g.add_argument("--no-polish", action="store_true", help="skip the polish of the default preset (barrier method)")
    g.add_argument("--backend", choices=("fast", "reference"), default="fast")
    g.add_argument("--seed", type=int, default=0)
    b = p.add_argument_group("collocation / retime")
    b.add_argument("--intervals", type=int, default=None, help="collocation intervals N (default 40)")
    b.add_argument("--grid", type=int, default=None, help="TOPP-RA grid intervals (default 200)")
    o = p.add_argument_group("output")
    o.add_argument("--csv", type=Path, default=None, help="write the trajectory's samples (t, q, x, y, tau) here")
    o.add_argument("--dt", type=float, default=0.01, help="sample period of --csv (s)")
    p.set_defaults(func=run)


def _solve_ga(args: argparse.Namespace, qa, qb, arm: r2opt.Arm) -> tuple[r2opt.Trajectory, dict, bool]:
    import dataclasses

    import ga
    from studies.settings import ga_settings_for

    settings = dataclasses.replace(ga_settings_for(args.preset, args.generations), backend=args.backend)
    if args.no_polish:
        settings = dataclasses.replace(settings, polish=False)
    r = ga.solve(qa, qb, args.criterion, settings, seed=args.seed, arm=arm, configurations=True)
    info = {
        "preset": args.preset,
        "seed": args.seed,
        "polish": settings.polish,
        "generations": settings.generations,
        "backend": settings.backend,
        "x": r.x.tolist(),
        "evaluations": int(r.evaluations),
        "own_breakdown": r.breakdown.as_dict(),
        "f_before_polish": float(r.breakdown_before_polish.f),
    }
    if r.polish is not None:
        info["polish_result"] = {
            "status": r.polish.status,
            "success": bool(r.polish.success),
            "iterations": int(r.polish.iterations),
            "time": float(r.polish.time),
        }
    return r.trajectory, info, True


def _solve_baseline(args: argparse.Namespace, qa, qb, arm: r2opt.Arm) -> tuple[r2opt.Trajectory | None, dict, bool]:
    import baselines

    if args.method == "collocation":
        cs = (
            baselines.CollocationSettings()
            if args.intervals is None
            else baselines.CollocationSettings(intervals=args.intervals)
        )
        res = baselines.collocate(qa, qb, args.criterion, arm=arm, settings=cs, configurations=True)
        extra = {"intervals": cs.intervals, "node_energy": res.node_energy}
    else:
        rs = baselines.RetimeSettings() if args.grid is None else baselines.RetimeSettings(grid_intervals=args.grid)
        res = baselines.retime(baselines.straight_line(qa, qb), arm, rs)
        extra = {"grid_points": res.grid_points}
    info = {
        "status": res.status,
        "success": bool(res.success),
        "iterations": res.iterations,
        "objective": res.objective,
        "solve_time": res.solve_time,
        "solver_time": res.solver_time,
        **extra,
    }
    return res.trajectory, info, bool(res.success)


def run(args: argparse.Namespace) -> int:
    arm = r2opt.Arm()
    if args.csv is not None and not (args.dt > 0 and np.isfinite(args.dt)):
        raise ValueError(f"--dt must be a positive number of seconds, got {args.dt}")
    a, b = parse_point(args.start), parse_point(args.goal)
    qa = r2opt.inverse(arm, a, branch=args.branch)
    qb = r2opt.inverse(arm, b, branch=args.branch)
    info: dict = {"method": args.method, "criterion": args.criterion, "start": a.tolist(), "goal": b.tolist()}
    t0 = time.perf_counter()
    traj, extra, ok = (_solve_ga if args.method == "ga" else _solve_baseline)(args, qa, qb, arm)
    info.update(extra, wall_time_s=time.perf_counter() - t0)
    if traj is not None:  # every answer scored by the one scorer, with the criterion's default spec
        info["figures"] = trajectory_row(traj, arm, r2opt.FitnessSpec(criterion=args.criterion))
    print(json.dumps(info, indent=2, default=float))
    if not ok:
        print(f"r2opt: {args.method} did not succeed: {info.get('status')}", file=sys.stderr)
        return 1
    if args.csv is not None:
        samples_table(traj, arm, args.dt).to_csv(args.csv, index=False)
        print(f"r2opt: samples written to {args.csv}", file=sys.stderr)
    return 0
