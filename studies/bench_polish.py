r"""Benchmark of the GA's polishers (IPOPT and the barrier method), and the study behind the default weights β.

``run(out_dir, quick)`` (joins ``r2opt study bench``) polishes with both polishers the same start
strings, for every fitness spec (time / energy × paper / dense torque term) and a seeded set of
problems (the paper's query A → B and random pairs of reachable points):

* *random* starts: strings drawn like the GA's initial population;
* *near* starts: the best multi-start answer perturbed by N(0, 0.05) (Δt by a 5 % factor),
  a stand-in for a GA's best string until the GA lands;

and writes one row per polish (``polish_bench.csv``) and the medians per spec and start kind
(``polish_bench_summary.csv``, per polisher): time per polish, fraction reaching the solver's KKT
tolerance ("Solve_Succeeded"), f before/after, and the fraction that reaches the best f of all runs.

``weights_study(out_dir)`` measures what a weight set does to the optimum of each criterion
(multi-start polish with the dense torque term) against references computed here:

* time: T_string_min, the minimum T over strings with the torque limits imposed at 16 points per
  interval of the string's own spline (no smoothness terms); T_toppra, TOPP-RA's minimum time
  along the optimum's own path (a lower bound for that path); for A → B, ≈ 1.1 s (docs/design.md).
* energy: E_string_min, the minimum over strings of the continuous E_a = ∫ Σ|τ_i q̇_i| dt
  (trapezoid on 16 points per interval of the spline, torque limits there), and the bound
  E_a ≥ |V(q_goal) − V(q_start)| of a rest-to-rest motion.

Every answer is judged densely with :func:`r2opt.dense_figures` (1 ms).
Command: ``PYTHONPATH=. python -m studies.bench_polish [--quick] [--weights] OUT_DIR``.
"""

from __future__ import annotations

import argparse
import logging
import pathlib
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ga.barrier import BarrierSettings
from ga.polish import PolisherBase, PolishSettings, get_polisher, multistart, multistart_strings
from r2opt import (
    Arm,
    FitnessSpec,
    Weights,
    dense_figures,
    evaluate_strings,
    inverse,
    inverse_dynamics,
    potential_energy,
    spline_stencil,
    string_trajectory,
)

log = logging.getLogger(__name__)

POINT_A = (-1.00, -0.20)
POINT_B = (1.40, 1.40)
SPECS = [FitnessSpec(criterion=c, torque_term=t) for c in ("time", "energy") for t in ("paper", "dense")]


@dataclass(frozen=True)
class Problem:
    """One string problem: its name, points and end configurations (q2 ≥ 0 branch)."""

    name: str
    p_start: tuple[float, float]
    p_goal: tuple[float, float]
    q_start: np.ndarray
    q_goal: np.ndarray


def problems(arm: Arm = Arm(), n_random: int = 10, seed: int = 2026) -> list[Problem]:
    """The paper's query A → B and ``n_random`` seeded pairs of reachable points.

    Random points are uniform in angle and in radius r ∈ [0.2, 1.9] m (away from the centre and
    from the outer boundary, where the arm is singular); a pair closer than 0.5 m is redrawn.
    """
    rng = np.random.default_rng(seed)
    out = [_problem(arm, "A-B", POINT_A, POINT_B)]
    while len(out) < n_random + 1:
        r, phi = rng.uniform(0.2, 1.9, 2), rng.uniform(-np.pi, np.pi, 2)
        p = np.round(np.stack([r * np.cos(phi), r * np.sin(phi)], axis=1), 2)
        if np.linalg.norm(p[0] - p[1]) < 0.5:
            continue
        out.append(_problem(arm, f"R{len(out):02d}", tuple(p[0]), tuple(p[1])))
    return out


def _problem(arm: Arm, name: str, a, b) -> Problem:
    return Problem(
        name, tuple(map(float, a)), tuple(map(float, b)), inverse(arm, np.array(a)), inverse(arm, np.array(b))
    )


def _near_starts(rng: np.random.Generator, x: np.ndarray, k: int, sigma: float, polisher: PolisherBase) -> np.ndarray:
    X = np.repeat(x[None, :], k, axis=0)
    X[:, 1:] += rng.normal(0.0, sigma, (k, x.size - 1))
    X[:, 0] *= np.exp(rng.normal(0.0, sigma, k))
    return np.clip(X, *polisher.box)


