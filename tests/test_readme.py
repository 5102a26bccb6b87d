"""Every ```python block of the README runs as written (the quick start and each package's example)."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)


def test_readme_has_examples():
    assert len(BLOCKS) >= 1


@pytest.mark.slow
@pytest.mark.parametrize("i", range(len(BLOCKS)))
def test_readme_block_runs(i, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("R2OPT_CACHE", str(tmp_path / "cache"))
    exec(compile(BLOCKS[i], f"README block {i}", "exec"), {"__name__": "__readme__"})
