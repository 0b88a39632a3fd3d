"""What a hostile pass found from Python: outputs that replaced the scenario, dicts that crashed
the interpreter, a Gymnasium environment that deadlocked or flew what it should have refused, and
arguments that were accepted and ignored. Each now raises a Python error that names the fault."""

import threading
import tomllib

import numpy as np
import pytest

import quadviz
from conftest import columns
from quadviz.gym import QuadvizEnv, QuadvizVectorEnv


@pytest.fixture
def short(paper_path, tmp_path):
    """The paper lasting 0.05 s, written to a file of its own."""
    path = tmp_path / "s.toml"
    path.write_text(paper_path.read_text().replace("duration = 10.0", "duration = 0.05"))
    return path


def test_save_never_replaces_the_scenario_after_a_change_of_directory(short, tmp_path, monkeypatch):
    before = short.read_bytes()
    monkeypatch.chdir(tmp_path)
    scenario = quadviz.Scenario.load("s.toml")
    monkeypatch.chdir("/")
    with pytest.raises(ValueError, match="same file"):
        quadviz.run(scenario, save=str(short))
    assert short.read_bytes() == before
    # A scenario parsed from a file's text, or made from a dict, under that file's name.
    for made in (
        quadviz.Scenario.parse(before.decode(), str(short)),
        quadviz.Scenario.from_dict(tomllib.loads(before.decode()), str(short)),
    ):
        with pytest.raises(ValueError, match="same file"):
            quadviz.run(made, save=str(short))
        assert short.read_bytes() == before


def test_a_dict_that_contains_itself_or_nests_too_deep_is_an_error_not_a_crash():
    cyclic = {"duration": 1.0}
    cyclic["vehicle"] = cyclic
    with pytest.raises(quadviz.ScenarioError, match="nested more than"):
        quadviz.Scenario.from_dict(cyclic)
    deep = inner = {}
    for _ in range(5000):
        inner["x"] = {}
        inner = inner["x"]
    with pytest.raises(quadviz.ScenarioError, match="nested more than"):
        quadviz.Scenario.from_dict(deep)
    looped = [1.0]
    looped.append(looped)
    with pytest.raises(quadviz.ScenarioError, match="nested more than"):
        quadviz.Scenario.from_dict({"duration": looped})
    with pytest.raises(quadviz.ScenarioError, match="does not fit a TOML integer"):
        quadviz.Scenario.from_dict({"duration": 10**30})
    campaign = {"runs": 2}
    campaign["vary"] = [campaign]
    with pytest.raises(quadviz.ScenarioError, match="nested more than"):
        quadviz.campaign(campaign, progress=False)


def test_campaign_threads_beyond_the_limit_are_refused(short):
    campaign = {"base": str(short), "runs": 2, "vary": [{"field": "vehicle.mass", "uniform": [0.6, 0.7]}]}
    for threads in (0, 10_000):
        with pytest.raises(ValueError, match="threads = 0|1 to 1024") as error:
            quadviz.campaign(campaign, threads=threads, progress=False)
        assert "threads" in str(error.value)


@pytest.mark.parametrize(
    "answer, named",
    [(["6.3", 0.0, 0.0, 0.0], "str"), ([True, 0.0, 0.0, 0.0], "bool"), (np.array([1, 0, 0, 1], dtype=bool), "bool")],
)
def test_a_controller_must_return_numbers(short, answer, named):
    class Odd:
        name, level = "Odd", "wrench"

        def command(self, obs):
            return answer

    with pytest.raises(quadviz.ControllerError) as error:
        quadviz.run(quadviz.Scenario.load(short), controllers=[Odd()])
    cause = error.value.__cause__
    assert isinstance(cause, TypeError) and "4 numbers" in str(cause) and named in str(cause), cause


def test_arguments_that_mean_nothing_or_are_out_of_range_are_refused(short):
    scenario = quadviz.Scenario.load(short)
    with pytest.raises(TypeError, match="ports"):
        quadviz.run(scenario, ports=(8000, 8001))
    with pytest.raises(ValueError, match="speed = -1(.0)? is not valid") as error:
        quadviz.run(scenario, speed=-1.0)
    assert "--speed" not in str(error.value), "no CLI flag the caller never typed"