def run(out_dir: pathlib.Path, quick: bool = False, progress: Callable[[int, int], None] | None = None) -> pd.DataFrame:
    """Polish bench (module docstring); writes ``polish_bench.csv`` and ``polish_bench_summary.csv``."""
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = Arm()
    probs = problems(arm, n_random=1 if quick else 10)
    n_random, n_near = (8, 4) if quick else (30, 10)
    rows = []
    total, done = len(SPECS) * len(probs), 0
    for spec in SPECS:
        ipopt = get_polisher(arm, spec, settings=PolishSettings())
        barrier = get_polisher(arm, spec, settings=BarrierSettings())
        for k, prob in enumerate(probs):
            rng = np.random.default_rng([7, k, SPECS.index(spec)])
            X_random = multistart_strings(rng, n_random, prob.q_start, prob.q_goal, spec.m, ipopt.dt_bounds, n_lines=0)
            runs = {"ipopt": {"random": ipopt.polish_many(X_random, prob.q_start, prob.q_goal)}}
            best = min(runs["ipopt"]["random"], key=lambda r: r.f_after)
            X_near = _near_starts(rng, best.x, n_near, 0.05, ipopt)
            runs["ipopt"]["near"] = ipopt.polish_many(X_near, prob.q_start, prob.q_goal)
            runs["barrier"] = {kind: barrier.polish_many(X, prob.q_start, prob.q_goal)
                               for kind, X in (("random", X_random), ("near", X_near))}  # fmt: skip
            f_best = min(r.f_after for by_kind in runs.values() for res in by_kind.values() for r in res)
            for name, by_kind in runs.items():
                for kind, results in by_kind.items():
                    for r in results:
                        rows.append(
                            dict(
                                polisher=name,
                                criterion=spec.criterion,
                                torque_term=spec.torque_term,
                                problem=prob.name,
                                start=kind,
                                f_before=r.f_before,
                                f_after=r.f_after,
                                f_best=f_best,
                                reached_best=bool(r.f_after <= f_best * (1 + 1e-6) + 1e-12),
                                iterations=r.iterations,
                                time_ms=1e3 * r.time,
                                status=r.status,
                                success=r.success,
                            )  # fmt: skip
                        )
            done += 1
            if progress is not None:
                progress(done, total)
    df = pd.DataFrame(rows)
    df.to_csv(out_dir / "polish_bench.csv", index=False)
    summary = summarise(df)
    summary.to_csv(out_dir / "polish_bench_summary.csv", index=False)
    return df


def summarise(df: pd.DataFrame) -> pd.DataFrame:
    """Medians and rates per (polisher, criterion, torque term, start kind)."""
    g = df.groupby(["polisher", "criterion", "torque_term", "start"], sort=False)
    return g.agg(
        runs=("success", "size"),
        time_ms_median=("time_ms", "median"),
        iterations_median=("iterations", "median"),
        success_rate=("success", "mean"),
        reached_best_rate=("reached_best", "mean"),
        f_before_median=("f_before", "median"),
        f_after_median=("f_after", "median"),
        f_ratio_median=("f_after", lambda s: float(np.median(s / df.loc[s.index, "f_before"]))),
    ).reset_index()


# --------------------------------------------------------------------------- references


class _ReferenceSolver:
    """min T or min continuous E_a over strings, torque limits at S points per interval (smooth NLP)."""

    def __init__(self, arm: Arm, criterion: str, m: int = 7, points: int = 15, dt_bounds=(0.05, 1.6)) -> None:
        import casadi as ca

        n = m + 1
        x = ca.SX.sym("x", 1 + 2 * m)
        p = ca.SX.sym("p", 4)
        dt = x[0]
        Q = ca.vertcat(p[0:2].T, ca.reshape(x[1:], 2, m).T, p[2:4].T)  # (n+1) x 2
        _, W0, W1, W2 = spline_stencil(n, points)
        qk, qdk, qddk = ca.mtimes(ca.DM(W0), Q), ca.mtimes(ca.DM(W1), Q) / dt, ca.mtimes(ca.DM(W2), Q) / (dt * dt)
        K = W0.shape[0]
        tau = [inverse_dynamics(arm, qk[k, :].T, qdk[k, :].T, qddk[k, :].T) for k in range(K)]
        tau_v = ca.vertcat(*tau)
        tau_max = np.tile(np.array(arm.tau_max), K)
        g, lbg, ubg = [tau_v], [-tau_max], [tau_max]
        if criterion == "time":
            z, obj, n_e = x, n * dt, 0
        else:
            power = ca.vertcat(*[tau[k] * qdk[k, :].T for k in range(K)])
            e = ca.SX.sym("e", 2 * K)
            h = np.full(K, 1.0 / (points + 1))
            h[0] *= 0.5
            h[-1] *= 0.5
            obj = dt * ca.dot(ca.DM(np.repeat(h, 2)), e)
            z, n_e = ca.vertcat(x, e), 2 * K
            g += [e - power, e + power]
            lbg += [np.zeros(2 * K)] * 2
            ubg += [np.full(2 * K, np.inf)] * 2
        self.n_x, self.n_e = 1 + 2 * m, n_e
        self.lbz = np.r_[dt_bounds[0], np.full(2 * m, -np.pi), np.zeros(n_e)]
        self.ubz = np.r_[dt_bounds[1], np.full(2 * m, np.pi), np.full(n_e, np.inf)]
        self.lbg, self.ubg = np.concatenate(lbg), np.concatenate(ubg)
        opts = {"ipopt": {"print_level": 0, "sb": "yes", "max_iter": 1000, "tol": 1e-9}, "print_time": False}
        self.solver = ca.nlpsol("reference", "ipopt", {"x": z, "p": p, "f": obj, "g": ca.vertcat(*g)}, opts)
        self.power = (
            ca.Function("power", [x, p], [ca.vertcat(*[tau[k] * qdk[k, :].T for k in range(K)])]) if n_e else None
        )

    def solve(self, x0: np.ndarray, p: np.ndarray) -> tuple[np.ndarray, float, bool]:
        z0 = np.asarray(x0, dtype=float)
        if self.n_e:
            z0 = np.r_[z0, np.abs(np.asarray(self.power(x0, p), dtype=float).ravel())]
        sol = self.solver(x0=z0, p=p, lbx=self.lbz, ubx=self.ubz, lbg=self.lbg, ubg=self.ubg)
        ok = bool(self.solver.stats()["success"])
        return np.asarray(sol["x"], dtype=float).ravel()[: self.n_x], float(sol["f"]), ok


