"""Mutation run over the formula modules: one small AST edit at a time, each against a focused test subset.

Usage (``make mutate``; not part of ``make test`` or CI)::

    python tests/mutation/mutate.py [--modules r2opt/fitness.py,...] [--timeout 120] [--out mutation.json]

For every module of :data:`TARGETS` the run copies the source tree (``git ls-files``) to a scratch
folder, checks that the focused tests pass there unmutated, then for each mutation site writes the
mutated module into the copy, runs the module's tests with ``pytest -x`` and restores it. A mutant is
*killed* when the tests fail (or exceed ``--timeout``), *survived* when they pass. Every run gets a
fresh ``NUMBA_CACHE_DIR`` (cached kernels do not notice edits in the modules they call) and
``NUMBA_DISABLE_JIT=1``, so the numba-decorated functions (the compiled walk, the random streams)
are mutated and run as plain Python.

Mutation operators (one site at a time): ``+ ↔ −``, ``* ↔ /``, ``** → *``, ``// → /``, ``<< ↔ >>``,
``& ↔ |``, ``^ → |``, ``< ↔ <=``, ``> ↔ >=``, ``== ↔ !=``, ``and ↔ or``, unary minus dropped, a numeric
constant c → c + 1 (integers) or 2c (floats; 0.0 → 1.0). Not mutated: docstrings, strings,
f-string parts, decorator arguments, ``raise`` statements (their messages), ``__all__`` and
module-level names written in capitals that are only labels (listed in :data:`SKIP_NAMES`).
"""

from __future__ import annotations

import argparse
import ast
import copy
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

#: module → the functions mutated (None: the whole module; validation and test-oracle helpers such as
#: ``kinetic_energy`` are left out)
FUNCTIONS: dict[str, tuple[str, ...] | None] = {
    "r2opt/kinematics.py": None,
    "r2opt/dynamics.py": ("torque_from_trig", "_torque", "gravity", "coriolis", "mass_matrix", "forward_dynamics"),
    "r2opt/fitness.py": ("string_configurations", "spline_stencil", "evaluate_strings", "string_trajectory"),
    "r2opt/dense.py": None,
    "store/grid.py": ("axis_index", "cell_of", "cells_of_unchecked", "bounds", "__init__", "code", "cell_from_code"),
    "store/walk.py": ("_walk", "_cell_of", "_point_ok", "query_points", "walk_cells", "query_cells"),
    "ga/streams.py": None,
}

#: module → the focused tests that should kill its mutants
TARGETS: dict[str, list[str]] = {
    "r2opt/kinematics.py": ["tests/r2opt/test_arm_kinematics.py", "tests/r2opt/test_unequal_arm.py"],
    "r2opt/dynamics.py": [
        "tests/r2opt/test_dynamics.py",
        "tests/r2opt/test_fitness.py",
        "tests/r2opt/test_unequal_arm.py",
    ],
    "r2opt/fitness.py": [
        "tests/r2opt/test_fitness.py",
        "tests/ga/test_ga_golden.py::test_golden_strings_reproduce_their_stored_breakdown",
    ],
    "r2opt/dense.py": [
        "tests/r2opt/test_energy_criteria.py",
        "tests/r2opt/test_dense_figures.py",
        "tests/r2opt/test_trajectory_dense.py",
    ],
    "store/grid.py": [
        "tests/store/test_store_grid.py",
        "tests/store/test_store_walk.py",
        "tests/r2opt/test_unequal_arm.py::test_grid_on_unequal_links",
    ],
    "store/walk.py": ["tests/store/test_store_walk.py"],
    "ga/streams.py": ["tests/ga/test_streams.py"],
}

SKIP_NAMES = {"__all__"}

_BIN = {
    ast.Add: ast.Sub,
    ast.Sub: ast.Add,
    ast.Mult: ast.Div,
    ast.Div: ast.Mult,
    ast.Pow: ast.Mult,
    ast.FloorDiv: ast.Div,
    ast.LShift: ast.RShift,
    ast.RShift: ast.LShift,
    ast.BitAnd: ast.BitOr,
    ast.BitOr: ast.BitAnd,
    ast.BitXor: ast.BitOr,
}
_CMP = {ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq}
_BOOL = {ast.And: ast.Or, ast.Or: ast.And}


def _protected(tree: ast.AST) -> set[int]:
    """ids of nodes never mutated (docstrings, f-strings, decorators, raise statements, __all__)."""
    out: set[int] = set()

    def protect(node: ast.AST) -> None:
        for n in ast.walk(node):
            out.add(id(n))

    for node in ast.walk(tree):
        if isinstance(node, (ast.JoinedStr, ast.Raise)):
            protect(node)
        if isinstance(node, (ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)):
            for d in node.decorator_list:
                protect(d)
        if isinstance(node, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef)) and node.body:
            first = node.body[0]
            if (
                isinstance(first, ast.Expr)
                and isinstance(first.value, ast.Constant)
                and isinstance(first.value.value, str)
            ):
                protect(first)
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id in SKIP_NAMES for t in node.targets):
            protect(node)
    return out


