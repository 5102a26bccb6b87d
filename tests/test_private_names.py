"""A leading underscore means private: no module imports an underscored name from another package."""

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("r2opt", "ga", "store", "baselines", "studies")


def _private_imports(path: Path, own: str) -> list[str]:
    """``module:line name`` of every import of another package's underscored module or name in ``path``."""
    found = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            parts = node.module.split(".")
            if parts[0] in PACKAGES and parts[0] != own:
                if any(p.startswith("_") for p in parts[1:]):
                    found.append(f"{node.lineno} {node.module}")
                found += [f"{node.lineno} {node.module}.{a.name}" for a in node.names if a.name.startswith("_")]
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] in PACKAGES and parts[0] != own and any(p.startswith("_") for p in parts[1:]):
                    found.append(f"{node.lineno} {a.name}")
    return found


@pytest.mark.parametrize("package", PACKAGES)
def test_no_private_name_crosses_a_package_line(package):
    bad = {
        str(p.relative_to(ROOT)): f
        for p in sorted((ROOT / package).rglob("*.py"))
        if (f := _private_imports(p, package))
    }
    assert not bad, bad


def test_the_check_finds_a_private_import(tmp_path):
    src = tmp_path / "m.py"
    src.write_text(
        "from r2opt._spline import clamped_spline\nfrom r2opt.dense_fast import _eval_piece, piece_bounds\n"
        "import r2opt._kernel_ops\nfrom r2opt import Arm\n"
    )
    assert _private_imports(src, "store") == [
        "1 r2opt._spline",
        "2 r2opt.dense_fast._eval_piece",
        "3 r2opt._kernel_ops",
    ]
    assert _private_imports(src, "r2opt") == []