def toppra_min_time(arm: Arm, x: np.ndarray, q_start: np.ndarray, q_goal: np.ndarray, gridpoints: int = 400) -> float:
    """TOPP-RA's minimum time along the path of string ``x`` (rest to rest), NaN if it fails.

    :func:`baselines.retime` of the string's own spline (its exact geometric path) on
    ``gridpoints`` grid intervals.
    """
    from baselines import RetimeSettings, retime

    r = retime(string_trajectory(x, q_start, q_goal), arm, RetimeSettings(grid_intervals=gridpoints))
    return float(r.trajectory.duration) if r.success else float("nan")


# --------------------------------------------------------------------------- weights study


def weights_candidates() -> dict[str, list[tuple[str, Weights, int]]]:
    """The weight sets the study compares, per criterion: (label, weights, points per interval S)."""
    old_t = Weights(mc=1.0, qd=1e-4, qdd=1e-6, pd=1e-2, pdd=1e-2, ot=10.0)
    old_e = Weights(mc=1.0, qd=1e-3, qdd=1e-5, pd=1e-2, pdd=1e-2, ot=10.0)
    low_t = Weights(1.0, 1e-5, 1e-7, 1e-3, 1e-3, 10.0)
    time_sets = [
        ("old guess", old_t, 3),
        ("no smoothing", Weights(1.0, 0.0, 0.0, 0.0, 0.0, 10.0), 3),
        ("old/10", low_t, 3),
        ("old/10, ot 100", Weights(1.0, 1e-5, 1e-7, 1e-3, 1e-3, 100.0), 3),
        ("old x10", Weights(1.0, 1e-3, 1e-5, 1e-1, 1e-1, 10.0), 3),
        ("old/10, S=15", low_t, 15),
    ]
    energy_sets = [
        ("old guess", old_e, 3),
        ("no smoothing", Weights(1.0, 0.0, 0.0, 0.0, 0.0, 10.0), 3),
        ("pdd 10", Weights(1.0, 1e-3, 1e-5, 1e-2, 10.0, 10.0), 3),
        ("pd 10", Weights(1.0, 1e-3, 1e-5, 10.0, 1e-2, 10.0), 3),
        ("pd 10 qd 1", Weights(1.0, 1.0, 1e-5, 10.0, 1e-2, 10.0), 3),
        ("pd 10 qd 3", Weights(1.0, 3.0, 1e-5, 10.0, 1e-2, 10.0), 3),
        ("pd 10 qd 10", Weights(1.0, 10.0, 1e-5, 10.0, 1e-2, 10.0), 3),
        ("pd 10 qd 30", Weights(1.0, 30.0, 1e-5, 10.0, 1e-2, 10.0), 3),
        ("pd 10 qd 10, ot 100", Weights(1.0, 10.0, 1e-5, 10.0, 1e-2, 100.0), 3),
    ]
    return {"time": time_sets, "energy": energy_sets}


