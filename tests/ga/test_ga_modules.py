"""The ga package's seams: each module imports first without a circle, and no import hides inside a function."""

import ast
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import ga
from ga.lines import joint_line
from ga.polish import POLISHERS, BarrierSettings, PolisherBase, get_polisher, polisher_settings
from ga.polish.barrier_method import OPT_BOUND_PUSH, OPT_MAX_ITER, OPT_MAX_STEP, OPT_MU_INIT, OPT_TOL, OPTION_ROWS
from r2opt import Arm, FitnessSpec

ROOT = Path(ga.__file__).parent
MODULES = sorted(
    ".".join(("ga",) + p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__") for p in ROOT.rglob("*.py")
)


def test_no_project_import_inside_a_function():
    for path in ROOT.rglob("*.py"):
        for fn in ast.walk(ast.parse(path.read_text())):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, ast.ImportFrom):
                    local = node.level > 0 or (node.module or "").split(".")[0] in ("ga", "r2opt")
                    assert not local, f"{path.name}:{node.lineno} imports {node.module!r} inside {fn.name}"
                if isinstance(node, ast.Import):
                    for a in node.names:
                        assert a.name.split(".")[0] not in ("ga", "r2opt"), f"{path.name}:{node.lineno} {a.name}"


def test_every_module_imports_first_in_a_fresh_interpreter():
    code = (
        "import importlib, sys\n"
        f"for name in {MODULES!r}:\n"
        "    for k in [k for k in sys.modules if k == 'ga' or k.startswith('ga.')]:\n"
        "        del sys.modules[k]\n"
        "    importlib.import_module(name)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert {"ga.lines", "ga.polish", "ga.polish.registry", "ga.polish.starts", "ga.solver"} <= set(MODULES)


def test_the_registry_pairs_each_name_with_its_settings_and_polisher():
    assert list(POLISHERS) == ["barrier", "ipopt"]
    for name, entry in POLISHERS.items():
        assert type(polisher_settings(name)) is entry.settings
        assert issubclass(entry.polisher, PolisherBase)
    assert ga.GASettings().polisher == "barrier"
    # the fixed-Δt rule is the polisher class's own
    assert not POLISHERS["barrier"].polisher.fixed_dt_ok and POLISHERS["ipopt"].polisher.fixed_dt_ok
    with pytest.raises(ValueError, match="polisher='ipopt'"):
        ga.GASettings(dt_bounds=(0.3, 0.3))


def test_the_option_vector_holds_the_settings_under_their_names():
    s = BarrierSettings(max_iter=7, tol=1e-6, mu_init=0.2, bound_push=0.03, max_step=0.4)
    opt = s.array()
    assert OPTION_ROWS == ("max_iter", "tol", "mu_init", "bound_push", "max_step")
    assert [opt[OPT_MAX_ITER], opt[OPT_TOL], opt[OPT_MU_INIT], opt[OPT_BOUND_PUSH], opt[OPT_MAX_STEP]] == [
        7.0, 1e-6, 0.2, 0.03, 0.4]  # fmt: skip


def test_box_is_the_strings_bounds_and_a_copy():
    p = get_polisher(Arm(), FitnessSpec(m=3), dt_bounds=(0.1, 0.9))
    lo, hi = p.box
    np.testing.assert_array_equal(lo, [0.1] + [-np.pi] * 6)
    np.testing.assert_array_equal(hi, [0.9] + [np.pi] * 6)
    lo[0] = 5.0
    assert p.box[0][0] == 0.1


def test_joint_line_is_one_function_for_the_ga_and_the_polish():
    assert ga.joint_line is joint_line
    from ga.polish import starts

    assert starts.joint_line is joint_line
