"""Tiny dispatch between numpy arrays and CasADi symbols, so each formula is written once."""

from __future__ import annotations

from typing import Any

import numpy as np


def is_casadi(x: Any) -> bool:
    """True for CasADi SX/MX/DM values (checked by module name: casadi is imported lazily)."""
    return type(x).__module__.startswith("casadi")


def split2(q: Any) -> tuple[Any, Any]:
    """The two joint components of ``q``: ``q[..., 0], q[..., 1]`` for arrays, ``q[0], q[1]`` for CasADi."""
    if is_casadi(q):
        return q[0], q[1]
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (2,):
        raise ValueError(f"expected a last axis of length 2 (q1, q2), got shape {q.shape}")
    return q[..., 0], q[..., 1]


def stack2(a: Any, b: Any, like: Any) -> Any:
    """Inverse of :func:`split2` for the type of ``like``."""
    if is_casadi(like):
        import casadi

        return casadi.vertcat(a, b)
    return np.stack(np.broadcast_arrays(a, b), axis=-1)


def sin(x: Any) -> Any:
    if is_casadi(x):
        import casadi

        return casadi.sin(x)
    return np.sin(x)


def cos(x: Any) -> Any:
    if is_casadi(x):
        import casadi

        return casadi.cos(x)
    return np.cos(x)
