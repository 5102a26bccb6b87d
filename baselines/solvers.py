r"""The collocation's NLP solvers: one small mapping from a solver name to its builder.

``"ipopt"``
    CasADi ``nlpsol(..., "ipopt", ...)``: the interior-point method of every cold solve.
``"sqp"``
    CasADi ``nlpsol(..., "sqpmethod", ...)``: an SQP with the exact Hessian of the Lagrangian and an
    active-set QP solver (qpOASES, sparse matrices by default). Each SQP iteration solves one QP

        min_d  ½ dᵀ ∇²L(x_k, λ_k) d + ∇f(x_k)ᵀ d
        s.t.   g_lo ≤ g(x_k) + ∇g(x_k)ᵀ d ≤ g_up,   x_lo ≤ x_k + d ≤ x_up

    and takes a line-search step on a merit function (CasADi's ℓ1 merit); near a solution with the right active
    set it converges in a few iterations (Newton on the KKT system), which is what a warm start
    needs. ``iter_count`` counts SQP iterations (QPs solved is ``n_call_QP``); CasADi does not
    expose the QP solver's own working-set iterations from inside ``sqpmethod``.
``"blocksqp"``
    CasADi ``nlpsol(..., "blocksqp", ...)``: an SQP with the exact Hessian (``which_second_derv``
    2), a filter line search with second-order corrections and, where qpOASES meets an indefinite
    reduced Hessian, a convexified fallback QP (Janka, Kirches, Sager, Wächter 2016). Slower per
    iteration and converging in more iterations than ``"sqp"`` near a solution, but it converged from
    every tree-answer start measured, where ``sqpmethod``'s line search (which accepts a step after
    ``max_iter_ls`` backtracks even if the merit rose) diverged on about half of them
    (docs/baselines.md). blockSQP's stats have no iteration count: one gradient/Jacobian
    evaluation per accepted iterate plus one at the start, so iterations = ``n_call_nlp_gf_jg`` − 1
    (checked against its printed iteration log); its QP count is not reported.

Options are kept frozen (sorted tuples of ``(name, value)``, nested mappings as nested tuples) so
that settings holding them stay hashable; :func:`thaw` turns them back into the dicts CasADi takes.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["SOLVERS", "DEFAULT_SQP", "DEFAULT_BLOCKSQP", "freeze", "thaw", "build_solver", "run_stats"]

#: sqpmethod options of the "sqp" warm solver (on top of which ``CollocationSettings.sqp`` goes).
#: qpOASES in sparse mode: the dense mode took the same 5 iterations and 1.6× the time (0.245 s against 0.152 s) on
#: the paper query from the GA-like warm start; Schur-complement mode needs HSL's MA27, which this CasADi build lacks.
DEFAULT_SQP: dict[str, Any] = {
    "hessian_approximation": "exact",
    "max_iter": 50,
    "tol_pr": 1e-8,
    "tol_du": 1e-8,
    "qpsol": "qpoases",
    "qpsol_options": {"sparse": True, "printLevel": "none", "error_on_fail": False},
    "print_header": False,
    "print_iteration": False,
    "print_status": False,
    "error_on_fail": False,
}

#: blocksqp options of the "blocksqp" warm solver (on top of which ``CollocationSettings.blocksqp`` goes). The
#: Schur-complement QP mode (blockSQP's default) needs HSL's MA27, absent from this CasADi build: ``schur`` off.
DEFAULT_BLOCKSQP: dict[str, Any] = {
    "which_second_derv": 2,
    "schur": False,
    "max_iter": 100,
    "opttol": 1e-8,
    "nlinfeastol": 1e-8,
    "print_header": False,
    "print_iteration": False,
    "error_on_fail": False,
}


def freeze(options: Mapping[str, Any] | tuple | None, what: str, nested: bool = False) -> tuple:
    """Options as a sorted tuple of ``(name, value)``; values are strings or numbers (and, with
    ``nested``, booleans and mappings, frozen in turn). A bad name or value is a ``ValueError``
    naming ``what`` (e.g. "IPOPT option")."""
    if options is None:
        return ()
    items = options.items() if isinstance(options, Mapping) else options
    out = []
    for item in items:
        if not (isinstance(item, tuple) and len(item) == 2):
            raise ValueError(f"{what}s must be a mapping of names to values, got {item!r}")
        k, v = item
        if not isinstance(k, str):
            raise ValueError(f"{what} names must be strings, got {k!r}")
        if nested and isinstance(v, (Mapping, tuple)):
            v = freeze(v, what, nested=True)
        elif nested and isinstance(v, bool):
            pass
        elif not isinstance(v, (str, int, float)) or isinstance(v, bool):
            raise ValueError(f"{what} {k!r} must be a string or a number, got {v!r}")
        out.append((k, v))
    return tuple(sorted(out))


def thaw(frozen: tuple) -> dict[str, Any]:
    """The dict of :func:`freeze`'s tuple (nested tuples back into dicts)."""
    return {k: thaw(v) if isinstance(v, tuple) else v for k, v in frozen}