def _nodes(tree: ast.AST, functions: tuple[str, ...] | None):
    if functions is None:
        yield from ast.walk(tree)
        return
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name in functions:
            yield from ast.walk(node)


def sites(tree: ast.AST, functions: tuple[str, ...] | None = None) -> list[tuple[ast.AST, str, int]]:
    """(node, description, option) of every mutation site (in ``functions`` only, if given), in a fixed order."""
    prot = _protected(tree)
    found = []
    for node in _nodes(tree, functions):
        if id(node) in prot:
            continue
        if isinstance(node, (ast.BinOp, ast.AugAssign)) and type(node.op) in _BIN:
            found.append((node, f"{type(node.op).__name__} -> {_BIN[type(node.op)].__name__}", 0))
        elif isinstance(node, ast.Compare):
            for i, op in enumerate(node.ops):
                if type(op) in _CMP:
                    found.append((node, f"{type(op).__name__} -> {_CMP[type(op)].__name__}", i))
        elif isinstance(node, ast.BoolOp):
            found.append((node, f"{type(node.op).__name__} -> {_BOOL[type(node.op)].__name__}", 0))
        elif isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            found.append((node, "drop unary minus", 0))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
            v = node.value
            new = v + 1 if isinstance(v, int) else (2 * v if v != 0 else 1.0)
            found.append((node, f"{v!r} -> {new!r}", 0))
    return found


class _Apply(ast.NodeTransformer):
    def __init__(self, target: ast.AST, option: int) -> None:
        self.target, self.option = target, option

    def visit(self, node: ast.AST) -> ast.AST:
        node = self.generic_visit(node)
        if node is not self.target:
            return node
        if isinstance(node, (ast.BinOp, ast.AugAssign)):
            node.op = _BIN[type(node.op)]()
        elif isinstance(node, ast.Compare):
            node.ops[self.option] = _CMP[type(node.ops[self.option])]()
        elif isinstance(node, ast.BoolOp):
            node.op = _BOOL[type(node.op)]()
        elif isinstance(node, ast.UnaryOp):
            return node.operand
        elif isinstance(node, ast.Constant):
            v = node.value
            node.value = v + 1 if isinstance(v, int) else (2 * v if v != 0 else 1.0)
        return node


def mutants(source: str, functions: tuple[str, ...] | None = None):
    """(line, description, mutated source) of every site of ``source``."""
    tree = ast.parse(source)
    for k, (node, what, _option) in enumerate(sites(tree, functions)):
        t2 = copy.deepcopy(tree)
        node2, _, option2 = sites(t2, functions)[k]
        t2 = _Apply(node2, option2).visit(t2)
        ast.fix_missing_locations(t2)
        yield node.lineno, what, ast.unparse(t2)


_PREIMPORT = (
    "numpy",
    "scipy.interpolate",
    "scipy.stats",
    "scipy.optimize",
    "numba",
    "pandas",
    "casadi",
    "hypothesis",
    "pytest",
)


def _preimport() -> None:
    """Import the heavy third-party packages once; every mutant's test run is a fork of this process.

    r2opt, ga and store are never imported here: each fork imports them fresh from its source copy.
    ``NUMBA_DISABLE_JIT`` is read when numba is imported, so it is set first.
    """
    os.environ["NUMBA_DISABLE_JIT"] = "1"
    os.environ["PYTHONDONTWRITEBYTECODE"] = "1"
    sys.dont_write_bytecode = True
    import importlib

    for name in _PREIMPORT:
        try:
            importlib.import_module(name)
        except ImportError:
            pass


def _child(work: Path, tests: list[str]) -> None:
    """In the fork: a fresh numba cache folder, the source copy first on sys.path, pytest on the tests."""
    code = 3
    try:
        os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="numba-cache-")
        try:
            from numba.core import config

            config.reload_config()
        except ImportError:
            pass
        os.chdir(work)
        sys.path.insert(0, str(work))
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.dup2(null, 2)
        import pytest

        code = int(
            pytest.main(
                [
                    "-x",
                    "-q",
                    "-p",
                    "no:randomly",
                    "-p",
                    "no:cacheprovider",
                    "-o",
                    "addopts=",
                    "-m",
                    "not slow",
                    "--hypothesis-seed=0",
                    *tests,
                ]
            )
        )
    finally:
        os._exit(code)


def _start(work: Path, tests: list[str]) -> int:
    pid = os.fork()
    if pid == 0:
        _child(work, tests)
    return pid


