import pytest

from studies.settings import CompareSettings, PaperSettings, load_settings, settings_dict


def test_defaults_and_quick():
    assert PaperSettings().cells == (4, 16, 64, 256)
    assert PaperSettings.quick().generations == 40
    assert load_settings(PaperSettings, None, "paper", quick=True).cells == (4, 16)


def test_toml_then_flags(tmp_path):
    f = tmp_path / "s.toml"
    f.write_text("[paper]\nseed = 5\ncells = [4, 16]\n[compare]\npairs = 3\n")
    s = load_settings(PaperSettings, f, "paper", overrides={"seed": 9, "generations": None})
    assert s.seed == 9 and s.cells == (4, 16) and s.generations is None
    c = load_settings(CompareSettings, f, "compare")
    assert c.pairs == 3 and c.cells == (4, 16, 64, 256)
    assert settings_dict(s)["cells"] == [4, 16]


@pytest.mark.parametrize(
    "text, msg",
    [
        ("[paper]\nsed = 1\n", "unknown keys"),
        ("[paper]\ncells = [4, 8]\n", "power of 4"),
        ("[paper]\ncriteria = ['speed']\n", "neither"),
        ("[paper\n", "not valid TOML"),
    ],
)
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
    from r2opt import Arm

    p = load_settings(PaperSettings, f, "paper")
    assert p.cells == (4, 16, 64, 256) and p.presets == ("plain", "default") and p.generations is None
    assert p.seed == 0 and p.start == (-1.0, -0.2) and p.arm == Arm(m1=0.7, m2=0.3, tau1_max=20.0, tau2_max=6.5)
    c = load_settings(CompareSettings, f, "compare")
    assert c.pairs == 200 and c.energy_pairs == 100 and c.ga_seeds == 3 and c.criteria == ("time", "energy")
    assert (c.reference_intervals, c.reference_fine_intervals, c.reference_detours) == (40, 80, True)
    assert c.arm == Arm(m1=0.7, m2=0.3, tau1_max=24.0, tau2_max=6.5)  # [compare.arm] over [arm]


def test_arm_table_sets_the_arm_of_every_study_with_one(tmp_path):
    from r2opt import Arm
    from studies.settings import BenchSettings

    f = tmp_path / "arm.toml"
    f.write_text(
        "[arm]\nl1 = 0.8\nl2 = 0.6\nm2 = 1\ntau1_max = 20.0\n[compare]\npairs = 2\n"
        "[compare.arm]\ntau2_max = 7.5\n[bench]\nseed = 3\n"
    )
    p = load_settings(PaperSettings, f, "paper")
    assert p.arm == Arm(l1=0.8, l2=0.6, m2=1.0, tau1_max=20.0)
    assert isinstance(p.arm.m2, float)
    c = load_settings(CompareSettings, f, "compare")  # its own [compare.arm] keys over the file's [arm]
    assert c.arm == Arm(l1=0.8, l2=0.6, m2=1.0, tau1_max=20.0, tau2_max=7.5) and c.pairs == 2
    assert load_settings(BenchSettings, f, "bench").seed == 3  # the bench has no arm: [arm] is not its table
    assert settings_dict(c)["arm"] == Arm(l1=0.8, l2=0.6, m2=1.0, tau1_max=20.0, tau2_max=7.5).to_dict()
    # no [arm]: the default arm, as without a file
    assert load_settings(PaperSettings, None, "paper").arm == Arm() == PaperSettings().arm == CompareSettings().arm


@pytest.mark.parametrize(
    "text, msg",
    [
        ("[arm]\nl3 = 1.0\n", r"\[arm\]: unknown keys l3"),
        ("[arm]\nm1 = -0.5\n", r"\[arm\]: Arm.m1 must be positive"),
        ("[arm]\ntau2_max = 0\n", r"\[arm\]: Arm.tau2_max must be positive"),
        ("[arm]\ng = -9.81\n", r"\[arm\]: Arm.g must be non-negative"),
        ("[arm]\nl1 = 'long'\n", r"\[arm\]: l1 must be a number"),
        ("[arm]\nl1 = true\n", r"\[arm\]: l1 must be a number"),
        ("[arm]\ndt_min = 2.0\n", r"\[arm\]: Arm.dt_min .* must not exceed"),
        ("arm = 3\n", r"\[arm\] must be a table"),
        ("[compare.arm]\nm1 = 0\n", r"\[compare.arm\]: Arm.m1 must be positive"),
    ],
)
def test_bad_arm_tables_are_clear_errors(tmp_path, text, msg):
    f = tmp_path / "bad_arm.toml"
    f.write_text(text)
    with pytest.raises(ValueError, match=msg):
        load_settings(CompareSettings, f, "compare")


def test_settings_refuse_an_arm_that_is_not_an_arm():
    with pytest.raises(ValueError, match="r2opt.Arm"):
        CompareSettings(arm={"l1": 1.0})


def test_presets_live_with_the_settings():
    from ga import GASettings
    from store import BuildSettings
    from studies.settings import PRESETS, build_settings_for, ga_settings_for

    assert PRESETS == ("plain", "default")
    assert ga_settings_for("plain") == GASettings.paper() and ga_settings_for("default") == GASettings.default()
    assert ga_settings_for("default", 7).generations == 7 and ga_settings_for("plain", 7) == GASettings.paper(
        generations=7
    )
    assert build_settings_for("default") == BuildSettings() and build_settings_for("plain") == BuildSettings.plain()
    for fn in (ga_settings_for, build_settings_for):
        with pytest.raises(ValueError, match="unknown GA preset 'fancy'"):
            fn("fancy")


def test_docs_studies_toml_example_loads(tmp_path):
    """The settings file of docs/studies.md is valid for every study, with its [arm] and [compare.arm]."""
    import re
    from pathlib import Path

    from r2opt import Arm
    from studies.settings import BenchSettings

    doc = (Path(__file__).resolve().parents[2] / "docs" / "studies.md").read_text()
    (block,) = re.findall(r"```toml\n(.*?)```", doc, re.S)
    f = tmp_path / "study.toml"
    f.write_text(block)
    arm = Arm(m1=0.7, m2=0.3, tau1_max=20.0, tau2_max=6.5)
    p = load_settings(PaperSettings, f, "paper")
    assert p.arm == arm and p == PaperSettings(arm=arm)
    c = load_settings(CompareSettings, f, "compare")
    assert c == CompareSettings(arm=Arm(m1=0.7, m2=0.3, tau1_max=24.0, tau2_max=6.5))
    assert load_settings(BenchSettings, f, "bench") == BenchSettings()