def weights_study(
    out_dir: pathlib.Path,
    n_problems: int = 10,
    n_random: int = 40,
    candidates: dict[str, Sequence[tuple[str, Weights, int]]] | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> pd.DataFrame:
    """Optimum of each criterion under each weight set vs the references (module docstring).

    Writes ``polish_weights.csv`` (one row per problem, criterion and weight set) and returns it.
    """
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    arm = Arm()
    cands = candidates if candidates is not None else weights_candidates()
    probs = problems(arm, n_random=n_problems)
    rows = []
    total = sum(len(v) for v in cands.values()) * len(probs)
    done = 0
    for criterion, sets in cands.items():
        ref = _ReferenceSolver(arm, criterion)
        for k, prob in enumerate(probs):
            p = np.r_[prob.q_start, prob.q_goal]
            answers = []
            for label, w, S in sets:
                t0 = time.perf_counter()
                spec = FitnessSpec(criterion=criterion, weights=w, torque_term="dense", points_per_interval=S)
                rng = np.random.default_rng([11, k])  # the same starts for every weight set
                best, res = multistart(
                    get_polisher(arm, spec, settings=PolishSettings()),
                    prob.q_start,
                    prob.q_goal,
                    rng,
                    n_random=n_random,
                )
                b = evaluate_strings(best.x, prob.q_start, prob.q_goal, arm, spec)
                d = dense_figures(string_trajectory(best.x, prob.q_start, prob.q_goal), arm)
                answers.append(best.x)
                rows.append(
                    dict(
                        criterion=criterion,
                        weights=label,
                        problem=prob.name,
                        p_start=prob.p_start,
                        p_goal=prob.p_goal,
                        beta=tuple(w.as_array()),
                        points_per_interval=S,
                        f=best.f_after,
                        T=float(b.T),
                        E_a_string=float(b.E_a),
                        E_a_dense=d.E_a,
                        f_ot=float(b.f_ot),
                        peak_ratio=d.peak_ratio,
                        feasible=d.feasible,
                        reg_share=float(1.0 - w.mc * b.f_mc / b.f) if b.f > 0 else 0.0,
                        success_rate=float(np.mean([r.success for r in res])),
                        seconds=time.perf_counter() - t0,
                    )  # fmt: skip
                )
                done += 1
                if progress is not None:
                    progress(done, total)
            # the reference from every answer found above (and the straight lines in multistart's starts)
            best_ref = (np.nan, None)
            for x0 in answers:
                xr, val, ok = ref.solve(x0, p)
                if ok and not (val >= best_ref[0]):
                    best_ref = (val, xr)
            ref_val, ref_x = best_ref
            extra = {}
            if criterion == "time":
                extra["T_string_min"] = ref_val
            else:
                extra["E_string_min"] = ref_val
                extra["E_lower_bound"] = float(
                    abs(potential_energy(arm, prob.q_goal) - potential_energy(arm, prob.q_start))
                )
            for row in rows[-len(sets) :]:
                row.update(extra)
                if criterion == "time":
                    xb = answers[[lab for lab, _, _ in sets].index(row["weights"])]
                    try:
                        row["T_toppra_own_path"] = toppra_min_time(arm, xb, prob.q_start, prob.q_goal)
                    except Exception as exc:  # a TOPP-RA failure is a missing figure, not a failed study
                        log.warning("TOPP-RA failed on %s: %s", prob.name, exc)
                        row["T_toppra_own_path"] = float("nan")
    df = pd.DataFrame(rows)
    if "T_string_min" in df:
        df["T_gap"] = df["T"] / df["T_string_min"] - 1.0
    if "E_string_min" in df:
        df["E_gap"] = df["E_a_dense"] / df["E_string_min"] - 1.0
    df.to_csv(out_dir / "polish_weights.csv", index=False)
    return df


def weights_summary(df: pd.DataFrame) -> pd.DataFrame:
    """Medians per (criterion, weight set) of the weights study."""
    agg = dict(
        T_median=("T", "median"), E_a_dense_median=("E_a_dense", "median"), feasible_rate=("feasible", "mean"),
        peak_ratio_max=("peak_ratio", "max"), reg_share_median=("reg_share", "median"),
    )  # fmt: skip
    if "T_gap" in df:
        agg["T_gap_median"] = ("T_gap", "median")
        agg["T_gap_max"] = ("T_gap", "max")
    if "E_gap" in df:
        agg["E_gap_median"] = ("E_gap", "median")
        agg["E_gap_max"] = ("E_gap", "max")
    return df.groupby(["criterion", "weights"], sort=False).agg(**agg).reset_index()


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=pathlib.Path)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--weights", action="store_true", help="run the weights study instead of the bench")
    args = ap.parse_args(argv)
    pd.set_option("display.width", 200)
    pd.set_option("display.max_columns", 30)
    if args.weights:
        df = weights_study(args.out, n_problems=2 if args.quick else 10, n_random=10 if args.quick else 40)
        s = weights_summary(df)
        s.to_csv(args.out / "polish_weights_summary.csv", index=False)
        print(s.to_string(index=False))
    else:
        df = run(args.out, quick=args.quick)
        print(summarise(df).to_string(index=False))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