def _wait(pid: int, t0: float, timeout: float, block: bool = False) -> str | None:
    """The mutant's status once its fork has ended (None while it runs); kills it past ``timeout``."""
    wpid, st = os.waitpid(pid, 0 if block else os.WNOHANG)
    if wpid:
        return "survived" if os.waitstatus_to_exitcode(st) == 0 else "killed"
    if time.perf_counter() - t0 > timeout:
        os.kill(pid, signal.SIGKILL)
        os.waitpid(pid, 0)
        return "timeout"
    return None


def _run_tests(work: Path, tests: list[str], timeout: float) -> tuple[str, float]:
    t0 = time.perf_counter()
    pid = _start(work, tests)
    while (status := _wait(pid, t0, timeout)) is None:
        time.sleep(0.05)
    return status, time.perf_counter() - t0


def _copy_tree(dest: Path) -> None:
    files = subprocess.run(
        ["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT, check=True, capture_output=True, text=True
    ).stdout.split()
    for f in files:
        src = ROOT / f
        if src.is_file():
            (dest / f).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / f)


def run(modules: list[str], timeout: float, out: Path, jobs: int = 1) -> dict:
    _preimport()
    report: dict = {"modules": {}, "started": time.strftime("%Y-%m-%d %H:%M:%S"), "jobs": jobs}
    t_all = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="r2opt-mutation-") as tmp:
        free = []
        for j in range(jobs):  # one source copy per job: each running mutant has its own copy
            w = Path(tmp) / f"src{j}"
            w.mkdir()
            _copy_tree(w)
            free.append(w)
        for mod in modules:
            tests = TARGETS[mod]
            status, secs = _run_tests(free[0], tests, 4 * timeout)
            if status != "survived":
                print(f"{mod}: the focused tests fail unmutated ({status}), module skipped: {tests}", flush=True)
                report["modules"][mod] = {"tests": tests, "error": f"unmutated tests {status}"}
                continue
            original = (ROOT / mod).read_text()
            t_mod = time.perf_counter()
            todo = list(mutants(original, FUNCTIONS[mod]))
            rows: list[dict | None] = [None] * len(todo)
            running: dict[int, tuple[int, Path, float]] = {}
            k = 0
            while k < len(todo) or running:
                while free and k < len(todo):
                    w = free.pop()
                    (w / mod).write_text(todo[k][2])
                    running[_start(w, tests)] = (k, w, time.perf_counter())
                    k += 1
                for pid, (i, w, t0) in list(running.items()):
                    status = _wait(pid, t0, timeout)
                    if status is None:
                        continue
                    del running[pid]
                    (w / mod).write_text(original)
                    free.append(w)
                    secs = time.perf_counter() - t0
                    line, what, _ = todo[i]
                    rows[i] = {"line": line, "mutation": what, "status": status, "seconds": round(secs, 2)}
                    print(f"{mod}:{line}: {what}: {status} ({secs:.1f} s)", flush=True)
                time.sleep(0.05)
            killed = sum(r["status"] in ("killed", "timeout") for r in rows)
            report["modules"][mod] = {
                "tests": tests,
                "mutants": len(rows),
                "killed": killed,
                "survived": len(rows) - killed,
                "seconds": round(time.perf_counter() - t_mod, 1),
                "rows": rows,
            }
            out.write_text(json.dumps(report, indent=1) + "\n")
    report["seconds"] = round(time.perf_counter() - t_all, 1)
    out.write_text(json.dumps(report, indent=1) + "\n")
    for mod, r in report["modules"].items():
        if "error" in r:
            print(f"{mod}: {r['error']}")
            continue
        print(f"{mod}: {r['killed']}/{r['mutants']} killed, {r['survived']} survived ({r['seconds']} s)")
        for row in r["rows"]:
            if row["status"] == "survived":
                print(f"    survived  line {row['line']}: {row['mutation']}")
    print(f"total {report['seconds']} s")
    return report


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--modules", default=",".join(TARGETS), help="comma-separated module paths")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds per mutant before it counts as killed")
    p.add_argument("--out", type=Path, default=Path("mutation.json"))
    p.add_argument("--jobs", type=int, default=1, help="mutants run at a time (each on its own source copy)")
    p.add_argument("--list", action="store_true", help="only count the mutation sites")
    args = p.parse_args(argv)
    modules = [m.strip() for m in args.modules.split(",") if m.strip()]
    unknown = set(modules) - set(TARGETS)
    if unknown:
        p.error(f"no focused tests for {sorted(unknown)}")
    if args.list:
        for m in modules:
            print(f"{m}: {sum(1 for _ in mutants((ROOT / m).read_text(), FUNCTIONS[m]))} mutants")
        return 0
    run(modules, args.timeout, args.out, args.jobs)
    return 0


if __name__ == "__main__":
    sys.exit(main())
