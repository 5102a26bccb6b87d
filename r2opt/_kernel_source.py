"""Source generator of the unrolled fitness kernel (``python -m r2opt._kernel_source`` rewrites it).

For one string length (n intervals) it writes straight-line numba code: one loop over the
strings (columns) whose body is the whole fitness f of :mod:`r2opt.fitness` except the dense
torque term, every configuration unrolled into local variables. The loop body only loads from
``Z`` and stores f into one 1-D array, with ``error_model="numpy"`` (no division check), so LLVM
vectorises it across strings. Stores into several rows of one array, or per-configuration state
kept in scratch rows (the loop kernel of :mod:`r2opt.kernel`, any n, which also returns the six
parts), defeat the vectoriser. The dense torque term is not unrolled (the unrolled version took
over a minute to compile): :func:`r2opt.kernel.dense_excess` adds it, one vectorised loop per
dense point.
"""

from __future__ import annotations

import sys
from pathlib import Path

__all__ = ["kernel_source", "GENERATED"]

#: interval counts n whose kernels are generated into the package (the paper's m = 7)
GENERATED: tuple[int, ...] = (8,)


def _lit(v: float) -> str:
    return repr(float(v))


def _lin(terms: list[tuple[float, str]]) -> str:
    parts = [f"{_lit(c)} * {v}" for c, v in terms if c != 0.0]
    return " + ".join(parts) if parts else "0.0"


def _body(n: int) -> list[str]:
    L: list[str] = []
    e = L.append
    e("dt = Z[0, i]")
    e("iv = 1.0 / dt")
    for j in range(n + 1):
        e(f"q1_{j} = Z[{1 + 2 * j}, i]")
        e(f"q2_{j} = Z[{2 + 2 * j}, i]")
    for j in range(1, n + 1):
        e(f"dq1_{j} = q1_{j} - q1_{j - 1}")
        e(f"dq2_{j} = q2_{j} - q2_{j - 1}")
        e(f"v1_{j} = dq1_{j} * iv")
        e(f"v2_{j} = dq2_{j} * iv")
    # accelerations a^0 … a^n (rest padding) and configuration velocities w^1 … w^m
    e("a1_0 = v1_1 * iv")
    e("a2_0 = v2_1 * iv")
    for j in range(1, n):
        e(f"a1_{j} = (v1_{j + 1} - v1_{j}) * iv")
        e(f"a2_{j} = (v2_{j + 1} - v2_{j}) * iv")
        e(f"w1_{j} = 0.5 * (v1_{j} + v1_{j + 1})")
        e(f"w2_{j} = 0.5 * (v2_{j} + v2_{j + 1})")
    e(f"a1_{n} = (0.0 - v1_{n}) * iv")
    e(f"a2_{n} = (0.0 - v2_{n}) * iv")
    # trig by angle sums; the ends are the same in every column (computed before the loop)
    e("s1_0, c1_0, s2_0, c2_0, c12_0, s12_0 = s1a, c1a, s2a, c2a, c12a, s12a")
    for j in range(1, n):
        e(f"s1_{j}, c1_{j} = sincos(q1_{j})")
        e(f"s2_{j}, c2_{j} = sincos(q2_{j})")
        e(f"c12_{j} = c1_{j} * c2_{j} - s1_{j} * s2_{j}")
        e(f"s12_{j} = s1_{j} * c2_{j} + c1_{j} * s2_{j}")
    e(f"s1_{n}, c1_{n}, s2_{n}, c2_{n}, c12_{n}, s12_{n} = s1b, c1b, s2b, c2b, c12b, s12b")
    # torques at the configurations (finite differences, eq. 9)
    for j in range(n + 1):
        w = ("0.0", "0.0") if j in (0, n) else (f"w1_{j}", f"w2_{j}")
        e(
            f"t1_{j}, t2_{j} = torque(l1, l2, m1, m2, g, c1_{j}, c12_{j}, s2_{j}, c2_{j}, {w[0]}, {w[1]}, a1_{j}, a2_{j})"
        )
    e(
        "E = "
        + " + ".join(
            f"abs(0.5 * (t1_{j - 1} + t1_{j}) * dq1_{j}) + abs(0.5 * (t2_{j - 1} + t2_{j}) * dq2_{j})"
            for j in range(1, n + 1)
        )
    )
    e("qd = " + " + ".join(f"v1_{j} * v1_{j} + v2_{j} * v2_{j}" for j in range(1, n + 1)))
    e("qdd = " + " + ".join(f"a1_{j} * a1_{j} + a2_{j} * a2_{j}" for j in range(n + 1)))
    for j in range(n + 1):
        e(f"px_{j} = l1 * c1_{j} + l2 * c12_{j}")
        e(f"py_{j} = l1 * s1_{j} + l2 * s12_{j}")
    for j in range(1, n + 1):
        e(
            f"d_{j} = math.sqrt((px_{j} - px_{j - 1}) * (px_{j} - px_{j - 1}) + (py_{j} - py_{j - 1}) * (py_{j} - py_{j - 1}))"
        )
    e("pd = " + " + ".join(f"d_{j} * d_{j}" for j in range(1, n + 1)))
    e("pdd = " + (" + ".join(f"(d_{j} - d_{j - 1}) * (d_{j} - d_{j - 1})" for j in range(2, n + 1)) or "0.0"))
    e("ot = " + " + ".join(f"max(abs(t1_{j}) - t1m, 0.0) + max(abs(t2_{j}) - t2m, 0.0)" for j in range(1, n)))
    e(f"T = {n}.0 * dt")
    e("fmc = E if energy else T")
    e("out[i] = b1 * fmc + b2 * qd + b3 * qdd + b4 * pd + b5 * pdd + b6p * ot")
    return L


