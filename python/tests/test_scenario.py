import pytest

import quadviz


def test_load_paper(paper_path):
    scenario = quadviz.Scenario.load(paper_path)
    assert scenario.name == "paper"
    assert scenario.duration == 10.0
    assert scenario.dt == 0.001
    assert scenario.steps == 10_000
    assert scenario.controllers == ["SMC", "SMC-BLF"]


def test_load_accepts_str(paper_path):
    assert quadviz.Scenario.load(str(paper_path)).name == "paper"


def test_parse_names_default_from_file(paper_path):
    text = paper_path.read_text().replace('name = "paper"\n', "")
    assert quadviz.Scenario.parse(text).name == "scenario"
    assert quadviz.Scenario.parse(text, name="mine.toml").name == "mine"


def test_bad_field_is_located(paper_path, tmp_path):
    text = paper_path.read_text()
    original = "gains = { c1 = 2.0, kappa = 5.0, l_delta = 1.0 }"
    assert text.count(original) == 2  # roll, then pitch
    bad = text.replace(original, original.replace("kappa = 5.0", "kappa = -5.0"), 1)
    line = bad.splitlines().index(original.replace("kappa = 5.0", "kappa = -5.0")) + 1
    path = tmp_path / "bad.toml"
    path.write_text(bad)
    with pytest.raises(quadviz.ScenarioError) as caught:
        quadviz.Scenario.load(path)
    message = str(caught.value)
    assert "channels.roll.gains.kappa" in message
    assert f"{path}:{line}:" in message
    # The same text through parse names the same field and line, under the given name.
    with pytest.raises(quadviz.ScenarioError) as parsed:
        quadviz.Scenario.parse(bad, name="given.toml")
    assert f"given.toml:{line}:" in str(parsed.value)
    assert "channels.roll.gains.kappa" in str(parsed.value)


def test_scenario_error_is_value_error():
    assert issubclass(quadviz.ScenarioError, ValueError)
    with pytest.raises(ValueError):
        quadviz.Scenario.parse("duration = ")


def test_missing_file(tmp_path):
    missing = tmp_path / "missing.toml"
    with pytest.raises(quadviz.ScenarioError, match="cannot read scenario"):
        quadviz.Scenario.load(missing)


def test_empty_text():
    with pytest.raises(quadviz.ScenarioError, match="empty"):
        quadviz.Scenario.parse("   \n")
