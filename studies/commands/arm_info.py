"""``r2opt arm``: the default arm, the IK of a point and its reachability."""

from __future__ import annotations

import argparse
import json

import numpy as np

import r2opt


def parse_point(text: str) -> np.ndarray:
    """``"X,Y"`` → array([X, Y]); a malformed point is a ValueError."""
    try:
        x, y = (float(v) for v in text.split(","))
    except ValueError:
        raise ValueError(f"a point is written X,Y (two numbers), got {text!r}") from None
    return np.array([x, y])


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("arm", help="show the arm's parameters; with --point, its inverse kinematics")
    p.add_argument("--point", type=str, default=None, help="X,Y in metres")
    p.add_argument("--branch", type=int, choices=(1, -1), default=1, help="+1: q2 >= 0, -1: q2 <= 0")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    arm = r2opt.Arm()
    out: dict = {"arm": arm.to_dict()}
    if args.point is not None:
        p = parse_point(args.point)
        q = r2opt.inverse(arm, p, branch=args.branch)
        out["point"] = p.tolist()
        out["q"] = q.tolist()
        out["gravity_torque"] = r2opt.gravity(arm, q).tolist()
    print(json.dumps(out, indent=2))
    return 0
