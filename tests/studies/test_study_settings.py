import pytest

from studies.settings import CompareSettings, PaperSettings, load_settings, settings_dict


def test_defaults_and_quick():
    assert PaperSettings().cells == (4, 16, 64, 256)
    assert PaperSettings.quick().generations == 40
    assert load_settings(PaperSettings, None, "paper", quick=True).cells == (4, 16)


def test_toml_then_flags(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text('[paper]\nseed = 5\ncells = [4, 16]\n[compare]\npairs = 3\n')
    s = load_settings(PaperSettings, f, "paper", overrides={"seed": 9, "generations": None})
    assert s.seed == 9 and s.cells == (4, 16) and s.generations is None
    c = load_settings(CompareSettings, f, "compare")
    assert c.pairs == 3 and c.cells == (4, 16, 64, 256)
    assert settings_dict(s)["cells"] == [4, 16]


@pytest.mark.parametrize("text, msg", [
    ("[paper]\nsed = 1\n", "unknown keys"),
    ("[paper]\ncells = [4, 8]\n", "power of 4"),
    ("[paper]\ncriteria = ['speed']\n", "neither"),
    ("[paper\n", "not valid TOML"),
])
def test_bad_settings_are_clear_errors(tmp_path, text, msg):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=msg):
        load_settings(PaperSettings, f, "paper")


def test_missing_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_settings(PaperSettings, tmp_path / "nope.toml", "paper")


def test_docs_toml_example_loads(tmp_path):
    """The settings file shown in docs/studies.md is valid for both studies."""
    import re
    from pathlib import Path

    doc = (Path(__file__).resolve().parents[2] / "docs" / "studies.md").read_text()
    block = next(b for b in re.findall(r"```toml\n(.*?)```", doc, re.S) if "[paper]" in b and "[compare]" in b)
    f = tmp_path / "my-study.toml"
    f.write_text(block)
    p = load_settings(PaperSettings, f, "paper")
    assert p.cells == (4, 16, 64) and p.presets == ("default",) and p.generations == 500 and p.seed == 1
    c = load_settings(CompareSettings, f, "compare")
    assert c.pairs == 10 and c.ga_seeds == 5 and c.criteria == ("time",)
