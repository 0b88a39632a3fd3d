import math

import numpy as np
import pytest

import quadviz
from conftest import columns

CHANNELS = ["roll", "pitch", "yaw", "altitude"]


class PD:
    """Hover thrust m·g/(cos φ cos θ) and a PD on each channel's error through the model's input
    gains (b1 = arm/ix, b2 = arm/iy, b3 = 1/iz, −cos φ cos θ/m): each error obeys
    η̈ = −kp η − kd η̇ (+ δ), a double pole at −ω."""

    level = "wrench"

    def __init__(self, name="PD", omega=20.0):
        self.name = name
        self.kp = omega * omega
        self.kd = 2.0 * omega
        self.calls = 0

    def command(self, obs):
        self.calls += 1
        x = obs.state
        y = x[[0, 2, 4, 6]]
        rate = x[[1, 3, 5, 7]]
        ref = obs.reference
        wanted = ref[:, 2] - self.kp * (y - ref[:, 0]) - self.kd * (rate - ref[:, 1])
        tilt = math.cos(x[0]) * math.cos(x[2])
        u1 = obs.mass * (obs.g - wanted[3]) / tilt  # z down: z̈ = g − cos φ cos θ U1/m
        return np.array(
            [
                u1,
                wanted[0] * obs.ix / obs.arm,
                wanted[1] * obs.iy / obs.arm,
                wanted[2] * obs.iz,
            ]
        )


def test_pd_flies_beside_smc_blf(paper_path):
    scenario = quadviz.Scenario.load(paper_path)
    pd = PD()
    result = quadviz.run(scenario, controllers=[pd])
    assert pd.calls == scenario.steps + 1
    summary = result.summary
    assert list(summary.controllers) == ["SMC", "SMC-BLF", "PD"]
    mine = summary.controllers["PD"]
    assert mine.law == "python"
    assert mine.fault is None
    assert mine.end_time == pytest.approx(scenario.duration)
    for channel, figures in mine.channels.items():
        assert figures.constraint_held, channel
        assert figures.max_abs_error < 0.2, channel
        # Only δ = sin t is left once settled: |η| ≈ 1/kp.
        assert figures.rms_error < 0.02, channel
    series = columns(result.series())
    for channel, figures in mine.channels.items():
        eta1 = series[f"PD/{channel}/eta1"]
        assert eta1.shape == (scenario.steps + 1,)
        assert np.max(np.abs(eta1)) == figures.max_abs_error
        assert f"PD/{channel}/sigma" not in series
    # The built-ins fly as without it.
    alone = quadviz.run(scenario).summary
    assert [summary.controllers[n] for n in ("SMC", "SMC-BLF")] == list(alone.controllers.values())


def test_inputs_are_what_it_commanded(paper_path):
    scenario = quadviz.Scenario.load(paper_path)

    class Constant:
        name, level = "hover", "wrench"

        def command(self, obs):
            return [obs.mass * obs.g, 0.0, 0.0, 0.0]

    series = columns(quadviz.run(scenario, [Constant()]).series())
    thrust = series["hover/altitude/input"]
    active = ~np.isnan(thrust)
    assert active[0]
    np.testing.assert_allclose(thrust[active], 0.65 * 9.81)
    assert np.all(series["hover/roll/input"][active] == 0.0)


def test_observation(paper_path):
    scenario = quadviz.Scenario.load(paper_path)
    seen = []

    class Recorder:
        name, level = "rec", "wrench"

        def command(self, obs):
            if not seen:
                seen.append(
                    (obs.t, obs.state.copy(), obs.reference.copy(), obs.lower.copy(), obs.upper.copy(), obs.mass, obs.g)
                )
            return (obs.mass * obs.g, 0.0, 0.0, 0.0)

    quadviz.run(scenario, [Recorder()])
    t, state, reference, lower, upper, mass, g = seen[0]
    assert t == 0.0
    assert state.shape == (12,)
    np.testing.assert_array_equal(state[[0, 1, 2, 3, 4, 5, 6, 7]], [0.25, 1.5, -0.25, -1.5, 0.30, 1.3, 1.30, 1.5])
    assert reference.shape == (4, 3)
    np.testing.assert_allclose(reference[:, 0], [0.1, -0.1, 0.2, 1.2])
    np.testing.assert_allclose(upper, [0.35, 0.35, 0.40, 1.40])
    np.testing.assert_allclose(lower, [-0.35, -0.35, -0.40, -1.40])
    assert (mass, g) == (0.65, 9.81)


