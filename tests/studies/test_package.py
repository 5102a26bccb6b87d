"""The studies package: its public names, re-exported lazily, and no import circle among its modules."""

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import studies


def test_every_public_name_is_its_modules_own():
    assert studies.__all__ and set(studies.__all__) <= set(dir(studies))
    for name in studies.__all__:
        mod = importlib.import_module(f"studies.{studies._EXPORTS[name]}")
        assert name in mod.__all__, name
        assert getattr(studies, name) is getattr(mod, name)


def test_importing_the_package_loads_no_study():
    code = "import sys, studies; print(sorted(m for m in sys.modules if m.startswith('studies')))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "['studies']"


def _studies_imports(path: Path) -> tuple[set[str], list[str]]:
    """(modules of studies imported at module level, those imported inside functions) by a studies module."""

    def target(node) -> list[str]:
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level == 1:
                return [f"studies.{base}" if base else f"studies.{a.name}" for a in node.names]
            return [base] if base.startswith("studies") else []
        if isinstance(node, ast.Import):
            return [a.name for a in node.names if a.name.startswith("studies")]
        return []

    tree = ast.parse(path.read_text())
    top = {t for node in tree.body for t in target(node)}
    local = [
        t
        for fn in ast.walk(tree)
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
        for node in ast.walk(fn)
        for t in target(node)
    ]
    return top, local


def test_no_import_circle_among_the_study_modules_and_none_dodged_inside_a_function():
    root = Path(studies.__file__).parent
    graph = {}
    for path in sorted(root.glob("*.py")):
        name = "studies" if path.stem == "__init__" else f"studies.{path.stem}"
        top, local = _studies_imports(path)
        assert not local, f"{name} imports {local} inside a function"
        graph[name] = {t for t in top if t != "studies"}
    assert graph["studies.paper"] >= {"studies.summary", "studies.settings"}
    assert "studies.paper" not in graph["studies.summary"]
    done: set[str] = set()

    def visit(node: str, stack: tuple[str, ...]) -> None:
        assert node not in stack, " -> ".join((*stack, node))
        if node in done or node not in graph:
            return
        for nxt in graph[node]:
            visit(nxt, (*stack, node))
        done.add(node)

    for node in graph:
        visit(node, ())