def _function(n: int) -> list[str]:
    L = [
        "",
        "",
        '@nb.njit(cache=True, error_model="numpy")',
        f"def base_n{n}(Z, i0, i1, prm, out):",
        f'    """f of the strings in columns i0 … i1−1 of Z ({3 + 2 * n}, N) into out[i0:i1].',
        "",
        "    With the dense torque term (prm[PRM_DENSE] != 0) f_ot is left out here (r2opt.kernel.dense_excess",
        '    adds it); otherwise the paper\'s f_ot is included."""',
        "    l1, l2, m1, m2, g = prm[PRM_L1], prm[PRM_L2], prm[PRM_M1], prm[PRM_M2], prm[PRM_G]",
        "    t1m, t2m = prm[PRM_TAU1_MAX], prm[PRM_TAU2_MAX]",
        "    b1, b2, b3 = prm[PRM_BETA1], prm[PRM_BETA2], prm[PRM_BETA3]",
        "    b4, b5 = prm[PRM_BETA4], prm[PRM_BETA5]",
        "    b6p = 0.0 if prm[PRM_DENSE] != 0.0 else prm[PRM_BETA6]",
        "    energy = prm[PRM_ENERGY] != 0.0",
        "    s1a, c1a = sincos(Z[1, i0])",
        "    s2a, c2a = sincos(Z[2, i0])",
        f"    s1b, c1b = sincos(Z[{1 + 2 * n}, i0])",
        f"    s2b, c2b = sincos(Z[{2 + 2 * n}, i0])",
        "    c12a, s12a = c1a * c2a - s1a * s2a, s1a * c2a + c1a * s2a",
        "    c12b, s12b = c1b * c2b - s1b * s2b, s1b * c2b + c1b * s2b",
        "    for i in range(i0, i1):",
    ]
    L += ["        " + line for line in _body(n)]
    return L


def _moments(n: int) -> list[str]:
    L = [
        "",
        "",
        '@nb.njit(cache=True, error_model="numpy")',
        f"def moments_n{n}(Z, i0, i1, amom, M):",
        '    """Spline moments M[2j + joint] = Σ_r amom[j, r] Q_r, one store-only loop per row."""',
    ]
    for j in range(n + 1):
        coeffs = ", ".join(f"amom[{j}, {r}]" for r in range(n + 1))
        names = ", ".join(f"a{r}" for r in range(n + 1))
        L.append(f"    {names} = {coeffs}")
        for jt in (0, 1):
            terms = " + ".join(f"a{r} * Z[{1 + 2 * r + jt}, i]" for r in range(n + 1))
            L.append("    for i in range(i0, i1):")
            L.append(f"        M[{2 * j + jt}, i] = {terms}")
    return L


def kernel_source(n: int) -> str:
    """Python source of the module with the unrolled kernel for n intervals."""
    head = [
        f'"""Unrolled fitness kernel for n = {n} intervals (m = {n - 1}).',
        "",
        "GENERATED by r2opt._kernel_source.kernel_source; do not edit. Regenerate with",
        "``python -m r2opt._kernel_source`` whenever r2opt/fitness.py's rules or the generator change",
        '(tests/r2opt/test_kernel.py fails while this file is stale)."""',
        "",
        "# fmt: off",
        "import math",
        "",
        "import numba as nb",
        "",
        "from r2opt.kernel_ops import sincos, torque",
        "from r2opt.kernel_params import (",
        "    PRM_BETA1, PRM_BETA2, PRM_BETA3, PRM_BETA4, PRM_BETA5, PRM_BETA6, PRM_DENSE, PRM_ENERGY, PRM_G, PRM_L1, PRM_L2,",
        "    PRM_M1, PRM_M2, PRM_TAU1_MAX, PRM_TAU2_MAX,",
        ")",
    ]
    return "\n".join(head + _function(n) + _moments(n)) + "\n"


def module_path(n: int) -> Path:
    return Path(__file__).with_name(f"_kernel_n{n}.py")


def main() -> int:
    for n in GENERATED:
        module_path(n).write_text(kernel_source(n))
        sys.stdout.write(f"wrote {module_path(n)}\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