def _ipopt(name: str, nlp: dict, options: dict[str, Any]) -> Any:
    import casadi as ca

    return ca.nlpsol(name, "ipopt", nlp, {"ipopt": options, "print_time": False, "record_time": True})


def _sqp(name: str, nlp: dict, options: dict[str, Any]) -> Any:
    import casadi as ca

    return ca.nlpsol(name, "sqpmethod", nlp, {**options, "print_time": False, "record_time": True})


def _blocksqp(name: str, nlp: dict, options: dict[str, Any]) -> Any:
    import casadi as ca

    return ca.nlpsol(name, "blocksqp", nlp, {**options, "print_time": False, "record_time": True})


#: name → builder(name, nlp, options) of a CasADi nlpsol
SOLVERS: dict[str, Callable[[str, dict, dict[str, Any]], Any]] = {"ipopt": _ipopt, "sqp": _sqp, "blocksqp": _blocksqp}


def build_solver(kind: str, name: str, nlp: dict, options: dict[str, Any]) -> Any:
    """The CasADi solver ``kind`` ("ipopt" | "sqp" | "blocksqp") of ``nlp`` with ``options``."""
    if kind not in SOLVERS:
        raise ValueError(f"solver must be one of {tuple(SOLVERS)}, got {kind!r}")
    return SOLVERS[kind](name, nlp, options)


def run_stats(solver: Any) -> dict[str, Any]:
    """The solver's ``stats()`` as (status, success, iterations, wall time, QPs solved).

    Iterations are ``iter_count``; blockSQP reports none, so for it they are
    ``n_call_nlp_gf_jg`` − 1 and its status is CasADi's ``unified_return_status``.

    CasADi's sqpmethod raises from ``stats()`` when its QP solver failed before setting a return
    status; that becomes the status ``"QP_Failed (no return status)"``, a failure.
    """
    try:
        st = solver.stats()
    except RuntimeError as exc:  # pragma: no cover - depends on the QP solver's failure mode
        first = str(exc).strip().splitlines()[-1] if str(exc).strip() else "unknown"
        return {
            "status": f"QP_Failed (no return status: {first})",
            "success": False,
            "iterations": -1,
            "solver_time": float("nan"),
            "qp_solves": 0,
        }
    if "iter_count" in st:
        iterations = int(st["iter_count"])
    elif "n_call_nlp_gf_jg" in st:  # blockSQP: one gradient/Jacobian per accepted iterate, plus the start
        iterations = max(int(st["n_call_nlp_gf_jg"]) - 1, 0)
    else:
        iterations = -1
    return {
        "status": str(st.get("return_status", st.get("unified_return_status", "unknown"))),
        "success": bool(st.get("success", False)),
        "iterations": iterations,
        "solver_time": float(st.get("t_wall_total", float("nan"))),
        "qp_solves": int(st.get("n_call_QP", 0)),
    }
