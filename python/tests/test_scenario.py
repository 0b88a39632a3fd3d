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


def _paper_dict():
    """paper.toml as the dict tomllib reads."""
    import tomllib

    from conftest import ROOT

    with open(ROOT / "scenarios" / "paper.toml", "rb") as f:
        return tomllib.load(f)


def test_from_dict_is_the_file(paper_path):
    from_file = quadviz.run(quadviz.Scenario.load(paper_path)).summary
    from_dict = quadviz.run(quadviz.Scenario.from_dict(_paper_dict(), name="paper.toml")).summary
    assert from_dict == from_file


def test_from_dict_errors_are_located_at_the_field():
    structure = _paper_dict()
    structure["channels"]["pitch"]["gains"]["kappa"] = -5.0
    with pytest.raises(quadviz.ScenarioError, match=r"channels\.pitch\.gains\.kappa"):
        quadviz.Scenario.from_dict(structure)
    with pytest.raises(TypeError, match="duration"):
        quadviz.Scenario.from_dict({**_paper_dict(), "duration": object()})


def test_with_values_sets_fields_by_their_paths_as_the_file_would(paper_path):
    base = quadviz.Scenario.load(paper_path)
    edited = base.with_values({"vehicle.mass": 0.8, "channels.*.disturbance.phase": 0.5, "controllers.SMC.gains.roll.kappa": 6.0})
    # The same values written into the structure by hand.
    structure = _paper_dict()
    structure.setdefault("vehicle", {})["mass"] = 0.8
    for channel in structure["channels"].values():
        channel["disturbance"]["phase"] = 0.5
    smc = next(c for c in structure["controllers"] if c["name"] == "SMC")
    smc.setdefault("gains", {}).setdefault("roll", {})["kappa"] = 6.0
    by_hand = quadviz.Scenario.from_dict(structure, name="paper.toml")
    assert quadviz.run(edited).summary == quadviz.run(by_hand).summary
    assert quadviz.run(edited).summary != quadviz.run(base).summary
    # The base is unchanged.
    assert quadviz.run(base).summary == quadviz.run(quadviz.Scenario.load(paper_path)).summary


def test_with_values_errors_name_the_field_and_what_is_valid(paper_path):
    base = quadviz.Scenario.load(paper_path)
    with pytest.raises(quadviz.ScenarioError, match="did you mean"):
        base.with_values({"vehicle.mas": 0.8})
    with pytest.raises(quadviz.ScenarioError, match=r"vehicle\.mass"):
        base.with_values({"vehicle.mass": -1.0})
    with pytest.raises(quadviz.ScenarioError, match="no controller named"):
        base.with_values({"controllers.LQR.gains.roll.kappa": 1.0})
    with pytest.raises(TypeError, match="number"):
        base.with_values({"vehicle.mass": "heavy"})