def test_a_gym_environment_refuses_what_it_cannot_fly(paper_path):
    scenario = quadviz.Scenario.load(paper_path).with_values({"duration": 0.05})
    # A range whose middle is valid but whose low end is not is refused at once, not mid-training.
    with pytest.raises(ValueError, match="its end -0.5 is not valid"):
        QuadvizEnv(scenario, randomize={"vehicle.mass": (-0.5, 2.0)})
    env = QuadvizEnv(scenario)
    env.reset(seed=0)
    hover = np.array([env.vehicle["mass"] * env.vehicle["gravity"], 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"shape \(4,\), not \(2, 2\)"):
        env.step(hover.reshape(2, 2))
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan, 0.0, 0.0, 0.0]))
    over = False
    while not over:
        _, _, terminated, truncated, _ = env.step(hover)
        over = terminated or truncated
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(hover)
    env.reset(seed=1)
    env.step(hover)
    vector = QuadvizVectorEnv(scenario, 2)
    vector.reset(seed=0)
    with pytest.raises(ValueError, match=r"shape \(2, 4\)"):
        vector.step(np.zeros(8))


def test_one_environment_stepped_from_two_threads_raises_rather_than_deadlocks(paper_path):
    # Steps long enough (500 episodes, 100 simulation steps each) that the two threads' steps
    # overlap: the second to arrive finds the first inside Rust, with the interpreter released.
    count = 500
    env = QuadvizVectorEnv(quadviz.Scenario.load(paper_path).with_values({"control_rate": 10.0}), count)
    env.reset(seed=0)
    actions = np.tile([6.0, 0.0, 0.0, 0.0], (count, 1))
    errors = []

    def steps():
        try:
            for _ in range(5):
                env.step(actions)
        except RuntimeError as error:
            errors.append(error)

    threads = [threading.Thread(target=steps) for _ in range(2)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=120)
    assert not any(thread.is_alive() for thread in threads), "deadlocked"
    assert errors and "another thread" in str(errors[0]), errors


def test_errors_in_a_dict_or_from_with_values_name_its_keys(paper_path):
    structure = tomllib.loads(paper_path.read_text())
    structure["channels"]["roll"]["gains"]["kappa"] = -1.0
    with pytest.raises(quadviz.ScenarioError) as error:
        quadviz.Scenario.from_dict(structure)
    message = str(error.value)
    assert message.startswith(
        'the dict given as scenario.toml at ["channels"]["roll"]["gains"]["kappa"] (`channels.roll.gains.kappa`): '
    ), message
    assert ":1:1" not in message
    with pytest.raises(quadviz.ScenarioError) as error:
        quadviz.Scenario.load(paper_path).with_values({"vehicle.mass": -1.0})
    message = str(error.value)
    assert "with_values({'vehicle.mass': -1.0}) at [\"vehicle\"][\"mass\"] (`vehicle.mass`): " in message, message


def test_with_values_of_a_whole_number_field_says_what_it_takes(paper_path):
    with pytest.raises(quadviz.ScenarioError) as error:
        quadviz.Scenario.load(paper_path).with_values({"seed": 5})
    assert "it takes a whole number" in str(error.value) and "1.0" not in str(error.value), error.value


@pytest.mark.parametrize("fails_from", [0.0, 0.5])
def test_summary_and_series_agree_on_the_sample_of_a_fault(paper_path, fails_from):
    """The state at which a fault is found is shown where it is finite; the input that failed
    there is not. The summary's figures and the series follow the same rule."""
    scenario = quadviz.Scenario.load(paper_path).with_values({"duration": 1.0})

    class FailsLater:
        name, level = "late", "wrench"

        def command(self, obs):
            if obs.t >= fails_from:
                return [float("nan")] * 4
            return [obs.mass * obs.g, 0.0, 0.0, 0.0]

    result = quadviz.run(scenario, [FailsLater()])
    mine = result.summary.controllers["late"]
    assert mine.fault.time == pytest.approx(fails_from)
    series = columns(result.series())
    at = int(round(fails_from / scenario.dt))
    for channel, figures in mine.channels.items():
        y = series[f"late/{channel}/y"]
        assert np.isfinite(y[: at + 1]).all() and np.isnan(y[at + 1 :]).all(), channel
        assert np.nanmax(np.abs(y)) == figures.max_abs_output, channel
        assert np.nanmax(np.abs(series[f"late/{channel}/eta1"])) == figures.max_abs_error, channel
        assert np.isnan(series[f"late/{channel}/input"][at:]).all(), channel
