"""The docs as reference: examples that run, links that stay inside the repository, a README of one
sitting whose headline table is the one `r2opt report` makes, and no measurement history or process
talk in README.md, docs/ or the packages' docstrings and comments (that belongs in CHANGELOG.md).
"""

from __future__ import annotations

import ast
import io
import re
import sys
import tokenize
import types
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
MARKDOWN = [README, *DOCS]
PACKAGES = ("r2opt", "ga", "store", "baselines", "studies")
SUMMARY = ROOT / "docs" / "results" / "compare_summary.csv"
README_MAX_LINES = 250

#: words and phrases that date a text or address colleagues (case-insensitive, on word boundaries);
#: checked in README.md, docs/ and the packages' docstrings and comments
FORBIDDEN: dict[str, str] = {
    r"\bsessions?\b": "session",
    r"\bhelper\b": "helper",
    r"\bbriefs?\b": "brief",
    r"\b(the|a|our|your) lead\b|\blead's\b": "the lead",
    r"\bissues?\b": "issue",
    r"\btasks?\b": "task",
    r"\b(first|second|third|previous|last|next|this|that|earlier|later|each|every|the) rounds?\b(?!-off)": "round",
    r"\bearlier\b": "earlier",
    r"\bpreviously\b": "previously",
    r"\bno longer\b": "no longer",
    r"\bsuperseded\b": "superseded",
    r"\bnow\b": "now",
}

#: the past tense of measurement history; checked in README.md and docs/ (in code, "computed before the
#: loop" or "the value that was drawn" describe the algorithm)
FORBIDDEN_IN_DOCS: dict[str, str] = {
    r"\bbefore\b": "before",
    r"\bwas\b": "was",
    r"\bwere\b": "were",
}

#: legitimate technical uses, matched where a forbidden word is found (the text around the hit)
ALLOWED: tuple[str, ...] = (
    r"before_polish",  # GAResult.breakdown_before_polish
    r"f[_ ]before",  # PolishResult.f_before: f of the string the polish starts from
    r"before pytest",  # make test lints before it tests
    r"rounds? of (a|the) (solver|search)",
)

_FENCE = re.compile(r"^```python([^\n]*)\n(.*?)^```", re.S | re.M)


def _blocks(path: Path) -> list[tuple[str, str]]:
    return [(info.strip(), body) for info, body in _FENCE.findall(path.read_text())]


def _prose_of_python(path: Path) -> list[tuple[int, str]]:
    """(line, text) of every comment and docstring of a Python file."""
    src = path.read_text()
    out = [
        (tok.start[0], tok.string)
        for tok in tokenize.generate_tokens(io.StringIO(src).readline)
        if tok.type == tokenize.COMMENT
    ]
    for node in ast.walk(ast.parse(src)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            doc = ast.get_docstring(node, clean=False)
            if doc:
                out.append((node.body[0].lineno, doc))
    return out


def _texts() -> list[tuple[str, str, bool]]:
    """(where, text, is a doc) of README.md, docs/*.md and every comment and docstring of the packages."""
    texts = [(str(p.relative_to(ROOT)), p.read_text(), True) for p in MARKDOWN]
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            for line, text in _prose_of_python(path):
                texts.append((f"{path.relative_to(ROOT)}:{line}", text, False))
    return texts


def forbidden_hits(text: str, docs: bool = True) -> list[str]:
    """The forbidden words of ``text`` (with :data:`FORBIDDEN_IN_DOCS` when ``docs``) that no
    :data:`ALLOWED` phrase around them excuses."""
    hits = []
    patterns = {**FORBIDDEN, **FORBIDDEN_IN_DOCS} if docs else FORBIDDEN
    for pattern, name in patterns.items():
        for m in re.finditer(pattern, text, re.I):
            around = text[max(0, m.start() - 20) : m.end() + 20]
            if not any(re.search(a, around, re.I) for a in ALLOWED):
                hits.append(f"{name}: …{around.strip()}…".replace("\n", " "))
    return hits


def test_the_word_guard_catches_history_and_spares_technical_english():
    assert forbidden_hits("Before the joint-line start the build took 148 s.")
    assert forbidden_hits("measured in an earlier session")
    assert forbidden_hits("the lead merges the second round")
    assert forbidden_hits("the issue's floor")
    assert not forbidden_hits("equal to it to round-off; the paper rounds half away from zero")
    assert not forbidden_hits("breakdown_before_polish holds f before the polish")
    assert not forbidden_hits("the trees do not lead from the start cell to the goal cell")
    assert not forbidden_hits("N = round(T/δ) + 1; the subtraction can round one ulp outside")
    assert not forbidden_hits("the two rounds of the search")
    assert forbidden_hits("the 9 queries of the round before")
    assert not forbidden_hits("computed before the loop", docs=False)
    assert forbidden_hits("computed before the loop", docs=True)


def test_no_history_or_process_words_in_the_reference():
    bad = [f"{where}: {hit}" for where, text, doc in _texts() for hit in forbidden_hits(text, doc)]
    assert not bad, "history belongs in CHANGELOG.md:\n" + "\n".join(bad)


def test_links_stay_inside_the_repository_and_resolve():
    link = re.compile(r"\]\(([^)\s]+)\)")
    for path in MARKDOWN:
        for target in link.findall(path.read_text()):
            assert "://" not in target or target.startswith("https://doi.org"), f"{path.name}: {target}"
            file = (path.parent / target.split("#")[0]).resolve()
            assert file.is_relative_to(ROOT), f"{path.name} points outside the repository: {target}"
            assert file.exists(), f"{path.name}: {target} does not exist"
    assert "shared/" not in README.read_text()


def test_readme_reads_in_one_sitting():
    assert len(README.read_text().splitlines()) <= README_MAX_LINES


def test_readme_table_is_what_r2opt_report_makes_from_the_committed_summary():
    from studies.report import headline_table, report, table_between_markers

    committed = table_between_markers(README.read_text())
    assert committed == report(SUMMARY, SUMMARY.parent / "compare_manifest.json")
    assert committed.startswith(headline_table(pd.read_csv(SUMMARY)))
    assert committed.count("\n") >= 6 and "`r2opt study compare`" in committed


def test_every_doc_has_examples_that_are_collected():
    assert len(_blocks(README)) >= 1
    with_examples = {p.name for p in DOCS if _blocks(p)}
    assert {"r2opt.md", "ga.md", "polish.md", "store.md", "baselines.md"} <= with_examples


def _doc_params() -> list:
    params = []
    for path in MARKDOWN:
        blocks = _blocks(path)
        if blocks:
            slow = any("slow" in info.split() for info, _ in blocks)
            params.append(pytest.param(path, id=path.name, marks=[pytest.mark.slow] if slow else []))
    return params


@pytest.mark.parametrize("path", _doc_params())
def test_doc_examples_run(path, tmp_path, monkeypatch):
    """Every ```python block of a file runs as written, in order, in one namespace (a block may continue the
    one above it); a file with a block tagged ```python slow is a slow test."""
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "cache"))
    module = types.ModuleType("__doc_example__")  # a real module: dataclasses and pickling look classes up there
    monkeypatch.setitem(sys.modules, module.__name__, module)
    namespace = module.__dict__
    for i, (_, body) in enumerate(_blocks(path)):
        exec(compile(body, f"{path.name} block {i}", "exec"), namespace)