class Divider(PD):
    def command(self, obs):
        if obs.t > 0.5:
            return 1 / 0
        return super().command(obs)


def test_exception_stops_the_run(paper_path):
    scenario = quadviz.Scenario.load(paper_path)
    with pytest.raises(quadviz.ControllerError) as caught:
        quadviz.run(scenario, [Divider(name="divider")])
    message = str(caught.value)
    assert "ZeroDivisionError" in message
    assert '"divider"' in message
    assert "t = 0.501 s" in message
    assert "return 1 / 0" in message  # the traceback's source line
    assert isinstance(caught.value.__cause__, ZeroDivisionError)
    assert issubclass(quadviz.ControllerError, RuntimeError)


def test_wrong_shape_is_an_error(paper_path):
    class Three:
        name, level = "three", "wrench"

        def command(self, obs):
            return [1.0, 2.0, 3.0]

    with pytest.raises(quadviz.ControllerError, match="returned 3 numbers, not 4"):
        quadviz.run(quadviz.Scenario.load(paper_path), [Three()])


def test_wrong_level(paper_path):
    pd = PD()
    pd.level = "rates"
    with pytest.raises(ValueError, match="valid levels: \"wrench\""):
        quadviz.run(quadviz.Scenario.load(paper_path), [pd])
    assert pd.calls == 0


def test_duplicate_name(paper_path):
    with pytest.raises(ValueError, match="SMC-BLF"):
        quadviz.run(quadviz.Scenario.load(paper_path), [PD(name="SMC-BLF")])


def test_missing_command(paper_path):
    class Nothing:
        name, level = "nothing", "wrench"

    with pytest.raises(TypeError, match="command"):
        quadviz.run(quadviz.Scenario.load(paper_path), [Nothing()])


class Attitude:
    """The references' angles, handed to the attitude loop, with a PD thrust on altitude."""

    name, level = "attitude", "thrust_attitude"

    def command(self, obs):
        x, ref = obs.state, obs.reference
        wanted = ref[3, 2] - 25.0 * (x[6] - ref[3, 0]) - 10.0 * (x[7] - ref[3, 1])
        u1 = obs.mass * (obs.gravity - wanted) / (math.cos(x[0]) * math.cos(x[2]))
        return [u1, ref[0, 0], ref[1, 0], ref[2, 0]]


def test_a_python_controller_flies_at_the_attitude_level(paper_path):
    result = quadviz.run(quadviz.Scenario.load(paper_path), controllers=[Attitude()])
    assert result.summary.controllers["attitude"].fault is None
    series = columns(result.series())
    late = series["t"] >= 2.0
    # The attitude loop's PD lags by kd/kp · |ẏ_d| ≤ 0.1 · 0.1 rad; δ/kp ≤ 1/400 rad.
    for channel in ["roll", "pitch", "yaw"]:
        worst = np.max(np.abs(series[f"attitude/{channel}/eta1"][late]))
        assert worst < 0.02, (channel, worst)
    assert np.max(np.abs(series["attitude/altitude/eta1"][late])) < 0.05


class Spin:
    """Every rotor at the hover speed √(m g / 4b)."""

    name, level = "spin", "rotor_speeds"

    def command(self, obs):
        return [math.sqrt(obs.mass * obs.gravity / (4.0 * obs.thrust_coefficient))] * 4


def test_rotor_speeds_from_python_reach_the_rotors_as_they_are(paper_path):
    result = quadviz.run(quadviz.Scenario.load(paper_path), controllers=[Spin()])
    series = columns(result.series())
    # The wrench the speeds stand for: U1 = 4 b Ω² = m g, no torques.
    scenario_mass, g = 0.65, 9.81
    assert series["spin/altitude/input"][0] == pytest.approx(scenario_mass * g, rel=1e-12)
    assert series["spin/roll/input"][0] == pytest.approx(0.0, abs=1e-12)
